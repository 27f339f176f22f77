"""HiGHS through highspy: LPs, with warm-started re-solves (dual simplex)."""

from __future__ import annotations

import os
import sys
import time

import highspy
import numpy as np
import scipy.sparse as sp

from ...errors import InvalidProblemError
from ..result import Status
from .base import PreparedProblem

_M = highspy.HighsModelStatus
_STATUS = {
    _M.kOptimal: Status.OPTIMAL,
    _M.kInfeasible: Status.INFEASIBLE,
    _M.kUnbounded: Status.UNBOUNDED,
    _M.kIterationLimit: Status.LIMIT_REACHED,
    _M.kTimeLimit: Status.LIMIT_REACHED,
    _M.kSolutionLimit: Status.LIMIT_REACHED,
}

DEFAULTS = {"output_flag": False, "presolve": "off"}

_banner_shown = False


def new_highs() -> highspy.Highs:
    """A ``Highs`` instance; the first one's copyright banner (printed by the C++
    library on standard output, once per process) is silenced."""
    global _banner_shown
    if _banner_shown:
        return highspy.Highs()
    _banner_shown = True
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            return highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)


class Prepared(PreparedProblem):
    """A ``highspy.Highs`` model kept alive; re-solves start from the last basis."""

    warm = True

    def _setup(self) -> None:
        p = self.problem
        if p.kind != "lp":
            raise InvalidProblemError(f"the highs backend solves LPs only, not {p.kind}")
        h = new_highs()
        for k, v in {**DEFAULTS, **self.settings}.items():
            st = h.setOptionValue(k, v)
            if st != highspy.HighsStatus.kOk:
                raise InvalidProblemError(f"HiGHS rejected the option {k}={v!r}")
        inf = highspy.kHighsInf
        n, m = p.n, p.m
        h.addVars(n, np.full(n, -inf), np.full(n, inf))
        self._cols = np.arange(n, dtype=np.int32)
        h.changeColsCost(n, self._cols, self.q)
        self._rows = np.arange(m, dtype=np.int32)
        self._lower = np.full(m, -inf)
        self._lower[: p.cones.zero] = self.b[: p.cones.zero]
        if m:
            R = sp.csr_matrix(p.A)
            h.addRows(m, self._lower, self.b, R.nnz, R.indptr.astype(np.int32),
                      R.indices.astype(np.int32), R.data)
        self._h = h

    def _update(self, q, b) -> None:
        if q is not None:
            self._h.changeColsCost(self.problem.n, self._cols, self.q)
        if b is not None and self.problem.m:
            z = self.problem.cones.zero
            self._lower[:z] = self.b[:z]
            self._h.changeRowsBounds(self.problem.m, self._rows, self._lower, self.b)

    def _solve(self):
        h = self._h
        t0 = time.perf_counter()
        h.run()
        ms = h.getModelStatus()
        if ms == _M.kUnboundedOrInfeasible:
            # Without presolve HiGHS usually decides; if not, ask for a ray.
            has_ray = h.getDualRayExist()[1] if hasattr(h, "getDualRayExist") else False
            ms = _M.kInfeasible if has_ray else ms
        dt = time.perf_counter() - t0
        status = _STATUS.get(ms, Status.NUMERICAL_ERROR)
        x = z = cert = ray = None
        if status.has_solution:
            sol = h.getSolution()
            x = np.asarray(sol.col_value)
            z = -np.asarray(sol.row_dual) if self.problem.m else None
        elif status is Status.INFEASIBLE and self.problem.m:
            got = h.getDualRay()
            cert = -np.asarray(got[2]) if got[1] else None
        elif status is Status.UNBOUNDED:
            got = h.getPrimalRay()
            ray = np.asarray(got[2]) if got[1] else None
        info = h.getInfo()
        return self._finish(status, h.modelStatusToString(ms), x, z,
                            iterations=int(info.simplex_iteration_count), solve_time=dt,
                            cert=cert, ray=ray)
