"""Any QP backend that qpsolvers has installed, as ``"qpsolvers:<name>"``.

qpsolvers rebuilds the backend's problem on every call, so re-solves are
cold. Its solutions only say "found" or not: a problem without a solution is
reported as ``Status.NOT_SOLVED`` (qpsolvers does not say whether it was
infeasible or unbounded).
"""

from __future__ import annotations

import time
import warnings

import qpsolvers
import scipy.sparse as sp

from ..result import Status
from .base import PreparedProblem

#: Accuracy settings per qpsolvers backend, so that graspopt's 1e-6 checks pass.
DEFAULTS: dict[str, dict] = {
    "osqp": {"eps_abs": 1e-9, "eps_rel": 1e-9, "polishing": True, "max_iter": 200000},
    "scs": {"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iters": 200000},
    "clarabel": {},
    "highs": {},
    "daqp": {},
    "ecos": {"abstol": 1e-10, "reltol": 1e-10, "feastol": 1e-10},
    "proxqp": {"eps_abs": 1e-10, "eps_rel": 0.0},
    "piqp": {"eps_abs": 1e-10, "eps_rel": 1e-10},
}

#: qpsolvers backends that want dense matrices.
DENSE = {"daqp", "quadprog", "qpoases", "qpswift", "hpipm", "cvxopt", "kvxopt"}


class Prepared(PreparedProblem):
    """The problem in qpsolvers' ``Problem`` form, re-filled on each solve."""

    def _setup(self) -> None:
        p = self.problem
        self._refuse_soc()
        self._name = self.solver.split(":", 1)[1]
        if self._name == "highs":  # silence HiGHS's once-per-process banner
            from .highs_ import new_highs

            new_highs()
        dense = self._name in DENSE
        P = p.P if p.P is not None else sp.csc_matrix((p.n, p.n))
        A = p.A
        if dense:
            P = P.toarray()
            A = p.dense_A()
        z = p.cones.zero
        self._P = P
        self._Aeq = A[:z] if z else None
        self._G = A[z:] if p.m > z else None
        self._kw = {**DEFAULTS.get(self._name, {}), **self.settings}

    def _update(self, q, b) -> None:
        pass

    def _solve(self):
        p = self.problem
        z = p.cones.zero
        prob = qpsolvers.Problem(self._P, self.q, self._G, self.b[z:] if p.m > z else None,
                                 self._Aeq, self.b[:z] if z else None)
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                # backends warn about their own non-optimal statuses: the status says it
                warnings.simplefilter("ignore")
                sol = qpsolvers.solve_problem(prob, solver=self._name, **self._kw)
        except (TypeError, OverflowError, AttributeError):
            raise  # a bad setting: PreparedProblem names it
        except Exception as e:  # qpsolvers' backends raise their own types: certify or not
            dt = time.perf_counter() - t0
            return self._finish(Status.NOT_SOLVED, f"error: {type(e).__name__}: {e}", None,
                                solve_time=dt)
        dt = time.perf_counter() - t0
        if sol.found and sol.x is not None:
            duals = None
            if (z == 0 or sol.y is not None) and (p.m == z or sol.z is not None):
                duals = self._stack_duals(sol.y, sol.z)
            return self._finish(Status.OPTIMAL, "found", sol.x, duals, solve_time=dt)
        return self._finish(Status.NOT_SOLVED, "not found", None, solve_time=dt)
