"""clarabel through its direct API: LP, QP and SOCP, with data updates."""

from __future__ import annotations

import functools
import time

import clarabel
import numpy as np
import scipy.sparse as sp

from ..result import Status
from .base import PreparedProblem, apply_settings

_STATUS = {
    "Solved": Status.OPTIMAL,
    "AlmostSolved": Status.OPTIMAL_INACCURATE,
    "PrimalInfeasible": Status.INFEASIBLE,
    "AlmostPrimalInfeasible": Status.INFEASIBLE,
    "DualInfeasible": Status.UNBOUNDED,
    "AlmostDualInfeasible": Status.UNBOUNDED,
    "MaxIterations": Status.LIMIT_REACHED,
    "MaxTime": Status.LIMIT_REACHED,
    "NumericalError": Status.NUMERICAL_ERROR,
    "InsufficientProgress": Status.NUMERICAL_ERROR,
}

DEFAULTS = {"verbose": False, "presolve_enable": False, "input_sparse_dropzeros": False}


def _upper(P: sp.csc_matrix) -> sp.csc_matrix:
    """The upper triangle of ``P`` (CSC): ``scipy.sparse.triu(P, format="csc")``'s matrix
    (the same pattern, order and values), cut from ``P``'s arrays directly when ``P`` is in
    canonical form (sorted indices, no duplicates), which a problem's ``P`` is."""
    if not P.has_canonical_format:
        return sp.triu(P, format="csc")
    cols = np.repeat(np.arange(P.shape[1]), np.diff(P.indptr))
    keep = P.indices <= cols
    indptr = np.zeros(P.shape[1] + 1, dtype=P.indptr.dtype)
    np.cumsum(np.bincount(cols[keep], minlength=P.shape[1]), out=indptr[1:])
    return sp.csc_matrix((P.data[keep], P.indices[keep], indptr), shape=P.shape)


@functools.lru_cache(maxsize=64)
def _no_P(n: int) -> sp.csc_matrix:
    """The all-zero ``P`` (n, n) of an LP or SOCP, built once per size (clarabel copies
    what it is given, so one matrix serves every solver)."""
    return sp.csc_matrix((n, n))


class Prepared(PreparedProblem):
    """A clarabel ``DefaultSolver`` kept alive between solves."""

    warm = True

    def _setup(self) -> None:
        p = self.problem
        P = _upper(p.P) if p.P is not None else _no_P(p.n)
        cones = []
        c = p.cones
        if c.zero:
            cones.append(clarabel.ZeroConeT(c.zero))
        if c.nonneg:
            cones.append(clarabel.NonnegativeConeT(c.nonneg))
        cones += [clarabel.SecondOrderConeT(k) for k in c.soc]
        st = clarabel.DefaultSettings()
        apply_settings(st, DEFAULTS, self.settings, "clarabel")
        if p.m == 0:  # clarabel needs at least one row: add the trivial 0 <= 1
            self._pad = True
            A = sp.csc_matrix((1, p.n))
            cones = [clarabel.NonnegativeConeT(1)]
            b = np.ones(1)
        else:
            self._pad = False
            A, b = p.A, self.b
        self._solver = clarabel.DefaultSolver(P, self.q, A, b, cones, st)

    def _update(self, q, b) -> None:
        if self._pad:
            self._solver.update(q=self.q)
        elif q is not None and b is not None:
            self._solver.update(q=self.q, b=self.b)
        elif q is not None:
            self._solver.update(q=self.q)
        else:
            self._solver.update(b=self.b)

    def _solve(self):
        t0 = time.perf_counter()
        sol = self._solver.solve()
        dt = time.perf_counter() - t0
        native = str(sol.status)
        status = _STATUS.get(native, Status.NUMERICAL_ERROR)
        z = None if self._pad else np.asarray(sol.z)
        x = np.asarray(sol.x)
        # clarabel's certificates: z is the Farkas ray, x the improving ray
        return self._finish(status, native, x, z, iterations=int(sol.iterations), solve_time=dt,
                            cert=z if status is Status.INFEASIBLE else None,
                            ray=x if status is Status.UNBOUNDED else None)
