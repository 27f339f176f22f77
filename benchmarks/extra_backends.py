"""Backends measured by benchmarks/small_solvers.py but not registered in graspopt.

ECOS, PIQP and ProxSuite were measured on graspopt's own problems against
clarabel and daqp (benchmarks/results/small_solvers.md) and none won on any
kind or gave warm re-solves the registered backends lack:

- ECOS (LP and SOCP, no quadratic cost, no workspace): at best clarabel's
  time (0.99x-1.23x in the committed run), no warm re-solves;
- PIQP (dense LP/QP): faster than clarabel cold (0.54x-0.81x) but slower than
  daqp on every kind, warm re-solves no faster than clarabel's (0.93x-1.06x),
  and on a closure LP with repeated rows (the pipeline on square_with_hole)
  its "infeasible" comes with no certificate;
- ProxSuite (dense QP): on graspopt's feasible LPs and on warm force QPs
  (55 of 200) it claims infeasibility or stops, which graspopt's certificate
  check refuses (NOT_SOLVED); on LPs it is also slower than clarabel.

They stay usable through qpsolvers (``qpsolvers:piqp``, ``qpsolvers:proxqp``,
``qpsolvers:ecos``) and cvxpy (``cvxpy:ECOS``). The classes follow
:class:`graspopt.solvers.backends.base.PreparedProblem` (row scaling, residual
check and certificates included), so their numbers compare with the
registered backends'.
"""

from __future__ import annotations

import time

import ecos
import numpy as np
import piqp
import scipy.sparse as sp
from proxsuite import proxqp

from graspopt.errors import InvalidProblemError
from graspopt.solvers.backends.base import PreparedProblem, apply_settings
from graspopt.solvers.result import Status

_ECOS_STATUS = {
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
ECOS_DEFAULTS = {"verbose": False, "abstol": 1e-9, "reltol": 1e-9, "feastol": 1e-9}


class Ecos(PreparedProblem):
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
        self._kw = {**ECOS_DEFAULTS, **self.settings}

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
        status = _ECOS_STATUS.get(flag, Status.NUMERICAL_ERROR)
        duals = self._stack_duals(r["y"], r["z"])
        x = np.asarray(r["x"], dtype=float)
        return self._finish(status, r["info"]["infostring"], x, duals,
                            iterations=int(r["info"]["iter"]), solve_time=dt,
                            cert=duals if status is Status.INFEASIBLE else None,
                            ray=x if status is Status.UNBOUNDED else None)


_S = piqp.Status
_PIQP_STATUS = {
    _S.PIQP_SOLVED: Status.OPTIMAL,
    _S.PIQP_PRIMAL_INFEASIBLE: Status.INFEASIBLE,
    _S.PIQP_DUAL_INFEASIBLE: Status.UNBOUNDED,
    _S.PIQP_MAX_ITER_REACHED: Status.LIMIT_REACHED,
    _S.PIQP_NUMERICS: Status.NUMERICAL_ERROR,
    _S.PIQP_UNSOLVED: Status.NUMERICAL_ERROR,
    _S.PIQP_INVALID_SETTINGS: Status.NUMERICAL_ERROR,
}

#: High-accuracy defaults so that graspopt's 1e-6 checks pass.
PIQP_DEFAULTS = {"verbose": False, "eps_abs": 1e-10, "eps_rel": 1e-10}


class Piqp(PreparedProblem):
    """A ``piqp.DenseSolver`` kept alive; re-solves update its vectors."""

    warm = True

    def _setup(self) -> None:
        p = self.problem
        self._refuse_soc()
        z = p.cones.zero
        A = p.dense_A()
        P = p.P.toarray() if p.P is not None else np.zeros((p.n, p.n))
        s = piqp.DenseSolver()
        apply_settings(s.settings, PIQP_DEFAULTS, self.settings, "piqp")
        eq = np.asfortranarray(A[:z]) if z else None
        G = np.asfortranarray(A[z:]) if p.m > z else None
        s.setup(np.asfortranarray(P), self.q, eq, self.b[:z] if z else None, G,
                None, self.b[z:] if p.m > z else None)
        self._s = s

    def _update(self, q, b) -> None:
        kw = self._vector_kwargs(q, b, "c", "b", "h_u")
        if kw:
            self._s.update(**kw)

    def _solve(self):
        t0 = time.perf_counter()
        st = self._s.solve()
        dt = time.perf_counter() - t0
        r = self._s.result
        status = _PIQP_STATUS.get(st, Status.NUMERICAL_ERROR)
        duals = self._stack_duals(r.y, np.asarray(r.z_u, dtype=float) - r.z_l)
        return self._finish(status, st.name, np.asarray(r.x), duals,
                            iterations=int(r.info.iter), solve_time=dt)


_O = proxqp.QPSolverOutput
_PROX_STATUS = {
    _O.PROXQP_SOLVED: Status.OPTIMAL,
    _O.PROXQP_PRIMAL_INFEASIBLE: Status.INFEASIBLE,
    _O.PROXQP_DUAL_INFEASIBLE: Status.UNBOUNDED,
    _O.PROXQP_MAX_ITER_REACHED: Status.LIMIT_REACHED,
    _O.PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE: Status.NUMERICAL_ERROR,
    _O.PROXQP_NOT_RUN: Status.NUMERICAL_ERROR,
}

#: High-accuracy defaults so that graspopt's 1e-6 checks pass; without the duality-gap
#: test, ProxQP's warm re-solves stop with solutions about 1e-6 off.
PROX_DEFAULTS = {"verbose": False, "eps_abs": 1e-10, "eps_rel": 0.0, "max_iter": 10000,
            "check_duality_gap": True, "eps_duality_gap_abs": 1e-10, "eps_duality_gap_rel": 0.0}


class Proxsuite(PreparedProblem):
    """A ``proxqp.dense.QP`` kept alive; re-solves update it and start warm."""

    warm = True
    detects = False

    def _setup(self) -> None:
        p = self.problem
        self._refuse_soc()
        z = p.cones.zero
        n_in = p.m - z
        A = p.dense_A()
        P = p.P.toarray() if p.P is not None else np.zeros((p.n, p.n))
        qp = proxqp.dense.QP(p.n, z, n_in)
        apply_settings(qp.settings, PROX_DEFAULTS, self.settings, "proxsuite")
        self._low = np.full(n_in, -1e30)
        qp.init(P, self.q, A[:z] if z else None, self.b[:z] if z else None,
                A[z:] if n_in else None, self._low if n_in else None,
                self.b[z:] if n_in else None)
        self._qp = qp
        self._warm = False

    def _update(self, q, b) -> None:
        kw = self._vector_kwargs(q, b, "g", "b", "u")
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
        status = _PROX_STATUS.get(r.info.status, Status.NUMERICAL_ERROR)
        return self._finish(status, r.info.status.name, np.asarray(r.x),
                            self._stack_duals(r.y, r.z),
                            iterations=int(r.info.iter), solve_time=dt)


#: name -> backend class
CLASSES = {"ecos": Ecos, "piqp": Piqp, "proxsuite": Proxsuite}
