"""The planar scale LPs of many grasps and directions by one compiled simplex, certified.

:func:`graspopt.max_wrench_scale` solves, per direction ``d``, the LP

.. math::

    \\max_{x, s} s \\quad \\text{s.t.} \\quad G x + s d = 0,\\quad
    |f_t| \\le \\mu f_n,\\quad f_{\\min} \\le f_n \\le f_{\\max},\\quad
    |T x| \\le \\tau_{\\max},\\quad s \\ge 0

through a conic backend, one prepared problem per direction. Here every
grasp's LPs are one dense tableau in the standard form (``f_n = f_min + f_n'``,
``f_t = f_t^+ - f_t^-``, a slack per inequality, an artificial per row that
has no slack to start from), with one column per direction: phase 1 (Bland's
rule) finds a feasible basis once per grasp with every direction's ``s`` held
at 0, and phase 2 is run from a copy of that basis for each direction.

Every answer is certified from the standard form's data, not from the
tableau's arithmetic: an optimum by a primal point within the constraints, a
dual point within its constraints and a zero gap (relative tolerance
:data:`CERT_TOL`), an unbounded direction by a ray that keeps every constraint
and increases ``s``. What is not certified (an iteration limit, an infeasible
phase 1, a redundant row that fixes ``s``, a failed check) is reported as
such and decided by the LP of :func:`graspopt.max_wrench_scale`.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit

__all__ = ["scale_lps", "CERT_TOL", "SCALE_RTOL", "OK", "UNBOUNDED", "UNDECIDED"]

#: Relative tolerance of the optimality and unboundedness certificates.
CERT_TOL = 1e-9
#: The scales agree with :func:`graspopt.max_wrench_scale`'s (clarabel's interior point,
#: gap and feasibility tolerances 1e-8) within this, relative to ``1 + |s|``.
SCALE_RTOL = 1e-7
#: Statuses per (grasp, direction): a certified optimum, a certified ray, no certificate.
OK, UNBOUNDED, UNDECIDED = 0, 1, 2
_EPS = 1e-11  # pivot and reduced-cost threshold (the data are O(1): moments over a length)


@njit(cache=True, nogil=True)
def _pivot(T, p, q):
    """Pivot the tableau ``T`` on row ``p``, column ``q`` (every row, the cost row too)."""
    inv = 1.0 / T[p, q]
    nc = T.shape[1]
    for j in range(nc):
        T[p, j] *= inv
    T[p, q] = 1.0
    for i in range(T.shape[0]):
        if i != p:
            f = T[i, q]
            if f != 0.0:
                for j in range(nc):
                    T[i, j] -= f * T[p, j]
                T[i, q] = 0.0


@njit(cache=True, nogil=True)
def _simplex(T, basis, allowed, max_iter):
    """Bland's rule on ``T`` (last row: reduced costs, last column: right-hand side).

    Returns (0 optimal | 1 unbounded | 2 iteration limit, the entering column of a ray).
    """
    m = T.shape[0] - 1
    n = T.shape[1] - 1
    for _ in range(max_iter):
        q = -1
        for j in range(n):
            if allowed[j] and T[m, j] < -_EPS:
                q = j
                break
        if q < 0:
            return 0, -1
        p = -1
        best = np.inf
        for i in range(m):
            a = T[i, q]
            if a > _EPS:
                r = T[i, n] / a
                tie = 1e-13 * (1.0 + abs(best)) if p >= 0 else 0.0
                if p < 0 or r < best - tie:
                    best, p = r, i
                elif r <= best + tie and basis[i] < basis[p]:  # Bland: the lowest index
                    best, p = min(best, r), i
        if p < 0:
            return 1, q
        _pivot(T, p, q)
        basis[p] = q
    return 2, -1


# size: one loop per constraint block filling one array in place (a compiled kernel)
@njit(cache=True, nogil=True)
def _standard_form(G, D, mu, fmin, fmax, T, tau):
    """The tableau (rows, then the cost row; columns: ``f_n'``, ``f_t^+``, ``f_t^-`` per
    contact, slacks, artificials, one ``s`` per direction, right-hand side) and each row's
    first basic column.

    (More than 15 branches: one loop per constraint block filling one array in place, in
    a compiled kernel where a helper per block would only pass the same indices around.)
    """
    k = mu.shape[0]
    nd = D.shape[0]
    has_fmax = np.isfinite(fmax)
    has_t = T.shape[0] == 3 and np.isfinite(tau)
    n_in = 2 * k + (k if has_fmax else 0) + (6 if has_t else 0)
    m = 3 + n_in
    ns = 3 * k
    c_art = ns + n_in
    c_s = c_art + m
    n = c_s + nd
    A = np.zeros((m + 1, n + 1))
    for r in range(3):  # G x + s d = 0, x_n = f_min + f_n'
        acc = 0.0
        for j in range(k):
            A[r, j] = G[r, 2 * j]
            A[r, k + j] = G[r, 2 * j + 1]
            A[r, 2 * k + j] = -G[r, 2 * j + 1]
            acc += G[r, 2 * j]
        for d in range(nd):
            A[r, c_s + d] = D[d, r]
        A[r, n] = -fmin * acc
    r = 3
    for sgn in (1.0, -1.0):  # +-f_t - mu f_n <= 0
        for j in range(k):
            A[r, j] = -mu[j]
            A[r, k + j] = sgn
            A[r, 2 * k + j] = -sgn
            A[r, n] = mu[j] * fmin
            r += 1
    if has_fmax:
        for j in range(k):
            A[r, j] = 1.0
            A[r, n] = fmax - fmin
            r += 1
    if has_t:
        for sgn in (1.0, -1.0):  # +-T x <= tau
            for i in range(3):
                acc = 0.0
                for j in range(k):
                    A[r, j] = sgn * T[i, 2 * j]
                    A[r, k + j] = sgn * T[i, 2 * j + 1]
                    A[r, 2 * k + j] = -sgn * T[i, 2 * j + 1]
                    acc += T[i, 2 * j]
                A[r, n] = tau - sgn * fmin * acc
                r += 1
    first = np.empty(m, dtype=np.int64)
    for i in range(m):
        if i >= 3:
            A[i, ns + i - 3] = 1.0
        if i >= 3 and A[i, n] >= 0.0:
            first[i] = ns + i - 3
        else:
            if A[i, n] < 0.0:
                for j in range(n + 1):
                    A[i, j] = -A[i, j]
            A[i, c_art + i] = 1.0
            first[i] = c_art + i
    return A, first, ns + n_in, c_s


@njit(cache=True, nogil=True)
def _phase1(A, first, n_real, max_iter):
    """A feasible basis with every ``s`` at 0 (status 0), or 2 (none certified)."""
    m = A.shape[0] - 1
    n = A.shape[1] - 1
    basis = first.copy()
    for i in range(m):
        if first[i] >= n_real:  # an artificial: its row enters the cost
            for j in range(n + 1):
                A[m, j] -= A[i, j]
            A[m, first[i]] = 0.0
    allowed = np.zeros(n, dtype=np.bool_)
    allowed[:n_real] = True
    st, _ = _simplex(A, basis, allowed, max_iter)
    scale = 1.0
    for i in range(m):
        scale = max(scale, abs(A[i, n]))
    if st != 0 or -A[m, n] > 1e-9 * scale:
        return basis, 2
    for i in range(m):  # drive the artificials out where a real column can replace them
        if basis[i] >= n_real:
            for j in range(n_real):
                if abs(A[i, j]) > 1e-9:
                    _pivot(A, i, j)
                    basis[i] = j
                    break
    return basis, 0


# size: each check of the certificate is one early return (a compiled kernel)
@njit(cache=True, nogil=True)
def _certify(M, first, n_real, col, basis, R, q, st):
    """Check the answer of phase 2 against the standard form ``M`` itself; returns
    (status, scale).

    (More than 15 branches: each check of the certificate is one early return.)
    """
    m = M.shape[0] - 1
    n = M.shape[1] - 1
    u = np.zeros(n)
    if st == 0:
        for i in range(m):
            u[basis[i]] = R[i, n]
    else:  # the ray: the entering column up by one, the basic ones along
        u[q] = 1.0
        for i in range(m):
            u[basis[i]] -= R[i, q]
    big = 1.0
    for j in range(n):
        big = max(big, abs(u[j]))
    tol = CERT_TOL * big
    for j in range(n):
        if u[j] < -tol or ((j >= n_real and j < n_real + m) and abs(u[j]) > tol):
            return UNDECIDED, 0.0
        if j >= n_real + m and j != col and u[j] != 0.0:
            return UNDECIDED, 0.0
    for i in range(m):
        acc = 0.0 if st == 1 else -M[i, n]
        for j in range(n):
            acc += M[i, j] * u[j]
        if abs(acc) > tol * (1.0 + abs(M[i, n])) * 10.0:
            return UNDECIDED, 0.0
    if st == 1:
        return (UNBOUNDED, np.inf) if u[col] > tol else (UNDECIDED, 0.0)
    y = np.empty(m)
    for i in range(m):
        y[i] = -R[m, first[i]]
    gap = u[col]  # primal -s against the dual r . y
    ybig = 1.0
    for i in range(m):
        gap += M[i, n] * y[i]
        ybig = max(ybig, abs(y[i]))
    for j in range(n):
        if j < n_real or j == col:
            red = -1.0 if j == col else 0.0
            for i in range(m):
                red -= y[i] * M[i, j]
            if red < -CERT_TOL * ybig * 10.0:
                return UNDECIDED, 0.0
    if abs(gap) > CERT_TOL * (big + ybig) * 10.0:
        return UNDECIDED, 0.0
    return OK, max(0.0, u[col])


@njit(cache=True, nogil=True)
def _one_grasp(G, D, mu, fmin, fmax, T, tau, out, status):
    A, first, n_real, c_s = _standard_form(G, D, mu, fmin, fmax, T, tau)
    M = A.copy()
    m = A.shape[0] - 1
    n = A.shape[1] - 1
    basis, st = _phase1(A, first, n_real, 50 * (n + m))
    nd = D.shape[0]
    if st != 0:
        for d in range(nd):
            status[d] = UNDECIDED
        return
    allowed = np.zeros(n, dtype=np.bool_)
    allowed[:n_real] = True
    for d in range(nd):
        col = c_s + d
        forced = False
        for i in range(m):
            if basis[i] >= n_real and abs(A[i, col]) > 1e-9:
                forced = True  # a redundant row that fixes s: the LP decides
        if forced:
            status[d] = UNDECIDED
            continue
        R = A.copy()
        R[m, :] = 0.0
        R[m, col] = -1.0
        b = basis.copy()
        allowed[col] = True
        st2, q = _simplex(R, b, allowed, 50 * (n + m))
        allowed[col] = False
        if st2 == 2:
            status[d] = UNDECIDED
            continue
        status[d], out[d] = _certify(M, first, n_real, col, b, R, q, st2)


@njit(cache=True, nogil=True)
def _all_grasps(G, D, mu, fmin, fmax, T, tau, out, status):
    for g in range(G.shape[0]):
        _one_grasp(G[g], D[g], mu[g], fmin[g], fmax[g], T[g], tau[g], out[g], status[g])


def scale_lps(G: np.ndarray, D: np.ndarray, mu: np.ndarray, f_min: np.ndarray,
              f_max: np.ndarray, T: np.ndarray | None, tau_max: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """Largest scales of ``B`` grasps of ``k`` contacts along ``m`` directions each.

    Parameters
    ----------
    G : ndarray, shape (B, 3, 2k)
        Components ``(f_n, f_t)`` per contact to the wrench (moment row over a length, N).
    D : ndarray, shape (B, m, 3)
        Directions as the equilibrium rows hold them (N).
    mu : ndarray, shape (B, k)
        Friction coefficients.
    f_min, f_max : ndarray, shape (B,)
        Normal force bounds (N; ``inf``: none).
    T : ndarray, shape (B, 3, 2k), or None
        Components to joint torques (m), with a hand.
    tau_max : ndarray, shape (B,)
        Joint torque limits (N m; ``inf``: none).

    Returns
    -------
    scale : ndarray, shape (B, m)
        The largest scale (N per unit of direction), ``inf`` where unbounded.
    status : ndarray of int, shape (B, m)
        :data:`OK`, :data:`UNBOUNDED` or :data:`UNDECIDED` (``scale`` is then meaningless).
    """
    B = G.shape[0]
    if T is None:
        T = np.zeros((B, 0, G.shape[2]))
    out = np.zeros(D.shape[:2])
    status = np.full(D.shape[:2], UNDECIDED, dtype=np.int64)
    _all_grasps(np.ascontiguousarray(G, dtype=float), np.ascontiguousarray(D, dtype=float),
                np.ascontiguousarray(mu, dtype=float), np.asarray(f_min, dtype=float),
                np.asarray(f_max, dtype=float), np.ascontiguousarray(T, dtype=float),
                np.asarray(tau_max, dtype=float), out, status)
    return out, status
