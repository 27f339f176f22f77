"""One force builder over contact frames: planar grasps, locally prismatic and mesh contacts.

A contact is a point, an orthonormal frame (rows ``(n, t[, t2])``, ``n`` the inward
normal) and a friction model; a :class:`ContactFrames` holds them for one grasp (the
points about a local point, the contacts' centroid), with the limits and, for a hand
configuration, the map from components to joint torques. :func:`build_conic` writes the
conic problem of one objective over them, every constraint a named block:

- ``"equilibrium"``: ``G x = -w`` (``dim`` rows), moments about :attr:`ContactFrames.center`
  and over :attr:`ContactFrames.length` (N), so the same grasp poses the same,
  well-scaled problem wherever it is and in any unit (:meth:`ContactFrames.local`);
  for ``objective="scale"`` ``G x + s w = 0``;
- ``"friction"``: the Coulomb cones, as their two planar edges (``cone="edges"``, planar,
  linear), second-order cones (``"soc"``: ``|(f_t[, f_z[, m_n / rho]])| <= mu f_n``), or
  the inscribed ``edges``-edge pyramids (``"pyramid"``, 3-D point contacts, linear:
  conservative by at most ``cos(pi / edges)`` on friction); none for frictionless contacts;
- ``"fmin"``, ``"fmax"``: the normal-force bounds (N; ``fmax`` only when finite);
- ``"torque"``: ``|T x| <= tau_max`` (N m), with a hand configuration: the MDH's three
  joints under one limit, or any hand's joints each under its own (one row pair per joint
  with a finite limit);
- ``"margin_cap"`` (``objective="margin"``, 3-D): ``s <= f_max`` (or :data:`MARGIN_CAP`
  N), which keeps the margin bounded; ``"scale"`` (``objective="scale"``): ``s >= 0``.

Objectives: ``"norm"`` (``min sum |x|^2``), ``"squeeze"`` (``min sum f_n``), ``"margin"``
(``max s`` with ``|tangential| + s <= mu f_n`` and ``|tau| + s l_f <= tau_max``) and
``"scale"`` (``max s`` with ``s w`` held). Variables: ``d`` components per contact
(``(f_n, f_t)`` planar; ``(f_n, f_1, f_2[, m_n])`` in 3-D; ``f_n`` frictionless), then
the scalar ``s`` of ``"margin"`` and ``"scale"``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .._validate import as_count
from ..contacts import grasp_matrix_3d, pyramid_edges
from ..contacts.spatial import MODELS_3D
from ..errors import InvalidInputError
from ..solvers import Block, Cones, ConicProblem
from ..solvers.problem import DENSE_LIMIT
from .joint_map import torque_rows
from .model import about, about_6d

__all__ = ["ContactFrames", "build_conic", "limit_blocks", "OBJECTIVES", "CONES",
           "MARGIN_CAP", "moment_length"]

#: The objectives :func:`build_conic` writes.
OBJECTIVES = ("norm", "squeeze", "margin", "scale")
#: The cone forms it writes.
CONES = ("edges", "soc", "pyramid")
#: Upper bound on the 3-D margin (N) when no ``f_max`` bounds it.
MARGIN_CAP = 1e3


def moment_length(points: np.ndarray) -> float:
    """The power of two nearest the mean distance of ``points`` (k, p) (m, about their
    centroid) from it, 1 for coincident points: exact to divide the moment rows by."""
    r = float(np.mean(np.linalg.norm(points - points.mean(axis=0), axis=1)))
    return float(2.0 ** np.round(np.log2(r))) if r > 0 else 1.0


@dataclass(frozen=True, eq=False)
class ContactFrames:
    """The contacts of one grasp as the force builder takes them.

    Attributes
    ----------
    points : ndarray, shape (k, p)
        Contact points about :attr:`center` (m); ``p`` is 2 (planar) or 3.
    frames : ndarray, shape (k, p, p)
        Rows ``(n, t[, t2])`` per contact: the inward normal and the tangents (unit).
    mu : ndarray, shape (k,)
        Friction coefficients (unitless, finite).
    contact : {"point_friction", "soft_finger", "frictionless"}
        ``"soft_finger"`` and ``"frictionless"`` in 3-D only (a frictionless planar
        contact is ``mu = 0``).
    center : ndarray, shape (p,)
        The local point moments are taken about (m, caller's frame).
    length : float
        Moment rows are written over it (m).
    torsion_radius : float
        Soft finger torsion length ``rho`` (m).
    torques : ndarray, shape (n_joints, k d), or None
        Components to joint torques (N m per N), with a hand configuration (the MDH's
        three joints, or any hand's).
    crank_length : float or ndarray, shape (n_joints,)
        ``l_f`` (m): the margin's weight on the torque rows (any hand: one per joint,
        :func:`~graspopt.forces.joint_map.joint_levers`).
    f_min, f_max : float
        Normal-force bounds (N; ``f_max`` may be ``inf``).
    tau_max : float or ndarray, shape (n_joints,)
        The joint torque limit (N m): one number for the MDH's three joints, one per joint
        for any other hand (``inf``: that joint has no rows).
    """

    points: np.ndarray
    frames: np.ndarray
    mu: np.ndarray
    contact: str
    center: np.ndarray
    length: float = 1.0
    torsion_radius: float = 0.005
    torques: np.ndarray | None = None
    crank_length: float | np.ndarray = 0.0
    f_min: float = 0.0
    f_max: float = np.inf
    tau_max: float | np.ndarray = np.inf

    @property
    def k(self) -> int:
        """Number of contacts."""
        return len(self.points)

    @property
    def dim(self) -> int:
        """Wrench dimension: 3 (planar ``(f_x, f_y, m_z)``) or 6 (``(f, m)``)."""
        return 3 if self.points.shape[1] == 2 else 6

    @property
    def d(self) -> int:
        """Components per contact: 2 planar, else 1, 3 or 4 by the contact model."""
        return 2 if self.dim == 3 else MODELS_3D[self.contact]

    def local(self, wrench: np.ndarray) -> np.ndarray:
        """Wrenches (..., dim) about the caller's origin (N, N m) as the equilibrium rows
        hold them: about :attr:`center`, moments over :attr:`length` (N)."""
        if self.dim == 3:
            w = about(wrench, self.center)
            w[..., 2] /= self.length
        else:
            w = about_6d(wrench, self.center)
            w[..., 3:] /= self.length
        return w

    def grasp_matrix(self) -> np.ndarray:
        """``G`` (dim, k d): components to the wrench about :attr:`center`, moment rows
        over :attr:`length`."""
        p, F = self.points, self.frames
        if self.dim == 3:
            G = np.zeros((3, 2 * self.k))
            G[:2] = F.transpose(2, 0, 1).reshape(2, -1)
            G[2] = (p[:, :1] * F[:, :, 1] - p[:, 1:] * F[:, :, 0]).reshape(-1)
            G[2] /= self.length
            return G
        G = grasp_matrix_3d(p, F[:, 0], self.contact, frames=F)
        G[3:] /= self.length
        return G


def _cones(c: ContactFrames, nx: int, margin: bool) -> list:
    """One second-order cone per contact: ``(mu f_n [- s], f_t[, f_z[, m_n / rho]])``."""
    d, out = c.d, []
    for j in range(c.k):
        A = np.zeros((d, nx))
        A[0, d * j] = -c.mu[j]
        for i in range(1, d):
            A[i, d * j + i] = -1.0
        if d == 4:
            A[3, d * j + 3] = -1.0 / c.torsion_radius
        if margin:
            A[0, -1] = 1.0
        out.append((A, np.zeros(d)))
    return out


def _pyramid_rows(c: ContactFrames, nx: int, n_edges: int, margin: bool) -> np.ndarray:
    """Facets of the inscribed pyramids: ``u . (f_1, f_2) [+ s] <= mu cos(pi/k) f_n``.

    The facet normals come from consecutive edges of unit-friction pyramids
    (:func:`~graspopt.contacts.pyramid_edges`) in contact coordinates, their
    tangential parts made unit (so a margin ``s`` is in N) and the normal part
    scaled by each contact's ``mu``.
    """
    E = pyramid_edges(c.frames[:, 0], 1.0, n_edges)  # (k, e, 3), caller's frame
    rows = np.zeros((c.k * n_edges, nx))
    for j in range(c.k):
        C = E[j] @ c.frames[j].T  # edges in (f_n, f_1, f_2) coordinates
        u = np.cross(C, np.roll(C, -1, axis=0))
        u *= np.sign(u[:, :1])  # inward: the normal axis inside
        u /= np.linalg.norm(u[:, 1:], axis=1)[:, None]
        u[:, 0] *= c.mu[j]
        rows[j * n_edges:(j + 1) * n_edges, 3 * j:3 * j + 3] = -u
    if margin:
        rows[:, -1] = 1.0
    return rows


def limit_blocks(c: ContactFrames, nx: int, objective: str = "squeeze", cone: str = "soc",
                 edges: int = 0) -> dict:
    """The named linear blocks ``name -> (A, b)`` (``A x <= b``) in their order: linear
    friction (``cone`` ``"edges"`` or ``"pyramid"``), ``fmin``, ``fmax``, ``torque``,
    then ``margin_cap`` or ``scale``; see the module docstring."""
    k, d = c.k, c.d
    margin = objective == "margin"
    sel = np.eye(nx)[: d * k]
    fn = sel[0::d]
    blocks = {}
    if cone == "pyramid":
        blocks["friction"] = (_pyramid_rows(c, nx, edges, margin), np.zeros(k * edges))
    if cone == "edges":
        ft = sel[1::d]
        M = np.vstack([ft - c.mu[:, None] * fn, -ft - c.mu[:, None] * fn])
        if margin:
            M[:, -1] = 1.0
        blocks["friction"] = (M, np.zeros(2 * k))
    blocks["fmin"] = (-fn, np.full(k, -c.f_min))
    if np.isfinite(c.f_max):
        blocks["fmax"] = (fn, np.full(k, c.f_max))
    if c.torques is not None:
        M, b = (mdh_torque_rows if np.ndim(c.tau_max) == 0 else _joint_torques)(c, nx, margin)
        if len(b):
            blocks["torque"] = (M, b)
    if margin and c.dim == 6:  # keep the margin bounded: at most the largest normal force
        cap = np.zeros((1, nx))
        cap[0, -1] = 1.0
        blocks["margin_cap"] = (cap, [MARGIN_CAP if not np.isfinite(c.f_max) else c.f_max])
    if objective == "scale":
        low = np.zeros((1, nx))
        low[0, -1] = -1.0
        blocks["scale"] = (low, [0.0])  # -s <= 0
    return blocks


def mdh_torque_rows(c: ContactFrames, nx: int, margin: bool) -> tuple[np.ndarray, np.ndarray]:
    """The MDH's ``torque`` rows ``+-T x [+ s l_f] <= tau_max``: three single-joint
    fingers, one limit (a scalar ``tau_max`` chooses it)."""
    T = np.zeros((3, nx))
    T[:, : c.d * c.k] = c.torques
    M = np.vstack([T, -T])
    if margin:
        M[:, -1] = c.crank_length
    return M, np.full(6, c.tau_max)


def _joint_torques(c: ContactFrames, nx: int, margin: bool) -> tuple[np.ndarray, np.ndarray]:
    """Any hand's ``torque`` rows ``+-T_i x [+ s l_i] <= tau_max_i``, one pair per joint with
    a finite limit (:func:`~graspopt.forces.joint_map.torque_rows`; a per-joint
    ``tau_max`` chooses it)."""
    T = np.zeros((len(c.torques), nx))
    T[:, : c.d * c.k] = c.torques
    M, b = torque_rows(T, c.tau_max)
    if margin:
        lev = np.broadcast_to(np.asarray(c.crank_length, dtype=float), (len(T),))
        lev = lev[np.isfinite(np.asarray(c.tau_max, dtype=float))]
        M[:, -1] = np.r_[lev, lev]
    return M, b


def _check(c: ContactFrames, objective: str, cone: str, edges: int) -> None:
    if objective not in OBJECTIVES:
        raise InvalidInputError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    if cone not in (("edges", "soc") if c.dim == 3 else ("soc", "pyramid")):
        raise InvalidInputError(f"cone must be 'edges' or 'soc' (3-D: 'soc' or 'pyramid'), got "
                                f"{cone!r}")
    if cone == "pyramid":
        if c.contact != "point_friction":
            raise InvalidInputError(f"a friction pyramid needs point contacts and an integer "
                                    f"edges >= 3, got contact={c.contact!r}, edges={edges!r}")
        as_count("edges (a friction pyramid's)", edges, low=3)


def build_conic(c: ContactFrames, wrench_local: np.ndarray, objective: str = "squeeze",
                cone: str = "soc", edges: int = 0, name: str = "forces") -> ConicProblem:
    """The conic problem of ``objective`` over the contacts ``c`` for one wrench.

    Parameters
    ----------
    c : ContactFrames
    wrench_local : ndarray, shape (dim,)
        The external wrench (a direction for ``"scale"``) as the equilibrium rows hold it
        (:meth:`ContactFrames.local`; N).
    objective : {"norm", "squeeze", "margin", "scale"}
    cone : {"edges", "soc", "pyramid"}
    edges : int
        Edges of the friction pyramids (``cone="pyramid"``).
    name : str
        The problem's name.

    Returns
    -------
    ConicProblem
        Named blocks as in the module docstring (equilibrium, linear limits in the order
        of :func:`limit_blocks`, then the second-order cones).
    """
    _check(c, objective, cone, edges)
    d, k = c.d, c.k
    extra = objective in ("margin", "scale")
    nx = d * k + int(extra)
    q = np.zeros(nx)
    P = 2.0 * np.eye(nx) if objective == "norm" else None
    if extra:
        q[-1] = -1.0
    elif objective == "squeeze":
        q[0 : d * k : d] = 1.0
    G = np.zeros((c.dim, nx))
    G[:, : d * k] = c.grasp_matrix()
    w = np.asarray(wrench_local, dtype=float)
    if objective == "scale":  # G x + s w = 0
        G[:, -1] = w
        w = np.zeros(c.dim)
    soc = {"friction": _cones(c, nx, objective == "margin")} if cone == "soc" and d > 1 else {}
    return stack(q, P, {"equilibrium": (G, -w)}, limit_blocks(c, nx, objective, cone, edges),
                 soc, name)


def stack(q: np.ndarray, P, eq: dict, ineq: dict, soc: dict, name: str,
          sparse: bool = True) -> ConicProblem:
    """The problem ``ConicProblem.from_blocks`` would build from these dense, finite blocks
    (the same matrix, right-hand side, cones and row map), stacked in one step: the
    general parser converts every block to a sparse matrix of its own, which was most of
    the time of a force problem's build. ``sparse=False`` hands the stacked dense matrix
    to :class:`~graspopt.solvers.ConicProblem` as ``from_blocks`` does (which then also
    keeps that very array as a small problem's dense copy); ``True`` gives the problem of
    the matrix converted to sparse first: a small one (``DENSE_LIMIT`` entries) is handed
    over dense with its zeros made positive, which is the conversion's matrix and its
    dense copy bit for bit, without converting twice."""
    mats, rhs, blocks, row = [], [], [], 0
    soc_dims: list[int] = []
    for kind, group in (("eq", eq), ("ineq", ineq), ("soc", soc)):
        for bname, pairs in group.items():
            pairs = pairs if kind == "soc" else [pairs]
            dims = []
            for M, v in pairs:
                v = np.asarray(v, dtype=float).reshape(-1)
                mats.append(np.asarray(M, dtype=float).reshape(len(v), len(q)))
                rhs.append(v)
                dims.append(len(v))
            blocks.append(Block(bname, kind, row, row + sum(dims),
                                tuple(dims) if kind == "soc" else ()))
            row += sum(dims)
            soc_dims += dims if kind == "soc" else []
    n_eq = sum(b.size for b in blocks if b.kind == "eq")
    n_in = sum(b.size for b in blocks if b.kind == "ineq")
    A = np.vstack(mats)
    if sparse:  # -0.0 + 0.0 is +0.0: the zeros a sparse matrix's toarray() gives
        A = A + 0.0 if A.size <= DENSE_LIMIT else sp.csc_matrix(A)
    return ConicProblem(q=q, A=A, b=np.concatenate(rhs),
                        cones=Cones(n_eq, n_in, tuple(soc_dims)), P=P, name=name,
                        blocks=tuple(blocks))
