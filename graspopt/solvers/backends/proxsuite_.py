"""ProxSuite's ProxQP through its direct API: LP and QP (augmented Lagrangian), dense.

The dense ``QP`` object is kept between solves; a re-solve calls ``update``
with the new vectors and warm-starts from the previous solution.
"""

from __future__ import annotations

import time

import numpy as np
from proxsuite import proxqp

from ...errors import InvalidProblemError
from ..result import Status
from .base import PreparedProblem

_O = proxqp.QPSolverOutput
_STATUS = {
    _O.PROXQP_SOLVED: Status.OPTIMAL,
    _O.PROXQP_PRIMAL_INFEASIBLE: Status.INFEASIBLE,
    _O.PROXQP_DUAL_INFEASIBLE: Status.UNBOUNDED,
    _O.PROXQP_MAX_ITER_REACHED: Status.LIMIT_REACHED,
    _O.PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE: Status.NUMERICAL_ERROR,
    _O.PROXQP_NOT_RUN: Status.NUMERICAL_ERROR,
}

#: High-accuracy defaults so that graspopt's 1e-6 checks pass; without the duality-gap
#: test, ProxQP's warm re-solves stop with solutions about 1e-6 off.
DEFAULTS = {"verbose": False, "eps_abs": 1e-10, "eps_rel": 0.0, "max_iter": 10000,
            "check_duality_gap": True, "eps_duality_gap_abs": 1e-10, "eps_duality_gap_rel": 0.0}


class Prepared(PreparedProblem):
    """A ``proxqp.dense.QP`` kept alive; re-solves update it and start warm."""

    warm = True
    detects = False

    def _setup(self) -> None:
        p = self.problem
        if p.cones.soc:
            raise InvalidProblemError("proxsuite cannot take second-order cones")
        z = p.cones.zero
        n_in = p.m - z
        A = p.dense_A()
        P = p.P.toarray() if p.P is not None else np.zeros((p.n, p.n))
        qp = proxqp.dense.QP(p.n, z, n_in)
        for k, v in {**DEFAULTS, **self.settings}.items():
            if not hasattr(qp.settings, k):
                raise InvalidProblemError(f"proxsuite has no setting {k!r}")
            setattr(qp.settings, k, v)
        self._z = z
        self._low = np.full(n_in, -1e30)
        qp.init(P, self.q, A[:z] if z else None, self.b[:z] if z else None,
                A[z:] if n_in else None, self._low if n_in else None,
                self.b[z:] if n_in else None)
        self._qp = qp
        self._warm = False

    def _update(self, q, b) -> None:
        z, m = self._z, self.problem.m
        kw = {}
        if q is not None:
            kw["g"] = self.q
        if b is not None:
            if z:
                kw["b"] = self.b[:z]
            if m > z:
                kw["u"] = self.b[z:]
        if kw:
            self._qp.update(**kw)

    def _solve(self):
        t0 = time.perf_counter()
        self._qp.solve()
        dt = time.perf_counter() - t0
        if not self._warm:  # warm starts need a previous result (before one, proxsuite crashes)
            self._qp.settings.initial_guess = proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            self._warm = True
        r = self._qp.results
        status = _STATUS.get(r.info.status, Status.NUMERICAL_ERROR)
        m, z = self.problem.m, self._z
        duals = None
        if m:
            duals = np.concatenate([np.asarray(r.y, dtype=float)[:z],
                                    np.asarray(r.z, dtype=float) if m > z else np.zeros(0)])
        return self._finish(status, r.info.status.name, np.asarray(r.x), duals,
                            iterations=int(r.info.iter), solve_time=dt)
