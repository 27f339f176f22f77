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

__all__ = ["improving_ray", "phase1"]


def _aux(prep, problem: ConicProblem):
    """Solve ``problem`` on ``prep``'s backend without certifying (no recursion)."""
    info = prep.info
    if info is not None and problem.kind not in info.kinds:
        # a QP-only backend: a tiny definite P keeps it a QP (candidates are checked anyway)
        problem = ConicProblem(q=problem.q, A=problem.A, b=problem.b, cones=problem.cones,
                               P=1e-9 * sp.eye(problem.n, format="csc"))
        if problem.kind not in info.kinds:
            return None
    try:
        inner = type(prep)(problem, prep.solver, prep.settings, prep.tol, info=info)
        inner.certify = False
        return inner.solve()
    except (GraspOptError, ArithmeticError, ValueError, RuntimeError):
        return None


def phase1(prep) -> tuple[np.ndarray | None, np.ndarray | None]:
    """A feasible point ``x0`` (n,) or a Farkas ray ``y`` (m,) candidate for ``prep``'s problem.

    Built on the backend's (row-scaled) problem; ``y`` is returned in the
    original rows. Either may be ``None``.
    """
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
    b = np.concatenate([prep.b[:zl], [1.0], prep.b[zl:]])
    q = np.zeros(n + 1)
    q[n] = 1.0
    aux = ConicProblem(q=q, A=A, b=b, cones=Cones(c.zero, c.nonneg + 1, c.soc), name="phase1")
    r = _aux(prep, aux)
    if r is None:
        return None, None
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
