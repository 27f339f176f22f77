"""The closure LP solved exactly by vertex enumeration, compiled (numba, cached on disk).

The LP of :mod:`.closure`, ``max d s.t. W lambda = 0, 1' lambda = 1,
lambda_i >= d, d <= 1`` over ``x = (lambda, d)`` in R^(g+1), has a pointed
feasible set (no line: a direction ``(v, delta)`` kept in both senses has
``v_i = delta`` and ``delta = 0``) and a bounded objective, so when the
equality block ``E = [W 0; 1' 0]`` has full row rank 4 the optimum is
attained at a vertex: ``g - 3`` of the ``g + 1`` inequalities active and the
``(g+1) x (g+1)`` system of those with ``E`` nonsingular. A rank-deficient
``E`` (collinear contacts, parallel normals) is replaced by an orthogonal
basis of its row space (rank ``r``, then ``g + 1 - r`` active
inequalities), after checking that ``E x = e_4`` is consistent (otherwise
the LP is infeasible: ``d* = -inf``). For the small grasps a planner scores
(``g <= 10`` generators: up to five frictional contacts) enumerating those
bases is cheaper than one call of an interior-point solver, and exact to
rounding. Larger ``g`` is left to the LP.

The LP's feasible set is the same for ``T W`` (``T`` invertible, 3 x 3), so ``d*`` is
scale-free: generators whose largest entry is outside ``[NORM_LOW, NORM_HIGH)`` are
first multiplied by a power of two (exact) bringing it into ``[1, 2)``, and every
tolerance below (absolute for entries of order 1) holds at any unit of force or moment
arm; generators already in the band are used as given (bit for bit the answers of the
ordinary grasp, whose entries are within ``[0.7, 2.3]``).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit

__all__ = ["closure_lp_vertices", "closure_lp_vertices_batch", "MAX_GENERATORS",
           "rank_tolerance"]

#: Largest number of generators the vertex enumeration takes (four frictional contacts:
#: C(9, 4) = 126 bases, still a few times faster than one interior-point solve; at 10
#: generators the 330 bases cost about what the LP does).
MAX_GENERATORS = 8


@njit(cache=True, nogil=True)
def _abs_max(W: np.ndarray) -> float:
    """``np.abs(W).max()`` of a non-empty 2-D array, as a loop (cheaper to compile)."""
    m = 0.0
    for i in range(W.shape[0]):
        for j in range(W.shape[1]):
            v = abs(W[i, j])
            if v > m or v != v:
                m = v
    return m


#: The band of ``max |W|`` used as given; outside it ``W`` is scaled by a power of two
#: into ``[1, 2)`` (before this, at ``max |W|`` about 1e6 the row-rank tolerance
#: ``1e-10 scale sv_max`` grew as the square of the scale and judged the row of ones
#: dependent: ``d = -inf`` for well-conditioned generators).
NORM_LOW, NORM_HIGH = 0.5, 8.0


@njit(cache=True, nogil=True)
def _unit_factor(m: float) -> float:
    """The power of two ``f`` with ``f m`` in ``[1, 2)`` when ``m`` (``max |W|``) is finite,
    positive and outside ``[NORM_LOW, NORM_HIGH)``; else 1.0 (``W`` used as given)."""
    if not (0.0 < m < np.inf) or NORM_LOW <= m < NORM_HIGH:
        return 1.0
    return math.ldexp(1.0, 1 - math.frexp(m)[1])


def rank_tolerance(m: float) -> float:
    """The singular-value threshold (units of ``W``) of ``rank W`` for ``m = max |W|``:
    ``1e-10 max(1, m)``, and ``1e-10 m`` below ``NORM_LOW`` (relative: the rank does not
    depend on the unit of the generators). The kernels' rule after their scaling."""
    return 1e-10 * (m if m < NORM_LOW else max(1.0, m))


@njit(cache=True, nogil=True)
def _equalities(W: np.ndarray) -> np.ndarray:
    """``E = [W 0; 1' 0]`` (4, g + 1), element by element: numba's slice copy
    compiles a formatted error message (seconds of cold start)."""
    g = W.shape[1]
    E = np.zeros((4, g + 1))
    for j in range(g):
        E[0, j] = W[0, j]
        E[1, j] = W[1, j]
        E[2, j] = W[2, j]
        E[3, j] = 1.0
    return E


@njit(cache=True, nogil=True)
def _solve_into(A: np.ndarray, b: np.ndarray, tiny: float, M: np.ndarray,
                x: np.ndarray) -> bool:
    """``A x = b`` by Gaussian elimination with partial pivoting in the caller's scratch
    ``M`` (n, n) and solution ``x`` (n,) (``A`` and ``b`` copied in element by element:
    no allocation per basis of the enumeration); ``False`` when a pivot is below
    ``tiny``."""
    n = A.shape[0]
    for i in range(n):
        x[i] = b[i]
        for j in range(n):
            M[i, j] = A[i, j]
    for c in range(n):
        p = c
        best = abs(M[c, c])
        for r in range(c + 1, n):
            if abs(M[r, c]) > best:
                best = abs(M[r, c])
                p = r
        if best <= tiny:
            return False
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
    return True


@njit(cache=True, nogil=True)
def _gram_certifies_full_rank(M: np.ndarray, abs_tol: float, rel_tol: float = 0.0) -> bool:
    """Whether ``M`` (p, q), p <= 4 <= q, certainly has every singular value above
    ``abs_tol`` and above ``rel_tol`` times the largest.

    With ``K = M M'`` (eigenvalues ``l_1 >= ... >= l_p``, trace ``T``):
    ``det K <= l_p l_1^(p-1) <= l_p T^(p-1)``, so ``sigma_min^2 >= det K / T^(p-1)``
    and ``sigma_max^2 <= T``. The bound is used only when ``det K`` is far above its
    rounding error (``1e-9 T^p``); otherwise the caller computes the singular values.
    """
    p, q = M.shape
    K = np.empty((p, p))  # M M' by explicit sums (numba's BLAS binding is slow to compile)
    for i in range(p):
        for j in range(p):
            acc = 0.0
            for c in range(q):
                acc += M[i, c] * M[j, c]
            K[i, j] = acc
    T = 0.0
    for i in range(p):
        T += K[i, i]
    if T <= 0.0:
        return False
    # determinant by elimination with partial pivoting (K is symmetric PSD)
    det = 1.0
    for c in range(p):
        q = c
        for r in range(c + 1, p):
            if abs(K[r, c]) > abs(K[q, c]):
                q = r
        if K[q, c] == 0.0:
            return False
        if q != c:
            for j in range(p):
                K[c, j], K[q, j] = K[q, j], K[c, j]
            det = -det
        det *= K[c, c]
        for r in range(c + 1, p):
            f = K[r, c] / K[c, c]
            for j in range(c, p):
                K[r, j] -= f * K[c, j]
    if not det > 1e-9 * T**p:
        return False
    smin2 = det / T ** (p - 1)
    return smin2 > 4.0 * abs_tol * abs_tol and smin2 > 4.0 * rel_tol * rel_tol * T


# Long by design: one compiled loop over the bases of the vertex enumeration; split
# into calls it compiles and runs slower (issue 15.3 measured every extra kernel).
# size: a compiled (numba) kernel: one loop nest, helpers would cost calls in the hot loop
@njit(cache=True, nogil=True)
def _best_vertex(A: np.ndarray, rhs: np.ndarray, E: np.ndarray, g: int, r: int,
                 scale: float, rank: int) -> tuple[int, float, int]:
    """The best feasible basis: ``A``'s first ``r`` rows (and ``rhs``) hold the
    equalities, the other ``n - r`` rows each active-inequality combination in turn."""
    n = g + 1
    s = n - r  # active inequalities per basis
    idx = np.arange(s)
    tiny = 1e-12 * scale
    feas_tol = 1e-9 * scale
    best = -np.inf
    found = False
    M = np.empty((n, n))  # the elimination's scratch and solution, reused by every basis
    x = np.empty(n)
    # A basis with ``d = 1`` active (index g) is never feasible when every entry is finite
    # and below 1e8 (feas_tol < 0.1): that row (0 ... 0 1 | 1) is never a pivot before the
    # last column (its zeros are skipped, f = 0) and never changed by the elimination, so
    # d comes out exactly 1; then either some lambda_i < 1 - feas_tol fails the bound, or
    # every lambda_i >= 0.9 and their sum, at least 0.9 g >= 1.8, fails the equality row
    # 1' lambda = 1 by far more than feas_tol (entries that finite keep x finite: partial
    # pivoting grows them at most 2^n, each pivot is above ``tiny``). Those C(g, s - 1)
    # bases (15 of 35 for three frictional contacts) are skipped: the same best, found.
    top = g if _abs_max(E) < 1e8 and scale < 1e8 else g + 1
    while True:
        for q in range(s):
            A[r + q, :] = 0.0
            k = idx[q]
            if k < g:  # d - lambda_k = 0
                A[r + q, k] = -1.0
            A[r + q, g] = 1.0  # k == g: d = 1
            rhs[r + q] = 1.0 if k == g else 0.0
        ok = _solve_into(A, rhs, tiny, M, x)
        if ok:
            d = x[g]
            feasible = d <= 1.0 + feas_tol
            for i in range(g):
                if x[i] < d - feas_tol:
                    feasible = False
                    break
            if feasible:
                # equality residual on the original rows: reject inaccurate bases
                for q in range(4):
                    acc = -1.0 if q == 3 else 0.0
                    for j in range(g):
                        acc += E[q, j] * x[j]
                    if abs(acc) > feas_tol:
                        feasible = False
                if feasible and d > best:
                    best = d
                    found = True
        # next combination of s out of top (g + 1, or g without d = 1)
        q = s - 1
        while q >= 0 and idx[q] == top - s + q:
            q -= 1
        if q < 0:
            break
        idx[q] += 1
        for j in range(q + 1, s):
            idx[j] = idx[j - 1] + 1
    if not found:
        return 0, np.nan, rank
    return 1, min(best, 1.0), rank


@njit(cache=True, nogil=True)
def _lp_vertices_full(W: np.ndarray) -> tuple[int, float, int]:
    """:func:`closure_lp_vertices` with the rank from singular values (any ``W``);
    same returns."""
    g = W.shape[1]
    n = g + 1
    f = _unit_factor(_abs_max(W))
    if f != 1.0:
        W = W * f  # exact: d* and the rank's verdict are the same for f W
    E = _equalities(W)
    scale = max(1.0, _abs_max(W))
    tw = 1e-10 * scale
    # full rank certified by a Gram determinant well above rounding (the usual grasp) or,
    # when that is inconclusive, decided by the singular values as matrix_rank does
    if _gram_certifies_full_rank(W, tw, 0.0):
        rank = 3
    else:
        rank = 0
        for v in np.linalg.svd(W)[1]:
            if v > tw:
                rank += 1
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    Eg = E[:, :g].copy()
    if g >= 4 and _gram_certifies_full_rank(Eg, 0.0, 1e-10 * scale):
        r = 4
    else:
        U, sv, Vt = np.linalg.svd(Eg)
        r = 0
        for v in sv:
            if v > 1e-10 * scale * sv[0]:
                r += 1
    if r == 4:
        for q in range(4):  # element-wise: numba's slice copy compiles an error message
            for j in range(n):
                A[q, j] = E[q, j]
        rhs[3] = 1.0
    else:  # dependent rows: keep an orthogonal basis of the row space, check consistency
        ub = U[3, :r].copy()  # U_r' e4
        miss = 1.0 - np.sum(ub * ub)  # |e4 - U_r U_r' e4|^2
        if miss > 1e-14:
            return 1, -np.inf, rank  # W lambda = 0, sum lambda = 1 has no solution
        for i in range(r):
            for j in range(g):
                A[i, j] = sv[i] * Vt[i, j]
            rhs[i] = ub[i]
    return _best_vertex(A, rhs, E, g, r, scale, rank)


@njit(cache=True, nogil=True)
def _lp_vertices_fast(W: np.ndarray) -> tuple[int, float, int]:
    """:func:`closure_lp_vertices` when both Gram certificates hold (the usual grasp),
    else status 2 (the caller runs the full kernel): no SVD, so the default path
    does not compile numba's LAPACK bindings (seconds of cold start)."""
    g = W.shape[1]
    n = g + 1
    f = _unit_factor(_abs_max(W))
    if f != 1.0:
        W = W * f  # as in _lp_vertices_full
    scale = max(1.0, _abs_max(W))
    if g < 4 or not _gram_certifies_full_rank(W, 1e-10 * scale, 0.0):
        return 2, np.nan, 0
    E = _equalities(W)
    Eg = E[:, :g].copy()
    if not _gram_certifies_full_rank(Eg, 0.0, 1e-10 * scale):
        return 2, np.nan, 0
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    for q in range(4):
        for j in range(n):
            A[q, j] = E[q, j]
    rhs[3] = 1.0
    return _best_vertex(A, rhs, E, g, 4, scale, 3)


def closure_lp_vertices(W: np.ndarray) -> tuple[int, float, int]:
    """Optimal ``d*`` of the closure LP for generators ``W`` (3, g), 2 <= g <= 10,
    C-ordered and writeable.

    The compiled fast path where the Gram determinants certify full rank, else
    the full kernel (singular values; compiled on first need only).

    Returns
    -------
    status : int
        1: solved (``d*`` is the optimum, ``-inf`` when the equalities have
        no solution); 0: no basis passed the feasibility check (rounding):
        use the LP.
    d : float
        ``d*`` when ``status == 1``.
    rank : int
        Rank of ``W`` (singular values above :func:`rank_tolerance` of ``max |W|``:
        ``1e-10 max(1, max |W|)``, relative below 0.5; as
        ``numpy.linalg.matrix_rank`` with that tolerance).
    """
    status, d, rank = _lp_vertices_fast(W)
    if status == 2:
        return _lp_vertices_full(W)
    return status, d, rank


@njit(cache=True, nogil=True)
def closure_lp_vertices_batch(W: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`closure_lp_vertices` of each ``W[i]`` (B, 3, g): status, d, rank arrays (B,)."""
    B = W.shape[0]
    status = np.zeros(B, dtype=np.int64)
    d = np.full(B, np.nan)
    rank = np.zeros(B, dtype=np.int64)
    for i in range(B):
        status[i], d[i], rank[i] = _lp_vertices_full(np.ascontiguousarray(W[i]))
    return status, d, rank


@njit(cache=True, nogil=True)
def contact_wrenches(points: np.ndarray, normals: np.ndarray, mu: np.ndarray,
                     origin: np.ndarray, scale: float, frictionless: bool) -> np.ndarray:
    """:meth:`graspopt.Grasp.primitive_wrenches` ``(scaled=True)`` compiled, shape (3, g):
    the same operations in the same order (``n``, or ``n + mu t`` then ``n - mu t`` per
    contact with ``t = rot90(n)``; moment ``r_x f_y - r_y f_x`` divided by ``scale``)."""
    k = points.shape[0]
    per = 1 if frictionless else 2
    W = np.empty((3, k * per))
    for j in range(k):
        nx, ny = normals[j, 0], normals[j, 1]
        rx, ry = points[j, 0] - origin[0], points[j, 1] - origin[1]
        for e in range(per):
            if frictionless:
                fx, fy = nx, ny
            else:
                sg = 1.0 if e == 0 else -1.0
                tx, ty = -ny, nx
                fx, fy = nx + sg * mu[j] * tx, ny + sg * mu[j] * ty
            c = j * per + e
            W[0, c] = fx
            W[1, c] = fy
            W[2, c] = (rx * fy - ry * fx) / scale
    return W


@njit(cache=True, nogil=True)
def _closure_of_contacts_fast(points, normals, mu, origin, scale, frictionless):
    W = contact_wrenches(points, normals, mu, origin, scale, frictionless)
    status, d, rank = _lp_vertices_fast(W)
    return status, d, rank, W


def closure_of_contacts(points, normals, mu, origin, scale, frictionless):
    """:func:`closure_lp_vertices` of :func:`contact_wrenches` (one compiled call on
    the usual grasp): status, d, rank and the generators W."""
    status, d, rank, W = _closure_of_contacts_fast(points, normals, mu, origin, scale,
                                                   frictionless)
    if status == 2:
        status, d, rank = _lp_vertices_full(W)
    return status, d, rank, W
