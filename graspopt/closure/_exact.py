"""The closure LP solved exactly by vertex enumeration, compiled (numba, cached on disk).

The LP of :mod:`.closure`, ``max d s.t. W lambda = 0, 1' lambda = 1,
lambda_i >= d, d <= 1`` over ``x = (lambda, d)`` in R^(g+1), has a pointed
feasible set (no line: a direction ``(v, delta)`` kept in both senses has
``v_i = delta`` and ``delta = 0``) and a bounded objective, so when the
equality block ``E = [W 0; 1' 0]`` has full row rank 4 the optimum is
attained at a vertex: ``g - 3`` of the ``g + 1`` inequalities active and the
``(g+1) x (g+1)`` system of those with ``E`` nonsingular. For the small
grasps a planner scores (``g <= 10`` generators: up to five frictional
contacts) enumerating those ``C(g+1, g-3)`` bases is cheaper than one call
of an interior-point solver, and exact to rounding. Rank-deficient equality
blocks (and larger ``g``) are left to the LP; the caller decides.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["closure_lp_vertices", "MAX_GENERATORS"]

#: Largest number of generators the vertex enumeration takes (C(11, 7) = 330 bases).
MAX_GENERATORS = 10


@njit(cache=True)
def _solve_square(A: np.ndarray, b: np.ndarray, tiny: float) -> tuple[bool, np.ndarray]:
    """Gaussian elimination with partial pivoting; ``False`` when a pivot is below ``tiny``."""
    n = A.shape[0]
    M = A.copy()
    x = b.copy()
    for c in range(n):
        p = c
        best = abs(M[c, c])
        for r in range(c + 1, n):
            if abs(M[r, c]) > best:
                best = abs(M[r, c])
                p = r
        if best <= tiny:
            return False, x
        if p != c:
            for j in range(n):
                M[c, j], M[p, j] = M[p, j], M[c, j]
            x[c], x[p] = x[p], x[c]
        for r in range(c + 1, n):
            f = M[r, c] / M[c, c]
            if f != 0.0:
                for j in range(c, n):
                    M[r, j] -= f * M[c, j]
                x[r] -= f * x[c]
    for c in range(n - 1, -1, -1):
        s = x[c]
        for j in range(c + 1, n):
            s -= M[c, j] * x[j]
        x[c] = s / M[c, c]
    return True, x


@njit(cache=True)
def closure_lp_vertices(W: np.ndarray) -> tuple[int, float, int]:
    """Optimal ``d*`` of the closure LP for generators ``W`` (3, g), 4 <= g <= 10.

    Returns
    -------
    status : int
        1: solved (``d*`` is the optimum); 0: not applicable (the equality
        block is rank-deficient, or no basis passed the feasibility check):
        use the LP.
    d : float
        ``d*`` when ``status == 1``.
    rank : int
        Rank of ``W`` (singular values above ``1e-10 max(1, max |W|)``, as
        ``numpy.linalg.matrix_rank`` with that tolerance).
    """
    g = W.shape[1]
    n = g + 1
    E = np.zeros((4, n))
    E[:3, :g] = W
    E[3, :g] = 1.0
    scale = max(1.0, np.abs(W).max())
    svw = np.linalg.svd(W)[1]
    rank = 0
    for v in svw:
        if v > 1e-10 * scale:
            rank += 1
    sv = np.linalg.svd(E[:, :g])[1]
    if sv[3] <= 1e-10 * scale * sv[0]:
        return 0, np.nan, rank
    s = g - 3  # active inequalities per basis
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    A[:4] = E
    rhs[3] = 1.0
    idx = np.arange(s)
    tiny = 1e-12 * scale
    feas_tol = 1e-9 * scale
    best = -np.inf
    found = False
    while True:
        for r in range(s):
            A[4 + r, :] = 0.0
            k = idx[r]
            if k < g:  # d - lambda_k = 0
                A[4 + r, k] = -1.0
            A[4 + r, g] = 1.0  # k == g: d = 1
            rhs[4 + r] = 1.0 if k == g else 0.0
        ok, x = _solve_square(A, rhs, tiny)
        if ok:
            d = x[g]
            feasible = d <= 1.0 + feas_tol
            for i in range(g):
                if x[i] < d - feas_tol:
                    feasible = False
                    break
            if feasible:
                # equality residual: reject bases solved inaccurately
                for r in range(4):
                    acc = -rhs[r]
                    for j in range(g):
                        acc += E[r, j] * x[j]
                    if abs(acc) > feas_tol:
                        feasible = False
                if feasible and d > best:
                    best = d
                    found = True
        # next combination of s out of g + 1
        r = s - 1
        while r >= 0 and idx[r] == g + 1 - s + r:
            r -= 1
        if r < 0:
            break
        idx[r] += 1
        for j in range(r + 1, s):
            idx[j] = idx[j - 1] + 1
    if not found:
        return 0, np.nan, rank
    return 1, min(best, 1.0), rank
