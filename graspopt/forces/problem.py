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
``"fmin"``, ``"fmax"``, ``"torque"`` and, for the 6-D margin, ``"margin_cap"``, written
by the one force builder over contact frames (:mod:`graspopt.forces.frames`; the planar
grasp's contacts as :func:`contact_frames_of` gives them), which the mesh-contact
problems (:mod:`graspopt.forces.mesh`) share. Re-solving with a new wrench, reading
forces and naming the limiting contact or joint all look rows up by these names, never
by offsets.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from .._validate import as_array
from ..errors import InvalidInputError
from ..hand import MDH
from ..solvers import ConicProblem, PreparedProblem, SolverResult, Status, prepare
from ..solvers.certify import FEAS_TOL, decides_feasible, primal_violation
from ..solvers.problem import csc_of_dense, csc_with_data
from .frames import MARGIN_CAP, ContactFrames, build_conic, limit_blocks, mdh_torque_rows
from .model import ForceModel
from .result import ForceDistribution, describe

__all__ = ["ForceProblem", "build", "check_wrench", "read_components", "planar_limits",
           "contact_frames_of", "refill", "FORMULATIONS", "DUAL_TOL", "MARGIN_TOL", "MARGIN_CAP"]

#: The planar methods as (objective, cone form).
FORMULATIONS = {"qp": ("norm", "edges"), "lp": ("squeeze", "edges"),
                "socp": ("squeeze", "soc"), "margin": ("margin", "edges")}
#: A multiplier counts as binding above this fraction of the largest (or of 1).
DUAL_TOL = 1e-9
#: A margin above ``-MARGIN_TOL`` (N) means the wrench is held.
MARGIN_TOL = 1e-9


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
    frames : ContactFrames or None
        The contacts the problem was written from (:func:`contact_frames_of`), which
        :func:`refill` re-fills the torque rows from; None where not kept.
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
    frames: ContactFrames | None = None

    @property
    def rows(self) -> dict[str, tuple[int, int]]:
        """Row ranges of the inequality and cone blocks, counted from the first row after
        the equilibrium (wave 1's layout), by name. Deprecated: read the blocks by name
        (``problem.rows(name)``, ``problem.dual(result, name)``)."""
        warnings.warn("ForceProblem.rows (row offsets) is deprecated: read blocks by name, "
                      "ForceProblem.problem.rows(name) or .dual(result, name)",
                      DeprecationWarning, stacklevel=2)
        z0 = self.problem.rows("equilibrium").stop
        return {b.name: (b.start - z0, b.stop - z0) for b in self.problem.blocks
                if b.name != "equilibrium"}

    def check_wrench(self, wrench: object) -> np.ndarray:
        """``wrench`` as a finite array of this problem's dimension."""
        return check_wrench(wrench, self.dim)

    @cached_property
    def _eq_rows(self) -> slice:
        return self.problem.rows("equilibrium")

    @cached_property
    def torque_slots(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Where the ``torque`` block's rows keep their non-zeros in ``problem.A`` (computed
        once: :func:`refill` writes every other configuration's rows there)."""
        return _torque_slots(self.problem.A, self.problem.rows("torque"))

    @cached_property
    def edge_rows(self) -> tuple[np.ndarray, list[str]]:
        """The rows of the inequality blocks, then of the cone blocks, and each inequality
        row's label (computed once: a task re-reads the same map per wrench)."""
        p = self.problem
        ineq = [b for b in p.blocks if b.kind == "ineq"]
        rows = [np.arange(b.start, b.stop) for b in ineq] + [
            np.arange(b.start, b.stop) for b in p.blocks if b.kind == "soc"]
        joints = self.model.torque_joints
        labels = [_named(b.name, j, self.model.k, joints) for b in ineq for j in range(b.size)]
        return (np.concatenate(rows) if rows else np.zeros(0, dtype=int), labels)

    @cached_property
    def cone_rows(self) -> tuple[slice | None, slice, tuple[int, ...]]:
        """The ``torque`` block's rows (None without one), the ``friction`` block's, and
        the torque rows' joints (computed once: a task re-reads them per wrench)."""
        p = self.problem
        torque = p.rows("torque") if "torque" in p.block_names else None
        return torque, p.rows("friction"), self.model.torque_joints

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
    if dim == 6 and type(wrench) is np.ndarray and wrench.shape == (6,) \
            and wrench.dtype == np.float64:  # a re-solve: to_local_6d's numbers, in floats
        a0, a1 = (float(v) for v in model.center)
        a2 = 0.0  # the grasp plane z = 0: the products np.cross forms, each rounded alike
        fx, fy, fz, mx, my, mz = wrench.tolist()
        L = model.length
        return np.array([fx, fy, fz, (mx - (a1 * fz - a2 * fy)) / L,
                         (my - (a2 * fx - a0 * fz)) / L, (mz - (a0 * fy - a1 * fx)) / L])
    w = model.to_local(wrench) if dim == 3 else model.to_local_6d(wrench)
    w[..., dim // 2 if dim == 6 else 2:] /= model.length
    return w


def _named(name: str, j: int, k: int, joints: tuple = (0, 1, 2)) -> str:
    """The label of row ``j`` of block ``name`` (``joints``: the torque rows' joints)."""
    joint = joints[j % len(joints)] if joints else j
    return {"friction": f"friction at contact {j % k}", "torque": f"torque limit of joint {joint}",
            "fmax": f"normal force limit at contact {j}",
            "fmin": f"minimum normal force at contact {j}"}.get(name, "")


def _limiter_edges(fp: ForceProblem, res: SolverResult) -> str:
    """The (up to three) linear constraints with the largest multipliers."""
    rows, labels = fp.edge_rows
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
    names: list[str] = []
    torque, friction, joints = fp.cone_rows
    z = res.z
    if torque is not None:
        zt = z[torque]
        if zt.max(initial=0) > DUAL_TOL:
            names.append(_named("torque", int(np.argmax(zt)), fp.model.k, joints))
    zf = z[friction]
    heads = zf.reshape(fp.model.k, fp.edges).sum(axis=1) if fp.cone == "pyramid" else zf[:: fp.d]
    if heads.size and heads.max() > DUAL_TOL:
        names.append(_named("friction", int(np.argmax(heads)), fp.model.k))
    return ", ".join(names)


def _exact_frames(g) -> np.ndarray:
    """Rows ``(n, rot90(n), z)`` per contact: the 3-D frames of in-plane normals (k, 3, 3)."""
    out = np.zeros((g.k, 3, 3))  # the rows' numbers copied in (no arithmetic)
    out[:, 0, :2] = g.normals
    out[:, 1, :2] = g.tangents
    out[:, 2, 2] = 1.0
    return out


def contact_frames_of(model: ForceModel, dim: int = 3, contact: str = "point_friction",
                      torsion_radius: float = 0.005) -> ContactFrames:
    """The contacts of a planar force model as the force builder takes them: planar
    frames ``(n, rot90(n))`` (``dim=3``) or the locally prismatic 3-D frames
    ``(n, rot90(n), z)`` in the grasp plane ``z = 0`` (``dim=6``), about the model's
    :attr:`~graspopt.forces.model.ForceModel.center` and over its ``length``; joint
    torques from the in-plane components only for the MDH (the vertical ``f_z`` runs
    along its joint axes), from every component for any other hand
    (``model.T_spatial``: ``f_z`` and a soft finger's torsion too)."""
    g, lim, k = model.grasp, model.limits, model.k
    d = 2 if dim == 3 else (4 if contact == "soft_finger" else 3)
    T = _torque_map(model, d)
    if dim == 3:
        frames = np.stack([g.normals, g.tangents], axis=1)
        points, center = g.points - model.center, model.center
    else:
        frames = _exact_frames(g)
        points = np.zeros((k, 3))
        points[:, :2] = g.points - model.center
        center = np.array([model.center[0], model.center[1], 0.0])
    crank = (model.levers if model.levers is not None else model.hand.crank_length
             if model.hand is not None else 0.0)
    return ContactFrames(points, frames, lim.mu, contact, center, model.length,
                         torsion_radius, T, crank, lim.f_min, lim.f_max, lim.tau_max)


def _torque_map(model: ForceModel, d: int) -> np.ndarray | None:
    """``model``'s components-to-joint-torques map laid out for ``d`` components per contact
    (n_joints, d k) (N m per N), or None without a hand (see :func:`contact_frames_of`)."""
    if model.T is None:
        return None
    T = np.zeros((len(model.T), d * model.k))
    T[:, 0::d] = model.T[:, 0::2]
    T[:, 1::d] = model.T[:, 1::2]
    if d >= 3 and model.T_spatial is not None:  # any hand: f_z (and m_n) load joints
        T[:, 2::d] = model.T_spatial[:, 2::4]
        if d == 4:
            T[:, 3::d] = model.T_spatial[:, 3::4]
    return T


def planar_limits(model: ForceModel) -> tuple[np.ndarray, np.ndarray]:
    """The planar limits ``A x <= b`` on the components ``x`` (2k,) as dense rows, in the
    order of the force problem's inequality blocks (friction edges, ``fmin``, ``fmax``,
    ``torque``): what :func:`graspopt.withstand.wrench_set` enumerates, without building a
    conic problem."""
    blocks = limit_blocks(contact_frames_of(model), 2 * model.k, "squeeze", "edges")
    return (np.vstack([M for M, _ in blocks.values()]),
            np.concatenate([np.asarray(v, dtype=float) for _, v in blocks.values()]))


def _check_choices(dim: int, contact: str, objective: str) -> None:
    if dim not in (3, 6):
        raise InvalidInputError(f"dim must be 3 (planar) or 6 (locally prismatic), got {dim}")
    if objective not in ("norm", "squeeze", "margin"):
        raise InvalidInputError(f"objective must be 'norm', 'squeeze' or 'margin', got "
                                f"{objective!r}")
    if contact not in ("point_friction", "soft_finger") or (contact == "soft_finger"
                                                             and dim == 3):
        raise InvalidInputError(f"contact must be 'point_friction' (or 'soft_finger' in 3-D), "
                                f"got {contact!r}")


def build(model: ForceModel, wrench: object, dim: int = 3, contact: str = "point_friction",
          objective: str = "norm", cone: str = "edges", torsion_radius: float = 0.005,
          method: str | None = None, edges: int = 8) -> ForceProblem:
    """The force problem of ``model`` for ``wrench`` (N, N m); see the module docstring."""
    _check_choices(dim, contact, objective)
    frames = contact_frames_of(model, dim, contact, torsion_radius)
    edges = edges if cone == "pyramid" else 0
    w = _local(model, check_wrench(wrench, dim), dim)
    prob = build_conic(frames, w, objective, cone, edges,
                       f"forces_{'3d_' if dim == 6 else ''}{method or objective}")
    return ForceProblem(prob, model, method or objective, dim, contact, objective, cone,
                        frames.d, torsion_radius, edges, frames)


def _same_limits(a: ForceModel, b: ForceModel) -> bool:
    """``a`` and ``b`` the same grasp, MDH, limits and moment frame (only ``T`` may differ)."""
    la, lb = a.limits, b.limits
    return (a.grasp is b.grasp and a.hand is b.hand and isinstance(a.hand, MDH)
            and a.levers is None and b.levers is None and a.T is not None and b.T is not None
            and np.array_equal(la.mu, lb.mu) and la.f_min == lb.f_min and la.f_max == lb.f_max
            and np.ndim(la.tau_max) == 0 and la.tau_max == lb.tau_max
            and np.array_equal(a.center, b.center) and a.length == b.length)


def refill(fp: ForceProblem, model: ForceModel) -> ForceProblem:
    """``fp`` for another MDH configuration of the same grasp: the problem
    :func:`build` gives for ``model`` and ``fp``'s wrench, with only the ``torque``
    rows re-filled from ``model.T`` (the equilibrium, friction and force-limit blocks
    and the right-hand side are the configuration's own too: they depend on the grasp
    and the limits only). The same matrix, entry for entry, as a fresh build; any
    other change (grasp, hand, limits, no torque block) is refused.

    The new rows are written into a copy of ``fp``'s sparse matrix when their non-zero
    entries sit where the old rows' did (the case for every generic configuration), else
    the matrix is converted afresh: either way the very matrix (pattern and values) that
    ``scipy.sparse.csc_matrix`` of the dense stack gives, as :func:`build` makes it. The
    problem is copied as :meth:`~graspopt.solvers.ConicProblem.with_data` copies one (its
    other data validated already).

    Parameters
    ----------
    fp : ForceProblem
        Built by :func:`build` for one configuration.
    model : ForceModel
        The same grasp, MDH and limits at another configuration
        (:func:`~graspopt.forces.model.force_model`).

    Returns
    -------
    ForceProblem

    Raises
    ------
    InvalidInputError
        ``model`` another grasp, hand or limits, or ``fp`` without a torque block.
    """
    p = fp.problem
    if not (_same_limits(fp.model, model) and "torque" in p.block_names):
        raise InvalidInputError("refill needs the same grasp, MDH and limits with a torque block")
    base = fp.frames if fp.frames is not None else contact_frames_of(
        fp.model, fp.dim, fp.contact, fp.torsion_radius)
    # the same frames but the torque map: grasp, limits and hand are the same (checked)
    frames = dataclasses.replace(base, torques=_torque_map(model, base.d))
    M, _ = mdh_torque_rows(frames, len(p.q), fp.objective == "margin")
    rows = p.rows("torque")
    dense = p.dense_A().copy()
    dense[rows] = M
    A = _csc_refilled(p.A, M, fp.torque_slots)
    prob = p.with_A(A if A is not None else csc_of_dense(dense),  # scipy's csc_matrix(dense)
                    dense if p.A_dense is not None else None)
    return dataclasses.replace(fp, problem=prob, model=model, frames=frames)


def _torque_slots(A: sp.csc_matrix, rows: slice) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where the rows ``rows`` of ``A`` (CSC, sorted indices) keep their non-zeros: the mask
    of those entries in ``A.data``, and each one's row (counted from ``rows.start``) and
    column."""
    inside = (A.indices >= rows.start) & (A.indices < rows.stop)
    cols = np.repeat(np.arange(A.shape[1]), np.diff(A.indptr))[inside]
    return inside, A.indices[inside] - rows.start, cols


def _csc_refilled(A: sp.csc_matrix, M: np.ndarray, slots: tuple) -> sp.csc_matrix | None:
    """``A`` (CSC, sorted indices) with its rows at ``slots`` (:func:`_torque_slots`)
    replaced by the dense ``M``, or None when ``M``'s non-zeros sit elsewhere than the old
    rows' (then convert afresh)."""
    inside, r, cols = slots
    vals = M[r, cols]
    if np.count_nonzero(M) != len(vals) or not np.all(vals != 0.0):
        return None
    data = A.data.copy()
    data[inside] = vals
    return csc_with_data(A, data)


def read_components(fp: ForceProblem, x: np.ndarray) -> dict:
    """Forces, torques and cone margins from the solution ``x``."""
    k, d, lim = fp.model.k, fp.d, fp.model.limits
    c = x[: d * k].reshape(k, d)
    planar_x = c[:, :2].reshape(-1)
    forces = fp.model.forces(planar_x)
    torsion = None
    if d >= 3:
        forces = np.column_stack((forces, c[:, 2]))
    if d == 3:
        tang = np.linalg.norm(c[:, 1:], axis=1)
    elif d != 4:
        tang = np.abs(c[:, 1])
    else:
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
