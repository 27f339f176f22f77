"""OSQP through its direct API: LP and QP, with vector updates.

ADMM converges slowly on graspopt's degenerate and nearly degenerate LPs: a
force LP whose optimal vertex has one more active row than it needs (one of
them with a zero multiplier), a Chebyshev (MIC) LP whose fourth edge almost
touches the circle (near-circles, near-rectangles). A single solve at
``eps = 1e-9`` ran out of its 200,000 iterations on 66 YCB force LPs and 94
YCB MIC LPs, where a polish (osqp's active-set solve, run only once ADMM
meets ``eps``) would give the exact vertex. graspopt's default therefore
solves in stages, ``eps = 1e-3, 1e-4, ..., 1e-9``, in one workspace, each
stage warm-started from the last and all sharing one ``max_iter`` budget,
and returns the first answer that osqp polished and graspopt's residual
check passed (``OPTIMAL``), or the last stage's if it passes unpolished.

On a few force LPs osqp's adaptive rho stalls instead (the primal residual
stays near 1): when the staged pass ends without an answer, a second staged
pass runs with a fixed rho (osqp's ``adaptive_rho=False``, a workspace of its
own, its own ``max_iter``; re-solves update both workspaces and try first the
pass that gave the last answer). Fixed rho is not the default: on the MIC LPs it needs
tens of thousands of iterations. Without an accepted answer the stage with
the smallest residuals is returned ``OPTIMAL_INACCURATE``: a loose stage's
bare ADMM iterate is only as accurate as its ``eps``, whatever its residuals.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import osqp
import scipy.sparse as sp

from ..._normalise import as_count
from ...errors import InvalidProblemError
from ..result import SolverResult, Status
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

#: The staged solve's tolerances (``eps_abs = eps_rel``), loosest first, ending at
#: ``DEFAULTS["eps_abs"]``. Given ``eps_abs``/``eps_rel`` or ``polishing=False``,
#: osqp solves once with the settings given.
STAGES = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)


class Prepared(PreparedProblem):
    """An ``osqp.OSQP`` workspace kept alive between solves."""

    warm = True

    def _setup(self) -> None:
        p = self.problem
        self._refuse_soc()
        self._P = sp.triu(p.P, format="csc") if p.P is not None else sp.csc_matrix((p.n, p.n))
        self._lower = np.full(p.m, -np.inf)
        self._lower[: p.cones.zero] = self.b[: p.cones.zero]
        self._pad = p.m == 0  # osqp needs a row: add the vacuous -inf <= 0 <= inf
        settings = {**DEFAULTS, **self.settings}
        # graspopt shares max_iter out among its stages itself: a whole number >= 1
        settings["max_iter"] = as_count("max_iter (an osqp setting)", settings["max_iter"],
                                        low=1, error=InvalidProblemError)
        self._staged = bool(settings["polishing"]) and not (
            {"eps_abs", "eps_rel"} & self.settings.keys())
        # the fixed-rho pass only where graspopt chose adaptive rho (osqp's default)
        self._retry = self._staged and "adaptive_rho" not in self.settings
        self._max_iter = settings["max_iter"]
        self._solver = self._workspace(settings)
        # the passes in the order tried: (workspace or None until first needed, settings,
        # tag); the pass that last gave the answer goes first on the next solve
        self._passes = [[self._solver, settings, ""]]
        if self._retry:
            self._passes.append([None, {**settings, "adaptive_rho": False}, ", fixed rho"])

    def _workspace(self, settings: dict) -> osqp.OSQP:
        """A new ``osqp.OSQP`` set up with the current data and ``settings``."""
        p = self.problem
        A, lo, up = (sp.csc_matrix((1, p.n)), np.full(1, -np.inf), np.full(1, np.inf)) \
            if self._pad else (p.A, self._lower, self.b)
        solver = osqp.OSQP()
        try:
            solver.setup(self._P, self.q, A, lo, up, **settings)
        except (TypeError, ValueError) as e:
            raise InvalidProblemError(f"osqp rejected the problem or a setting: {e}; settings "
                                      f"given: {self.settings}") from e
        except Exception as e:  # OSQPException: its code says which datum it refused
            raise InvalidProblemError(f"osqp refused the problem or a setting ("
                                      f"{type(e).__name__}: {e}); settings: {self.settings}") from e
        return solver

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
            for ws, _, _ in self._passes:
                if ws is not None:
                    ws.update(**kw)

    def _solve(self):
        if not self._staged:
            return self._result(self._run(self._solver), 0, 0.0, "")
        # adaptive rho can stall ADMM (on some force LPs its primal residual stays near 1
        # for 200,000 iterations): then a pass with osqp's fixed rho, in a workspace of
        # its own (adaptive_rho is a setup-time setting); re-solves keep both warm
        iters, dt, last, best = 0, 0.0, None, None
        for k, entry in enumerate(self._passes):
            if entry[0] is None:
                entry[0] = self._workspace(entry[1])
            done, last, cand = self._stages(entry[0], iters, dt, entry[2])
            if done is not None:
                if k:  # the pass that worked is tried first next time
                    self._passes.insert(0, self._passes.pop(k))
                return done
            iters, dt = last.iterations, last.solve_time
            if cand is not None and (best is None or cand[1] < best[1]):
                best = cand
        return last if best is None else _relabel(best[0], last)

    def _stages(self, solver, iters: int, dt: float, tag: str):
        """One staged pass on ``solver``: ``(answer, last, best)`` with ``answer`` the
        result to return (accepted, or a checked verdict) or ``None``, ``last`` the last
        stage's result and ``best`` ``(result, largest residual)`` of the stage with a
        solution and the smallest residuals (or ``None``)."""
        best, start, res = None, iters, None
        for k, eps in enumerate(STAGES):
            left = self._max_iter - (iters - start)
            if left <= 0:
                break
            solver.update_settings(eps_abs=eps, eps_rel=eps, max_iter=left)
            r, t = self._run(solver)
            polished = r.info.status_polish == 1
            note = f" (stage eps {eps:g}, {k + 1} of {len(STAGES)}" \
                   f"{', polished' if polished else ''}{tag})"
            res = self._result((r, t), iters, dt, note)
            iters, dt = res.iterations, res.solve_time
            if res.status is Status.OPTIMAL and (polished or k == len(STAGES) - 1):
                # a loose stage counts only through its polish (an exact active-set
                # solve): its bare ADMM iterate is no more accurate than its eps
                return res, res, best
            if not res.status.has_solution:
                # a checked infeasible/unbounded verdict stands; a stop (limit,
                # failure) ends the pass
                done = res if res.status in (Status.INFEASIBLE, Status.UNBOUNDED) else None
                return done, res, best
            err = max(res.residuals.primal, _num(res.residuals.dual), _num(res.residuals.gap))
            if best is None or err < best[1]:
                best = (res, err)
        return None, res, best

    def _run(self, solver):
        t0 = time.perf_counter()
        r = solver.solve(raise_error=False)
        return r, time.perf_counter() - t0

    def _result(self, run, iters0: int, dt0: float, note: str):
        r, dt = run
        sv = r.info.status_val
        try:
            code = _S(sv)
        except ValueError:
            code = None
        status = _STATUS.get(code, Status.NUMERICAL_ERROR)
        cert = None if self._pad or status is not Status.INFEASIBLE else r.prim_inf_cert
        ray = r.dual_inf_cert if status is Status.UNBOUNDED else None
        return self._finish(status, str(r.info.status) + note, r.x,
                            None if self._pad else r.y, iterations=iters0 + int(r.info.iter),
                            solve_time=dt0 + dt, cert=cert, ray=ray)


def _num(v: float) -> float:
    """A residual for ranking stages: NaN (no duals) ranks as 0."""
    return 0.0 if v != v else v


def _relabel(best: SolverResult, last: SolverResult) -> SolverResult:
    """The answer of the stage with the smallest largest residual, ``OPTIMAL_INACCURATE``,
    with the whole solve's iterations and time and the last stage's verdict in
    ``native_status``. Such an answer is an unpolished iterate of a loose stage (any
    other that passed the check was returned): even when its residuals meet ``tol``
    it is only as accurate as that stage's ``eps``, so it is not called ``OPTIMAL``."""
    native = best.native_status if last is best else \
        f"{best.native_status}; last stage: {last.native_status}"
    native += ("; unpolished, only as accurate as its eps" if best.status is Status.OPTIMAL
               else "; no stage passed graspopt's residual check")
    return replace(best, status=Status.OPTIMAL_INACCURATE, iterations=last.iterations,
                   solve_time=last.solve_time, native_status=native)
