"""Which wrenches does a grasp withstand: per-wrench LPs, one prepared problem re-solved.

``withstands``: for each external wrench, whether contact forces exist
within the friction cones, the normal-force bounds and the joint torque
limits (the feasibility LP of :mod:`graspopt.forces`, re-solved with a new
right-hand side). ``max_wrench_scale``: for each direction ``d``, the
largest ``s >= 0`` with ``s d`` withstood,

.. math::

    \\max_{x, s} s \\quad \\text{s.t.} \\quad G x + s d = 0,
    \\quad x \\in \\text{limits}, \\quad s \\ge 0,

``inf`` where unbounded. For many wrenches ``withstands`` builds the set
once (:class:`graspopt.withstand.WrenchSet`) and asks the LP only about the
wrenches on its boundary.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .._validate import as_array
from ..contacts import Grasp
from ..errors import AccuracyWarning, InvalidInputError, SolverError, UnboundedForcesWarning
from ..forces import build_force_problem, force_model
from ..hand import MDH, Hand, IKSolution, Placement
from ..solvers import ConicProblem, Status, backend_info, default_solver, prepare
from ..solvers.certify import decides_feasible

__all__ = ["withstands", "max_wrench_scale", "build_scale_problem", "SET_ROUTE_MIN",
           "BOUNDARY_BAND"]


#: From this many wrenches on, ``withstands(method="auto")`` builds the wrench set once.
SET_ROUTE_MIN = 256
#: Wrenches within this margin (scaled units, relative to the set's size) of the set's
#: boundary are decided by their LP, so the routed answers equal the per-wrench ones.
BOUNDARY_BAND = 1e-6


def _wrenches(w: object, name: str = "wrenches") -> np.ndarray:
    return as_array(f"{name} (fx, fy, mz)", w, (None, 3), allow_vector=True)


def _bulk_wrenches(w: object) -> np.ndarray:
    """``w`` as :func:`_wrenches` takes it, without its copy when ``w`` already is a float
    array (m, 3) whose sum is finite (so is every entry): the answers are read from it, never
    kept, and a copy and a finiteness mask of 10^6 wrenches cost a tenth of ``withstands``.
    Anything else goes through the normaliser (its message when it is refused)."""
    if type(w) is np.ndarray and w.dtype == np.float64 and w.ndim == 2 and w.shape[1] == 3:
        with np.errstate(over="ignore", invalid="ignore"):  # a sum beyond 1e308: the normaliser
            total = float(np.sum(w))
        if math.isfinite(total):
            return w
    return _wrenches(w)


def _directions(d: object) -> np.ndarray:
    D = _wrenches(d, "directions")
    zero = ~np.any(D != 0, axis=1)
    if zero.any():
        raise InvalidInputError(f"directions must be nonzero; rows {np.flatnonzero(zero)[:5]} "
                                "are zero (a scale along no direction is undefined)")
    return D


def _per_wrench(model, W: np.ndarray, solver: str | None) -> np.ndarray:
    """One prepared feasibility problem re-solved per wrench; a wrench its answer does not
    decide (an inaccurate point that violates the limits, an iteration limit) is decided
    by the default backend (:func:`_redecide`)."""
    out = np.zeros(len(W), dtype=bool)
    if not len(W):
        return out
    # feasibility through the strongly convex minimum-norm QP where the backend takes QPs:
    # first-order methods (osqp) converge on it, and crawl on the LP
    kind = "qp" if "qp" in backend_info(solver or default_solver("qp")).kinds else "lp"
    fp = build_force_problem(model, W[0], kind)
    prep = prepare(fp.problem, solver=solver)
    # infeasible wrenches beyond one face of the wrench set share their Farkas rays: a
    # backend's claim without a ray of its own is certified by a kept one before phase 1
    prep.keep_rays()
    open_ = []
    for i, w in enumerate(W):
        r = prep.solve(b=fp.rhs(w))
        if r.status is Status.NOT_SOLVED:
            continue
        yes = decides_feasible(r)  # a yes needs a point satisfying the problem itself
        if yes is None:
            open_.append((i, r))
        else:
            out[i] = yes
    if open_:
        out[[i for i, _ in open_]] = _redecide(model, W, open_, solver)
    return out


def _redecide(model, W: np.ndarray, open_: list, solver: str | None) -> np.ndarray:
    """The wrenches ``open_`` ((index, result) pairs) whose answers decided nothing,
    decided by the default LP backend (clarabel), with an
    :class:`~graspopt.errors.AccuracyWarning` naming them; raises
    :class:`~graspopt.errors.SolverError` when that backend is the one that could not
    decide, or cannot either."""
    i0, r0 = open_[0]
    name = default_solver("lp")
    if r0.solver == name or solver == name:
        raise SolverError(f"{r0.solver} returned {r0.status.value} on wrench {i0} and its "
                          "answer decides nothing (no point within the limits); "
                          "try another solver", problem=r0.problem, result=r0)
    warnings.warn(f"withstands: {r0.solver} could not decide {len(open_)} wrench(es) (first "
                  f"#{i0}: {r0.status.value}, no point within the limits); decided by "
                  f"{name}", AccuracyWarning, stacklevel=4)
    return _per_wrench(model, W[[i for i, _ in open_]], name)


def _through_set(grasp, model, W, hand, ik, solver, limits) -> np.ndarray | None:
    """Answers from the wrench set, the LP deciding the boundary band; None if no set."""
    from .wrench_set import wrench_set

    try:
        S = wrench_set(grasp, hand=hand, ik=ik, **limits)
    except InvalidInputError:  # unbounded, flat or too many vertices: no set to route through
        return None
    from .membership import ABOVE, BETWEEN, classify

    band = BOUNDARY_BAND * (1.0 + (np.abs(S.offsets).max() if len(S.offsets) else 0.0))
    side = classify(S, W, -band, band)  # the margin against +-band, one compiled pass
    out = side == ABOVE
    near = side == BETWEEN
    out[near] = _per_wrench(model, W[near], solver)
    return out


def _warn_unbounded(model, what: str) -> None:
    """The same sentence wrench_set refuses with, as a warning (one consistent answer)."""
    from .wrench_set import UNBOUNDED, forces_unbounded

    if forces_unbounded(model):
        warnings.warn(f"{what}: {UNBOUNDED}", UnboundedForcesWarning, stacklevel=3)


def withstands(grasp: Grasp, wrenches: object, hand: MDH | Hand | None = None,
               ik: IKSolution | Placement | None = None, solver: str | None = None,
               method: str = "auto", **limits) -> np.ndarray:
    """Whether each external wrench (m, 3) is withstood, shape (m,) bool.

    Parameters
    ----------
    grasp : Grasp
    wrenches : array_like, shape (m, 3) or (3,)
        External wrenches on the object (N, N, N m) about the object origin.
    hand, ik : optional
        The MDH and an IKSolution, or any Hand and a Placement (its joints' torques
        ``J(q)^T f`` bounded per joint; see :func:`graspopt.distribute_forces`).
        Hand configuration whose joint torque limits apply.
    solver : str, optional
        LP backend; default clarabel.
    method : {"auto", "lp", "set"}
        ``"lp"``: one prepared problem re-solved per wrench. ``"set"``: the
        exact wrench set built once, the wrenches within ``BOUNDARY_BAND`` of
        its boundary decided by their LP (the same answers). ``"auto"``: the
        set from :data:`SET_ROUTE_MIN` wrenches on, when the set can be
        built (bounded, few enough vertices), else the LPs.
    **limits
        ``mu``, ``f_min``, ``f_max``, ``tau_max`` (see :func:`graspopt.forces.force_model`).
    """
    if method not in ("auto", "lp", "set"):
        raise InvalidInputError(f"method must be 'auto', 'lp' or 'set', got {method!r}")
    W = _bulk_wrenches(wrenches)
    model = force_model(grasp, hand, ik, **limits)
    _warn_unbounded(model, "withstands")
    if method == "set" or (method == "auto" and len(W) >= SET_ROUTE_MIN):
        out = _through_set(grasp, model, W, hand, ik, solver, limits)
        if out is not None:
            return out
        if method == "set":
            raise InvalidInputError("this grasp's wrench set cannot be built (unbounded, flat "
                                    "or too many vertices); use method='lp'")
    return _per_wrench(model, W, solver)


def build_scale_problem(model, direction: object) -> ConicProblem:
    """The LP of :func:`max_wrench_scale` for one direction; variables ``(x, s)``.

    Blocks: ``"equilibrium"`` (``G x + s d = 0``, moments about the contacts' centroid
    :attr:`~graspopt.forces.model.ForceModel.center`; ``d`` about the origin), the force
    problem's
    inequality blocks (friction, normal-force and torque limits) and
    ``"scale"`` (``s >= 0``).
    """
    d = as_array("direction (fx, fy, mz)", direction, (3,))
    fp = build_force_problem(model, np.zeros(3), "lp")
    base = fp.problem
    A = np.c_[base.dense_A(), np.zeros(base.m)]
    eq = base.rows("equilibrium")
    A[eq, -1] = fp.local(d)  # G x + s d = 0 as the rows hold it (about the model's centre)
    ineq = {blk.name: (A[blk.rows], base.b[blk.rows]) for blk in base.blocks
            if blk.kind == "ineq"}
    ineq["scale"] = (np.r_[np.zeros(base.n), -1.0][None], [0.0])  # -s <= 0
    q = np.r_[np.zeros(base.n), -1.0]
    return ConicProblem.from_blocks(q, eq={"equilibrium": (A[eq], np.zeros(3))}, ineq=ineq,
                                    name="max_scale")


def max_wrench_scale(grasp: Grasp, directions: object, hand: MDH | Hand | None = None,
                     ik: IKSolution | Placement | None = None, solver: str | None = None,
                     **limits) -> np.ndarray:
    """Largest ``s >= 0`` with ``s * direction`` withstood, per direction, shape (m,);
    ``inf`` where unbounded (the grasp withstands that direction at any magnitude)."""
    D = _directions(directions)
    model = force_model(grasp, hand, ik, **limits)
    _warn_unbounded(model, "max_wrench_scale")
    out = np.empty(len(D))
    for i, d in enumerate(D):
        # the direction enters the matrix, not the right-hand side: one problem each
        prob = build_scale_problem(model, d)
        r = prepare(prob, solver=solver).solve()
        if r.found and not r.optimal and solver not in (None, default_solver("lp")):
            # an inaccurate largest scale is no answer: the default backend decides it
            warnings.warn(f"max_wrench_scale: {r.solver} returned {r.status.value} on "
                          f"direction {i}; decided by {default_solver('lp')}",
                          AccuracyWarning, stacklevel=2)
            r = prepare(prob, solver=default_solver("lp")).solve()
        if r.status is Status.UNBOUNDED:
            out[i] = np.inf
        elif r.optimal or (r.found and decides_feasible(r)):  # a held scale, certified
            out[i] = max(0.0, float(r.x[-1]))
        elif r.status is Status.INFEASIBLE:
            out[i] = 0.0  # not even the zero wrench: the limits exclude every force
        else:
            raise SolverError(f"{r.solver} returned {r.status.value} on direction {i}",
                              problem=prob, result=r)
    return out
