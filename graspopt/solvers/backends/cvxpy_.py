"""cvxpy as a modelling route, ``"cvxpy"`` or ``"cvxpy:<SOLVER>"``.

The cost and right-hand side are cvxpy ``Parameter`` objects, so re-solves
reuse cvxpy's compiled problem (DPP); each still pays cvxpy's per-solve
overhead (about 1 ms), which is what graspopt's direct backends avoid.
"""

from __future__ import annotations

import time
import warnings

import cvxpy as cp
import numpy as np

from ...errors import SolverError
from ..result import Status
from .base import PreparedProblem

_STATUS = {
    cp.OPTIMAL: Status.OPTIMAL,
    cp.OPTIMAL_INACCURATE: Status.OPTIMAL_INACCURATE,
    cp.INFEASIBLE: Status.INFEASIBLE,
    cp.INFEASIBLE_INACCURATE: Status.INFEASIBLE,
    cp.UNBOUNDED: Status.UNBOUNDED,
    cp.UNBOUNDED_INACCURATE: Status.UNBOUNDED,
    cp.USER_LIMIT: Status.LIMIT_REACHED,
    cp.SOLVER_ERROR: Status.NUMERICAL_ERROR,
}

#: The solver cvxpy is asked for under the plain name ``"cvxpy"``.
DEFAULT_SOLVER = "CLARABEL"

DEFAULTS: dict[str, dict] = {
    "SCS": {"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iters": 200000},
    "ECOS": {"abstol": 1e-10, "reltol": 1e-10, "feastol": 1e-10},
    "OSQP": {"eps_abs": 1e-9, "eps_rel": 1e-9, "polishing": True, "max_iter": 200000},
}


class Prepared(PreparedProblem):
    """A DPP-compliant cvxpy ``Problem`` with ``q`` and ``b`` as parameters."""

    warm = True

    def _setup(self) -> None:
        p = self.problem
        name = self.solver.split(":", 1)[1] if ":" in self.solver else DEFAULT_SOLVER
        self._cvx_solver = name.upper()
        x = cp.Variable(p.n)
        self._q = cp.Parameter(p.n, value=self.q)
        self._b = cp.Parameter(p.m, value=self.b) if p.m else None
        obj = self._q @ x
        if p.P is not None:
            obj = obj + 0.5 * cp.quad_form(x, cp.psd_wrap(p.P))
        cons = []
        c = p.cones
        A = p.A.tocsr()
        if c.zero:
            cons.append(A[: c.zero] @ x == self._b[: c.zero])
        if c.nonneg:
            sl = slice(c.zero, c.zero + c.nonneg)
            cons.append(A[sl] @ x <= self._b[sl])
        a = c.zero + c.nonneg
        for k in c.soc:
            s = self._b[a : a + k] - A[a : a + k] @ x
            cons.append(cp.SOC(s[0], s[1:]) if k > 1 else s[0] >= 0)
            a += k
        self._x = x
        self._cons = cons
        self._prob = cp.Problem(cp.Minimize(obj), cons)
        self._kw = {**DEFAULTS.get(self._cvx_solver, {}), **self.settings}

    def _update(self, q, b) -> None:
        if q is not None:
            self._q.value = self.q
        if b is not None and self._b is not None:
            self._b.value = self.b

    def _duals(self) -> np.ndarray | None:
        p = self.problem
        parts = []
        c = p.cones
        i = 0
        if c.zero:
            parts.append(np.asarray(self._cons[i].dual_value, dtype=float).reshape(-1))
            i += 1
        if c.nonneg:
            parts.append(np.asarray(self._cons[i].dual_value, dtype=float).reshape(-1))
            i += 1
        for k in c.soc:
            dv = self._cons[i].dual_value
            if dv is None:
                return None
            if k > 1:
                parts.append(np.concatenate([np.atleast_1d(np.asarray(d, dtype=float)).reshape(-1)
                                             for d in dv]))
            else:
                parts.append(np.atleast_1d(np.asarray(dv, dtype=float)).reshape(-1))
            i += 1
        return np.concatenate(parts) if parts else None

    def _solve(self):
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                # "solution may be inaccurate": the status (checked by graspopt) says it
                warnings.simplefilter("ignore", UserWarning)
                self._prob.solve(solver=self._cvx_solver, **self._kw)
        except cp.error.SolverError as e:
            dt = time.perf_counter() - t0
            return self._finish(Status.NOT_SOLVED, f"SolverError: {e}", None, solve_time=dt)
        except (TypeError, OverflowError):
            raise  # a bad setting: PreparedProblem names it
        except Exception as e:
            raise SolverError(f"cvxpy with {self._cvx_solver} failed: {e}",
                              problem=self.problem) from e
        dt = time.perf_counter() - t0
        native = str(self._prob.status)
        status = _STATUS.get(native, Status.NUMERICAL_ERROR)
        x = self._x.value if status.has_solution else None
        z = None
        if status.has_solution:
            try:
                z = self._duals()
            except (TypeError, ValueError):
                z = None
        return self._finish(status, native, x, z, solve_time=dt)
