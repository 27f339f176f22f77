"""The interface every backend implements: prepare once, solve many times."""

from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from ...errors import InvalidProblemError
from ..problem import ConicProblem
from ..result import DEFAULT_TOL, SolverResult

__all__ = ["PreparedProblem"]


class PreparedProblem(ABC):
    """A problem handed to one backend, ready to be solved and re-solved.

    Re-solving with a new cost ``q`` or right-hand side ``b`` (same sparsity,
    same cones) reuses the backend's factorisation or workspace where the
    backend allows it (clarabel, osqp, HiGHS); otherwise the backend's
    problem is rebuilt internally, which is still correct, only slower.

    Parameters
    ----------
    problem : ConicProblem
        The problem.
    solver : str
        The backend's registry name.
    settings : dict
        Backend-native settings overriding graspopt's defaults.
    tol : float
        Relative residual tolerance of graspopt's own check.
    """

    #: Whether re-solves reuse a factorisation/workspace (data, not a promise).
    warm: bool = False

    def __init__(self, problem: ConicProblem, solver: str, settings: dict[str, Any],
                 tol: float = DEFAULT_TOL) -> None:
        self.problem = problem
        self.solver = solver
        self.settings = settings
        self.tol = tol
        self.q = problem.q
        self.b = problem.b
        t0 = time.perf_counter()
        self._setup()
        self.build_time = time.perf_counter() - t0
        self._first = True

    @abstractmethod
    def _setup(self) -> None:
        """Build the backend's problem from ``self.problem``, ``self.q``, ``self.b``."""

    @abstractmethod
    def _update(self, q: np.ndarray | None, b: np.ndarray | None) -> None:
        """Pass a new ``q`` and/or ``b`` to the backend (``self.q``/``self.b`` already set)."""

    @abstractmethod
    def _solve(self) -> SolverResult:
        """Run the backend and return a finished result."""

    def solve(self, q: object = None, b: object = None) -> SolverResult:
        """Solve, optionally with a new cost ``q`` (n,) and/or right-hand side ``b`` (m,).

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
                self.b = bn
            self._update(qn, bn)
        res = self._solve()
        if self._first:
            self._first = False
            object.__setattr__(res, "build_time", self.build_time)
        return res

    def __repr__(self) -> str:
        p = self.problem
        return f"<{type(self).__name__} {self.solver} {p.kind} n={p.n} m={p.m}>"


def _check_vec(name: str, v: object, n: int) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape != (n,):
        raise InvalidProblemError(f"{name} must have shape ({n},), got {a.shape}")
    t = float(a @ a)  # one reduction: NaN or inf in a make it non-finite
    if not math.isfinite(t) and not np.isfinite(a).all():
        raise InvalidProblemError(f"{name} contains NaN or inf")
    return a
