"""QOCO through its direct API: LP, QP and SOCP (primal-dual interior point).

QOCO's form, ``Ax = b, Gx <=_K h`` with a non-negative part and second-order
cones, is graspopt's; the solver is set up once and re-solves pass new
vectors to ``update_vector_data``. QOCO has no infeasibility detection: a
problem without a solution ends at its iteration limit and graspopt's
certificates (:mod:`..fallback`) decide whether it is infeasible or
unbounded.
"""

from __future__ import annotations

import time

import numpy as np
import qoco
import scipy.sparse as sp

from ...errors import InvalidProblemError
from ..result import Status
from .base import PreparedProblem

_STATUS = {
    "QOCO_SOLVED": Status.OPTIMAL,
    "QOCO_SOLVED_INACCURATE": Status.OPTIMAL_INACCURATE,
    # no certificate of its own: graspopt checks whether it is infeasible or unbounded
    "QOCO_MAX_ITER": Status.LIMIT_REACHED,
    "QOCO_NUMERICAL_ERROR": Status.NOT_SOLVED,
    "QOCO_UNSOLVED": Status.NOT_SOLVED,
}

#: High-accuracy defaults so that graspopt's 1e-6 checks pass; a short iteration
#: limit, since an infeasible problem runs to it.
DEFAULTS = {"verbose": False, "abstol": 1e-9, "reltol": 1e-9, "max_iters": 100}


class Prepared(PreparedProblem):
    """A ``qoco.QOCO`` solver kept alive; re-solves update its vectors."""

    warm = True
    detects = False

    def _setup(self) -> None:
        p = self.problem
        c = p.cones
        z = c.zero
        A = sp.csc_matrix(p.A)
        self._pad = p.m == z  # QOCO wants a cone row: add the trivial 0 <= 1
        G = sp.csc_matrix((1, p.n)) if self._pad else A[z:]
        h = np.ones(1) if self._pad else self.b[z:]
        self._s = qoco.QOCO()
        known = self._s.ext.QOCOSettings()
        for k in self.settings:  # QOCO itself ignores names it does not know
            if not hasattr(known, k):
                raise InvalidProblemError(f"qoco has no setting {k!r}")
        settings = {**DEFAULTS, **self.settings}
        self._s.setup(p.n, G.shape[0], z, p.P, self.q, A[:z] if z else None,
                      self.b[:z] if z else None, G, h,
                      1 if self._pad else c.nonneg, len(c.soc), list(c.soc) or None,
                      **settings)

    def _update(self, q, b) -> None:
        kw = self._vector_kwargs(q, b, "c", "b", "h")
        if kw:
            self._s.update_vector_data(**kw)

    def _solve(self):
        t0 = time.perf_counter()
        r = self._s.solve()
        dt = time.perf_counter() - t0
        status = _STATUS.get(r.status, Status.NUMERICAL_ERROR)
        return self._finish(status, r.status, np.asarray(r.x), self._stack_duals(r.y, r.z),
                            iterations=int(r.iters), solve_time=dt)
