"""The whole set of wrenches a grasp withstands, built once, queried in bulk.

With the planar contact model every limit is linear in the contact-frame
components ``x``: ``P = {x : A x <= b}`` (friction cone edges, normal-force
bounds, joint torque limits) is a polytope, and the withstandable external
wrenches are its image ``S = {-G x : x in P}``, itself a polytope. It is
built exactly: the vertices of ``P`` by enumerating every choice of ``n``
active constraints (``n = 2k``, vectorised), their images, one convex hull.
Queries are then one matrix product against the hull's facets:

- membership (``contains``) and a signed margin (``margin``: distance to the
  nearest facet plane, positive inside, in scaled wrench units
  ``(f_x, f_y, m_z / L)``);
- the largest scale along directions (``max_scale``), exactly;
- volume, the largest origin-centred inscribed ball (a task-aware quality)
  and the direction in which it touches (the worst direction).

``P`` must be bounded: pass ``f_max`` when forces through a joint axis
could grow without loading the joint.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull, QhullError

from .._validate import as_array, as_scalar
from ..contacts import Grasp
from ..errors import InvalidInputError
from ..forces import force_model
from ..forces.model import about
from ..forces.problem import planar_limits
from ..hand import MDH, Hand, IKSolution, Placement
from ..solvers import ConicProblem, Status, solve

__all__ = ["WrenchSet", "wrench_set"]

#: Above this many active-set combinations, vertex enumeration is refused.
MAX_COMBINATIONS = 400_000
#: An active set is a vertex when its relative determinant exceeds this.
VERTEX_DET_TOL = 1e-10
#: A vertex is feasible when no constraint is violated by more than this (relative).
VERTEX_FEAS_TOL = 1e-9
#: Facets whose (normal, offset) agree to this relative precision are merged.
FACET_MERGE_TOL = 1e-9
#: A polygon block is unbounded when its rows' directions leave a gap within this of pi.
BOUNDED_ANGLE_TOL = 1e-12
#: A direction counts as leaving through a facet when its projection exceeds this.
TINY = 1e-300


@dataclass(frozen=True, eq=False)
class WrenchSet:
    """The withstandable-wrench polytope of one grasp and configuration.

    Attributes
    ----------
    vertices : ndarray, shape (v, 3)
        Vertices (N, N, N m).
    normals : ndarray, shape (f, 3)
        Unit outward facet normals in scaled coordinates ``(f_x, f_y, m_z / L)``.
    offsets : ndarray, shape (f,)
        Facet offsets: ``normals @ w_scaled <= offsets`` inside.
    length : float
        The torque scale ``L`` (m).
    empty : bool
        No wrench is withstood (the limits admit no forces).
    center : ndarray, shape (2,)
        The local point (m, the contacts' centroid) the set is built and queried about:
        wrenches are moved there before any product, so a grasp far from the origin
        gives the same answers as at the origin.
    local_normals, local_offsets : ndarray
        The facets in the scaled coordinates ``(f_x, f_y, m_z / L)`` about ``center``;
        ``normals``/``offsets`` are the same facets about the origin.
    """

    vertices: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    length: float
    empty: bool = False
    info: dict = field(default_factory=dict)
    center: np.ndarray = field(default_factory=lambda: np.zeros(2))
    local_normals: np.ndarray | None = None
    local_offsets: np.ndarray | None = None

    def _array(self, w: object, name: str) -> np.ndarray:
        a = as_array(f"{name} (fx, fy, mz)", w)
        if a.ndim == 0 or a.shape[-1] != 3:
            raise InvalidInputError(f"{name} must have shape (..., 3) = (fx, fy, mz), got "
                                    f"{a.shape}")
        return a

    def _scaled(self, w: object, name: str = "wrenches") -> np.ndarray:
        """Wrenches about the origin in the scaled coordinates about :attr:`center`."""
        return about(self._array(w, name), self.center) * np.array([1.0, 1.0,
                                                                     1.0 / self.length])

    def _facets(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The local facets ``(normals, offsets)`` and, per facet, the factor turning a
        local distance to its plane into the distance about the origin (``1 / |S' n|``
        for the shear ``S`` between the two coordinates)."""
        if self.local_normals is None:  # built by hand about the origin
            return self.normals, self.offsets, np.ones(len(self.offsets))
        return self.local_normals, self.local_offsets, self.info["facet_factor"]

    def margin(self, wrenches: object, chunk: int = 200_000) -> np.ndarray:
        """Signed distance to the nearest facet plane (scaled units), shape (...).

        Positive inside (the distance to the boundary), negative outside (a
        lower bound on the distance to the set).
        """
        ws = self._scaled(wrenches)
        flat = ws.reshape(-1, 3)
        out = np.empty(flat.shape[0])
        if self.empty:
            out[:] = -np.inf
            return out.reshape(ws.shape[:-1])
        N, off, f = self._facets()  # the distances about the origin, from local products
        NT = np.ascontiguousarray(N.T)
        for i in range(0, flat.shape[0], chunk):
            out[i : i + chunk] = ((off - flat[i : i + chunk] @ NT) * f).min(axis=1)
        return out.reshape(ws.shape[:-1])

    def contains(self, wrenches: object, tol: float = 0.0) -> np.ndarray:
        """Whether each wrench is withstood (``margin >= -tol``), shape (...)."""
        tol = as_scalar("tol", tol, low=0.0)
        return self.margin(wrenches) >= -tol

    def max_scale(self, directions: object) -> np.ndarray:
        """Largest ``s >= 0`` with ``s d`` in the set, shape (...) (``inf`` if unbounded;
        0 when the origin itself is not inside)."""
        ds = self._scaled(directions, "directions")
        flat = ds.reshape(-1, 3)
        if np.any(~np.any(flat != 0, axis=1)):
            raise InvalidInputError("directions must be nonzero (a scale along no direction is "
                                    "undefined)")
        if self.empty or np.any(self.offsets < 0):
            return np.zeros(flat.shape[0]).reshape(ds.shape[:-1])
        # about the centre (as a wrench is), local facets: the scale is a ratio, the same
        # in either coordinates
        N, off, _ = self._facets()
        proj = flat @ N.T  # (m, f)
        with np.errstate(divide="ignore"):
            s = np.where(proj > TINY, off / proj, np.inf)
        return s.min(axis=1).reshape(ds.shape[:-1])

    @property
    def volume(self) -> float:
        """Volume in scaled units (N^2 N m / m)."""
        if self.empty:
            return 0.0  # the shear to the local coordinates keeps volumes (determinant 1)
        return float(ConvexHull(self._scaled(self.vertices)).volume)

    @property
    def inscribed_radius(self) -> float:
        """Radius of the largest origin-centred ball inside (scaled units); 0 if the
        origin is not interior."""
        if self.empty:
            return 0.0
        return float(max(0.0, self.offsets.min()))

    @property
    def worst_direction(self) -> np.ndarray:
        """Unit direction (scaled units) in which the inscribed ball touches the boundary."""
        return self.normals[int(np.argmin(self.offsets))]


@functools.lru_cache(maxsize=32)
def _all_combinations(m: int, n: int) -> np.ndarray:
    """Every choice of ``n`` of ``m`` rows in lexicographic order, shape (c, n); cached
    (a grasp of k contacts has the same ``m, n`` every time)."""
    combos = np.array(list(itertools.combinations(range(m), n)), dtype=np.intp).reshape(-1, n)
    combos.flags.writeable = False
    return combos


#: What wrench_set's refusal and the queries' warning say when the forces are unbounded.
UNBOUNDED = ("forces can grow without reaching a limit (no hand and no f_max, or f_max=inf "
             "with a force through a joint axis); pass f_max (N) to bound the normal forces "
             "(with a hand the default is its rated fingertip force tau_max / l_f)")


def forces_unbounded(model) -> bool:
    """Whether the planar limits of ``model`` leave the contact forces unbounded (exact
    for per-contact limits; otherwise one LP)."""
    A, b = planar_limits(model)
    bounded = _polygons_bounded(_split(A, b))
    if bounded is None:
        q = np.zeros(A.shape[1])
        q[0::2] = -1.0
        bounded = solve(ConicProblem.from_blocks(q, ineq=(A, b)),
                        solver="highs").status is not Status.UNBOUNDED
    return not bounded


def _blocks(A: np.ndarray) -> list[np.ndarray]:
    """The columns of ``A`` split into independent blocks: no row touches two blocks
    (the planar model's rows are per contact unless a joint is loaded by two contacts)."""
    S = A != 0
    n = A.shape[1]
    if n % 2 == 0:  # the usual case: each row within one contact's (f_n, f_t)
        touch = S[:, 0::2] | S[:, 1::2]
        if (touch.sum(axis=1) <= 1).all() and touch.any(axis=0).all():
            return [np.array([2 * j, 2 * j + 1]) for j in range(n // 2)]
    _, label = connected_components(S.T.astype(float) @ S > 0, directed=False)
    return [np.flatnonzero(label == r) for r in range(label.max() + 1)]


def _enumerate(A: np.ndarray, b: np.ndarray, scale: float) -> list[np.ndarray]:
    """Vertices of each ``{x : A[j] x <= b[j]}`` (``A`` (B, m, n), ``b`` (B, m)): every
    choice of ``n`` active rows that is regular and feasible (to ``VERTEX_FEAS_TOL *
    scale``), in lexicographic order of the choices; all B polytopes in one batch."""
    nb, m, n = A.shape
    if m < n:
        return [np.zeros((0, n)) for _ in range(nb)]
    combos = _all_combinations(m, n)
    V: list[list[np.ndarray]] = [[] for _ in range(nb)]
    for i in range(0, len(combos), 20000):
        C = combos[i : i + 20000]
        M = A[:, C]  # (B, c, n, n)
        det = np.linalg.det(M)
        ok = np.abs(det) > VERTEX_DET_TOL * np.abs(M).max(axis=(2, 3)) ** n
        if not ok.any():
            continue
        jb, jc = np.nonzero(ok)
        x = np.linalg.solve(M[jb, jc], b[jb[:, None], C[jc]][..., None])[..., 0]
        feas = (np.einsum("vmn,vn->vm", A[jb], x) - b[jb] <= VERTEX_FEAS_TOL * scale).all(axis=1)
        for j in range(nb):
            V[j].append(x[feas & (jb == j)])
    return [np.vstack(v) if v else np.zeros((0, n)) for v in V]


def _split(A: np.ndarray, b: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(columns, A_block, b_block) of each independent block (rows touching it)."""
    out = []
    for cols in _blocks(A):
        rows = np.flatnonzero((A[:, cols] != 0).any(axis=1))
        out.append((cols, A[np.ix_(rows, cols)], b[rows]))
    return out


def _polygons_bounded(parts) -> bool | None:
    """Whether every block is bounded, when all are 2-D (each contact's (f_n, f_t)):
    a polygon ``{x : a_i x <= b_i}`` is bounded exactly when the rows' directions leave
    no angular gap of pi or more. ``None`` when a block is not 2-D (ask an LP)."""
    for _, Ab, _ in parts:
        if Ab.shape[1] != 2:
            return None
        ang = np.sort(np.arctan2(Ab[:, 1], Ab[:, 0]))
        gaps = np.diff(np.r_[ang, ang[0] + 2 * np.pi])
        if len(ang) < 3 or gaps.max() >= np.pi - BOUNDED_ANGLE_TOL:
            return False
    return True


def _vertices(A: np.ndarray, b: np.ndarray, parts=None) -> np.ndarray:
    """Vertices of the bounded polytope ``{x : A x <= b}``, shape (v, n).

    When the columns split into independent blocks (each contact's limits touch only
    its own components), the polytope is the product of the blocks' polygons and its
    vertices are every combination of theirs: a 3-contact grasp needs three
    enumerations of C(5, 2) pairs (in one batch) instead of one of C(15, 6).
    """
    m, n = A.shape
    scale = 1.0 + np.abs(b).max()
    parts = _split(A, b) if parts is None else parts
    if len(parts) == 1:
        return _enumerate(A[None], b[None], scale)[0]
    if np.any(b[~(A != 0).any(axis=1)] < -VERTEX_FEAS_TOL * scale):
        return np.zeros((0, n))  # a violated row of zeros: empty
    shapes = {Ab.shape for _, Ab, _ in parts}
    if len(shapes) == 1:  # the usual case: every contact has the same limits
        Vs = _enumerate(np.stack([Ab for _, Ab, _ in parts]),
                        np.stack([bb for _, _, bb in parts]), scale)
    else:
        Vs = [_enumerate(Ab[None], bb[None], scale)[0] for _, Ab, bb in parts]
    if any(not len(Vb) for Vb in Vs):
        return np.zeros((0, n))
    idx = np.meshgrid(*[np.arange(len(Vb)) for Vb in Vs], indexing="ij")
    X = np.zeros((idx[0].size, n))
    for (cols, _, _), Vb, ix in zip(parts, Vs, idx, strict=True):
        X[:, cols] = Vb[ix.ravel()]
    return X


def wrench_set(grasp: Grasp, hand: MDH | Hand | None = None,
               ik: IKSolution | Placement | None = None, length: float | None = None,
               **limits) -> WrenchSet:
    """Build the :class:`WrenchSet` of ``grasp`` (and hand configuration).

    Parameters
    ----------
    grasp : Grasp
    hand, ik : optional
        The MDH and an IKSolution, or any Hand and a Placement (its joints' torques
        ``J(q)^T f`` bounded per joint; see :func:`graspopt.distribute_forces`).
        Hand configuration whose joint torque limits apply.
    length : float, optional
        Torque scale L (m) for margins and volumes; default the grasp's.
    **limits
        ``mu``, ``f_min``, ``f_max`` (N), ``tau_max`` (N m).
    """
    model = force_model(grasp, hand, ik, **limits)
    L = grasp.torque_scale if length is None else as_scalar(
        "length", length, low=0.0, strict_low=True, unit="m")
    A, b = planar_limits(model)
    n = A.shape[1]
    parts = _split(A, b)
    bounded = _polygons_bounded(parts)
    if bounded is None:  # not per-contact polygons: maximise the total squeeze over P
        q = np.zeros(n)
        q[0::2] = -1.0
        ray = solve(ConicProblem.from_blocks(q, ineq=(A, b)), solver="highs")
        bounded = ray.status is not Status.UNBOUNDED
        if ray.status is Status.INFEASIBLE:
            return WrenchSet(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), L, empty=True)
    if not bounded:
        raise InvalidInputError(f"the withstandable set is unbounded: {UNBOUNDED}")
    ncomb = int(np.prod(range(A.shape[0] - n + 1, A.shape[0] + 1)) //
                np.prod(range(1, n + 1)))
    if ncomb > MAX_COMBINATIONS:
        raise InvalidInputError(f"vertex enumeration would try {ncomb} active sets; use "
                                "withstands() / max_wrench_scale() (one LP per wrench) instead")
    X = _vertices(A, b, parts)
    if not len(X):  # bounded and no vertex: no forces satisfy the limits
        return WrenchSet(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), L, empty=True)
    # external wrenches that these forces balance, about the contacts' centroid
    W = -(X @ model.G_local.T)
    Ws = W * np.array([1.0, 1.0, 1.0 / L])
    try:
        hull = ConvexHull(Ws)
    except QhullError as e:
        raise InvalidInputError(f"the withstandable set is flat (no interior): {e}") from e
    eq = hull.equations  # n . w + c <= 0 inside, |n| = 1
    N, off = eq[:, :3], -eq[:, 3]
    # merge coplanar facets (Qhull triangulates)
    key = np.round(np.c_[N, off] / max(TINY, np.abs(off).max() + 1.0) / FACET_MERGE_TOL)
    _, first = np.unique(key, axis=0, return_index=True)
    N, off = N[first], off[first]
    No, factor = _about_origin(N, model.center, L)
    return WrenchSet(about(W[hull.vertices], -model.center), No, off * factor, L,
                     info={"force_vertices": len(X), "combinations": ncomb,
                           "facet_factor": factor},
                     center=model.center, local_normals=N, local_offsets=off)


def _about_origin(N: np.ndarray, c: np.ndarray, L: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit facet normals (f, 3) in the scaled coordinates about ``c`` (m) as unit normals
    about the origin, and the factor per facet that turns an offset (or a distance) about
    ``c`` into one about the origin: ``y_c = S y_o`` with ``S`` the shear adding
    ``(c_y f_x - c_x f_y) / L`` to the moment, so ``n . y_c = (S' n) . y_o``."""
    No = N.copy()
    No[:, 0] += N[:, 2] * c[1] / L
    No[:, 1] -= N[:, 2] * c[0] / L
    nn = np.linalg.norm(No, axis=1)
    return No / nn[:, None], 1.0 / nn
