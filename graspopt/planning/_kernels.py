"""Compiled kernels of segment certification and screening (numba, cached on disk),
for the self-collision obstacle alone (no objects).

They take the same decisions as the array code of :mod:`.certify` (the same
pieces, the same bounds, the same arithmetic, piece by piece and depth first
instead of breadth first), and stop a segment at its first failing piece.
The hand enters through :class:`graspopt.hand.clearance.TipKernel`'s constants
``ax, ay, beta, lf``.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit

_NX = (1, 2, 0)


@njit(cache=True, inline="always")
def _dists(t0, t1, t2, ax, ay, beta, lf, out):
    """Fingertip centre distances D_01, D_12, D_20 at joint angles (t0, t1, t2)."""
    x0 = ax[0] + lf * math.cos(t0 + beta[0])
    y0 = ay[0] + lf * math.sin(t0 + beta[0])
    x1 = ax[1] + lf * math.cos(t1 + beta[1])
    y1 = ay[1] + lf * math.sin(t1 + beta[1])
    x2 = ax[2] + lf * math.cos(t2 + beta[2])
    y2 = ay[2] + lf * math.sin(t2 + beta[2])
    out[0] = math.hypot(x0 - x1, y0 - y1)
    out[1] = math.hypot(x1 - x2, y1 - y2)
    out[2] = math.hypot(x2 - x0, y2 - y0)


@njit(cache=True, inline="always")
def _piece_count(V, lf, dmax, contact, typical, L, M):
    """Fill the bounds L, M of a segment with increments V; return its initial pieces:
    as many as the second-order bound needs to prove ``typical`` in one pass (1 to 64)."""
    mmax = 0.0
    for c in range(3):
        a = abs(V[c])
        an = abs(V[_NX[c]])
        L[c] = lf * (a + an)
        M[c] = 2 * dmax[c] * lf * (a * a + an * an)
        mmax = max(mmax, M[c])
    kf = math.ceil(math.sqrt(mmax * (1.0 / (16.0 * max(contact, 1e-9) * typical))))
    return int(min(max(kf, 1.0), 64.0))


@njit(cache=True, inline="always")
def _push_pieces(a, V, dB, k, L, M, ax, ay, beta, lf, st_s, st_h, st_dep, st_hL, st_hM,
                 st_d0, st_d1):
    """Push the k equal pieces of a segment (the first on top); return the stack size."""
    h = 1.0 / k
    top = 0
    for i in range(k - 1, -1, -1):  # pushed in reverse: popped in order
        s = i * h
        _dists(a[0] + s * V[0], a[1] + s * V[1], a[2] + s * V[2], ax, ay, beta, lf,
               st_d0[top])
        st_s[top] = s
        st_h[top] = h
        st_dep[top] = 0
        for c in range(3):
            st_hL[top, c] = (0.5 * h) * L[c]
            st_hM[top, c] = (0.125 * h * h) * M[c]
            st_d1[top, c] = dB[c] if i == k - 1 else 0.0
        top += 1
    for j in range(top - 1):  # piece i ends where piece i + 1 starts
        for c in range(3):
            st_d1[j + 1, c] = st_d0[j, c]
    return top


@njit(cache=True, inline="always")
def _piece_state(top, need, st_hL, st_hM, st_d0, st_d1):
    """(open: some channel's lower bound <= need, bad: some end value <= need)."""
    is_open = False
    bad = False
    for c in range(3):
        d0 = st_d0[top, c]
        d1 = st_d1[top, c]
        dmin = min(d0, d1)
        lower = max(0.5 * (d0 + d1) - st_hL[top, c],
                    math.sqrt(max(dmin * dmin - st_hM[top, c], 0.0)))
        if lower <= need:
            is_open = True
        if dmin <= need:
            bad = True
    return is_open, bad


@njit(cache=True, inline="always")
def _split_piece(top, a, V, ax, ay, beta, lf, dm, st_s, st_h, st_dep, st_hL, st_hM, st_d0,
                 st_d1):
    """Replace the piece at ``top`` by its halves, the left one on top."""
    hh = 0.5 * st_h[top]
    sm = st_s[top] + hh
    _dists(a[0] + sm * V[0], a[1] + sm * V[1], a[2] + sm * V[2], ax, ay, beta, lf, dm)
    dep = st_dep[top] + 1
    st_s[top + 1] = sm
    st_h[top + 1] = hh
    st_dep[top + 1] = dep
    st_h[top] = hh
    st_dep[top] = dep
    for c in range(3):
        hL = 0.5 * st_hL[top, c]
        hM = 0.25 * st_hM[top, c]
        st_hL[top + 1, c] = hL
        st_hM[top + 1, c] = hM
        st_hL[top, c] = hL
        st_hM[top, c] = hM
        st_d0[top + 1, c] = dm[c]
        st_d1[top + 1, c] = st_d1[top, c]
        st_d1[top, c] = dm[c]


@njit(cache=True)
def certify_work(max_depth):
    """The work arrays of :func:`segment_certified` for ``max_depth`` halvings: a tuple
    (piece stack of parameters, lengths, depths, half Lipschitz and second-order terms,
    start and end distances; then 3-vectors for a midpoint's and the end's distances,
    the increments and the two bounds), views of two allocations."""
    cap = 64 + 2 * (max_depth + 2)
    f = np.empty(14 * cap + 15)
    dep = np.empty(cap, np.int64)
    c3 = 3 * cap
    hL = f[2 * cap:2 * cap + c3].reshape((cap, 3))
    hM = f[2 * cap + c3:2 * cap + 2 * c3].reshape((cap, 3))
    d0 = f[2 * cap + 2 * c3:2 * cap + 3 * c3].reshape((cap, 3))
    d1 = f[2 * cap + 3 * c3:2 * cap + 4 * c3].reshape((cap, 3))
    v = 14 * cap
    return (f[0:cap], f[cap:2 * cap], dep, hL, hM, d0, d1, f[v:v + 3], f[v + 3:v + 6],
            f[v + 6:v + 9], f[v + 9:v + 12], f[v + 12:v + 15])


@njit(cache=True, inline="always")
def segment_certified(a, b, ax, ay, beta, lf, contact, dmax, need, max_depth, typical, work):
    """Whether the segment ``a -> b`` (3,) keeps every pair distance > ``need`` (m):
    its pieces depth first, failing at the first piece with an end at or below ``need``
    or still open at ``max_depth`` halvings (``work``: :func:`certify_work`)."""
    st_s, st_h, st_dep, st_hL, st_hM, st_d0, st_d1, dm, dB, V, L, M = work
    for c in range(3):
        V[c] = b[c] - a[c]
    k = _piece_count(V, lf, dmax, contact, typical, L, M)
    _dists(b[0], b[1], b[2], ax, ay, beta, lf, dB)
    top = _push_pieces(a, V, dB, k, L, M, ax, ay, beta, lf, st_s, st_h, st_dep, st_hL, st_hM,
                       st_d0, st_d1)
    while top > 0:
        top -= 1
        is_open, bad = _piece_state(top, need, st_hL, st_hM, st_d0, st_d1)
        if not is_open:
            continue
        if bad or st_dep[top] >= max_depth:
            return False
        _split_piece(top, a, V, ax, ay, beta, lf, dm, st_s, st_h, st_dep, st_hL, st_hM, st_d0,
                     st_d1)
        top += 2
    return True


@njit(cache=True)
def certify_pairs(A, B, ax, ay, beta, lf, contact, dmax, margin, max_depth, typical, ok):
    """``ok[k] &= segment A[k] -> B[k] keeps every pair distance > contact + margin``
    (see :func:`.certify.certify_segments` for the bounds): the pieces of a segment
    depth first, the segment failing at its first piece with an end at or below the
    margin or still open at ``max_depth`` halvings."""
    work = certify_work(max_depth)
    need = contact + margin
    for q in range(A.shape[0]):
        if ok[q]:
            ok[q] = segment_certified(A[q], B[q], ax, ay, beta, lf, contact, dmax, need,
                                      max_depth, typical, work)


@njit(cache=True)
def screen_pairs(A, B, s, ax, ay, beta, lf, contact, tau, out):
    """``out[k]``: the self-collision clearance exceeds ``tau`` at every ``A[k] + s_j
    (B[k] - A[k])`` (a sampled filter, not a proof)."""
    d = np.empty(3)
    for q in range(A.shape[0]):
        v0 = B[q, 0] - A[q, 0]
        v1 = B[q, 1] - A[q, 1]
        v2 = B[q, 2] - A[q, 2]
        good = True
        for j in range(s.shape[0]):
            _dists(A[q, 0] + s[j] * v0, A[q, 1] + s[j] * v1, A[q, 2] + s[j] * v2,
                   ax, ay, beta, lf, d)
            if min(d[0], min(d[1], d[2])) - contact <= tau:
                good = False
                break
        out[q] = good


@njit(cache=True, inline="always")
def _seg_free(a0, a1, a2, v0, v1, v2, s, ax, ay, beta, lf, contact, tau, d):
    for j in range(s.shape[0]):
        _dists(a0 + s[j] * v0, a1 + s[j] * v1, a2 + s[j] * v2, ax, ay, beta, lf, d)
        if min(d[0], min(d[1], d[2])) - contact <= tau:
            return False
    return True


@njit(cache=True)
def chord_costs(W, euclid, s, ax, ay, beta, lf, contact, tau):
    """The cost matrix (m, m) of a waypoint sequence W (m, 3): consecutive segments at
    their cost, chords ``i < j - 1`` at theirs where they pass the sampled screen at
    ``tau`` (:func:`screen_pairs`), ``inf`` elsewhere."""
    m = W.shape[0]
    C = np.full((m, m), np.inf)
    d = np.empty(3)
    for i in range(m - 1):
        for j in range(i + 1, m):
            v0 = W[j, 0] - W[i, 0]
            v1 = W[j, 1] - W[i, 1]
            v2 = W[j, 2] - W[i, 2]
            if j > i + 1 and not _seg_free(W[i, 0], W[i, 1], W[i, 2], v0, v1, v2, s, ax, ay,
                                           beta, lf, contact, tau, d):
                continue
            if euclid:
                C[i, j] = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
            else:
                C[i, j] = max(abs(v0), max(abs(v1), abs(v2)))
    return C


@njit(cache=True)
def cheapest_chain(C):
    """The cheapest path 0 -> m - 1 through the upper-triangular costs C (m, m) by
    dynamic programming (ties: the lowest predecessor): (node indices, its cost)."""
    m = C.shape[0]
    best = np.full(m, np.inf)
    best[0] = 0.0
    prev = np.zeros(m, np.int64)
    for t in range(1, m):
        bi = 0
        bv = best[0] + C[0, t]
        for u in range(1, t):
            v = best[u] + C[u, t]
            if v < bv:
                bv = v
                bi = u
        prev[t] = bi
        best[t] = bv
    n = 1
    q = m - 1
    while q != 0:
        q = prev[q]
        n += 1
    path = np.empty(n, np.int64)
    q = m - 1
    for k in range(n - 1, -1, -1):
        path[k] = q
        q = prev[q]
    return path, best[m - 1]


@njit(cache=True)
def in_range(A, B, lo, hi, eps, out):
    """``out[k]``: the motion ``A[k] -> B[k]`` keeps every joint in ``[lo, hi]`` modulo
    ``2 pi`` (:meth:`.cspace.CSpace.segments_in_range`)."""
    two_pi = 2.0 * math.pi
    for q in range(A.shape[0]):
        good = True
        for c in range(A.shape[1]):
            a = A[q, c]
            b = B[q, c]
            if not (lo - eps <= a <= hi + eps and lo - eps <= b <= hi + eps):
                shift = two_pi * math.floor((a - (lo - eps)) / two_pi)
                a -= shift
                b -= shift
                if not (a <= hi + eps and lo - eps <= b <= hi + eps):
                    good = False
                    break
        out[q] = good


@njit(cache=True)
def move_points(W, idx, X, steps, s, ax, ay, beta, lf, contact, tau):
    """Move each waypoint ``W[idx[q]]`` towards ``X[q]`` by the first fraction of
    ``steps`` whose two segments pass the sampled screen at ``tau``, in place (the
    moved points' neighbours are not moved: ``idx`` skips every other point)."""
    d = np.empty(3)
    c = np.empty(3)
    for q in range(idx.shape[0]):
        i = idx[q]
        for f in steps:
            for k in range(3):
                c[k] = W[i, k] + f * (X[q, k] - W[i, k])
            if _seg_free(W[i - 1, 0], W[i - 1, 1], W[i - 1, 2], c[0] - W[i - 1, 0],
                         c[1] - W[i - 1, 1], c[2] - W[i - 1, 2], s, ax, ay, beta, lf,
                         contact, tau, d) and \
                    _seg_free(c[0], c[1], c[2], W[i + 1, 0] - c[0], W[i + 1, 1] - c[1],
                              W[i + 1, 2] - c[2], s, ax, ay, beta, lf, contact, tau, d):
                for k in range(3):
                    W[i, k] = c[k]
                break


@njit(cache=True)
def best_route(D, P, iS, iG, cS, cG):
    """The cheapest ``cS[a] + D[iS[a], iG[b]] + cG[b]`` (ties: the first in row-major
    order) and its node chain iS[a] -> ... -> iG[b] along the predecessors ``P[iS[a]]``;
    an empty chain when nothing is finite."""
    bu, bv = 0, 0
    best = np.inf
    for a in range(iS.shape[0]):
        for b in range(iG.shape[0]):
            t = (cS[a] + np.float64(D[iS[a], iG[b]])) + cG[b]
            if t < best:
                best = t
                bu, bv = a, b
    if not np.isfinite(best):
        return np.empty(0, np.int64)
    u, v = iS[bu], iG[bv]
    n = 1
    q = v
    while q != u:
        q = P[u, q]
        n += 1
    out = np.empty(n, np.int64)
    q = v
    for k in range(n - 1, -1, -1):
        out[k] = q
        q = P[u, q]
    return out
