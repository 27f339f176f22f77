"""Compiled kernels of the exact MIC (numba, cached on disk): a branch-and-bound
global search, the closed-form solve on the features near its answer (or all of
them, for small polygons), and the contact points of a circle.

Coordinates are local (the caller subtracts the bounding-box centre). Segments
are ``a + t d`` (``t`` in [0, 1]) over all rings, the interior on their left.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .._libm import atan2

SQRT2 = np.sqrt(2.0)


@njit(cache=True)
def _closest(x, y, q, A, D, L2):
    """Segment q's closest point to (x, y): its parameter t in [0, 1] and the offset
    (ex, ey) from that point to (x, y)."""
    wx = x - A[q, 0]
    wy = y - A[q, 1]
    t = (wx * D[q, 0] + wy * D[q, 1]) / L2[q]
    if t < 0.0:
        t = 0.0
    elif t > 1.0:
        t = 1.0
    return t, wx - t * D[q, 0], wy - t * D[q, 1]


@njit(cache=True)
def _seg_dist(x, y, q, A, D, L2):
    _, ex, ey = _closest(x, y, q, A, D, L2)
    return np.sqrt(ex * ex + ey * ey)


@njit(cache=True)
def clearance(x, y, A, D, L2, RS, NX, ALL, tmp):
    """Signed clearance of a point (m): distance to the boundary, negative outside."""
    return nearest_features(x, y, A, D, L2, RS, NX, ALL, np.int64(0), A.shape[0], tmp)[0]


@njit(cache=True)
def nearest_features(mx, my, A, D, L2, RS, NX, buf, off, ln, tmp):
    """Signed distance from a point to the listed segments ``buf[off:off + ln]``, and
    ``|ex| + |ey|`` of the offset ``e`` from the nearest point to it (m, for
    :func:`cell_bound`); the squared distances go to ``tmp[:ln]``.

    The sign comes from the nearest feature: left of a segment whose closest point is
    interior, or a reflex vertex (``RS[q]``: segment q starts at a reflex vertex;
    ``NX[q]``: the segment after q); a point nearest to a convex vertex is outside.
    """
    d2 = np.inf
    qb = np.int64(-1)
    tb = 0.0
    eb = 0.0
    for t_ in range(ln):
        q = buf[off + t_]
        t, ex, ey = _closest(mx, my, q, A, D, L2)
        v = ex * ex + ey * ey
        tmp[t_] = v
        if v < d2:
            d2, qb, tb, eb = v, q, t, abs(ex) + abs(ey)
    d = np.sqrt(d2)
    if qb < 0:
        return -np.inf, 0.0
    if tb <= 0.0:
        ins = RS[qb]
    elif tb >= 1.0:
        ins = RS[NX[qb]]
    else:
        ins = D[qb, 0] * (my - A[qb, 1]) - D[qb, 1] * (mx - A[qb, 0]) > 0.0
    return (d if ins else -d), eb


@njit(cache=True)
def pair_bound(mx, my, hs, buf, off, ln, tmp, A, D, L2):
    """An upper bound on the clearance over the square cell of half side ``hs`` (m)
    about ``(mx, my)`` from the two listed segments nearest its centre (``tmp[:ln]``:
    :func:`nearest_features`'s squared distances): the clearance is at most ``min(d1,
    d2) <= (d1 + d2) / 2``, a convex function, largest at a corner. Between parallel
    edges the mean is constant: the cells along a slide are bounded by its radius, not
    split down to the tolerance. ``inf`` with fewer than two segments."""
    i1, i2 = -1, -1
    v1, v2 = np.inf, np.inf
    for t in range(ln):
        v = tmp[t]
        if v < v1:
            i2, v2, i1, v1 = i1, v1, t, v
        elif v < v2:
            i2, v2 = t, v
    if i2 < 0:
        return np.inf
    q1, q2 = buf[off + i1], buf[off + i2]
    ub = -np.inf
    for k in range(4):
        cx = mx + (hs if k & 1 else -hs)
        cy = my + (hs if k & 2 else -hs)
        _, ex, ey = _closest(cx, cy, q1, A, D, L2)
        _, fx, fy = _closest(cx, cy, q2, A, D, L2)
        ub = max(ub, 0.5 * (np.sqrt(ex * ex + ey * ey) + np.sqrt(fx * fx + fy * fy)))
    return ub


@njit(cache=True)
def cell_bound(ds, e1, hs):
    """An upper bound on the signed clearance over a square cell of half side ``hs``
    (m) whose centre has clearance ``ds`` with ``e1 = |ex| + |ey|`` of the offset from
    its nearest boundary point ``p``: the clearance anywhere is at most the distance to
    ``p``, largest at a corner, ``sqrt(d^2 + 2 hs e1 + 2 hs^2)`` (at most ``d + hs
    sqrt(2)``, the Lipschitz bound, and near ``d + hs`` when ``e`` is along an axis)."""
    if ds <= 0.0:
        return ds + hs * SQRT2
    return min(np.sqrt(ds * ds + 2.0 * hs * e1 + 2.0 * hs * hs), ds + hs * SQRT2)


# size: a compiled (numba) kernel: the branch-and-bound loop in one body
@njit(cache=True)
def branch_and_bound(A, D, L2, RS, NX, lo_x, lo_y, hi_x, hi_y, seed_x, seed_y, eps,
                     max_cells):
    """Largest signed clearance over the bounding box to within ``eps`` (m).

    Cells are squares; a cell with centre ``m`` and half-diagonal ``h`` bounds the
    clearance in it by the distance to ``m``'s nearest boundary point
    (:func:`cell_bound`, at most ``d(m) + h``). Each cell keeps the segments that can be the
    nearest for a point in it (``dist(s, m) <= d(m) + 2 h``), so deep cells test a few
    segments only; the sign comes from the nearest feature (no crossing test).
    Returns the best point and its clearance, an upper bound on the optimum, and the
    number of cells evaluated; past ``max_cells`` evaluations it stops with the bound
    reached so far.
    """
    E = A.shape[0]
    cap = np.int64(1024)
    cx = np.empty(cap)
    cy = np.empty(cap)
    ch = np.empty(cap)  # half side
    lst_off = np.empty(cap, dtype=np.int64)
    lst_len = np.empty(cap, dtype=np.int64)
    buf = np.empty(max(16 * E, 1024), dtype=np.int64)
    for q in range(E):
        buf[q] = q
    used = E
    ncell = np.int64(0)
    best_x, best_y = seed_x, seed_y
    tmp = np.empty(E)
    best = nearest_features(seed_x, seed_y, A, D, L2, RS, NX, buf, np.int64(0), E, tmp)[0]
    evaluated = np.int64(1)
    # a disc where the clearance is proven at most a bound (cell_optimum): x, y, bound,
    # radius (none yet)
    cert = np.zeros(4)
    cert[2] = -np.inf
    hk = np.empty(1024)  # a binary max-heap of the cells' bounds (keys) and ids
    hv = np.empty(1024, dtype=np.int64)
    hn = np.int64(0)
    # the initial cells: squares of the bounding box's smaller side, all segments
    w = hi_x - lo_x
    hh = hi_y - lo_y
    s = min(w, hh)
    nx = int(np.ceil(w / s))
    ny = int(np.ceil(hh / s))
    n0 = nx * ny
    px = np.empty(n0)
    py = np.empty(n0)
    for i in range(nx):
        for j in range(ny):
            px[i * ny + j] = lo_x + (i + 0.5) * s
            py[i * ny + j] = lo_y + (j + 0.5) * s
    parent = np.int64(-1)
    while True:
        # the cells to evaluate now: the initial grid, then the 4 children of a cell
        if parent < 0:
            m = n0
            hs = 0.5 * s
            off, ln = 0, E
        else:
            m = np.int64(4)
            hs = 0.5 * ch[parent]
            off, ln = lst_off[parent], lst_len[parent]
        hd = hs * SQRT2
        for k in range(m):
            if parent < 0:
                mx, my = px[k], py[k]
            else:
                mx = cx[parent] + (hs if k & 1 else -hs)
                my = cy[parent] + (hs if k & 2 else -hs)
            ds, e1 = nearest_features(mx, my, A, D, L2, RS, NX, buf, off, ln, tmp)
            d = abs(ds)
            evaluated += 1
            if ds > best:
                best, best_x, best_y = ds, mx, my
            ub = cell_bound(ds, e1, hs)
            if ub > best + eps:
                ub = min(ub, pair_bound(mx, my, hs, buf, off, ln, tmp, A, D, L2))
            if in_disc(mx, my, hs, cert):
                ub = min(ub, cert[2])
            if ub <= best + eps:
                continue
            # every point of the cell is within sqrt(...) of m's nearest point
            lim = np.sqrt(d * d + 2.0 * hs * e1 + 2.0 * hs * hs) + hd
            lim2 = lim * lim
            if used + ln > buf.shape[0]:
                nb = np.empty(2 * buf.shape[0] + ln, dtype=np.int64)
                for q in range(used):
                    nb[q] = buf[q]
                buf = nb
            start = used
            for t in range(ln):
                if tmp[t] <= lim2:
                    buf[used] = buf[off + t]
                    used += 1
            if used - start <= 6:  # three features may decide the cell (and beyond)
                best, best_x, best_y, ub = decide_cell(buf, start, used - start, A, D, L2,
                                                       RS, NX, mx, my, hs, tmp, cert, best,
                                                       best_x, best_y, ub)
                if ub <= best + eps:
                    used = start
                    continue
            if ncell >= cap:
                cap *= 2
                cx = grow(cx, cap)
                cy = grow(cy, cap)
                ch = grow(ch, cap)
                lst_off = grow_i(lst_off, cap)
                lst_len = grow_i(lst_len, cap)
            cx[ncell], cy[ncell], ch[ncell] = mx, my, hs
            lst_off[ncell], lst_len[ncell] = start, used - start
            if hn == hk.shape[0]:
                hk = grow(hk, 2 * hn)
                hv = grow_i(hv, 2 * hn)
            hn = heap_push(hk, hv, hn, ub, ncell)
            ncell += 1
        # every cell dropped so far had a bound below best + eps (best only grows)
        if hn == 0:
            bound = best + eps
            break
        ub, parent = hk[0], hv[0]
        hn = heap_pop(hk, hv, hn)
        if ub <= best + eps or evaluated >= max_cells:
            bound = max(best + eps, ub)
            break
    return best_x, best_y, best, bound, evaluated


# size: a compiled (numba) kernel: every feature pair of a cell in one body
@njit(cache=True)
def cell_optimum(buf, off, ln, A, D, L2, RS, NX, mx, my, hs, tmp):
    """The optimum of a cell decided by three features, with its certificate.

    The cell (centre m, half side ``hs``) lists ``ln`` segments ``buf[off:off + ln]``
    (those that can be nearest in it). When, at all four corners, each one's foot is
    inside it (an edge) or at the same reflex end (a vertex), and that makes three
    features, their equidistant points (:func:`_triple`) inside the cell are scored by
    their clearance over the list (exact in the cell). For the best, ``c``, with its
    contact points ``p_i`` (boundary points at distances ``r_i`` from ``c``, between
    ``r_min`` and ``r_max``) whose largest angular gap ``g`` is below pi: a point ``x
    = c + e`` is within ``g / 2`` of the direction of some ``p_i``, so ``|x - p_i|^2
    <= r_i^2 - 2 |e| r_i cos(g / 2) + |e|^2 <= r_max^2`` for ``|e| <= 2 r_min cos(g /
    2)``: on that disc the clearance (at most the distance to any boundary point) is at
    most ``r_max``. Returns ``x, y`` (m), the clearance, the bound ``r_max`` on the disc
    (with a rounding margin) and the disc's radius (0 when nothing applies; clearance
    -inf)."""
    fail = (0.0, 0.0, -np.inf, np.inf, 0.0)
    if ln < 2 or ln > 6:
        return fail
    lines = np.empty(3, dtype=np.int64)
    verts = np.empty(6, dtype=np.int64)
    ns = np.int64(0)
    nv = np.int64(0)
    for i in range(ln):
        q = buf[off + i]
        lo, hi = np.inf, -np.inf
        for k in range(4):
            px = mx + (hs if k & 1 else -hs)
            py = my + (hs if k & 2 else -hs)
            t = ((px - A[q, 0]) * D[q, 0] + (py - A[q, 1]) * D[q, 1]) / L2[q]
            lo, hi = min(lo, t), max(hi, t)
        if lo > 0.0 and hi < 1.0:
            if ns == 3:
                return fail
            lines[ns] = q
            ns += 1
            continue
        if hi <= 0.0:
            v = q
        elif lo >= 1.0:
            v = NX[q]
        else:
            return fail
        if not RS[v]:
            continue  # nearest to a convex vertex: outside, never the optimum's feature
        dup = False
        for u in range(nv):
            dup = dup or verts[u] == v
        if dup:
            continue
        if nv == 6:
            return fail
        verts[nv] = v
        nv += 1
    # a vertex ending an edge of the list is never nearer than that edge: redundant
    k = np.int64(0)
    for u in range(nv):
        v = verts[u]
        red = False
        for t in range(ns):
            red = red or lines[t] == v or NX[lines[t]] == v
        if not red:
            verts[k] = v
            k += 1
    nv = k
    if ns + nv != 3:
        return fail
    Nl, Cl, Vl = _feature_frames(lines, ns, verts, nv, A, D, L2)
    sol = np.empty((2, 3))
    out = fail
    ang = np.empty(3)
    for s_ in range(_triple(0, 1, 2, ns, Nl, Cl, Vl, sol)):
        x, y, r = sol[s_, 0], sol[s_, 1], sol[s_, 2]
        if not (r > 0.0 and abs(x - mx) <= hs and abs(y - my) <= hs):
            continue
        dt = nearest_features(x, y, A, D, L2, RS, NX, buf, off, ln, tmp)[0]
        if not dt > out[2]:
            continue
        # the contact points: the feet on the edges, the vertices
        rmin, rmax = np.inf, 0.0
        ok = True
        for f in range(3):
            if f < ns:
                q = lines[f]
                t = ((x - A[q, 0]) * D[q, 0] + (y - A[q, 1]) * D[q, 1]) / L2[q]
                ok = ok and 0.0 <= t <= 1.0
                px, py = A[q, 0] + t * D[q, 0], A[q, 1] + t * D[q, 1]
            else:
                px, py = Vl[f - ns, 0], Vl[f - ns, 1]
            dd = np.sqrt((x - px) ** 2 + (y - py) ** 2)
            rmin, rmax = min(rmin, dd), max(rmax, dd)
            ang[f] = atan2(py - y, px - x)
        if not ok:
            continue
        a0, a1, a2 = ang[0], ang[1], ang[2]  # sorted by hand: no compiled sort
        if a0 > a1:
            a0, a1 = a1, a0
        if a1 > a2:
            a1, a2 = a2, a1
        if a0 > a1:
            a0, a1 = a1, a0
        gap = max(a1 - a0, a2 - a1, 2.0 * np.pi - (a2 - a0))
        rho = 0.0
        if gap < np.pi - 1e-6 and rmax <= dt * (1.0 + 1e-9):
            rho = 2.0 * rmin * np.cos(0.5 * gap) * (1.0 - 1e-9)
        out = (x, y, dt, rmax * (1.0 + 1e-12) + 1e-12 * (abs(x) + abs(y)), rho)
    return out


@njit(cache=True)
def _feature_frames(lines, ns, verts, nv, A, D, L2):
    """The features :func:`_triple` solves over: each edge ``lines[:ns]`` as its inward
    unit normal ``Nl`` (ns, 2) and offset ``Cl`` (ns,) (the line ``Nl . p = Cl``), each
    reflex vertex ``verts[:nv]`` as its point ``Vl`` (nv, 2) (m)."""
    Nl = np.empty((ns, 2))
    Cl = np.empty(ns)
    for t in range(ns):
        q = lines[t]
        ln = np.sqrt(L2[q])
        Nl[t, 0], Nl[t, 1] = -D[q, 1] / ln, D[q, 0] / ln
        Cl[t] = Nl[t, 0] * A[q, 0] + Nl[t, 1] * A[q, 1]
    Vl = np.empty((nv, 2))
    for t in range(nv):
        Vl[t, 0], Vl[t, 1] = A[verts[t], 0], A[verts[t], 1]
    return Nl, Cl, Vl


@njit(cache=True)
def decide_cell(buf, start, n, A, D, L2, RS, NX, mx, my, hs, tmp, cert, best, best_x,
                best_y, ub):
    """A cell whose features ``buf[start:start + n]`` (three may decide it) solved by
    :func:`cell_optimum`: the incumbent ``(best, best_x, best_y)`` improved, the
    certified disc ``cert`` (x, y, r, rho) updated in place, and the upper bound ``ub``
    (m) lowered when the cell lies in that disc. Returns ``(best, best_x, best_y, ub)``."""
    xt, yt, dt, rt, rho = cell_optimum(buf, start, n, A, D, L2, RS, NX, mx, my, hs, tmp)
    if dt > best:
        best, best_x, best_y = dt, xt, yt
    if rho > 0.0 and dt >= cert[2]:
        cert[0], cert[1], cert[2], cert[3] = xt, yt, rt, rho
    if in_disc(mx, my, hs, cert):
        ub = min(ub, cert[2])
    return best, best_x, best_y, ub


@njit(cache=True)
def in_disc(mx, my, hs, cert):
    """Whether the cell (centre m, half side hs) lies in the certificate's disc."""
    ex = abs(mx - cert[0]) + hs
    ey = abs(my - cert[1]) + hs
    return cert[3] > 0.0 and ex * ex + ey * ey <= cert[3] * cert[3]


@njit(cache=True)
def heap_push(hk, hv, n, key, val):
    """Add ``(key, val)`` to the binary max-heap of size ``n``; returns the new size."""
    i = n
    while i > 0:
        p = (i - 1) >> 1
        if hk[p] >= key:
            break
        hk[i], hv[i] = hk[p], hv[p]
        i = p
    hk[i], hv[i] = key, val
    return n + 1


@njit(cache=True)
def heap_pop(hk, hv, n):
    """Remove the top (the caller has read it); returns the new size."""
    n -= 1
    if n == 0:
        return 0
    key, val = hk[n], hv[n]
    i = np.int64(0)
    while True:
        c = 2 * i + 1
        if c >= n:
            break
        if c + 1 < n and hk[c + 1] > hk[c]:
            c += 1
        if hk[c] <= key:
            break
        hk[i], hv[i] = hk[c], hv[c]
        i = c
    hk[i], hv[i] = key, val
    return n


@njit(cache=True)
def grow(a, cap):
    """A float array of ``cap`` entries starting with ``a``'s."""
    b = np.empty(cap)
    for i in range(a.shape[0]):
        b[i] = a[i]
    return b


@njit(cache=True)
def grow_i(a, cap):
    """An int64 array of ``cap`` entries starting with ``a``'s."""
    b = np.empty(cap, dtype=np.int64)
    for i in range(a.shape[0]):
        b[i] = a[i]
    return b


@njit(cache=True)
def _row(f, ns, N, C, V, vx, vy):
    """Linear row (gx, gy, gr) and right-hand side of feature ``f`` about the local
    origin ``v`` (the triple's quadratic point): a line's own equation ``n . x - r = c
    - n . v``, or a point's difference with v, ``2 p' . x = |p'|^2`` (``p' = p - v``)."""
    if f < ns:
        return N[f, 0], N[f, 1], -1.0, C[f] - (N[f, 0] * vx + N[f, 1] * vy)
    px, py = V[f - ns, 0] - vx, V[f - ns, 1] - vy
    return 2.0 * px, 2.0 * py, 0.0, px * px + py * py


@njit(cache=True)
def _triple(i, j, k, ns, Nl, Cl, Vl, out):
    """The points (x, y, r) equidistant from features i < j < k (lines ``0..ns-1``,
    then points), written to ``out[:m]``; returns m (0 to 2).

    With a point among them, the solve runs about that point (a local origin: a thin
    sliver's centre sits within r of it), the two other features give linear rows, and
    the point's own ``|x|^2 = r^2`` a quadratic along their line of solutions."""
    if k < ns:  # three lines: Cramer on the differences of their equations
        ux, uy = Nl[j, 0] - Nl[i, 0], Nl[j, 1] - Nl[i, 1]
        wx, wy = Nl[k, 0] - Nl[i, 0], Nl[k, 1] - Nl[i, 1]
        hu, hw = Cl[j] - Cl[i], Cl[k] - Cl[i]
        det = ux * wy - uy * wx
        if abs(det) <= 1e-12:
            return 0
        x = (hu * wy - hw * uy) / det
        y = (ux * hw - wx * hu) / det
        out[0, 0], out[0, 1], out[0, 2] = x, y, Nl[i, 0] * x + Nl[i, 1] * y - Cl[i]
        return 1
    # the first point (features are sorted: lines first) gives the quadratic
    if i >= ns:
        v, f1, f2 = i, j, k
    elif j >= ns:
        v, f1, f2 = j, i, k
    else:
        v, f1, f2 = k, i, j
    vx, vy = Vl[v - ns, 0], Vl[v - ns, 1]
    a0, a1, a2, h0 = _row(f1, ns, Nl, Cl, Vl, vx, vy)
    b0, b1, b2, h1 = _row(f2, ns, Nl, Cl, Vl, vx, vy)
    w0 = a1 * b2 - a2 * b1
    w1 = a2 * b0 - a0 * b2
    w2 = a0 * b1 - a1 * b0
    g00 = a0 * a0 + a1 * a1 + a2 * a2
    g01 = a0 * b0 + a1 * b1 + a2 * b2
    g11 = b0 * b0 + b1 * b1 + b2 * b2
    det = g00 * g11 - g01 * g01
    if abs(det) <= 1e-24 * (g00 * g11 + 1e-300):
        return 0
    y0_ = (g11 * h0 - g01 * h1) / det
    y1_ = (g00 * h1 - g01 * h0) / det
    z0 = a0 * y0_ + b0 * y1_
    z1 = a1 * y0_ + b1 * y1_
    z2 = a2 * y0_ + b2 * y1_
    qa = w0 * w0 + w1 * w1 - w2 * w2
    qb = 2.0 * (z0 * w0 + z1 * w1 - z2 * w2)
    qc = z0 * z0 + z1 * z1 - z2 * z2
    disc = qb * qb - 4.0 * qa * qc
    if disc < 0.0:
        return 0
    sq = np.sqrt(disc)
    qq = -0.5 * (qb + (sq if qb >= 0 else -sq))
    m = np.int64(0)
    for root in range(2):
        if root == 0:
            if abs(qa) > 1e-300:
                tt = qq / qa
            elif abs(qb) > 1e-300:
                tt = -qc / qb
            else:
                continue
        elif abs(qq) > 1e-300:
            tt = qc / qq
        else:
            continue
        out[m, 0], out[m, 1], out[m, 2] = vx + z0 + tt * w0, vy + z1 + tt * w1, z2 + tt * w2
        m += 1
    return m


# size: a compiled (numba) kernel: the local Newton iteration in one body
@njit(cache=True)
def local_solve(A, D, L2, RS, NX, x0, y0, d0, band, max_features, box, ctol):
    """The best point equidistant from three features near ``(x0, y0)``.

    Features: the segments within ``d0 + band`` of the point (as lines) and the reflex
    vertices (``A[q]`` where ``RS[q]``) as near. Every triple's equidistant points are
    computed in closed form (:func:`_triple`); those within ``band / 2`` of the point, with a radius
    between ``d0`` (less 1e-9 relative) and ``d0 + band / 2`` and no band feature
    closer (to ``ctol``, the rounding of the coordinates, m), are scored by their signed
    clearance (which the band decides there), by decreasing radius until a radius falls
    below the best clearance. Returns the best point, its clearance and the number of
    features; the clearance is ``-inf`` when nothing beat ``d0`` or there were more than
    ``max_features`` features (nothing was solved). Candidates outside ``box`` (xmin,
    ymin, xmax, ymax) or with a radius above half its smaller side cannot be inscribed
    centres and are skipped.
    """
    rmax = 0.5 * min(box[2] - box[0], box[3] - box[1]) * (1 + 1e-9)
    E = A.shape[0]
    lim = d0 + band
    lim2 = lim * lim
    si = np.empty(E, dtype=np.int64)
    vi = np.empty(E, dtype=np.int64)
    ns = np.int64(0)
    nv = np.int64(0)
    for q in range(E):  # squared distances: no root per segment
        wx, wy = x0 - A[q, 0], y0 - A[q, 1]
        if RS[q] and wx * wx + wy * wy <= lim2:
            vi[nv] = q
            nv += 1
        t = (wx * D[q, 0] + wy * D[q, 1]) / L2[q]
        t = min(1.0, max(0.0, t))
        ex, ey = wx - t * D[q, 0], wy - t * D[q, 1]
        if ex * ex + ey * ey <= lim2:
            si[ns] = q
            ns += 1
    nf = ns + nv
    bx, by = x0, y0
    best = d0 - 1e-9 * abs(d0) - ctol if np.isfinite(d0) else -np.inf
    if nf < 2 or nf > max_features:
        return bx, by, -np.inf, nf
    cand = np.empty((64, 3))
    nc = np.int64(0)  # typed (not a literal): one compiled signature of _score
    # a candidate within band / 2 of the start with r <= d0 + band / 2 has every feature
    # nearer than r inside the band: the band alone decides its clearance
    reach2 = (0.5 * band) ** 2
    rcap = min(rmax, d0 + 0.5 * band)
    Nl, Cl, Vl = _feature_frames(si, ns, vi, nv, A, D, L2)
    sol = np.empty((2, 3))
    for i in range(nf):
        for j in range(i + 1, nf):
            for k in range(j + 1, nf):
                for s_ in range(_triple(i, j, k, ns, Nl, Cl, Vl, sol)):
                    x, y, r = sol[s_, 0], sol[s_, 1], sol[s_, 2]
                    if r > best and r <= rcap and (x - x0) ** 2 + (y - y0) ** 2 <= reach2 and \
                            box[0] <= x <= box[2] and box[1] <= y <= box[3]:
                        if nc == cand.shape[0]:
                            cand = _grow2(cand)
                        cand[nc, 0], cand[nc, 1], cand[nc, 2] = x, y, r
                        nc += 1
    return _score(cand, nc, best, bx, by, A, D, L2, RS, NX, si, ns, nf, Vl, nv, ctol)


@njit(cache=True)
def _score(cand, nc, best, bx, by, A, D, L2, RS, NX, si, ns, nf, Vl, nv, ctol):
    """By decreasing radius (a heap): a candidate with no band feature closer than its
    radius (:func:`_band_ok`) is scored by its signed clearance; the optimum's own
    candidate has clearance = its radius, so once a radius falls below the best
    clearance found, nothing later can beat it (most candidates are never tested)."""
    tmp = np.empty(max(ns, 1))
    found = np.bool_(False)
    hk = np.empty(max(nc, 1))
    hv = np.empty(max(nc, 1), dtype=np.int64)
    hn = np.int64(0)
    for u in range(nc):
        hn = heap_push(hk, hv, hn, cand[u, 2], u)
    while hn > 0:
        t = hv[0]
        hn = heap_pop(hk, hv, hn)
        x, y, r = cand[t, 0], cand[t, 1], cand[t, 2]
        if r < best:
            break
        if not _band_ok(x, y, r, A, D, L2, si, ns, Vl, nv, ctol):
            continue
        dsg = nearest_features(x, y, A, D, L2, RS, NX, si, np.int64(0), ns, tmp)[0]
        if dsg > best:
            bx, by, best, found = x, y, dsg, True
    return bx, by, (best if found else -np.inf), nf


@njit(cache=True)
def _grow2(a):
    b = np.empty((2 * a.shape[0], a.shape[1]))
    for i in range(a.shape[0]):  # loops: a slice assignment compiles for seconds
        for j in range(a.shape[1]):
            b[i, j] = a[i, j]
    return b


@njit(cache=True)
def _band_ok(x, y, r, A, D, L2, si, ns, Vl, nv, ctol):
    """No band feature is closer than r (a cheap necessary test before the full one), to
    1e-9 of r plus ``ctol``, the coordinates' rounding (m): at a sliver's optimum the
    three distances agree only to that."""
    tol = 1e-9 * abs(r) + ctol
    for t in range(ns):
        q = si[t]
        if _seg_dist(x, y, q, A, D, L2) < r - tol:
            return False
    for t in range(nv):
        ex, ey = x - Vl[t, 0], y - Vl[t, 1]
        if np.sqrt(ex * ex + ey * ey) < r - tol:
            return False
    return True
