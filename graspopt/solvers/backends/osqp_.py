"""OSQP through its direct API: LP and QP, with vector updates."""

from __future__ import annotations

import time

import numpy as np
import osqp
import scipy.sparse as sp

from ...errors import InvalidProblemError
from ..result import Status
from .base import PreparedProblem

_S = osqp.SolverStatus
_STATUS = {
    _S.OSQP_SOLVED: Status.OPTIMAL,
    _S.OSQP_SOLVED_INACCURATE: Status.OPTIMAL_INACCURATE,
    _S.OSQP_PRIMAL_INFEASIBLE: Status.INFEASIBLE,
    _S.OSQP_PRIMAL_INFEASIBLE_INACCURATE: Status.INFEASIBLE,
    _S.OSQP_DUAL_INFEASIBLE: Status.UNBOUNDED,
    _S.OSQP_DUAL_INFEASIBLE_INACCURATE: Status.UNBOUNDED,
    _S.OSQP_MAX_ITER_REACHED: Status.LIMIT_REACHED,
    _S.OSQP_TIME_LIMIT_REACHED: Status.LIMIT_REACHED,
    _S.OSQP_NON_CVX: Status.NUMERICAL_ERROR,
}

#: High-accuracy defaults: ADMM's own 1e-3 would fail graspopt's 1e-6 checks.
DEFAULTS = {
    "verbose": False,
    "eps_abs": 1e-9,
    "eps_rel": 1e-9,
    "eps_prim_inf": 1e-7,
    "eps_dual_inf": 1e-7,
    "max_iter": 200000,
    "polishing": True,
    "polish_refine_iter": 10,
}


class Prepared(PreparedProblem):
    """An ``osqp.OSQP`` workspace kept alive between solves."""

    warm = True

    def _setup(self) -> None:
        p = self.problem
        if p.cones.soc:
            raise InvalidProblemError("osqp cannot take second-order cones")
        P = sp.triu(p.P, format="csc") if p.P is not None else sp.csc_matrix((p.n, p.n))
        self._lower = np.full(p.m, -np.inf)
        self._lower[: p.cones.zero] = self.b[: p.cones.zero]
        self._pad = p.m == 0  # osqp needs a row: add the vacuous -inf <= 0 <= inf
        A, lo, up = (sp.csc_matrix((1, p.n)), np.full(1, -np.inf), np.full(1, np.inf)) \
            if self._pad else (p.A, self._lower, self.b)
        self._solver = osqp.OSQP()
        settings = {**DEFAULTS, **self.settings}
        try:
            self._solver.setup(P, self.q, A, lo, up, **settings)
        except (TypeError, ValueError) as e:
            raise InvalidProblemError(f"osqp rejected the problem or a setting: {e}; settings "
                                      f"given: {self.settings}") from e
        except Exception as e:  # OSQPException: its code says which datum it refused
            raise InvalidProblemError(f"osqp refused the problem or a setting ("
                                      f"{type(e).__name__}: {e}); settings: {self.settings}") from e

    def _update(self, q, b) -> None:
        kw = {}
        if q is not None:
            kw["q"] = self.q
        if b is not None and not self._pad:
            z = self.problem.cones.zero
            self._lower[:z] = self.b[:z]
            kw["l"] = self._lower
            kw["u"] = self.b
        if kw:
            self._solver.update(**kw)

    def _solve(self):
        t0 = time.perf_counter()
        r = self._solver.solve(raise_error=False)
        dt = time.perf_counter() - t0
        sv = r.info.status_val
        try:
            code = _S(sv)
        except ValueError:
            code = None
        status = _STATUS.get(code, Status.NUMERICAL_ERROR)
        cert = None if self._pad or status is not Status.INFEASIBLE else r.prim_inf_cert
        ray = r.dual_inf_cert if status is Status.UNBOUNDED else None
        return self._finish(status, str(r.info.status), r.x, None if self._pad else r.y,
                            iterations=int(r.info.iter), solve_time=dt, cert=cert, ray=ray)
