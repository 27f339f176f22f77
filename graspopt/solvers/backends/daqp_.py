"""DAQP through its direct API: dense LP and QP (dual active set).

DAQP has no setup to keep, so a re-solve is a fresh solve of dense data;
for the small problems of grasp analysis that is its strength.
"""

from __future__ import annotations

import time

import daqp
import numpy as np

from ..result import Status
from .base import PreparedProblem

_STATUS = {
    1: Status.OPTIMAL,
    2: Status.OPTIMAL,  # soft-optimal: only with soft constraints, which graspopt never sets
    -1: Status.INFEASIBLE,
    -2: Status.NUMERICAL_ERROR,  # cycling
    -3: Status.UNBOUNDED,
    -4: Status.LIMIT_REACHED,
    -5: Status.NUMERICAL_ERROR,  # nonconvex
    -6: Status.NUMERICAL_ERROR,  # overdetermined initial active set
}
_NAMES = {1: "optimal", 2: "soft_optimal", -1: "infeasible", -2: "cycling", -3: "unbounded",
          -4: "iteration_limit", -5: "nonconvex", -6: "overdetermined_initial_active_set"}
_INF = 1e30


class Prepared(PreparedProblem):
    """Dense arrays laid out once for ``daqp.solve``."""

    def _setup(self) -> None:
        p = self.problem
        self._refuse_soc()
        self._H = np.ascontiguousarray(p.P.toarray() if p.P is not None else np.zeros((p.n, p.n)))
        self._A = np.ascontiguousarray(p.dense_A())
        self._sense = np.zeros(p.m, dtype=np.int32)
        self._sense[: p.cones.zero] = 5
        self._lower = np.full(p.m, -_INF)
        self._update(None, self.b)

    def _update(self, q, b) -> None:
        if b is not None:
            z = self.problem.cones.zero
            self._upper = np.ascontiguousarray(self.b)
            self._lower[:z] = self.b[:z]

    def _solve(self):
        t0 = time.perf_counter()
        if self.problem.m:
            x, _, flag, info = daqp.solve(self._H, self.q, self._A, self._upper, self._lower,
                                          self._sense, **self.settings)
        else:
            x, _, flag, info = daqp.solve(self._H, self.q, np.zeros((0, self.problem.n)),
                                          np.zeros(0), np.zeros(0), np.zeros(0, dtype=np.int32),
                                          **self.settings)
        dt = time.perf_counter() - t0
        status = _STATUS.get(int(flag), Status.NUMERICAL_ERROR)
        z = info.get("lam") if self.problem.m else None
        cert = -np.asarray(z) if status is Status.INFEASIBLE and z is not None else None
        return self._finish(status, _NAMES.get(int(flag), str(flag)), x, z,
                            iterations=int(info.get("iterations", -1)), solve_time=dt, cert=cert)
