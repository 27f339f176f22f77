"""The 6-D withstandable-wrench set of a grasp at mesh contacts, with certified inner and outer
bounds.

With exact Coulomb cones the set ``S = {-G x : x feasible}`` (the wrenches
the contacts hold, :mod:`graspopt.forces.mesh`; its limits are the blocks of the one force
builder, :mod:`graspopt.forces.frames`, without the equilibrium) is convex but not a
polytope, so it is bracketed by support functions. Moments are taken about the contacts'
centroid ``c`` (:func:`~graspopt.forces.mesh_axes.local_point`), so the set and every
number of it are the same wherever the grasp is: a wrench ``(f, m)`` about the caller's
origin is ``(f, m - c x f)`` about ``c``, and answers (membership, the worst direction)
are given back in the caller's frame. In scaled coordinates
``y = (f, m_c / L)`` (``L`` a torque length, m) and for unit directions
``u_j``, one SOCP each gives ``h(u_j) = max_{y in S} u_j . y`` and a maximiser
``y_j`` in ``S``:

- inner bound ``conv{y_j}`` (every ``y_j`` is a held wrench: contained);
- outer bound ``{y : u_j . y <= h(u_j)}`` (supporting half-spaces: contains S).

Both volumes bracket ``vol(S)``. The largest origin-centred ball in ``S``
(the task-independent capacity) has radius ``r* = min_u h(u)``: the inner
hull's nearest facet gives ``r_in <= r*`` and the smallest sampled support
``r_out >= r*``; the directions of the inner hull's nearest facets are added
and re-solved a few rounds, so the bracket tightens where it matters, and
the worst direction is the sampled ``u`` of least support. Membership is
certified where the bounds decide it (inside the inner hull: held; outside
the outer one: not held) and settled by one SOCP otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from .._validate import as_scalar
from ..contacts import grasp_matrix_3d
from ..contacts.contacts3d import Grasp3D
from ..errors import InvalidInputError
from ..forces import HandAxes, build_mesh_problem, withstands_mesh
from ..forces.deprecation import renamed
from ..forces.mesh import with_hand
from ..forces.mesh_axes import local_point
from ..forces.model import about_6d
from ..solvers import Status, prepare

__all__ = ["MeshWrenchSet", "wrench_set_mesh", "sphere_directions"]


def sphere_directions(n: int, seed: int = 0) -> np.ndarray:
    """``n`` unit directions in R^6: the 12 axis directions, then seeded Gaussian ones."""
    ax = np.vstack([np.eye(6), -np.eye(6)])
    rest = np.random.default_rng(seed).standard_normal((max(0, n - 12), 6))
    rest /= np.linalg.norm(rest, axis=1)[:, None]
    return np.vstack([ax, rest])[:n] if n >= 12 else ax[:n]


@dataclass(frozen=True, eq=False)
class MeshWrenchSet:
    """Inner and outer bounds of the 6-D withstandable set (scaled units ``(f, m_c / L)``,
    moments about :attr:`center`).

    Attributes
    ----------
    directions : ndarray (p, 6)
        Unit directions solved.
    support : ndarray (p,)
        ``h(u_j)`` (N, scaled).
    points : ndarray (p, 6)
        Maximisers (held wrenches, scaled).
    length : float
        ``L`` (m).
    inner_volume, outer_volume : float
        Certified ``inner <= vol(S) <= outer`` (scaled units, N^6).
    radius_bounds : (float, float)
        ``r_in <= r* <= r_out``: the largest origin-centred ball in S.
    worst_direction : ndarray (6,)
        The direction of least support found (an unscaled wrench direction about the
        caller's origin, unit).
    center : ndarray (3,)
        The point moments are taken about (m): the contacts' centroid.
    """

    directions: np.ndarray
    support: np.ndarray
    points: np.ndarray
    length: float
    inner_volume: float
    outer_volume: float
    radius_bounds: tuple
    worst_direction: np.ndarray
    grasp: Grasp3D = field(repr=False, default=None)
    axes: HandAxes | None = field(repr=False, default=None)
    limits: dict = field(default_factory=dict, repr=False)
    info: dict = field(default_factory=dict, repr=False)
    center: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def scale(self, w: object) -> np.ndarray:
        """Wrenches (..., 6) about the caller's origin (N, N m) in the set's coordinates
        ``(f, (m - c x f) / L)`` (N)."""
        a = np.asarray(w, dtype=float)
        if a.shape[-1] != 6:
            raise InvalidInputError(f"wrenches must have shape (..., 6), got {a.shape}")
        return about_6d(a, self.center) * np.r_[np.ones(3), np.full(3, 1.0 / self.length)]

    def _inner(self) -> tuple[np.ndarray, np.ndarray] | None:
        return self.info.get("inner_facets")

    def bounds_contain(self, wrenches: object) -> np.ndarray:
        """Certified answers: +1 held (inside the inner hull), -1 not held (outside the
        outer bound), 0 undecided; shape (m,)."""
        y = self.scale(np.atleast_2d(wrenches))
        out = np.zeros(len(y), dtype=int)
        out[(y @ self.directions.T > self.support + 1e-12).any(axis=1)] = -1
        f = self._inner()
        if f is not None:
            A, b = f
            out[((y @ A.T) <= b - 1e-12).all(axis=1)] = 1
        return out

    def contains(self, wrenches: object, solver: str | None = None) -> np.ndarray:
        """Whether each wrench (m, 6) is held: the bounds where they decide, one SOCP
        per undecided wrench otherwise."""
        W = np.atleast_2d(np.asarray(wrenches, dtype=float))
        c = self.bounds_contain(W)
        und = np.flatnonzero(c == 0)
        if len(und):
            c[und] = np.where(withstands_mesh(self.grasp, W[und], self.axes, solver,
                                              **self.limits), 1, -1)
        return c > 0

    @property
    def inscribed_radius(self) -> float:
        """The certified lower bound ``r_in`` (scaled units)."""
        return float(self.radius_bounds[0])


def _support_points(prep, prob, G, u_scaled, Dinv):
    """Support values and maximisers (scaled) for unit scaled directions ``u``:
    ``h(u) = max u . D w`` over ``w = -G x``, ``x`` within the limits."""
    h = np.empty(len(u_scaled))
    pts = np.empty((len(u_scaled), 6))
    for i, u in enumerate(u_scaled):
        c = Dinv @ u  # u . (D w) = (D u) . w
        q = np.zeros(prob.n)
        q[: G.shape[1]] = G.T @ c  # max c . (-G x)  <=>  min (G^T c) . x
        res = prep.solve(q=q)
        if res.status is Status.UNBOUNDED:
            raise InvalidInputError("the withstandable set is unbounded: pass f_max (N) so "
                                    "every contact force is bounded")
        if not res.found:
            raise InvalidInputError(f"support SOCP failed ({res.status.value}): the limits "
                                    "may admit no forces (f_min against tau_max?)")
        pts[i] = Dinv @ (-G @ res.x[: G.shape[1]])
        h[i] = float(u @ pts[i])
    return h, pts


def _hull(points: np.ndarray):
    try:
        hull = ConvexHull(points)
    except (QhullError, ValueError):
        return None
    return hull


def _outer_volume(U: np.ndarray, h: np.ndarray, interior: np.ndarray) -> float:
    try:
        hs = HalfspaceIntersection(np.c_[U, -h], interior)
        return float(ConvexHull(hs.intersections).volume)
    except (QhullError, ValueError):
        return float("nan")


def wrench_set_mesh(g: Grasp3D, axes: HandAxes | None = None, f_max: float | None = None,
                    f_min: float = 0.0, length: float | None = None, n_directions: int = 120,
                    refine: int = 3, outer_halfspaces: int = 30, solver: str | None = None,
                    seed: int = 0, *, hand: object = None, ik: object = None,
                    tau_max: object = None) -> MeshWrenchSet:
    """Bracket the 6-D withstandable set; see the module docstring.

    Parameters
    ----------
    g : Grasp3D
    axes : HandAxes, optional
        Joint torque limits of a hand configuration (the MDH's).
    hand, ik, tau_max : optional
        Any :class:`~graspopt.hand.Hand` at a :class:`~graspopt.hand.Placement` in place
        of ``axes``, its joints' limits ``tau_max`` (N m, a number or one per joint;
        default ``hand.torque_limits``).
    f_max : float
        Normal-force bound (N); required (the set must be bounded).
    f_min : float
        Smallest normal force (N).
    length : float, optional
        Torque length ``L`` (m); default the largest contact distance from the contacts'
        centroid.
    n_directions : int
        Initial number of support directions (at least 12).
    refine : int
        Rounds adding the inner hull's nearest facet normals.
    outer_halfspaces : int
        How many supporting half-spaces the outer volume intersects (the 12
        axis ones and the tightest others): any subset still contains S, and
        6-D half-space intersection grows fast with their number.
    """
    if f_max is None:
        raise InvalidInputError("wrench_set_mesh needs a finite f_max (N): with exact cones "
                                "the set is bounded only when every normal force is")
    f_max = as_scalar("f_max (wrench_set_mesh: the set is bounded only when every normal "
                      "force is)", f_max, low=0.0, unit="N")
    axes = with_hand(axes, hand, ik, {} if tau_max is None else {"tau_max": tau_max})
    # the limits alone (cones, force bounds, torques), without equilibrium: w = -G x is free
    fp = build_mesh_problem(g, np.zeros(6), axes, "squeeze", f_min, f_max)
    sub = fp.limits_only()
    c = local_point(g)
    P0 = g.points - c  # moments about the centroid: the same set wherever the grasp is
    L = float(length or max(np.linalg.norm(P0, axis=1).max(), 1e-6))
    D = np.r_[np.ones(3), np.full(3, 1.0 / L)]
    Dinv = np.diag(D)
    G = grasp_matrix_3d(P0, g.normals, g.model)
    prep = prepare(sub, solver)
    U = sphere_directions(n_directions, seed)
    h, P = _support_points(prep, sub, G, U, Dinv)
    for _ in range(refine):
        hull = _hull(P)
        if hull is None:
            break
        A, b = hull.equations[:, :-1], -hull.equations[:, -1]
        near = np.argsort(b)[:8]
        newU = A[near] / np.linalg.norm(A[near], axis=1)[:, None]
        h2, P2 = _support_points(prep, sub, G, newU, Dinv)
        U, h, P = np.vstack([U, newU]), np.r_[h, h2], np.vstack([P, P2])
    hull = _hull(P)
    info: dict = {}
    if hull is not None:
        A, b = hull.equations[:, :-1], -hull.equations[:, -1]
        info["inner_facets"] = (A, b)
        inner_v = float(hull.volume)
        r_in = float(max(0.0, b.min()))
        interior = P[hull.vertices].mean(0)
        sel = _outer_subset(U, h, outer_halfspaces)
        outer_v = (_outer_volume(U[sel], h[sel], interior) if _inside(U, h, interior)
                   else float("nan"))
    else:
        sel = _outer_subset(U, h, outer_halfspaces)
        inner_v, r_in, outer_v = 0.0, 0.0, _outer_volume(U[sel], h[sel], _cheb(U, h))
        info["degenerate"] = True
    j = int(np.argmin(h))
    r_out = float(max(0.0, h[j]))
    worst = np.linalg.solve(Dinv, U[j])  # scaled direction u <-> wrench direction D^-1 u
    worst = about_6d(worst, -c)  # about the caller's origin: (f, m_c + c x f)
    worst = worst / np.linalg.norm(worst)
    return MeshWrenchSet(U, h, P, L, inner_v, outer_v, (r_in, r_out), worst, g, axes,
                         {"f_min": f_min, "f_max": f_max}, info, c)


def _outer_subset(U: np.ndarray, h: np.ndarray, m: int) -> np.ndarray:
    """Indices of the axis directions and the ``m - 12`` of least support."""
    rest = 12 + np.argsort(h[12:])[: max(0, m - 12)]
    return np.r_[np.arange(min(12, len(h))), rest]


def _inside(U, h, y) -> bool:
    return bool(np.all(U @ y < h - 1e-12))


def _cheb(U, h) -> np.ndarray:
    n = np.linalg.norm(U, axis=1)
    res = linprog(np.r_[np.zeros(6), -1.0], A_ub=np.c_[U, n], b_ub=h,
                  bounds=[(None, None)] * 6 + [(0, None)])
    return res.x[:6] if res.success else np.zeros(6)


#: The names before "6d" was named for what it is (mesh contacts), with a DeprecationWarning.
RENAMED = {"wrench_set_6d": ("graspopt.withstand.set6d.wrench_set_mesh", wrench_set_mesh),
           "WrenchSet6D": ("graspopt.withstand.set6d.MeshWrenchSet", MeshWrenchSet)}
__getattr__ = renamed(__name__, RENAMED)
