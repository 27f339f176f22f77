"""PIQP through its direct API: LP and QP (proximal interior point), dense.

The dense solver is kept between solves; a re-solve passes the new ``c``,
``b`` and ``h`` to ``update`` (same KKT structure, no new setup).
"""

from __future__ import annotations

import time

import numpy as np
import piqp

from ...errors import InvalidProblemError
from ..result import Status
from .base import PreparedProblem

_S = piqp.Status
_STATUS = {
    _S.PIQP_SOLVED: Status.OPTIMAL,
    _S.PIQP_PRIMAL_INFEASIBLE: Status.INFEASIBLE,
    _S.PIQP_DUAL_INFEASIBLE: Status.UNBOUNDED,
    _S.PIQP_MAX_ITER_REACHED: Status.LIMIT_REACHED,
    _S.PIQP_NUMERICS: Status.NUMERICAL_ERROR,
    _S.PIQP_UNSOLVED: Status.NUMERICAL_ERROR,
    _S.PIQP_INVALID_SETTINGS: Status.NUMERICAL_ERROR,
}

#: High-accuracy defaults so that graspopt's 1e-6 checks pass.
DEFAULTS = {"verbose": False, "eps_abs": 1e-10, "eps_rel": 1e-10}


class Prepared(PreparedProblem):
    """A ``piqp.DenseSolver`` kept alive; re-solves update its vectors."""

    warm = True

    def _setup(self) -> None:
        p = self.problem
        if p.cones.soc:
            raise InvalidProblemError("piqp cannot take second-order cones")
        z = p.cones.zero
        A = p.dense_A()
        P = p.P.toarray() if p.P is not None else np.zeros((p.n, p.n))
        s = piqp.DenseSolver()
        for k, v in {**DEFAULTS, **self.settings}.items():
            if not hasattr(s.settings, k):
                raise InvalidProblemError(f"piqp has no setting {k!r}")
            setattr(s.settings, k, v)
        self._z = z
        eq = np.asfortranarray(A[:z]) if z else None
        G = np.asfortranarray(A[z:]) if p.m > z else None
        s.setup(np.asfortranarray(P), self.q, eq, self.b[:z] if z else None, G,
                None, self.b[z:] if p.m > z else None)
        self._s = s

    def _update(self, q, b) -> None:
        z, m = self._z, self.problem.m
        kw = {}
        if q is not None:
            kw["c"] = self.q
        if b is not None:
            if z:
                kw["b"] = self.b[:z]
            if m > z:
                kw["h_u"] = self.b[z:]
        if kw:
            self._s.update(**kw)

    def _solve(self):
        t0 = time.perf_counter()
        st = self._s.solve()
        dt = time.perf_counter() - t0
        r = self._s.result
        status = _STATUS.get(st, Status.NUMERICAL_ERROR)
        m, z = self.problem.m, self._z
        duals = None
        if m:
            duals = np.concatenate([np.asarray(r.y, dtype=float)[:z],
                                    np.asarray(r.z_u, dtype=float) - np.asarray(r.z_l, dtype=float)
                                    if m > z else np.zeros(0)])
        return self._finish(status, st.name, np.asarray(r.x), duals,
                            iterations=int(r.info.iter), solve_time=dt)
