"""Compiled ring kernels: normalisation, and a conservative test that a ring is simple.

Segments are registered in the cells of a uniform grid that they pass through
(column by column, padded), and pairs sharing a cell are tested with
orientation predicates. The answer is one-sided: True means every pair was
decided with a margin (no two non-adjacent edges meet, adjacent edges share
only their vertex); False means an intersection *or* a case too close to call,
and the caller then asks GEOS, which also explains what is wrong.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .._libm import atan2


@njit(cache=True)
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(cache=True)
def _cells_of(x0, y0, x1, y1, lox, loy, cw, ch, G, pad, out, write, k):
    """Append the grid cells the segment passes through (padded) to out[k:] (only
    count them unless ``write``: one compiled signature for both passes)."""
    xa, xb = min(x0, x1), max(x0, x1)
    c0 = max(0, min(G - 1, int((xa - pad - lox) / cw)))
    c1 = max(0, min(G - 1, int((xb + pad - lox) / cw)))
    for c in range(c0, c1 + 1):
        # the segment's y-range over this column's x-range
        sx0 = max(xa, lox + c * cw)
        sx1 = min(xb, lox + (c + 1) * cw)
        if x1 != x0:
            ya = y0 + (sx0 - x0) / (x1 - x0) * (y1 - y0)
            yb = y0 + (sx1 - x0) / (x1 - x0) * (y1 - y0)
        else:
            ya, yb = y0, y1
        lo_y, hi_y = min(ya, yb), max(ya, yb)
        r0 = max(0, min(G - 1, int((lo_y - pad - loy) / ch)))
        r1 = max(0, min(G - 1, int((hi_y + pad - loy) / ch)))
        for r in range(r0, r1 + 1):
            if write:
                out[k] = c * G + r
            k += 1
    return k


@njit(cache=True)
def convex_once(V, rel_tol):
    """Whether the ring turns left at every vertex, each turn clearly (``|u x v| >
    rel_tol |u| |v|``), and turns once in all (total 2 pi): then it is a simple convex
    polygon (an O(n) test before the grid; a pentagram turns twice). A kernel of its
    own: convex objects never compile the grid test."""
    n = V.shape[0]
    total = 0.0
    for i in range(n):
        p = i - 1 if i > 0 else n - 1
        q = i + 1 if i < n - 1 else 0
        ux, uy = V[i, 0] - V[p, 0], V[i, 1] - V[p, 1]
        vx, vy = V[q, 0] - V[i, 0], V[q, 1] - V[i, 1]
        cr = ux * vy - uy * vx
        if not cr > rel_tol * np.sqrt((ux * ux + uy * uy) * (vx * vx + vy * vy)):
            return False
        total += atan2(cr, ux * vx + uy * vy)
    return abs(total - 2.0 * np.pi) < 1e-6


# size: a compiled (numba) kernel: the sweep's event loop in one body
@njit(cache=True)
def rings_are_valid(V: np.ndarray, NX: np.ndarray, RG: np.ndarray, nring: int,
                    rel_tol: float, grid: float) -> bool:
    """Whether the closed rings stacked in ``V (n, 2)`` (``NX[i]``: the vertex after
    ``i`` on its ring; ``RG[i]``: its ring, 0 the exterior, ``nring`` rings) are
    certainly a valid polygon (see the module doc): every ring simple; two rings meet
    only at shared vertices (exactly equal coordinates), where they touch without
    crossing; every hole inside the exterior and outside the other holes; and the
    interior connected (the rings touch as a forest: no two rings joined twice, directly
    or through others). False: invalid *or* too close to call (the caller asks GEOS).

    ``rel_tol``: orientations below ``rel_tol * size^2`` are too close to call (1e-10);
    ``grid``: cells per side over ``sqrt(n)`` (1). Pass both: numba's defaults cost
    more than the test itself on small rings.
    """
    n = V.shape[0]
    if n < 3:
        return False
    lox, loy, hix, hiy = np.inf, np.inf, -np.inf, -np.inf
    for i in range(n):  # loops, not .min(): numba's reductions compile for seconds
        lox, loy = min(lox, V[i, 0]), min(loy, V[i, 1])
        hix, hiy = max(hix, V[i, 0]), max(hiy, V[i, 1])
    w = hix - lox
    h = hiy - loy
    size = np.sqrt(w * w + h * h)
    if not size > 0:
        return False
    G = max(1, int(grid * np.sqrt(n)))
    cw = max(w, 1e-300) / G * (1 + 1e-12)
    ch = max(h, 1e-300) / G * (1 + 1e-12)
    pad = 1e-9 * size
    # two passes: count the registrations per cell, then fill them (CSR by cell); typed
    # flags and zero, not literals, so that _cells_of compiles once
    no, yes, zero = n < 0, n >= 0, np.int64(0)
    count = np.zeros(G * G + 1, dtype=np.int64)
    buf = np.empty(4 * G + 8, dtype=np.int64)
    one = np.empty(n, dtype=np.int64)  # the cell of a segment within one cell, else -1
    icw, ich = 1.0 / cw, 1.0 / ch
    for i in range(n):
        j = NX[i]
        # most segments of a fine boundary lie in one cell, padding included
        c0 = max(0, min(G - 1, int((min(V[i, 0], V[j, 0]) - pad - lox) * icw)))
        c1 = max(0, min(G - 1, int((max(V[i, 0], V[j, 0]) + pad - lox) * icw)))
        r0 = max(0, min(G - 1, int((min(V[i, 1], V[j, 1]) - pad - loy) * ich)))
        r1 = max(0, min(G - 1, int((max(V[i, 1], V[j, 1]) + pad - loy) * ich)))
        if c0 == c1 and r0 == r1:
            one[i] = c0 * G + r0
            count[one[i] + 1] += 1
            continue
        one[i] = -1
        m = _cells_of(V[i, 0], V[i, 1], V[j, 0], V[j, 1], lox, loy, cw, ch, G, pad, buf, no, zero)
        if m > buf.shape[0]:
            buf = np.empty(2 * m, dtype=np.int64)
        _cells_of(V[i, 0], V[i, 1], V[j, 0], V[j, 1], lox, loy, cw, ch, G, pad, buf, yes, zero)
        for t in range(m):
            count[buf[t] + 1] += 1
    for c in range(G * G):
        count[c + 1] += count[c]
    total = count[G * G]
    seg = np.empty(total, dtype=np.int64)
    fill = np.empty(G * G, dtype=np.int64)
    for c in range(G * G):
        fill[c] = count[c]
    for i in range(n):
        if one[i] >= 0:
            seg[fill[one[i]]] = i
            fill[one[i]] += 1
            continue
        j = NX[i]
        m = _cells_of(V[i, 0], V[i, 1], V[j, 0], V[j, 1], lox, loy, cw, ch, G, pad, buf, yes,
                      zero)
        for t in range(m):
            seg[fill[buf[t]]] = i
            fill[buf[t]] += 1
    tol = rel_tol * size * size
    # rings touching at shared vertices: a union-find over the rings (a second join of
    # two joined rings closes a loop that cuts the interior, or is too close to call)
    PV = np.empty(n, dtype=np.int64)
    for i in range(n):
        PV[NX[i]] = i
    uf = np.empty(max(nring, 1), dtype=np.int64)
    for k in range(uf.shape[0]):
        uf[k] = k
    for cc in range(G * G):
        s, e = count[cc], count[cc + 1]
        for p in range(s, e):
            a = seg[p]
            a1 = NX[a]
            for q in range(p + 1, e):
                b = seg[q]
                b1 = NX[b]
                if a == b:
                    continue
                if b == a1 or a == b1:  # adjacent: they must not fold back on each other
                    if b == a1:
                        sx, sy = V[a1, 0], V[a1, 1]
                        px, py, qx, qy = V[a, 0], V[a, 1], V[b1, 0], V[b1, 1]
                    else:
                        sx, sy = V[b1, 0], V[b1, 1]
                        px, py, qx, qy = V[b, 0], V[b, 1], V[a1, 0], V[a1, 1]
                    cr = _orient(sx, sy, px, py, qx, qy)
                    dt = (px - sx) * (qx - sx) + (py - sy) * (qy - sy)
                    if abs(cr) <= tol and dt > 0:
                        return False
                    continue
                ax, ay, bx, by = V[a, 0], V[a, 1], V[a1, 0], V[a1, 1]
                cx, cy, dx, dy = V[b, 0], V[b, 1], V[b1, 0], V[b1, 1]
                # bounding boxes apart (with a margin): no contact
                if max(ax, bx) < min(cx, dx) - pad or max(cx, dx) < min(ax, bx) - pad or \
                        max(ay, by) < min(cy, dy) - pad or max(cy, dy) < min(ay, by) - pad:
                    continue
                if nring > 1 and RG[a] != RG[b]:
                    # segments of two rings sharing one end exactly: they meet there only
                    # unless they run on along each other
                    sa = -1
                    if ax == cx and ay == cy:
                        sa, sb = a, b
                    elif ax == dx and ay == dy:
                        sa, sb = a, b1
                    elif bx == cx and by == cy:
                        sa, sb = a1, b
                    elif bx == dx and by == dy:
                        sa, sb = a1, b1
                    if sa >= 0:
                        pa = a1 if sa == a else a
                        pb = b1 if sb == b else b
                        if V[pa, 0] == V[pb, 0] and V[pa, 1] == V[pb, 1]:
                            return False  # the same segment in two rings
                        sx, sy = V[sa, 0], V[sa, 1]
                        cr = _orient(sx, sy, V[pa, 0], V[pa, 1], V[pb, 0], V[pb, 1])
                        dt = (V[pa, 0] - sx) * (V[pb, 0] - sx) + (V[pa, 1] - sy) * \
                            (V[pb, 1] - sy)
                        if abs(cr) <= tol and dt > 0:
                            return False
                        ci = max(0, min(G - 1, int((sx - lox) / cw)))
                        cj = max(0, min(G - 1, int((sy - loy) / ch)))
                        if sa == a and sb == b and cc == ci * G + cj:
                            # the shared vertex, once (a and b start there; in its own
                            # cell): the rings must not cross there, and join once
                            if not _touch_ok(V, a, b, PV, NX):
                                return False
                            ra, rb = RG[a], RG[b]
                            while uf[ra] != ra:
                                ra = uf[ra]
                            while uf[rb] != rb:
                                rb = uf[rb]
                            if ra == rb:
                                return False
                            uf[ra] = rb
                        continue
                o1 = _orient(ax, ay, bx, by, cx, cy)
                o2 = _orient(ax, ay, bx, by, dx, dy)
                o3 = _orient(cx, cy, dx, dy, ax, ay)
                o4 = _orient(cx, cy, dx, dy, bx, by)
                if abs(o1) <= tol or abs(o2) <= tol or abs(o3) <= tol or abs(o4) <= tol:
                    # too close to call (touching, collinear, or nearly): ask GEOS
                    if (o1 > tol and o2 > tol) or (o1 < -tol and o2 < -tol) or \
                            (o3 > tol and o4 > tol) or (o3 < -tol and o4 < -tol):
                        continue  # clearly on one side of the other's line
                    return False
                if (o1 > 0) != (o2 > 0) and (o3 > 0) != (o4 > 0):
                    return False  # a proper crossing
    if nring <= 1:
        return True
    # no crossings: each hole lies wholly inside or outside each other ring. A ray to +x
    # from the middle of each hole's first edge counts the crossings of every ring (a
    # parity per ring; the grid row of the ray only, each segment once)
    par = np.zeros(nring, dtype=np.int64)
    stamp = np.empty(n, dtype=np.int64)  # loops, not np.full: quicker to compile
    first = np.empty(nring, dtype=np.int64)
    for k in range(nring):
        first[k] = -1
    for i in range(n):
        stamp[i] = -1
        if first[RG[i]] < 0:
            first[RG[i]] = i
    for k in range(1, nring):
        i0 = first[k]
        if i0 < 0:
            return False
        i1 = NX[i0]
        px, py = 0.5 * (V[i0, 0] + V[i1, 0]), 0.5 * (V[i0, 1] + V[i1, 1])
        for r in range(nring):
            par[r] = 0
        ci = max(0, min(G - 1, int((px - lox) / cw)))
        rj = max(0, min(G - 1, int((py - loy) / ch)))
        for c in range(ci, G):
            cc = c * G + rj
            for p in range(count[cc], count[cc + 1]):
                a = seg[p]
                if stamp[a] == k or RG[a] == k:
                    continue
                stamp[a] = k
                a1 = NX[a]
                ya, yb = V[a, 1], V[a1, 1]
                if (ya > py) == (yb > py):
                    continue
                # the edge crosses the ray's line: right of the point? (orientation)
                o = _orient(V[a, 0], V[a, 1], V[a1, 0], V[a1, 1], px, py)
                if abs(o) <= tol:
                    return False
                if (o > 0) == (yb > ya):
                    par[RG[a]] += 1
        if par[0] % 2 == 0:
            return False  # outside the exterior
        for r in range(1, nring):
            if r != k and par[r] % 2 == 1:
                return False  # inside another hole
    return True


@njit(cache=True)
def _touch_ok(V, a, b, PV, NX):
    """Two rings through the vertex ``V[a] == V[b]`` touch without crossing: b's two
    edges there lie in the same one of the two sectors that a's edges bound."""
    sx, sy = V[a, 0], V[a, 1]
    al = atan2(V[PV[a], 1] - sy, V[PV[a], 0] - sx)
    t2 = (atan2(V[NX[a], 1] - sy, V[NX[a], 0] - sx) - al) % (2.0 * np.pi)
    u1 = (atan2(V[PV[b], 1] - sy, V[PV[b], 0] - sx) - al) % (2.0 * np.pi)
    u2 = (atan2(V[NX[b], 1] - sy, V[NX[b], 0] - sx) - al) % (2.0 * np.pi)
    return (u1 < t2) == (u2 < t2) and u1 > 0.0 and u2 > 0.0


@njit(cache=True)
def ring_is_simple(V: np.ndarray, rel_tol: float, grid: float) -> bool:
    """Whether the closed ring ``V (n, 2)`` is certainly simple: :func:`rings_are_valid`
    on the one ring (callers try :func:`convex_once` first)."""
    n = V.shape[0]
    if n < 3:
        return False
    NX = np.empty(n, dtype=np.int64)
    for i in range(n):
        NX[i] = i + 1 if i + 1 < n else 0
    return rings_are_valid(V, NX, NX, 1, rel_tol, grid)


@njit(cache=True)
def clean_ring(V, tol, rel):
    """Drop repeated consecutive vertices (closer than ``tol``, the closing one too) and
    then, repeatedly, vertices where the boundary runs straight on (``|u x v| <= rel
    |u| |v|`` with ``u . v > 0``); spikes are kept. Returns the kept vertices."""
    n = V.shape[0]
    keep = np.empty(n, dtype=np.bool_)
    m = np.int64(0)
    for i in range(n):
        j = i - 1 if i > 0 else n - 1
        ex, ey = V[i, 0] - V[j, 0], V[i, 1] - V[j, 1]
        keep[i] = ex * ex + ey * ey > tol * tol
        m += keep[i]
    if m == 0:
        W = np.empty((1, 2))
        W[0, 0], W[0, 1] = V[0, 0], V[0, 1]
        return W, 1
    W = np.empty((m, 2))
    k = np.int64(0)
    for i in range(n):
        if keep[i]:
            W[k, 0], W[k, 1] = V[i, 0], V[i, 1]
            k += 1
    distinct = m
    if distinct < 3:
        return W, distinct
    while W.shape[0] >= 3:
        m = W.shape[0]
        straight = np.zeros(m, dtype=np.bool_)
        any_ = np.bool_(False)
        for i in range(m):
            p = i - 1 if i > 0 else m - 1
            q = i + 1 if i < m - 1 else 0
            ux, uy = W[i, 0] - W[p, 0], W[i, 1] - W[p, 1]
            vx, vy = W[q, 0] - W[i, 0], W[q, 1] - W[i, 1]
            cr = ux * vy - uy * vx
            dt = ux * vx + uy * vy
            uv = np.sqrt((ux * ux + uy * uy) * (vx * vx + vy * vy))
            if abs(cr) <= rel * uv + 1e-300 and dt > 0:
                straight[i] = True
                any_ = np.bool_(True)
        if not any_:
            break
        k = np.int64(0)
        for i in range(m):  # compact in place (no boolean indexing: slow to compile)
            if not straight[i]:
                W[k, 0], W[k, 1] = W[i, 0], W[i, 1]
                k += 1
        W = W[:k]
    return W, distinct


@njit(cache=True)
def segment_arrays(V, starts):
    """The boundary's segments from its rings stacked in ``V (E, 2)``, ring k being
    ``V[starts[k]:starts[k + 1]]``: directions, squared lengths, inward normals (left),
    ring ids, the next segment, and whether each starts at a reflex vertex."""
    E = V.shape[0]
    D = np.empty((E, 2))
    L2 = np.empty(E)
    N = np.empty((E, 2))
    ring = np.empty(E, dtype=np.int64)
    nxt = np.empty(E, dtype=np.int64)
    reflex = np.empty(E, dtype=np.bool_)
    for k in range(starts.shape[0] - 1):
        s, e = starts[k], starts[k + 1]
        for i in range(s, e):
            j = i + 1 if i + 1 < e else s
            dx, dy = V[j, 0] - V[i, 0], V[j, 1] - V[i, 1]
            D[i, 0], D[i, 1] = dx, dy
            L2[i] = dx * dx + dy * dy
            ln = np.sqrt(L2[i])
            N[i, 0], N[i, 1] = -dy / ln, dx / ln
            ring[i] = k
            nxt[i] = j
    for k in range(starts.shape[0] - 1):
        s, e = starts[k], starts[k + 1]
        for i in range(s, e):
            p = i - 1 if i > s else e - 1
            reflex[i] = D[p, 0] * D[i, 1] < D[p, 1] * D[i, 0]  # the boundary turns right
    return D, L2, N, ring, nxt, reflex


@njit(cache=True)
def ring_stats(V):
    """One pass over a ring: all finite?, its bounding box and its signed area (m^2).

    The area is summed relative to the first vertex (a local origin), so that it keeps
    its digits far from the global origin (a 10 cm square at 1e7 m)."""
    n = V.shape[0]
    xmin = ymin = np.inf
    xmax = ymax = -np.inf
    finite = np.bool_(True)
    a2 = 0.0
    ox, oy = V[0, 0], V[0, 1]
    for i in range(n):
        x, y = V[i, 0], V[i, 1]
        if not (np.isfinite(x) and np.isfinite(y)):
            finite = np.bool_(False)
        xmin, xmax = min(xmin, x), max(xmax, x)
        ymin, ymax = min(ymin, y), max(ymax, y)
        j = i + 1 if i + 1 < n else 0
        a2 += (x - ox) * (V[j, 1] - oy) - (V[j, 0] - ox) * (y - oy)
    return finite, xmin, ymin, xmax, ymax, 0.5 * a2


@njit(cache=True)
def prepare_ring(V, scale, max_coord, rel_coincident, rel_straight, orient=0.0):
    """:func:`ring_stats` then, when the ring is finite and within ``max_coord``,
    :func:`clean_ring` with ``tol = rel_coincident * scale`` (``scale <= 0``: the ring's
    own size) and ``rel = rel_straight``: one call for the common path. Returns the
    stats and the cleaned ring with its count of distinct vertices (the ring itself
    and -1 when it was not cleaned). ``orient`` 1 (-1): the cleaned ring is reversed
    when its signed area is negative (positive), so that it comes out counter-clockwise
    (clockwise); the area returned is the ring's as given."""
    finite, x0, y0, x1, y1, area = ring_stats(V)
    if not finite or max(-x0, -y0, x1, y1) > max_coord:
        return finite, x0, y0, x1, y1, area, V, np.int64(-1)
    if not scale > 0:
        scale = np.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2)
        if not scale > 0:
            scale = 1.0
    W, distinct = clean_ring(V, rel_coincident * scale, rel_straight)
    if orient * area < 0.0:
        m = W.shape[0]
        for i in range(m // 2):  # in place: W is the cleaning's own array, never V
            j = m - 1 - i
            ax, ay = W[i, 0], W[i, 1]
            W[i, 0], W[i, 1] = W[j, 0], W[j, 1]
            W[j, 0], W[j, 1] = ax, ay
    return finite, x0, y0, x1, y1, area, W, distinct


@njit(cache=True)
def inside_far(P: np.ndarray, A: np.ndarray, nxt: np.ndarray, dist: np.ndarray,
               rel: float) -> np.ndarray:
    """Whether points ``P`` (n, 2) lie inside the rings of segment starts ``A`` (E, 2)
    (segment ``e`` runs to ``A[nxt[e]]``): the parity of a rightward ray's crossings
    (half-open in y, the vertices exact), for points whose boundary distance ``dist``
    (n,) (m) exceeds ``rel`` times the largest coordinate of the point and rings (there
    the ray's crossing abscissae are far beyond their rounding, so the parity is the
    closed polygon's covers); 2 for the others (the caller asks GEOS). Returns int8 (n,):
    1 inside, 0 outside, 2 undecided."""
    n, E = P.shape[0], A.shape[0]
    vmax = 0.0
    for e in range(E):
        vmax = max(vmax, abs(A[e, 0]), abs(A[e, 1]))
    out = np.empty(n, dtype=np.int8)
    for i in range(n):
        px, py = P[i, 0], P[i, 1]
        if not dist[i] > rel * max(vmax, abs(px), abs(py)):
            out[i] = 2
            continue
        c = 0
        for e in range(E):
            x0, y0 = A[e, 0], A[e, 1]
            x1, y1 = A[nxt[e], 0], A[nxt[e], 1]
            if (y0 > py) != (y1 > py):
                if px < x0 + (py - y0) / (y1 - y0) * (x1 - x0):
                    c += 1
        out[i] = c & 1
    return out
