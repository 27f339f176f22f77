"""Which wrenches does a grasp withstand: per-wrench LPs, one prepared problem re-solved.

``withstands``: for each external wrench, whether contact forces exist
within the friction cones, the normal-force bounds and the joint torque
limits (the feasibility LP of :mod:`graspopt.forces`, re-solved with a new
right-hand side). ``max_wrench_scale``: for each direction ``d``, the
largest ``s >= 0`` with ``s d`` withstood,

.. math::

    \\max_{x, s} s \\quad \\text{s.t.} \\quad G x + s d = 0,
    \\quad x \\in \\text{limits}, \\quad s \\ge 0,

``inf`` where unbounded. For millions of wrenches, build the set once
(:class:`graspopt.withstand.WrenchSet`).
"""

from __future__ import annotations

import numpy as np

from ..contacts import Grasp
from ..errors import InvalidInputError, SolverError
from ..forces import build_force_problem, force_model
from ..hand import MDH, IKSolution
from ..solvers import ConicProblem, Status, backend_info, default_solver, prepare

__all__ = ["withstands", "max_wrench_scale", "build_scale_problem"]


def _wrenches(w: object, name: str = "wrenches") -> np.ndarray:
    a = np.asarray(w, dtype=float)
    if a.ndim == 1:
        a = a[None]
    if a.ndim != 2 or a.shape[1] != 3:
        raise InvalidInputError(f"{name} must have shape (m, 3) = (fx, fy, mz), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InvalidInputError(f"{name} contain NaN or inf")
    return a


def withstands(grasp: Grasp, wrenches: object, hand: MDH | None = None,
               ik: IKSolution | None = None, solver: str | None = None, **limits) -> np.ndarray:
    """Whether each external wrench (m, 3) is withstood, shape (m,) bool.

    Parameters
    ----------
    grasp : Grasp
    wrenches : array_like, shape (m, 3) or (3,)
        External wrenches on the object (N, N, N m) about the object origin.
    hand, ik : optional
        Hand configuration whose joint torque limits apply.
    solver : str, optional
        LP backend; default clarabel.
    **limits
        ``mu``, ``f_min``, ``f_max``, ``tau_max`` (see :func:`graspopt.forces.force_model`).
    """
    W = _wrenches(wrenches)
    model = force_model(grasp, hand, ik, **limits)
    # feasibility through the strongly convex minimum-norm QP where the backend takes QPs:
    # first-order methods (osqp) converge on it, and crawl on the LP
    kind = "qp" if "qp" in backend_info(solver or default_solver("qp")).kinds else "lp"
    fp = build_force_problem(model, W[0], kind)
    prep = prepare(fp.problem, solver=solver)
    out = np.zeros(len(W), dtype=bool)
    for i, w in enumerate(W):
        r = prep.solve(b=fp.rhs(w))
        if r.status is Status.INFEASIBLE or r.status is Status.NOT_SOLVED:
            continue
        if not r.found:
            raise SolverError(f"{r.solver} returned {r.status.value} on wrench {i}; try another "
                              "solver", problem=fp.problem, result=r)
        out[i] = True
    return out


def build_scale_problem(model, direction: object) -> ConicProblem:
    """The LP of :func:`max_wrench_scale` for one direction; variables ``(x, s)``."""
    d = np.asarray(direction, dtype=float)
    base = build_force_problem(model, np.zeros(3), "lp").problem
    A = base.A.toarray()
    n = base.n
    A = np.c_[A, np.zeros(A.shape[0])]
    A[:3, -1] = d  # G x + s d = 0
    G2 = np.r_[np.zeros(n), -1.0]  # -s <= 0
    c = base.cones
    q = np.r_[np.zeros(n), -1.0]
    return ConicProblem.from_blocks(
        q, eq=(A[: c.zero], base.b[: c.zero] * 0),
        ineq=(np.vstack([A[c.zero:], G2]), np.r_[base.b[c.zero:], 0.0]), name="max_scale")


def max_wrench_scale(grasp: Grasp, directions: object, hand: MDH | None = None,
                     ik: IKSolution | None = None, solver: str | None = None,
                     **limits) -> np.ndarray:
    """Largest ``s >= 0`` with ``s * direction`` withstood, per direction, shape (m,);
    ``inf`` where unbounded (the grasp withstands that direction at any magnitude)."""
    D = _wrenches(directions, "directions")
    model = force_model(grasp, hand, ik, **limits)
    out = np.empty(len(D))
    for i, d in enumerate(D):
        # the direction enters the matrix, not the right-hand side: one problem each
        prob = build_scale_problem(model, d)
        r = prepare(prob, solver=solver).solve()
        if r.status is Status.UNBOUNDED:
            out[i] = np.inf
        elif r.found:
            out[i] = max(0.0, float(r.x[-1]))
        elif r.status is Status.INFEASIBLE:
            out[i] = 0.0  # not even the zero wrench: the limits exclude every force
        else:
            raise SolverError(f"{r.solver} returned {r.status.value} on direction {i}",
                              problem=prob, result=r)
    return out
