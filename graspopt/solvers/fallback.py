"""Certificates graspopt computes itself when a backend gives none.

Both auxiliary problems are solved by the same backend as the problem they
certify (with its settings), and what they return is only a *candidate*:
:mod:`.certify` checks it against the original problem. They sit beside
:mod:`.certify` (the checks) and below the backends, which call them; the
backend's capabilities come from the registry's record the adapter was given
(``prepared.info``), so nothing here reaches up into the registry.

- Phase 1: ``min t  s.t.  A x + s = b + t e, s in K, t >= -1`` with ``e`` the
  cone's unit (1 on inequality rows, 1 on each cone's head, 0 on
  equalities). At a solution with ``t <= 0``, ``x`` is feasible; with
  ``t > 0`` the duals of its rows are a Farkas ray of the original.
- Ray: ``min q'd  s.t.  P d = 0, -A d in K, -1 <= d <= 1``; a negative
  optimum is an improving ray.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import GraspOptError
from .problem import Cones, ConicProblem

__all__ = ["KeptRays", "Phase1", "improving_ray", "phase1"]


def _for_backend(prep, problem: ConicProblem) -> ConicProblem | None:
    """``problem`` as ``prep``'s backend takes it (a QP-only backend: with a tiny definite
    ``P``), or ``None`` when it takes neither."""
    info = prep.info
    if info is not None and problem.kind not in info.kinds:
        # a QP-only backend: a tiny definite P keeps it a QP (candidates are checked anyway)
        problem = ConicProblem(q=problem.q, A=problem.A, b=problem.b, cones=problem.cones,
                               P=1e-9 * sp.eye(problem.n, format="csc"))
        if problem.kind not in info.kinds:
            return None
    return problem


def _solve_on_backend(prep, problem: ConicProblem | None):
    """Solve ``problem`` (as :func:`_for_backend` gave it) on a fresh instance of ``prep``'s
    backend with its settings, without certifying (no recursion); ``None`` if it fails."""
    if problem is None:
        return None
    try:
        inner = type(prep)(problem, prep.solver, prep.settings, prep.tol, info=prep.info)
        inner.certify = False
        return inner.solve()
    except _AUX_ERRORS:
        return None


def _aux(prep, problem: ConicProblem):
    """Solve ``problem`` on ``prep``'s backend without certifying (no recursion)."""
    return _solve_on_backend(prep, _for_backend(prep, problem))


#: What an auxiliary solve may raise: its answer is then "no candidate".
_AUX_ERRORS = (GraspOptError, ArithmeticError, ValueError, RuntimeError)


def _phase1_rhs(prep) -> np.ndarray:
    """The phase-1 problem's right-hand side, shape (m + 1,): ``prep``'s (row-scaled)
    ``b`` with the row ``-t <= 1`` after the inequality rows."""
    c = prep.problem.cones
    zl = c.zero + c.nonneg
    return np.concatenate([prep.b[:zl], [1.0], prep.b[zl:]])


def _phase1_problem(prep) -> ConicProblem:
    """``min t  s.t.  A x + s = b + t e, s in K, t >= -1`` on ``prep``'s (row-scaled)
    problem, variables ``(x, t)``; only its ``b`` depends on ``prep``'s ``b``."""
    p = prep.problem
    n, m = p.n, p.m
    c = p.cones
    zl = c.zero + c.nonneg
    e = np.zeros(m)
    e[c.zero : zl] = 1.0
    a = zl
    for k in c.soc:
        e[a] = 1.0
        a += k
    A = sp.vstack([sp.hstack([p.A[:zl], sp.csc_matrix(-e[:zl, None])]),
                   sp.csc_matrix(([-1.0], ([0], [n])), shape=(1, n + 1)),
                   sp.hstack([p.A[zl:], sp.csc_matrix(-e[zl:, None])])], format="csc")
    q = np.zeros(n + 1)
    q[n] = 1.0
    return ConicProblem(q=q, A=A, b=_phase1_rhs(prep), cones=Cones(c.zero, c.nonneg + 1, c.soc),
                        name="phase1")


def _phase1_read(prep, r) -> tuple[np.ndarray | None, np.ndarray | None]:
    """``(x0, y)`` of :func:`phase1` from the phase-1 problem's result ``r``."""
    if r is None:
        return None, None
    p = prep.problem
    n, m = p.n, p.m
    zl = p.cones.zero + p.cones.nonneg
    x0 = y = None
    if r.found:
        x0 = r.x[:n]
        z = r.z
    else:
        z = r.certificate
    if z is not None and len(z) == m + 1:
        y = np.concatenate([z[:zl], z[zl + 1 :]])
        if prep.row_scale is not None:
            y = y * prep.row_scale
    return x0, y


def phase1(prep) -> tuple[np.ndarray | None, np.ndarray | None]:
    """A feasible point ``x0`` (n,) or a Farkas ray ``y`` (m,) candidate for ``prep``'s problem.

    Built on the backend's (row-scaled) problem; ``y`` is returned in the
    original rows. Either may be ``None``. The phase-1 problem is built and prepared
    afresh; :class:`Phase1` keeps it for the re-solves of one prepared problem.
    """
    return _phase1_read(prep, _aux(prep, _phase1_problem(prep)))


class Phase1:
    """Phase 1 of one prepared problem, kept for its re-solves: what :func:`phase1`
    returns, bit for bit, without rebuilding the auxiliary problem (its matrix, cost and
    cones do not depend on ``b``; the scipy blocks and the problem's checks were most of
    the cost of a certificate in a batch of wrenches).

    The auxiliary problem is built on the first call and kept; later calls give it the
    new right-hand side (``ConicProblem.with_data``) and solve it on a fresh instance of
    the backend, as :func:`phase1` does. With ``reuse`` (backends whose re-solve is a
    fresh solve, ``BackendInfo.fresh_resolve``) the backend's prepared instance is kept
    too and re-solved with the new ``b``. One instance belongs to one prepared problem
    (it holds a backend workspace).

    Parameters
    ----------
    reuse : bool
        Keep the backend's prepared instance between calls.
    """

    def __init__(self, reuse: bool) -> None:
        self.reuse = bool(reuse)
        self._problem: ConicProblem | None = None  # the phase-1 problem as the backend takes it
        self._built = False
        self._inner = None  # with reuse: its prepared instance (the backend's workspace)

    def __call__(self, prep) -> tuple[np.ndarray | None, np.ndarray | None]:
        """``(x0, y)`` for ``prep``'s problem with its current ``b``, as :func:`phase1`."""
        if not self._built:  # first call: phase1's own construction, kept
            self._problem = _for_backend(prep, _phase1_problem(prep))
            self._built = True
            fresh = self._problem
        elif self._problem is None:  # the backend takes no phase-1 problem
            return None, None
        else:
            fresh = None
        if not self.reuse:
            problem = fresh if fresh is not None else self._problem.with_data(
                b=_phase1_rhs(prep))
            return _phase1_read(prep, _solve_on_backend(prep, problem))
        try:
            if self._inner is None:
                inner = type(prep)(self._problem.with_data(b=_phase1_rhs(prep)), prep.solver,
                                   prep.settings, prep.tol, info=prep.info)
                inner.certify = False
                r = inner.solve()
                self._inner = inner
            else:
                r = self._inner.solve(b=_phase1_rhs(prep))
        except _AUX_ERRORS:
            self._inner = None  # a failed solve leaves no workspace to trust: build anew
            return None, None
        return _phase1_read(prep, r)


def improving_ray(prep) -> np.ndarray | None:
    """An improving ray candidate ``d`` (n,) for ``prep``'s problem, or ``None``."""
    p = prep.problem
    n = p.n
    c = p.cones
    zl = c.zero + c.nonneg
    eye = sp.eye(n, format="csc")
    zero_rows = [p.A[: c.zero]] + ([p.P] if p.P is not None else [])
    A = sp.vstack(zero_rows + [p.A[c.zero : zl], eye, -eye, p.A[zl:]], format="csc")
    nz = c.zero + (n if p.P is not None else 0)
    b = np.concatenate([np.zeros(nz + c.nonneg), np.ones(2 * n), np.zeros(p.m - zl)])
    aux = ConicProblem(q=prep.q, A=A, b=b, cones=Cones(nz, c.nonneg + 2 * n, c.soc), name="ray")
    r = _aux(prep, aux)
    if r is None or not r.found or not r.objective < 0:
        return None
    return r.x


class KeptRays:
    """Farkas rays that certified earlier right-hand sides of one prepared problem, tried
    on a later one before phase 1 is solved.

    A ray ``y`` of ``A x + s = b, s in K`` proves infeasibility through ``A'y = 0`` and
    ``y in K*``, which do not depend on ``b``, and ``b'y < 0``, which does: a ray kept
    from one right-hand side certifies every other with ``b'y < 0`` (a batch of wrenches
    beyond one face of a grasp's wrench set shares its rays). A candidate is screened for
    the new ``b`` in one product over the kept rays and then checked by
    :func:`.certify.farkas_ok` itself, as any certificate is.

    Parameters
    ----------
    size : int
        Rays kept (the most recently useful first; the oldest dropped).
    """

    def __init__(self, size: int = 8) -> None:
        self.size = max(1, int(size))
        self._rays: list[np.ndarray] = []  # each over its largest |entry| (farkas_ok's scaling)
        self._Y: np.ndarray | None = None  # the rays stacked, for the screen

    def add(self, y: np.ndarray) -> None:
        """Keep ``y`` (m,), a ray :func:`.certify.farkas_ok` accepted for this problem."""
        y = np.asarray(y, dtype=float)
        y = y / float(np.abs(y).max())
        self._rays = [y] + self._rays[: self.size - 1]
        self._Y = None

    def find(self, problem: ConicProblem, b: np.ndarray) -> np.ndarray | None:
        """A kept ray that certifies ``problem`` with right-hand side ``b`` infeasible
        (checked by :func:`.certify.farkas_ok`), moved to the front; None if none does."""
        from .certify import CERT_TOL, farkas_ok

        if not self._rays:
            return None
        if self._Y is None:
            self._Y = np.stack(self._rays)
        by = self._Y @ b
        # the screen: b'y below the check's threshold by a margin (rounding of the product)
        ok = by < -0.5 * CERT_TOL * (np.abs(self._Y) @ np.abs(b))
        for i in np.flatnonzero(ok):
            y = self._rays[int(i)]
            if farkas_ok(problem, y, b):
                if i:
                    self._rays.insert(0, self._rays.pop(int(i)))
                    self._Y = None
                return y.copy()  # the result's own array: the kept one stays as it is
        return None
