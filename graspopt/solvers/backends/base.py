"""The interface every backend implements: prepare once, solve many times.

:class:`PreparedProblem` also does what no backend is trusted with:

- it equilibrates rows (:func:`..certify.row_scale`, exact powers of two)
  before the backend sees the problem, and maps duals and certificates back;
- it checks every ``INFEASIBLE``/``UNBOUNDED`` claim (:mod:`..certify`),
  with the backend's own certificate when it gives one and otherwise with
  certificates it computes by solving two small auxiliary problems on the
  same backend (:mod:`..fallback`): a phase-1 problem (a feasible point, or a
  Farkas ray from its duals) and a ray problem (an improving direction in a
  box). A claim no certificate supports is reported ``NOT_SOLVED``; a
  backend's "not found" (qpsolvers) is turned into a checked status the same way.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from ..._normalise import as_scalar
from ...errors import GraspOptError, InvalidProblemError
from .. import fallback
from ..certify import farkas_ok, ray_ok, row_scale, scale_rows
from ..problem import ConicProblem
from ..result import DEFAULT_TOL, SolverResult, Status, finish, residuals

__all__ = ["PreparedProblem", "check_tol"]

#: Exceptions a backend raises for a setting it does not know or cannot take.
_SETTING_ERRORS = (TypeError, ValueError, OverflowError, AttributeError)


def check_tol(tol: object) -> float:
    """``tol`` as a float in (0, 1) (a relative tolerance, e.g. 1e-6); anything else (a
    string, a bool, NaN, inf, 0, 1 or beyond) raises :class:`InvalidProblemError`."""
    return as_scalar("tol", tol, low=0.0, high=1.0, strict_low=True, strict_high=True,
                     error=InvalidProblemError)


class PreparedProblem(ABC):
    """A problem handed to one backend, ready to be solved and re-solved.

    Re-solving with a new cost ``q`` or right-hand side ``b`` (same sparsity,
    same cones) reuses the backend's factorisation or workspace where the
    backend allows it (clarabel, osqp, HiGHS); otherwise the backend's
    problem is rebuilt internally, which is still correct, only slower.
    Each prepared problem owns its backend workspace: two threads may solve
    two prepared problems at once (one prepared problem is not for sharing).

    Parameters
    ----------
    problem : ConicProblem
        The problem.
    solver : str
        The backend's registry name.
    settings : dict
        Backend-native settings overriding graspopt's defaults.
    tol : float
        Relative residual tolerance of graspopt's own check, in (0, 1).
    info : BackendInfo, optional
        The registry's record of the backend (its problem kinds), handed over by
        :func:`graspopt.solvers.prepare`; the certificates' auxiliary problems read
        it (:mod:`graspopt.solvers.fallback`) instead of looking the registry up.

    Attributes
    ----------
    original : ConicProblem
        The problem as given (results refer to it).
    problem : ConicProblem
        What the backend sees: ``original`` with rows scaled by ``row_scale``.
    """

    #: Whether re-solves reuse a factorisation/workspace (data, not a promise).
    warm: bool = False
    #: Whether the backend detects infeasibility and unboundedness itself. Without
    #: (QOCO, ProxQP), an iteration limit or a "solved" that fails the residual check
    #: is also put to graspopt's certificates before it is reported.
    detects: bool = True

    def __init__(self, problem: ConicProblem, solver: str, settings: dict[str, Any],
                 tol: float = DEFAULT_TOL, info: Any = None) -> None:
        self.tol = check_tol(tol)
        self.original = problem
        self.solver = solver
        self.info = info
        self.settings = dict(settings)
        self.row_scale = row_scale(problem)
        self.problem = problem if self.row_scale is None else _scaled(problem, self.row_scale)
        self.q = problem.q
        self.b_user = problem.b
        self.b = self.problem.b
        self.certify = True
        t0 = time.perf_counter()
        try:
            self._setup()
        except GraspOptError:
            raise
        except _SETTING_ERRORS as e:
            raise InvalidProblemError(self._rejected(e)) from e
        self.build_time = time.perf_counter() - t0
        self._first = True

    def _rejected(self, e: Exception) -> str:
        names = ", ".join(f"{k}={v!r}" for k, v in self.settings.items()) or "none"
        return (f"solver {self.solver!r} rejected its settings or the problem ({type(e).__name__}:"
                f" {e}); settings given: {names}; check their names and ranges in the "
                "backend's documentation")

    @abstractmethod
    def _setup(self) -> None:
        """Build the backend's problem from ``self.problem``, ``self.q``, ``self.b``."""

    @abstractmethod
    def _update(self, q: np.ndarray | None, b: np.ndarray | None) -> None:
        """Pass a new ``q`` and/or ``b`` to the backend (``self.q``/``self.b`` already set)."""

    @abstractmethod
    def _solve(self) -> SolverResult:
        """Run the backend and return a result built by :meth:`_finish`."""

    def solve(self, q: object = None, b: object = None) -> SolverResult:
        """Solve, optionally with a new cost ``q`` (n,) and/or right-hand side ``b`` (m,).

        The vectors are copied: changing them afterwards changes nothing here.

        Returns
        -------
        SolverResult
            With ``build_time`` set on the first solve only.
        """
        if q is not None or b is not None:
            qn = _check_vec("q", q, self.problem.n) if q is not None else None
            bn = _check_vec("b", b, self.problem.m) if b is not None else None
            if qn is not None:
                self.q = qn
            if bn is not None:
                self.b_user = bn
                self.b = bn if self.row_scale is None else bn * self.row_scale
            self._update(qn, None if bn is None else self.b)
        try:
            res = self._solve()
        except GraspOptError:
            raise
        except _SETTING_ERRORS as e:
            if not self.settings:
                raise
            raise InvalidProblemError(self._rejected(e)) from e
        if self._first:
            self._first = False
            res = dataclasses.replace(res, build_time=self.build_time)
        return res

    # ---------------------------------------------------------------- results
    def _finish(self, status: Status, native: str, x, z=None, *, iterations: int = -1,
                solve_time: float = 0.0, cert=None, ray=None) -> SolverResult:
        """Unscale, check and assemble a result from what the backend returned.

        Parameters
        ----------
        status, native
            The backend's verdict, mapped and verbatim.
        x, z
            Primal and dual solution of the backend's (scaled) problem.
        cert : ndarray, shape (m,), optional
            The backend's Farkas ray when it claims infeasibility (scaled rows).
        ray : ndarray, shape (n,), optional
            The backend's improving ray when it claims unboundedness.
        """
        D = self.row_scale
        if D is not None:
            if z is not None:
                z = np.asarray(z, dtype=float) * D if np.shape(z) == (len(D),) else None
            if cert is not None:
                cert = np.asarray(cert, dtype=float) * D if np.shape(cert) == (len(D),) else None
        point = None
        if self.certify and status in (Status.INFEASIBLE, Status.UNBOUNDED, Status.NOT_SOLVED):
            status, native, cert, point = self._verify(status, native, cert, ray)
        elif status is not Status.INFEASIBLE:
            cert = ray if status is Status.UNBOUNDED else None
        res = finish(self.original, self.solver, status, native, x, z, iterations=iterations,
                     solve_time=solve_time, b=self.b_user, q=self.q, tol=self.tol,
                     certificate=cert, feasible_point=point)
        if not self.detects and self.certify and res.status in (Status.LIMIT_REACHED,
                                                                 Status.OPTIMAL_INACCURATE):
            # no detection of its own: a limit or a failed "solved" may be a certificate's case
            st, nat, cert, point = self._verify(Status.NOT_SOLVED, native, None, None)
            if st is not Status.NOT_SOLVED:
                res = finish(self.original, self.solver, st, nat, None, iterations=iterations,
                             solve_time=solve_time, b=self.b_user, q=self.q, tol=self.tol,
                             certificate=cert, feasible_point=point)
        return res

    @functools.cached_property
    def _phase1(self) -> fallback.Phase1:
        """This problem's phase 1 (:class:`..fallback.Phase1`): prepared once and re-solved
        with each new ``b`` where the backend's re-solve is a fresh solve
        (``info.fresh_resolve``), else built afresh on every call."""
        return fallback.Phase1(reuse=self.info is not None
                               and getattr(self.info, "fresh_resolve", False))

    #: Farkas rays kept across re-solves (:meth:`keep_rays`); None: each claim on its own.
    kept_rays: fallback.KeptRays | None = None

    def keep_rays(self, size: int = 8) -> None:
        """Keep up to ``size`` Farkas rays that certified this problem's re-solves and try
        them on a later re-solve whose backend claims infeasibility without a ray of its own
        that checks, before graspopt's phase 1 (:class:`..fallback.KeptRays`). The status
        is the one phase 1 certifies (a backend's ``INFEASIBLE``, checked by a Farkas ray);
        the ray may be an earlier right-hand side's, and where phase 1 would have found no
        ray the claim is certified instead of reported ``NOT_SOLVED``. For callers that
        read statuses of many right-hand sides (:func:`graspopt.withstands`)."""
        self.kept_rays = fallback.KeptRays(size)

    def _kept(self, y: np.ndarray) -> np.ndarray:
        """``y``, a ray that certified this re-solve, kept when :meth:`keep_rays` asked."""
        if self.kept_rays is not None:
            self.kept_rays.add(y)
        return y

    def _verify(self, status: Status, native: str, cert, ray):
        """Check an infeasible/unbounded claim; compute certificates where none are given."""
        p, b, q = self.original, self.b_user, self.q
        if status is Status.INFEASIBLE and farkas_ok(p, cert, b):
            return status, native, self._kept(np.asarray(cert, dtype=float)), None
        y = self.kept_rays.find(p, b) if status is Status.INFEASIBLE and self.kept_rays \
            else None  # the backend's claim, certified by an earlier right-hand side's ray
        if y is not None:
            return status, f"{native} (certificate by graspopt: a kept ray)", y, None
        x0, y = self._phase1(self)
        if y is not None and farkas_ok(p, y, b):
            return Status.INFEASIBLE, _note(native, status, Status.INFEASIBLE), self._kept(y), \
                None
        if status is Status.INFEASIBLE or x0 is None \
                or not residuals(p, x0, None, b=b, q=q).primal <= self.tol:
            return Status.NOT_SOLVED, f"{native} (not verified: no certificate)", None, None
        own = ray_ok(p, ray, q)
        d = ray if own else fallback.improving_ray(self)
        if d is not None and ray_ok(p, d, q):
            note = (f"{native} (checked: its ray, graspopt's feasible point)" if own
                    else _note(native, status, Status.UNBOUNDED))
            return Status.UNBOUNDED, note, np.asarray(d, dtype=float), x0
        return Status.NOT_SOLVED, f"{native} (not verified: feasible, no improving ray)", \
            None, None

    # ------------------------------------------------- helpers for the backends
    def _refuse_soc(self) -> None:
        """Raise :class:`InvalidProblemError` if the problem has second-order cones
        (for the backends that take only linear rows)."""
        if self.problem.cones.soc:
            raise InvalidProblemError(f"{self.solver} cannot take second-order cones")

    def _vector_kwargs(self, q, b, cost: str, eq: str, ineq: str) -> dict[str, np.ndarray]:
        """Keyword arguments for a backend's vector update after :meth:`solve` set
        ``self.q``/``self.b``: the cost as ``cost`` when ``q`` is new, and when ``b`` is
        new its zero-cone rows as ``eq`` and its other rows as ``ineq`` (only the parts
        the problem has)."""
        z, m = self.problem.cones.zero, self.problem.m
        kw = {}
        if q is not None:
            kw[cost] = self.q
        if b is not None:
            if z:
                kw[eq] = self.b[:z]
            if m > z:
                kw[ineq] = self.b[z:]
        return kw

    def _stack_duals(self, y, z) -> np.ndarray | None:
        """Duals in graspopt's row order, shape (m,), from a backend's equality
        multipliers ``y`` (its first ``cones.zero`` entries are used) and its
        multipliers ``z`` of the other rows (ignored when there are none, e.g. a
        padding row); ``None`` for a problem without rows."""
        m, nz = self.problem.m, self.problem.cones.zero
        if not m:
            return None
        eq = np.asarray(y, dtype=float)[:nz] if nz else np.zeros(0)
        return np.concatenate([eq, np.asarray(z, dtype=float) if m > nz else np.zeros(0)])

    def __repr__(self) -> str:
        p = self.problem
        return f"<{type(self).__name__} {self.solver} {p.kind} n={p.n} m={p.m}>"


def _note(native: str, claimed: Status, found: Status) -> str:
    if claimed is found:
        return f"{native} (certificate by graspopt)"
    return f"{native} (graspopt certified {found.value})"


def _scaled(problem: ConicProblem, D: np.ndarray) -> ConicProblem:
    """``problem`` with row ``i`` of ``A`` and ``b`` multiplied by ``D[i]`` (no re-validation)."""
    new = object.__new__(ConicProblem)
    new.__dict__.update({k: v for k, v in problem.__dict__.items() if not k.startswith("_")})
    object.__setattr__(new, "A", scale_rows(problem.A, D))
    object.__setattr__(new, "b", problem.b * D)
    if problem.A_dense is not None:
        object.__setattr__(new, "A_dense", D[:, None] * problem.A_dense)
    return new


def apply_settings(target: Any, defaults: dict[str, Any], settings: dict[str, Any],
                   solver: str) -> None:
    """Set ``{**defaults, **settings}`` as attributes of a backend's settings object,
    refusing a name it does not have (backends that ignore unknown names silently)."""
    for k, v in {**defaults, **settings}.items():
        if not hasattr(target, k):
            raise InvalidProblemError(f"{solver} has no setting {k!r}")
        setattr(target, k, v)


def _check_vec(name: str, v: object, n: int) -> np.ndarray:
    from ..blocks import as_vector

    if isinstance(v, np.ndarray) and v.dtype == np.float64 and v.shape == (n,):
        a = v.copy()
        if math.isfinite(float(a @ a)):  # one reduction: NaN or inf in a make it non-finite
            return a
    a = as_vector(name, v)  # the full check (and its message) when the fast one cannot tell
    if a.shape != (n,):
        raise InvalidProblemError(f"{name} must have shape ({n},), got {a.shape}")
    return a
