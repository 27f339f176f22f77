"""Joint torques with a safety factor: what to command so the grasp holds the task with margin.

A torque-controlled hand holds fixed joint torques ``tau`` (N m). With three
fingers and three joints the planar contact components ``x`` are then fixed by
``G x = -w`` and ``T x = tau`` (the out-of-plane components, in the locally
prismatic 3-D analysis, by the remaining three rows of the equilibrium), so a
grasp holds the load ``s w`` with the torques ``tau`` when those forces lie in the
friction cones and the normal-force limits. The forces are affine in ``s``, so
holding ``s w`` and the unloaded squeeze (``s = 0``) holds every load in between.

:func:`task_torques` chooses ``tau`` for every task wrench ``w_j`` at once: the
minimum-norm torques (``min |tau|^2``) such that the unloaded squeeze ``x_0`` and
each loaded state ``x_j`` (``G x_j = -s w_j``, ``T x_j = T x_0 = tau``) lie in the
cones and the force limits, with ``|tau| <= tau_max``, for the requested safety
factor ``s`` (default :data:`DEFAULT_SAFETY`). One problem through the solver layer
(a QP with the planar cones' edges; an SOCP with Coulomb cones when the task leaves
the plane). When no torques achieve ``s`` within ``tau_max`` and ``f_max``, the
largest achievable factor ``s*`` (an LP / SOCP: ``max s``) is computed and the
minimum-norm torques for it returned, with the status ``"reduced"`` (``s* >= 1``:
the task is still held) or ``"insufficient"`` (``s* < 1``: no fixed torques hold
every task wrench; the torques are the best there are).

The thesis's baseline (torques of one distribution that just balances the load,
:func:`~graspopt.forces.distribute_forces` with ``method="thesis"`` or the
minimum-norm ``"qp"``) has factor 1 at best: the forces sit on a cone's boundary.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .._validate import as_array, as_scalar
from ..contacts import Grasp
from ..errors import InvalidInputError, PhysicsWarning, SolverError
from ..hand import MDH, IKSolution
from ..solvers import ConicProblem, Status, default_solver, prepare
from .frames import stack
from .model import ForceModel, force_model
from .problem import build, read_components
from .result import ForceDistribution, describe
from .task import is_spatial

__all__ = ["TaskTorques", "task_torques", "check_safety", "solve_torque_problem",
           "DEFAULT_SAFETY", "FACTOR_CAP", "TIGHT_CLARABEL", "TORQUE_STATUSES"]

#: The default safety factor: the chosen torques hold twice every task wrench.
DEFAULT_SAFETY = 2.0
#: The largest factor the ``max s`` problem looks for (above it: "unbounded", reported as is).
FACTOR_CAP = 1e3
#: The statuses of :class:`TaskTorques`.
TORQUE_STATUSES = ("achieved", "reduced", "insufficient", "infeasible")
#: The factor actually solved for when falling back to ``s*``: a hair below it, so the
#: minimum-norm problem stays strictly feasible.
FALLBACK_SHRINK = 1.0 - 1e-6


@dataclass(frozen=True, eq=False)
class TaskTorques:
    """Fixed joint torques for a task, and the safety factor they achieve.

    Attributes
    ----------
    torques : ndarray (3,) or None
        Joint torques (N m, finger order); None when ``status == "infeasible"``.
    safety : float
        The factor asked for.
    achieved : float
        The factor the torques achieve: they hold ``achieved`` times every task wrench
        (and every smaller multiple, down to the unloaded squeeze); 0 when infeasible.
    max_factor : float
        The largest achievable factor ``s*`` when the requested one was not
        (``inf``: unbounded up to :data:`FACTOR_CAP`); ``nan`` when not computed.
    status : str
        ``"achieved"`` (``achieved == safety``), ``"reduced"`` (``1 <= achieved <
        safety``), ``"insufficient"`` (``achieved < 1``: the torques do not hold every
        task wrench) or ``"infeasible"`` (no torques within the limits at all).
    message : str
    forces : ForceDistribution or None
        The contact forces the torques and the first task wrench (1x) give, with
        ``torques`` as its torques.
    unloaded : ndarray (k, 2) or (k, 3), or None
        The squeeze the torques give at zero load (N, Cartesian, object frame).
    wrenches : ndarray (m, 3) or (m, 6)
        The distinct task wrenches the torques hold (N, N m).
    spatial : bool
        Whether the locally prismatic 3-D analysis was used.
    info : dict
    """

    torques: np.ndarray | None
    safety: float
    achieved: float
    max_factor: float
    status: str
    message: str
    forces: ForceDistribution | None
    unloaded: np.ndarray | None
    wrenches: np.ndarray
    spatial: bool
    info: dict = field(default_factory=dict)

    @property
    def holds(self) -> bool:
        """Whether the torques hold every task wrench (``achieved >= 1``)."""
        return self.status in ("achieved", "reduced")


def check_safety(safety: object) -> float:
    """A safety factor on the task wrenches: a number >= 1 (finite), or the message
    saying what it must be (:class:`~graspopt.errors.InvalidInputError`)."""
    return as_scalar("safety (factor on the task wrenches)", safety, low=1.0)  # finite


def _template(model: ForceModel, dim: int) -> dict:
    """The one-load force problem's rows, by block name (dense), for replication."""
    fp = build(model, np.zeros(dim), dim=dim, objective="squeeze",
               cone="edges" if dim == 3 else "soc")
    p = fp.problem
    A = p.dense_A().copy()  # (small: its dense copy, the toarray() values, zeros positive)
    out: dict = {"fp": fp, "nx": p.n}
    for b in p.blocks:
        rows = slice(b.start, b.stop)
        if b.kind == "soc":
            cones, r = [], b.start
            for n in b.soc:
                cones.append((A[r:r + n], p.b[r:r + n]))
                r += n
            out[b.name] = ("soc", cones)
        else:
            out[b.name] = (b.kind, (A[rows], p.b[rows]))
    return out


# size: one conic problem assembled block by block, a branch per optional limit
def _problem(tpl: dict, W: np.ndarray, factor: float | None) -> ConicProblem:
    """Loads 0 (none) .. m (``s W[j-1]``) sharing the torques; ``factor`` fixes ``s``
    (minimum-norm torques), ``None`` maximises it. ``W`` about the template's local
    point (:meth:`~graspopt.forces.problem.ForceProblem.local`)."""
    nx, L = tpl["nx"], len(W) + 1
    N = L * nx + 1

    def at(M: np.ndarray, load: int) -> np.ndarray:
        out = np.zeros((M.shape[0], N))
        out[:, load * nx:(load + 1) * nx] = M
        return out

    G = tpl["equilibrium"][1][0]
    T = tpl["torque"][1][0][:3] if "torque" in tpl else None
    eq_rows = []
    for load in range(L):
        r = at(G, load)
        if load:
            r[:, -1] = W[load - 1]  # G x + s w = 0
        eq_rows.append(r)
    eq = {"equilibrium": (np.vstack(eq_rows), np.zeros(len(eq_rows) * G.shape[0]))}
    if T is not None and L > 1:
        eq["same_torques"] = (np.vstack([at(T, load) - at(T, 0) for load in range(1, L)]),
                              np.zeros(3 * (L - 1)))
    if factor is not None:
        row = np.zeros((1, N))
        row[0, -1] = 1.0
        eq["factor"] = (row, [factor])
    ineq, soc = {}, {}
    for name in ("friction", "fmin", "fmax"):
        if name not in tpl:
            continue
        kind, val = tpl[name]
        if kind == "soc":
            soc[name] = [(at(A, load), bb) for load in range(L) for A, bb in val]
        else:
            A, bb = val
            ineq[name] = (np.vstack([at(A, load) for load in range(L)]), np.tile(bb, L))
    if "torque" in tpl:
        A, bb = tpl["torque"][1]
        ineq["torque"] = (at(A, 0), bb)
    q = np.zeros(N)
    P = None
    if factor is None:  # 0 <= s <= FACTOR_CAP
        cap = np.zeros((2, N))
        cap[0, -1], cap[1, -1] = -1.0, 1.0
        ineq["factor_range"] = (cap, [0.0, FACTOR_CAP])
        q[-1] = -1.0
    else:
        P = np.zeros((N, N))
        if T is not None:
            P[:nx, :nx] = 2.0 * T.T @ T
        # a ridge far below the torques' scale keeps the QP strictly convex for every
        # backend; it does not move the torques beyond the solver's tolerance
        P += 2e-9 * np.max(np.diag(P), initial=1.0) * np.eye(N)
    # the problem ConicProblem.from_blocks builds from these blocks, stacked in one step
    return stack(q, P, eq, ineq, soc, "task_torques_" + ("max" if factor is None else "norm"),
                 sparse=False)


#: Clarabel's tolerances for the torque problems: the minimum-norm torques are an
#: argmin, accurate to about the square root of the duality gap, so the default 1e-8
#: leaves them 1e-5 (relative) off and different for the same grasp turned in the plane.
TIGHT_CLARABEL = {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12}


def solve_torque_problem(prob: ConicProblem, solver: str | None,
                         what: str = "task-torque problem"):
    """The solution of a torque problem (an argmin: with clarabel at
    :data:`TIGHT_CLARABEL`, then the default tolerances where that is not certified), or
    None when it is infeasible; :class:`~graspopt.errors.SolverError` naming ``what``
    when the solver finds no answer."""
    r = None
    if (solver or default_solver(prob.kind)) == "clarabel":
        r = prepare(prob, solver=solver, **TIGHT_CLARABEL).solve()
    # clarabel calls a gap of 1e-12 "almost solved" when it stalls near it; graspopt's own
    # residual check (is_optimal) decides, else the default tolerances
    if r is None or not (r.is_optimal() or r.status is Status.INFEASIBLE):
        r = prepare(prob, solver=solver).solve()
    if r.status is Status.INFEASIBLE:
        return None
    if not r.found:
        raise SolverError(f"{r.solver} returned {r.status.value} ({r.native_status}) on the "
                          f"{what}; try another solver", problem=prob, result=r)
    return r


def _distribution(tpl: dict, x_load: np.ndarray, x0: np.ndarray, s: float, dim: int,
                  method: str) -> ForceDistribution:
    """The forces of the first task wrench at 1x: ``x0 + (x_s - x0) / s`` (affine in s)."""
    fp = tpl["fp"]
    x = x0 + (x_load - x0) / s if s > 0 else x0
    parts = read_components(fp, x) if dim == 6 else {"x": x}
    ok = bool(np.all(fp.model.limits.mu * parts["x"][0::2] - np.abs(parts["x"][1::2])
                     >= -1e-7)) if dim == 3 else bool(np.all(parts["cone_margin"] >= -1e-7))
    return describe(fp.model, parts["x"], ok, Status.OPTIMAL, float("nan"), method,
                    "" if ok else "the first task wrench is not held at these torques",
                    dim=dim, parts=parts if dim == 6 else None)


# size: the safety search and its statuses in one place, a branch per outcome
def task_torques(grasp: Grasp, wrenches: object, hand: MDH, ik: IKSolution,
                 safety: float = DEFAULT_SAFETY, solver: str | None = None,
                 warn: bool = True, **limits) -> TaskTorques:
    """Minimum-norm fixed joint torques that hold ``safety`` times every task wrench.

    Parameters
    ----------
    grasp : Grasp
        Three planar contacts with friction.
    wrenches : array_like (m, 6) or (m, 3)
        External wrenches on the object about its origin (N, N m): 6-D task wrenches
        (:func:`~graspopt.forces.task_wrenches`; the 3-D locally prismatic analysis when
        any leaves the grasp plane) or planar ``(fx, fy, mz)``. Row 0 is the one
        :attr:`TaskTorques.forces` reports.
    hand, ik : MDH and IKSolution
        The configuration whose joints hold the torques.
    safety : float
        Factor (>= 1, unitless) on every task wrench; default :data:`DEFAULT_SAFETY`.
    solver : str, optional
        Backend name (QP for planar loads, SOCP otherwise; the fallback ``max s`` is an
        LP / SOCP).
    warn : bool
        Issue a :class:`~graspopt.errors.PhysicsWarning` when the factor is not achieved.
    **limits
        ``mu``, ``f_min`` (N), ``f_max`` (N; default the hand's fingertip force),
        ``tau_max`` (N m; default the hand's): as :func:`~graspopt.forces.force_model`.

    Returns
    -------
    TaskTorques
        The torques, the factor achieved and a status (see the module docstring).
    """
    s0 = check_safety(safety)
    if hand is None or ik is None:
        raise InvalidInputError("task_torques needs the hand configuration (hand= and ik=)")
    W = np.atleast_2d(np.asarray(wrenches, dtype=float))
    if W.ndim != 2 or W.shape[1] not in (3, 6) or not len(W):
        raise InvalidInputError(f"wrenches must have shape (m, 6) or (m, 3), got "
                                f"{np.shape(wrenches)}")
    W = as_array("wrenches (N, N m)", W, (None, W.shape[1]))
    spatial = W.shape[1] == 6 and is_spatial(W)
    dim = 6 if spatial else 3
    if W.shape[1] == 6 and not spatial:
        W = W[:, [0, 1, 5]]
    first = W[0]
    _, idx = np.unique(W, axis=0, return_index=True)
    Wd = W[np.sort(idx)]  # distinct, in the task's order
    j0 = int(np.flatnonzero(np.all(Wd == first, axis=1))[0])
    model = force_model(grasp, hand, ik, **limits)
    tpl = _template(model, dim)
    nx = tpl["nx"]
    # the problems take moments about the contacts' centroid (the template's equilibrium)
    Wl = tpl["fp"].local(Wd)
    method = f"fixed torques, safety {s0:g} ({'SOCP, 3-D' if spatial else 'QP'})"

    def result(r, s: float, status: str, msg: str, smax: float) -> TaskTorques:
        x = np.asarray(r.x, dtype=float)
        x0 = x[:nx]
        tau = model.T @ _planar(x0, dim)
        xl = x[(1 + j0) * nx:(2 + j0) * nx]
        d = _distribution(tpl, xl, x0, s, dim, method)
        unl = read_components(tpl["fp"], x0)["forces"] if dim == 6 else model.forces(x0)
        if warn and status != "achieved":
            warnings.warn(f"task torques: {msg}", PhysicsWarning, stacklevel=3)
        return TaskTorques(tau, s0, s, smax, status, msg, d, unl, Wd, spatial,
                           {"solver": r.solver})

    r = solve_torque_problem(_problem(tpl, Wl, s0), solver)
    if r is not None:
        return result(r, s0, "achieved", f"holds {s0:g} x every task wrench", float("nan"))
    rm = solve_torque_problem(_problem(tpl, Wl, None), solver)
    if rm is None:
        msg = "no joint torques within the limits hold even the unloaded squeeze"
        if warn:
            warnings.warn(f"task torques: {msg}", PhysicsWarning, stacklevel=2)
        return TaskTorques(None, s0, 0.0, 0.0, "infeasible", msg, None, None, Wd, spatial)
    smax = float(rm.x[-1])
    s = smax * FALLBACK_SHRINK
    if smax >= FACTOR_CAP * FALLBACK_SHRINK:  # nothing bounds the factor below the cap
        smax = float("inf")
    rn = solve_torque_problem(_problem(tpl, Wl, s), solver) if s > 0 else None
    status = "reduced" if s >= 1.0 - 1e-9 else "insufficient"
    lim = model.limits
    msg = (f"safety {s0:g} is not achievable within tau_max {lim.tau_max:g} N m and f_max "
           f"{lim.f_max:.3g} N; the largest factor is {smax:.3g}"
           + ("" if status == "reduced" else ": these fixed torques do not hold every task "
              "wrench"))
    return result(rn if rn is not None else rm, s if rn is not None else smax, status, msg,
                  smax)


def _planar(x: np.ndarray, dim: int) -> np.ndarray:
    """The planar components ``(f_n, f_t)`` per contact (2k,) of one load's variables."""
    if dim == 3:
        return x
    c = x.reshape(-1, 3)
    return c[:, :2].reshape(-1)
