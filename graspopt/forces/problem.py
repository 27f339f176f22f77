"""One force problem: planar or locally prismatic 3-D, named constraint blocks, one reader.

A :class:`ForceProblem` is fixed by three choices:

- ``dim``: 3 (planar wrenches ``(fx, fy, mz)``; per contact ``(f_n, f_t)``)
  or 6 (locally prismatic, thesis section 4.2: wrenches ``(f, m)``; per
  contact ``(f_n, f_t, f_z)`` and, for a soft finger, the torsion ``m_n``);
- ``contact``: ``"point_friction"`` or ``"soft_finger"`` (6-D only), with the
  friction cone as its two exact planar edges (``cone="edges"``, linear), as
  second-order cones (``cone="soc"``), or, in 6-D, as the inscribed k-edge
  pyramid of :func:`graspopt.contacts.pyramid_edges` (``cone="pyramid"``:
  an LP, conservative by at most a factor ``cos(pi / k)`` on friction);
- ``objective``: ``"norm"`` (``min sum |f|^2``), ``"squeeze"`` (``min sum
  f_n``) or ``"margin"`` (``max s`` with ``|f_t| + s <= mu f_n`` and
  ``|tau| + s l_f <= tau_max``).

The constraints are named blocks of the :class:`~graspopt.solvers.ConicProblem`:
``"equilibrium"`` (``G x = -w``, moments about the contacts' centroid and over a
length, :meth:`ForceProblem.local`), ``"friction"`` (edges or cones),
``"fmin"``, ``"fmax"``, ``"torque"`` and, for the 6-D margin, ``"margin_cap"``.
Re-solving with a new wrench, reading forces and naming the limiting
contact or joint all look rows up by these names, never by offsets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from .._validate import as_array
from ..contacts import grasp_matrix_3d, pyramid_edges
from ..errors import InvalidInputError
from ..solvers import Block, Cones, ConicProblem, PreparedProblem, SolverResult, Status, prepare
from ..solvers.certify import FEAS_TOL, decides_feasible, primal_violation
from .model import ForceModel
from .result import ForceDistribution, describe

__all__ = ["ForceProblem", "build", "check_wrench", "read_components", "planar_limits",
           "FORMULATIONS", "DUAL_TOL",
           "MARGIN_TOL", "MARGIN_CAP"]

#: The planar methods as (objective, cone form).
FORMULATIONS = {"qp": ("norm", "edges"), "lp": ("squeeze", "edges"),
                "socp": ("squeeze", "soc"), "margin": ("margin", "edges")}
#: A multiplier counts as binding above this fraction of the largest (or of 1).
DUAL_TOL = 1e-9
#: A margin above ``-MARGIN_TOL`` (N) means the wrench is held.
MARGIN_TOL = 1e-9
#: Upper bound on the 6-D margin (N) when no ``f_max`` bounds it.
MARGIN_CAP = 1e3


@dataclass(frozen=True, eq=False)
class ForceProblem:
    """A built force formulation: the conic problem and how to read it.

    Attributes
    ----------
    problem : ConicProblem
        With named blocks (see the module docstring), built for one wrench.
    model : ForceModel
    method : str
        ``"qp"``, ``"lp"``, ``"socp"``, ``"margin"`` (planar) or
        ``"socp (3-D, locally prismatic)"``, ``"margin (3-D, locally prismatic)"``.
    dim : {3, 6}
        Wrench dimension.
    contact : {"point_friction", "soft_finger"}
    objective : {"norm", "squeeze", "margin"}
    cone : {"edges", "soc", "pyramid"}
    d : int
        Force components per contact (2, 3 or 4).
    torsion_radius : float
        Soft finger torsion length (m).
    edges : int
        Edges of the friction pyramids (``cone="pyramid"``), else 0.
    """

    problem: ConicProblem
    model: ForceModel
    method: str
    dim: int = 3
    contact: str = "point_friction"
    objective: str = "norm"
    cone: str = "edges"
    d: int = 2
    torsion_radius: float = 0.005
    edges: int = 0

    @property
    def rows(self) -> dict[str, tuple[int, int]]:
        """Row ranges of the inequality and cone blocks, counted from the first row after
        the equilibrium (wave 1's layout), by name."""
        z0 = self.problem.rows("equilibrium").stop
        return {b.name: (b.start - z0, b.stop - z0) for b in self.problem.blocks
                if b.name != "equilibrium"}

    def check_wrench(self, wrench: object) -> np.ndarray:
        """``wrench`` as a finite array of this problem's dimension."""
        return check_wrench(wrench, self.dim)

    @cached_property
    def _eq_rows(self) -> slice:
        return self.problem.rows("equilibrium")

    def rhs(self, wrench: object) -> np.ndarray:
        """The right-hand side ``b`` for another wrench."""
        b = self.problem.b.copy()
        w = wrench
        if not (type(w) is np.ndarray and w.dtype == np.float64 and w.shape == (self.dim,)
                and math.isfinite(float(w @ w))):  # the common case checked in one product
            w = self.check_wrench(wrench)
        b[self._eq_rows] = -_local(self.model, w, self.dim)
        return b

    def local(self, wrench: np.ndarray) -> np.ndarray:
        """A wrench (or direction) (..., dim) about the object origin as the equilibrium
        rows hold it: about the model's :attr:`~graspopt.forces.model.ForceModel.center`,
        its moments over the model's ``length`` (N)."""
        return _local(self.model, wrench, self.dim)

    def prepare(self, solver: str | None = None, **settings) -> PreparedProblem:
        """Hand the problem to a backend for repeated solves (``.solve(b=self.rhs(w))``)."""
        return prepare(self.problem, solver=solver, **settings)

    def read(self, res: SolverResult, wrench: object = None) -> ForceDistribution:
        """Interpret a solver result as a :class:`ForceDistribution`."""
        return _read(self, res)

    def limiter(self, res: SolverResult) -> str:
        """The binding constraints at the optimum, named (contact or joint)."""
        if res.z is None:
            return ""
        return _limiter_cones(self, res) if self.dim == 6 else _limiter_edges(self, res)


def check_wrench(wrench: object, dim: int = 3, name: str = "wrench") -> np.ndarray:
    """A planar ``(fx, fy, mz)`` (``dim=3``) or spatial (``dim=6``) wrench, finite (N, N m)."""
    what = "(fx, fy, mz)" if dim == 3 else "(fx, fy, fz, mx, my, mz)"
    return as_array(f"{name} {what}", wrench, (dim,))


def _local(model: ForceModel, wrench: object, dim: int) -> np.ndarray:
    """``wrench`` about ``model.center``, moments over ``model.length`` (N, N, N)."""
    if dim == 3 and type(wrench) is np.ndarray and wrench.shape == (3,):  # a re-solve
        cx, cy = model.center
        fx, fy, m = wrench
        return np.array([fx, fy, (m - (cx * fy - cy * fx)) / model.length])
    w = model.to_local(wrench) if dim == 3 else model.to_local_6d(wrench)
    w[..., dim // 2 if dim == 6 else 2:] /= model.length
    return w


def _named(name: str, j: int, k: int) -> str:
    return {"friction": f"friction at contact {j % k}", "torque": f"torque limit of joint {j % 3}",
            "fmax": f"normal force limit at contact {j}",
            "fmin": f"minimum normal force at contact {j}"}.get(name, "")


def _edge_rows(fp: ForceProblem) -> tuple[np.ndarray, list[str]]:
    """The rows of the inequality blocks, then of the cone blocks, and each inequality
    row's label (cached on the problem: a task re-reads the same map per wrench)."""
    cache = fp.__dict__.get("_edge_rows")
    if cache is None:
        p = fp.problem
        ineq = [b for b in p.blocks if b.kind == "ineq"]
        rows = [np.arange(b.start, b.stop) for b in ineq] + [
            np.arange(b.start, b.stop) for b in p.blocks if b.kind == "soc"]
        labels = [_named(b.name, j, fp.model.k) for b in ineq for j in range(b.size)]
        cache = (np.concatenate(rows) if rows else np.zeros(0, dtype=int), labels)
        fp.__dict__["_edge_rows"] = cache
    return cache


def _limiter_edges(fp: ForceProblem, res: SolverResult) -> str:
    """The (up to three) linear constraints with the largest multipliers."""
    rows, labels = _edge_rows(fp)
    z = np.asarray(res.z)[rows]
    out: list[str] = []
    if not z.size:
        return ""
    cut = DUAL_TOL * max(1.0, z.max())
    for i in np.argsort(-z)[:3]:
        if z[i] <= cut:
            break
        if i < len(labels):
            label = labels[i]
            if label and label not in out:
                out.append(label)
    return ", ".join(out)


def _limiter_cones(fp: ForceProblem, res: SolverResult) -> str:
    """The most loaded joint torque limit and friction cone."""
    p, names = fp.problem, []
    if "torque" in p.block_names:
        zt = p.dual(res, "torque")
        if zt.max(initial=0) > DUAL_TOL:
            names.append(_named("torque", int(np.argmax(zt)), fp.model.k))
    zf = p.dual(res, "friction")
    heads = zf.reshape(fp.model.k, fp.edges).sum(axis=1) if fp.cone == "pyramid" else zf[:: fp.d]
    if heads.size and heads.max() > DUAL_TOL:
        names.append(_named("friction", int(np.argmax(heads)), fp.model.k))
    return ", ".join(names)


def _equilibrium(model: ForceModel, dim: int, contact: str, nx: int) -> np.ndarray:
    g = model.grasp
    if dim == 3:  # moments about the contacts' centroid (model.center), not the origin
        G = model.G_local.copy()
        G[2] /= model.length  # moments over a length: the same rows in any unit
    else:  # the 3-D contact frames of in-plane normals are (n, rot90(n), z)
        frames = _exact_frames(g)
        G = grasp_matrix_3d(np.c_[g.points - model.center, np.zeros(g.k)], frames[:, 0],
                            contact, frames=frames)
        G[3:] /= model.length
    return np.c_[G, np.zeros((dim, nx - G.shape[1]))]


def _cones(model: ForceModel, d: int, nx: int, margin: bool, torsion_radius: float) -> list:
    """One second-order cone per contact: ``(mu f_n [- s], f_t[, f_z[, m_n / rho]])``."""
    out = []
    for j in range(model.k):
        A = np.zeros((d, nx))
        A[0, d * j] = -model.limits.mu[j]
        for c in range(1, d):
            A[c, d * j + c] = -1.0
        if d == 4:
            A[3, d * j + 3] = -1.0 / torsion_radius
        if margin:
            A[0, -1] = 1.0
        out.append((A, np.zeros(d)))
    return out


def _exact_frames(g) -> np.ndarray:
    """Rows ``(n, rot90(n), z)`` per contact: the 3-D frames of in-plane normals (k, 3, 3)."""
    z = np.zeros(g.k)
    return np.stack([np.c_[g.normals, z], np.c_[g.tangents, z],
                     np.tile([0.0, 0.0, 1.0], (g.k, 1))], axis=1)


def _pyramid_rows(model: ForceModel, nx: int, n_edges: int, margin: bool) -> np.ndarray:
    """Facets of the inscribed pyramids: ``u . (f_t, f_z) [+ s] <= mu cos(pi/k) f_n``.

    The facet normals come from consecutive edges of unit-friction pyramids
    (:func:`~graspopt.contacts.pyramid_edges`) in contact coordinates, their
    tangential parts made unit (so a margin ``s`` is in N) and the normal part
    scaled by each contact's ``mu``.
    """
    g, k = model.grasp, model.k
    frames = _exact_frames(g)
    E = pyramid_edges(frames[:, 0], 1.0, n_edges)  # (k, e, 3), object frame
    rows = np.zeros((k * n_edges, nx))
    for j in range(k):
        C = E[j] @ frames[j].T  # edges in (f_n, f_t, f_z) coordinates
        c = np.cross(C, np.roll(C, -1, axis=0))
        c *= np.sign(c[:, :1])  # inward: the normal axis inside
        c /= np.linalg.norm(c[:, 1:], axis=1)[:, None]
        c[:, 0] *= model.limits.mu[j]
        rows[j * n_edges:(j + 1) * n_edges, 3 * j:3 * j + 3] = -c
    if margin:
        rows[:, -1] = 1.0
    return rows


def _inequalities(model: ForceModel, d: int, nx: int, margin: bool, cone: str,
                  spatial: bool, n_edges: int = 0) -> dict:
    k, lim = model.k, model.limits
    sel = np.eye(nx)[: d * k]
    fn, ft = sel[0::d], sel[1::d]
    blocks = {}
    if cone == "pyramid":
        blocks["friction"] = (_pyramid_rows(model, nx, n_edges, margin), np.zeros(k * n_edges))
    if cone == "edges":
        M = np.vstack([ft - lim.mu[:, None] * fn, -ft - lim.mu[:, None] * fn])
        if margin:
            M[:, -1] = 1.0
        blocks["friction"] = (M, np.zeros(2 * k))
    blocks["fmin"] = (-fn, np.full(k, -lim.f_min))
    if np.isfinite(lim.f_max):
        blocks["fmax"] = (fn, np.full(k, lim.f_max))
    if model.T is not None:
        T = np.zeros((3, nx))
        T[:, 0 : d * k : d] = model.T[:, 0::2]
        T[:, 1 : d * k : d] = model.T[:, 1::2]
        M = np.vstack([T, -T])
        if margin:
            M[:, -1] = model.hand.crank_length
        blocks["torque"] = (M, np.full(6, lim.tau_max))
    if margin and spatial:  # keep the margin bounded: at most the largest normal force bound
        cap = np.zeros((1, nx))
        cap[0, -1] = 1.0
        blocks["margin_cap"] = (cap, [MARGIN_CAP if not np.isfinite(lim.f_max) else lim.f_max])
    return blocks


def planar_limits(model: ForceModel) -> tuple[np.ndarray, np.ndarray]:
    """The planar limits ``A x <= b`` on the components ``x`` (2k,) as dense rows, in the
    order of the force problem's inequality blocks (friction edges, ``fmin``, ``fmax``,
    ``torque``): what :func:`graspopt.withstand.wrench_set` enumerates, without building a
    conic problem."""
    blocks = _inequalities(model, 2, 2 * model.k, False, "edges", False)
    return (np.vstack([M for M, _ in blocks.values()]),
            np.concatenate([np.asarray(v, dtype=float) for _, v in blocks.values()]))


def _check_choices(dim: int, contact: str, objective: str, cone: str, edges: int) -> None:
    if dim not in (3, 6):
        raise InvalidInputError(f"dim must be 3 (planar) or 6 (locally prismatic), got {dim}")
    if objective not in ("norm", "squeeze", "margin"):
        raise InvalidInputError(f"objective must be 'norm', 'squeeze' or 'margin', got "
                                f"{objective!r}")
    if contact not in ("point_friction", "soft_finger") or (contact == "soft_finger"
                                                             and dim == 3):
        raise InvalidInputError(f"contact must be 'point_friction' (or 'soft_finger' in 3-D), "
                                f"got {contact!r}")
    if cone not in (("edges", "soc") if dim == 3 else ("soc", "pyramid")):
        raise InvalidInputError(f"cone must be 'edges' or 'soc' (3-D: 'soc' or 'pyramid'), got "
                                f"{cone!r}")
    if cone == "pyramid" and (contact != "point_friction" or isinstance(edges, bool)
                              or not isinstance(edges, int) or edges < 3):
        raise InvalidInputError(f"a friction pyramid needs point contacts and an integer "
                                f"edges >= 3, got contact={contact!r}, edges={edges!r}")


def build(model: ForceModel, wrench: object, dim: int = 3, contact: str = "point_friction",
          objective: str = "norm", cone: str = "edges", torsion_radius: float = 0.005,
          method: str | None = None, edges: int = 8) -> ForceProblem:
    """The force problem of ``model`` for ``wrench`` (N, N m); see the module docstring."""
    _check_choices(dim, contact, objective, cone, edges)
    edges = edges if cone == "pyramid" else 0
    d = 2 if dim == 3 else (4 if contact == "soft_finger" else 3)
    margin = objective == "margin"
    nx = d * model.k + int(margin)
    q = np.zeros(nx)
    P = 2.0 * np.eye(nx) if objective == "norm" else None
    if margin:
        q[-1] = -1.0
    elif objective == "squeeze":
        q[0 : d * model.k : d] = 1.0
    w = _local(model, check_wrench(wrench, dim), dim)
    soc = {"friction": _cones(model, d, nx, margin, torsion_radius)} if cone == "soc" else {}
    prob = _stack(q, P, {"equilibrium": (_equilibrium(model, dim, contact, nx), -w)},
                  _inequalities(model, d, nx, margin, cone, dim == 6, edges), soc,
                  f"forces_{'3d_' if dim == 6 else ''}{method or objective}")
    return ForceProblem(prob, model, method or objective, dim, contact, objective, cone, d,
                        torsion_radius, edges)


def _stack(q: np.ndarray, P, eq: dict, ineq: dict, soc: dict, name: str) -> ConicProblem:
    """The problem ``ConicProblem.from_blocks`` would build from these dense, finite blocks
    (the same matrix, right-hand side, cones and row map), stacked in one step: the
    general parser converts every block to a sparse matrix of its own, which was most of
    the time of a force problem's build."""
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
    return ConicProblem(q=q, A=sp.csc_matrix(np.vstack(mats)), b=np.concatenate(rhs),
                        cones=Cones(n_eq, n_in, tuple(soc_dims)), P=P, name=name,
                        blocks=tuple(blocks))


def read_components(fp: ForceProblem, x: np.ndarray) -> dict:
    """Forces, torques and cone margins from the solution ``x``."""
    k, d, lim = fp.model.k, fp.d, fp.model.limits
    c = x[: d * k].reshape(k, d)
    planar_x = c[:, :2].reshape(-1)
    forces = fp.model.forces(planar_x)
    torsion = None
    if d >= 3:
        forces = np.c_[forces, c[:, 2]]
    tang = np.abs(c[:, 1])
    if d == 3:
        tang = np.linalg.norm(c[:, 1:], axis=1)
    elif d == 4:
        torsion = c[:, 3]
        tang = np.linalg.norm(np.c_[c[:, 1:3], c[:, 3] / fp.torsion_radius], axis=1)
    return {"x": planar_x, "forces": forces, "torsion": torsion, "tang": tang,
            "cone_margin": lim.mu * c[:, 0] - tang}


def _read(fp: ForceProblem, res: SolverResult) -> ForceDistribution:
    model, method = fp.model, fp.method
    if res.status is Status.INFEASIBLE or (res.status is Status.NOT_SOLVED
                                           and fp.objective != "margin"):
        return describe(model, None, False, Status.INFEASIBLE, float("nan"), method,
                        "no contact forces hold this wrench within the limits", res,
                        dim=fp.dim)
    if res.status is Status.UNBOUNDED:
        return describe(model, None, False, Status.UNBOUNDED, float("nan"), method,
                        "no limit bounds the margin: the squeeze can grow without loading any "
                        "joint (add f_max or a hand configuration)", res, dim=fp.dim)
    if not res.found:  # an iteration limit or a numerical failure: a status, no answer
        return describe(model, None, False, res.status, float("nan"), method,
                        f"undecided: {res.solver} returned {res.status.value} "
                        f"({res.native_status}) on the {method} force problem: neither held "
                        "nor refused; try another solver", res, info={"undecided": True},
                        dim=fp.dim)
    x = np.asarray(res.x, dtype=float)
    # planar: the components are (f_n, f_t) per contact, which describe() reads itself
    parts = read_components(fp, x) if fp.dim == 6 else {"x": x[: 2 * model.k]}
    parts_arg = parts if fp.dim == 6 else None
    status = Status.OPTIMAL if res.optimal else res.status
    feasible, msg, obj, info = True, "", res.objective, None
    # an inaccurate answer is no yes: its point must satisfy the problem itself, and an
    # inaccurate margin below zero is no no either (the optimum may lie above it)
    if not res.optimal and (decides_feasible(res) is not True or (
            fp.objective == "margin" and float(x[-1]) < -MARGIN_TOL)):
        v = primal_violation(fp.problem, x, res.b)
        return describe(model, parts["x"], False, status, float("nan"), method,
                        undecided(res, v), res, info={"undecided": True}, dim=fp.dim,
                        parts=parts_arg)
    if fp.objective == "margin":
        obj = float(res.x[-1])
        feasible = obj >= -MARGIN_TOL
        lim = fp.limiter(res)
        info = {"limiter": lim}  # check_task reads it instead of asking again
        msg = f"limited by {lim}" if feasible else f"short by {-obj:.3g} N; limited by {lim}"
    return describe(model, parts["x"], feasible, status, obj, method, msg, res, info=info,
                    dim=fp.dim, parts=parts_arg)


def undecided(res: SolverResult, violation: float) -> str:
    """Why an inaccurate answer decides nothing (the message of an undecided result): its
    point violates the problem by ``violation`` (relative), or, within it, carries a
    margin below zero that is no proof (the optimum may lie above)."""
    why = (f"its forces violate the problem by {violation:.3g} (relative, above "
           f"{FEAS_TOL:g})" if violation > FEAS_TOL else
           f"its margin {float(res.x[-1]):.3g} N is below zero but not optimal")
    return (f"undecided: {res.solver} returned {res.status.value} ({res.native_status}) and "
            f"{why}: neither held nor refused; try another solver")
