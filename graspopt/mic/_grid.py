"""A uniform-grid index of the boundary segments, for the branch and bound of large
polygons (compiled): the signed clearance of a point in about constant time instead
of a pass over every segment.

Segments are registered in the cells they pass through (CSR by cell). A
query scans the square rings of cells around the point's cell outwards and stops
once the nearest distance found is within the rings scanned (any segment not seen
lies wholly beyond them, at least ``k`` cell sides away after ring ``k``).
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from ._kernels import (
    SQRT2,
    cell_bound,
    decide_cell,
    grow,
    grow_i,
    heap_pop,
    heap_push,
    in_disc,
    nearest_features,
    pair_bound,
)


@njit(cache=True)
def build_grid(A, D, lox, loy, w, h, max_spread):
    """The grid: columns, rows, cell side (m), and the CSR arrays (start, segs); segs
    empty when the segments would fill more than ``max_spread`` cells each on average.

    A segment is registered in the cells it passes through, column by column (padded by
    1e-9 of the extent against rounding), not in every cell of its bounding box: long
    oblique edges (spiky stars) stay in a few cells."""
    E = A.shape[0]
    ext = max(w, h, 1e-300)
    cs = ext / max(1.0, np.sqrt(E))
    gx = max(1, int(w / cs) + 1)
    gy = max(1, int(h / cs) + 1)
    pad = 1e-9 * ext
    inv = 1.0 / cs
    count = np.zeros(gx * gy + 1, dtype=np.int64)
    segs = np.empty(0, dtype=np.int64)
    fill = np.empty(gx * gy, dtype=np.int64)
    one = np.empty(E, dtype=np.int64)  # the cell of a segment within one cell, else -1
    for pass_ in range(2):  # count, then fill (CSR by cell)
        for q in range(E):
            if pass_ == 1 and one[q] >= 0:
                c = one[q]
                segs[fill[c]] = q
                fill[c] += 1
                continue
            x0, y0 = A[q, 0], A[q, 1]
            x1, y1 = x0 + D[q, 0], y0 + D[q, 1]
            xa, xb = min(x0, x1), max(x0, x1)
            i0 = min(gx - 1, max(0, int((xa - pad - lox) * inv)))
            i1 = min(gx - 1, max(0, int((xb + pad - lox) * inv)))
            if pass_ == 0:
                j0 = min(gy - 1, max(0, int((min(y0, y1) - pad - loy) * inv)))
                j1 = min(gy - 1, max(0, int((max(y0, y1) + pad - loy) * inv)))
                if i0 == i1 and j0 == j1:  # most segments of a fine boundary
                    one[q] = i0 * gy + j0
                    count[one[q] + 1] += 1
                    continue
                one[q] = -1
            for i in range(i0, i1 + 1):
                # the segment's y-range over this column's x-range
                if x1 != x0:
                    sa = max(xa, lox + i * cs)
                    sb = min(xb, lox + (i + 1) * cs)
                    ya = y0 + (sa - x0) / (x1 - x0) * (y1 - y0)
                    yb = y0 + (sb - x0) / (x1 - x0) * (y1 - y0)
                else:
                    ya, yb = y0, y1
                j0 = min(gy - 1, max(0, int((min(ya, yb) - pad - loy) * inv)))
                j1 = min(gy - 1, max(0, int((max(ya, yb) + pad - loy) * inv)))
                for j in range(j0, j1 + 1):
                    c = i * gy + j
                    if pass_ == 0:
                        count[c + 1] += 1
                    else:
                        segs[fill[c]] = q
                        fill[c] += 1
        if pass_ == 0:
            for c in range(gx * gy):
                count[c + 1] += count[c]
            if count[gx * gy] > max_spread * E:  # not selective: the caller's lists
                break
            segs = np.empty(count[gx * gy], dtype=np.int64)
            for c in range(gx * gy):
                fill[c] = count[c]
    return gx, gy, cs, count, segs


# size: a compiled (numba) kernel: the grid walk in one body
@njit(cache=True)
def grid_clearance(x, y, A, D, L2, RS, NX, lox, loy, cs, gx, gy, start, segs, lb):
    """Signed distance from (x, y) to the boundary (m): negative outside (the sign
    from the nearest feature), and ``|ex| + |ey|`` of the offset from the nearest
    point, as :func:`._kernels.nearest_features`. ``lb``: a lower bound on
    the distance (m; 0 if none): the rings of cells wholly nearer are skipped."""
    ci = int((x - lox) / cs)
    cj = int((y - loy) / cs)
    inside = 0 <= ci < gx and 0 <= cj < gy
    d2 = np.inf
    qb = np.int64(-1)
    tb = 0.0
    eb = 0.0
    kmax = max(gx, gy) if inside else np.int64(0)
    # ring k's points lie within (k + 1) sqrt(2) cs of the point: skip the rings nearer
    # than the lower bound (they hold no segment)
    k0 = min(kmax, max(0, int(lb / (SQRT2 * cs)) - 2))
    for k in range(k0, kmax + 1):
        for i in range(ci - k, ci + k + 1):
            if i < 0 or i >= gx:
                continue
            step = 1 if (i == ci - k or i == ci + k) else 2 * k
            j = cj - k
            while j <= cj + k:
                # the cell's nearest point to (x, y): skip it when no closer than the best
                ux = max(0.0, abs(x - (lox + (i + 0.5) * cs)) - 0.5 * cs)
                uy = max(0.0, abs(y - (loy + (j + 0.5) * cs)) - 0.5 * cs)
                if 0 <= j < gy and ux * ux + uy * uy < d2:
                    c = i * gy + j
                    for p in range(start[c], start[c + 1]):
                        q = segs[p]
                        wx, wy = x - A[q, 0], y - A[q, 1]
                        t = min(1.0, max(0.0, (wx * D[q, 0] + wy * D[q, 1]) / L2[q]))
                        ex, ey = wx - t * D[q, 0], wy - t * D[q, 1]
                        v = ex * ex + ey * ey
                        if v < d2:
                            d2, qb, tb, eb = v, q, t, abs(ex) + abs(ey)
                j += max(step, 1)
        if qb >= 0 and np.sqrt(d2) <= k * cs:
            break
    if not inside:  # outside the grid: every segment
        for q in range(A.shape[0]):
            wx, wy = x - A[q, 0], y - A[q, 1]
            t = min(1.0, max(0.0, (wx * D[q, 0] + wy * D[q, 1]) / L2[q]))
            ex, ey = wx - t * D[q, 0], wy - t * D[q, 1]
            v = ex * ex + ey * ey
            if v < d2:
                d2, qb, tb, eb = v, q, t, abs(ex) + abs(ey)
    d = np.sqrt(d2)
    if tb <= 0.0:
        ins = RS[qb]
    elif tb >= 1.0:
        ins = RS[NX[qb]]
    else:
        ins = D[qb, 0] * (y - A[qb, 1]) - D[qb, 1] * (x - A[qb, 0]) > 0.0
    return (d if ins else -d), eb


@njit(cache=True)
def grid_branch_and_bound(A, D, L2, RS, NX, lo_x, lo_y, hi_x, hi_y, seed_x, seed_y, eps,
                          max_cells, list_frac, list_max, max_spread):
    """:func:`build_grid` then :func:`grid_search` (the grid built for this call)."""
    gx, gy, cs, start, segs = build_grid(A, D, lo_x, lo_y, hi_x - lo_x, hi_y - lo_y,
                                         max_spread)
    return grid_search(A, D, L2, RS, NX, lo_x, lo_y, hi_x, hi_y, seed_x, seed_y, eps,
                       max_cells, list_frac, list_max, gx, gy, cs, start, segs)


# size: a compiled (numba) kernel: the branch-and-bound loop in one body
@njit(cache=True)
def grid_search(A, D, L2, RS, NX, lo_x, lo_y, hi_x, hi_y, seed_x, seed_y, eps,
                max_cells, list_frac, list_max, gx, gy, cs, start, segs):
    """:func:`._kernels.branch_and_bound` with the clearance from the grid index (same
    cells, bounds and answer). Coarse cells query the grid; a cell small beside its
    clearance (half-diagonal ``<= list_frac`` times it) collects from the grid the
    segments that can be nearest in it (within ``d + 2 h`` of its centre; at most
    ``list_max``, else it keeps querying the grid), and its descendants test only their
    parent's list, as the list search does: the deep cells about the optimum cost a few
    segments each, not a scan of the grid out to the radius. When the grid is not
    selective (more than ``max_spread`` cells per segment on average) it returns at
    once with ``evaluated = -1`` and the caller uses the lists. The grid ``(gx, gy, cs,
    start, segs)`` is :func:`build_grid`'s (a caller may keep it per polygon)."""
    E = A.shape[0]
    if segs.shape[0] == 0:
        return seed_x, seed_y, -np.inf, np.inf, np.int64(-1)
    cap = np.int64(1024)
    cx = np.empty(cap)
    cy = np.empty(cap)
    ch = np.empty(cap)
    cd = np.empty(cap)  # |clearance| at the centre
    lst_off = np.empty(cap, dtype=np.int64)
    lst_len = np.empty(cap, dtype=np.int64)  # -1: no list, query the grid
    buf = np.empty(max(4 * E, 1024), dtype=np.int64)
    used = np.int64(0)
    stamp = np.empty(E, dtype=np.int64)
    visit = np.int64(-1)
    for q in range(E):
        stamp[q] = -1
    tmp = np.empty(max(E, 1))
    best_x, best_y = seed_x, seed_y
    best = grid_clearance(seed_x, seed_y, A, D, L2, RS, NX, lo_x, lo_y, cs, gx, gy, start,
                          segs, 0.0)[0]
    evaluated = np.int64(1)
    cert = np.zeros(4)  # the certificate disc of :func:`._kernels.cell_optimum`
    cert[2] = -np.inf
    ncell = np.int64(0)
    hk = np.empty(1024)
    hv = np.empty(1024, dtype=np.int64)
    hn = np.int64(0)
    w = hi_x - lo_x
    hh = hi_y - lo_y
    s = min(w, hh)
    nx = int(np.ceil(w / s))
    ny = int(np.ceil(hh / s))
    parent = np.int64(-1)
    while True:
        if parent < 0:
            m = nx * ny
            hs = 0.5 * s
            lb = 0.0
            off, ln = np.int64(0), np.int64(-1)
        else:
            m = np.int64(4)
            hs = 0.5 * ch[parent]
            # a child's centre is hs sqrt(2) from its parent's: a 1-Lipschitz bound
            lb = max(0.0, cd[parent] - hs * SQRT2)
            off, ln = lst_off[parent], lst_len[parent]
        hd = hs * SQRT2
        for k in range(m):
            if parent < 0:
                mx, my = lo_x + (k // ny + 0.5) * s, lo_y + (k % ny + 0.5) * s
            else:
                mx = cx[parent] + (hs if k & 1 else -hs)
                my = cy[parent] + (hs if k & 2 else -hs)
            if ln >= 0:
                ds, e1 = nearest_features(mx, my, A, D, L2, RS, NX, buf, off, ln, tmp)
            else:
                ds, e1 = grid_clearance(mx, my, A, D, L2, RS, NX, lo_x, lo_y, cs, gx, gy,
                                        start, segs, lb)
            evaluated += 1
            if ds > best:
                best, best_x, best_y = ds, mx, my
            ub = cell_bound(ds, e1, hs)
            if ln >= 0 and ub > best + eps:  # a listed cell: the two nearest segments
                ub = min(ub, pair_bound(mx, my, hs, buf, off, ln, tmp, A, D, L2))
            if in_disc(mx, my, hs, cert):
                ub = min(ub, cert[2])
            if ub <= best + eps:
                continue
            d = abs(ds)
            # every point of the cell is within sqrt(...) of m's nearest point
            lim = np.sqrt(d * d + 2.0 * hs * e1 + 2.0 * hs * hs) + hd
            lim2 = lim * lim
            nl = np.int64(-1)
            if ln >= 0 or hd <= list_frac * d:
                if used + max(ln, E) > buf.shape[0]:
                    nb = np.empty(2 * buf.shape[0] + max(ln, E), dtype=np.int64)
                    for q in range(used):
                        nb[q] = buf[q]
                    buf = nb
            nstart = used
            if ln >= 0:  # the parent's list, filtered by this cell's reach
                for t in range(ln):
                    if tmp[t] <= lim2:
                        buf[used] = buf[off + t]
                        used += 1
                nl = used - nstart
            elif hd <= list_frac * d:
                # from the grid: the cells within lim of the centre that reach beyond d
                # (none is nearer than d); each segment once (stamped with this visit)
                visit += 1
                i0 = max(0, int((mx - lim - lo_x) / cs))
                i1 = min(gx - 1, int((mx + lim - lo_x) / cs))
                j0 = max(0, int((my - lim - lo_y) / cs))
                j1 = min(gy - 1, int((my + lim - lo_y) / cs))
                for i in range(i0, i1 + 1):
                    ax = abs(mx - (lo_x + (i + 0.5) * cs))
                    ux = max(0.0, ax - 0.5 * cs)
                    fx = ax + 0.5 * cs
                    for j in range(j0, j1 + 1):
                        ay = abs(my - (lo_y + (j + 0.5) * cs))
                        uy = max(0.0, ay - 0.5 * cs)
                        fy = ay + 0.5 * cs
                        if ux * ux + uy * uy > lim2 or fx * fx + fy * fy < d * d * 0.999:
                            continue
                        c = i * gy + j
                        for p in range(start[c], start[c + 1]):
                            q = segs[p]
                            if stamp[q] == visit:
                                continue
                            stamp[q] = visit
                            wx, wy = mx - A[q, 0], my - A[q, 1]
                            t_ = min(1.0, max(0.0, (wx * D[q, 0] + wy * D[q, 1]) / L2[q]))
                            ex, ey = wx - t_ * D[q, 0], wy - t_ * D[q, 1]
                            if ex * ex + ey * ey <= lim2:
                                buf[used] = q
                                used += 1
                nl = used - nstart
                if nl > list_max:
                    used = nstart
                    nl = np.int64(-1)
            if 0 <= nl <= 6:  # three features may decide the cell (and beyond)
                best, best_x, best_y, ub = decide_cell(buf, nstart, nl, A, D, L2, RS, NX, mx,
                                                       my, hs, tmp, cert, best, best_x,
                                                       best_y, ub)
                if ub <= best + eps:
                    used = nstart
                    continue
            if ncell >= cap:
                cap *= 2
                cx = grow(cx, cap)
                cy = grow(cy, cap)
                ch = grow(ch, cap)
                cd = grow(cd, cap)
                lst_off = grow_i(lst_off, cap)
                lst_len = grow_i(lst_len, cap)
            cx[ncell], cy[ncell], ch[ncell], cd[ncell] = mx, my, hs, d
            lst_off[ncell], lst_len[ncell] = nstart, nl
            if hn == hk.shape[0]:
                hk = grow(hk, 2 * hn)
                hv = grow_i(hv, 2 * hn)
            hn = heap_push(hk, hv, hn, ub, ncell)
            ncell += 1
        if hn == 0:
            bound = best + eps
            break
        ub, parent = hk[0], hv[0]
        hn = heap_pop(hk, hv, hn)
        if ub <= best + eps or evaluated >= max_cells:
            bound = max(best + eps, ub)
            break
    return best_x, best_y, best, bound, evaluated
