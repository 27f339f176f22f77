"""ECOS through its direct API, as a graspopt backend class, for benchmarks/small_solvers.py.

Measured, not registered: ECOS (LP and SOCP, no quadratic cost, no warm
re-solves) is slower than clarabel on every kind of graspopt's problems
(benchmarks/results/small_solvers.md), so it is not one of graspopt's backends
(``cvxpy:ECOS`` remains). The class follows
:class:`graspopt.solvers.backends.base.PreparedProblem`, residual check and
certificates included, so its numbers compare with the registered backends'.
"""

from __future__ import annotations

import time

import ecos
import numpy as np
import scipy.sparse as sp

from graspopt.errors import InvalidProblemError
from graspopt.solvers.backends.base import PreparedProblem
from graspopt.solvers.result import Status

_STATUS = {
    0: Status.OPTIMAL,
    10: Status.OPTIMAL_INACCURATE,
    1: Status.INFEASIBLE,
    11: Status.INFEASIBLE,
    2: Status.UNBOUNDED,
    12: Status.UNBOUNDED,
    -1: Status.LIMIT_REACHED,
    -2: Status.NUMERICAL_ERROR,
    -3: Status.NUMERICAL_ERROR,
    -4: Status.NUMERICAL_ERROR,
    -7: Status.NUMERICAL_ERROR,
}

#: High-accuracy defaults so that graspopt's 1e-6 checks pass.
DEFAULTS = {"verbose": False, "abstol": 1e-9, "reltol": 1e-9, "feastol": 1e-9}


class Prepared(PreparedProblem):
    """ECOS's arrays laid out once; each solve calls ``ecos.solve``."""

    def _setup(self) -> None:
        p = self.problem
        if p.P is not None:
            raise InvalidProblemError("ecos takes no quadratic cost; use clarabel or qoco")
        c = p.cones
        z = c.zero
        A = sp.csc_matrix(p.A)
        self._z = z
        self._pad = p.m == z
        self._G = sp.csc_matrix((1, p.n)) if self._pad else sp.csc_matrix(A[z:])
        self._Aeq = sp.csc_matrix(A[:z]) if z else None
        self._dims = {"l": 1 if self._pad else c.nonneg, "q": list(c.soc)}
        self._kw = {**DEFAULTS, **self.settings}

    def _update(self, q, b) -> None:
        pass

    def _solve(self):
        z = self._z
        h = np.ones(1) if self._pad else self.b[z:]
        t0 = time.perf_counter()
        if z:
            r = ecos.solve(self.q, self._G, h, self._dims, self._Aeq, self.b[:z], **self._kw)
        else:
            r = ecos.solve(self.q, self._G, h, self._dims, **self._kw)
        dt = time.perf_counter() - t0
        flag = int(r["info"]["exitFlag"])
        status = _STATUS.get(flag, Status.NUMERICAL_ERROR)
        y = np.asarray(r["y"], dtype=float)[:z]
        zz = np.zeros(0) if self._pad else np.asarray(r["z"], dtype=float)
        duals = np.concatenate([y, zz]) if self.problem.m else None
        x = np.asarray(r["x"], dtype=float)
        return self._finish(status, r["info"]["infostring"], x, duals,
                            iterations=int(r["info"]["iter"]), solve_time=dt,
                            cert=duals if status is Status.INFEASIBLE else None,
                            ray=x if status is Status.UNBOUNDED else None)
