"""The MIC of a convex polygon: its 3-variable Chebyshev LP, by a dense cutting-plane
method (compiled, one small kernel).

.. math:: \\max_{c, r} r \\quad \\text{s.t.} \\quad n_j \\cdot c - r \\ge h_j

``n_j`` the inward unit normals, ``h_j = n_j . a_j``, all in local coordinates (the
caller subtracts a local origin). The working set starts with the bounding box (so
every sub-LP is bounded) and the edges extreme in eight directions; its optimum is
found by enumerating vertices (3x3 systems, Cramer's rule). Then, while some edge is
violated by more than rounding, that edge joins the set and, by the basic lemma of
incremental LP (Seidel's), the new optimum lies on its plane: only the vertices the
new plane makes with pairs of the set are enumerated. Each step is one O(E) pass
over the edges; the radius decreases monotonically and the answer is the vertex of
three edge lines, equidistant to machine precision.

A circle that can slide between antiparallel edges (the LP's optimal face a segment:
a strip, a long rectangle) is resolved by :func:`ring_slide_into`: the face's other
end is the vertex of the two edge lines and the line that stops the slide, and the
tie rule of :func:`graspopt.mic.exact._resolve_slide` picks one.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit
from .._libm import atan2

#: Working-set capacity (rows); the cutting-plane loop stops (failure) beyond it.
MAX_ROWS = 96


@njit(cache=True)
def _solve3(G, b, i, j, k):
    """The point where rows i, j, k of ``G x = b`` meet (Cramer); ok=False if singular."""
    a0, a1, a2 = G[i, 0], G[i, 1], G[i, 2]
    b0, b1, b2 = G[j, 0], G[j, 1], G[j, 2]
    c0, c1, c2 = G[k, 0], G[k, 1], G[k, 2]
    m0 = b1 * c2 - b2 * c1
    m1 = b2 * c0 - b0 * c2
    m2 = b0 * c1 - b1 * c0
    det = a0 * m0 + a1 * m1 + a2 * m2
    if abs(det) <= 1e-12:
        return 0.0, 0.0, 0.0, False
    u, v, w = b[i], b[j], b[k]
    # x = adj(M) rhs / det
    x = (u * m0 + v * (a2 * c1 - a1 * c2) + w * (a1 * b2 - a2 * b1)) / det
    y = (u * m1 + v * (a0 * c2 - a2 * c0) + w * (a2 * b0 - a0 * b2)) / det
    z = (u * m2 + v * (a1 * c0 - a0 * c1) + w * (a0 * b1 - a1 * b0)) / det
    return x, y, z, True


@njit(cache=True)
def _best_vertex(G, b, k, fixed, tol, M, nm):
    """max r over the first k rows by vertex enumeration (``fixed >= 0``: only the
    vertices on that row's plane). Returns x, y, r and whether one was feasible.

    :func:`_solve3`'s arithmetic, reordered: the minors of the rows ``(j, m)``, ``j <
    m``, once per pair in ``M`` (those with ``m < nm`` are there already: the working
    set only grows), ``r`` first and ``x, y`` only for a vertex that would improve on
    the best (the same values, in the same order of the triples: the same vertex wins
    a tie)."""
    bx = by = 0.0
    br = -np.inf
    found = np.bool_(False)
    for m in range(nm, k):
        c0, c1, c2 = G[m, 0], G[m, 1], G[m, 2]
        for j in range(m):
            b0, b1, b2 = G[j, 0], G[j, 1], G[j, 2]
            M[j, m, 0] = b1 * c2 - b2 * c1
            M[j, m, 1] = b2 * c0 - b0 * c2
            M[j, m, 2] = b0 * c1 - b1 * c0
    for i in range(k):
        if fixed >= 0 and i != fixed:
            continue
        a0, a1, a2 = G[i, 0], G[i, 1], G[i, 2]
        u = b[i]
        j0 = 0 if fixed >= 0 else i + 1
        for j in range(j0, k):
            if j == i:
                continue
            b0, b1, b2 = G[j, 0], G[j, 1], G[j, 2]
            v = b[j]
            for m in range(j + 1, k):
                if m == i:
                    continue
                c0, c1, c2 = G[m, 0], G[m, 1], G[m, 2]
                m0, m1, m2 = M[j, m, 0], M[j, m, 1], M[j, m, 2]
                det = a0 * m0 + a1 * m1 + a2 * m2
                if abs(det) <= 1e-12:
                    continue
                w = b[m]
                r = (u * m2 + v * (a1 * c0 - a0 * c1) + w * (a0 * b1 - a1 * b0)) / det
                if r <= br:
                    continue
                x = (u * m0 + v * (a2 * c1 - a1 * c2) + w * (a1 * b2 - a2 * b1)) / det
                y = (u * m1 + v * (a0 * c2 - a2 * c0) + w * (a2 * b0 - a0 * b2)) / det
                feas = np.bool_(True)
                for q in range(k):
                    if G[q, 0] * x + G[q, 1] * y + G[q, 2] * r > b[q] + tol:
                        feas = np.bool_(False)
                        break
                if feas:
                    bx, by, br, found = x, y, r, True
    return bx, by, br, found


#: The eight directions whose extreme edges start the working set (``cos, sin`` of
#: ``t pi / 4``, by the C library as the kernel computed them in place before).
DIRS = np.array([[math.cos(0.25 * math.pi * t), math.sin(0.25 * math.pi * t)]
                 for t in range(8)])


@njit(cache=True)
def convex_mic(S, bx0, by0, bx1, by1, tol):
    """The Chebyshev centre of ``n_j . c - r >= h_j`` (the inward unit normals ``n_j =
    S[j, 3:5]``, ``h_j = S[j, 5]``, local coordinates) inside the box ``(bx0, by0, bx1,
    by1)`` (m), to ``tol`` (m, the rounding of the slacks).

    Returns x, y, r (the smallest slack at the centre, its clearance), the number of
    cutting-plane steps, and ok (False: the working set overflowed or no vertex was
    feasible; the caller then takes another route).
    """
    E = S.shape[0]
    G = np.empty((MAX_ROWS, 3))
    b = np.empty(MAX_ROWS)
    inset = np.zeros(E, dtype=np.bool_)
    cap = min(MAX_ROWS, E + 4)  # the rows there can be (each edge joins once)
    M = np.empty((cap, cap, 3))  # the pairs' minors (:func:`_best_vertex`)
    # the bounding box keeps every sub-LP bounded
    G[0, 0], G[0, 1], G[0, 2], b[0] = 1.0, 0.0, 0.0, bx1
    G[1, 0], G[1, 1], G[1, 2], b[1] = -1.0, 0.0, 0.0, -bx0
    G[2, 0], G[2, 1], G[2, 2], b[2] = 0.0, 1.0, 0.0, by1
    G[3, 0], G[3, 1], G[3, 2], b[3] = 0.0, -1.0, 0.0, -by0
    k = np.int64(4)
    for t in range(8):
        ca, sa = DIRS[t, 0], DIRS[t, 1]
        jb, vb = 0, -np.inf
        for j in range(E):
            v = S[j, 3] * ca + S[j, 4] * sa
            if v > vb:
                jb, vb = j, v
        if not inset[jb]:
            inset[jb] = True
            G[k, 0], G[k, 1], G[k, 2], b[k] = -S[jb, 3], -S[jb, 4], 1.0, -S[jb, 5]
            k += 1
    anyrow = np.int64(-1)  # a typed value: a literal -1 compiles _best_vertex once more
    x, y, r, ok = _best_vertex(G, b, k, anyrow, tol, M, 0)
    steps = np.int64(0)
    while ok:
        steps += 1
        jm, sm = -1, np.inf
        for j in range(E):
            s = S[j, 3] * x + S[j, 4] * y - S[j, 5]
            if s < sm:
                jm, sm = j, s
        if sm >= r - tol or inset[jm] or k == MAX_ROWS:
            ok = sm >= r - tol or inset[jm]
            return x, y, sm, steps, ok
        inset[jm] = True
        G[k, 0], G[k, 1], G[k, 2], b[k] = -S[jm, 3], -S[jm, 4], 1.0, -S[jm, 5]
        k += 1
        x, y, r, ok = _best_vertex(G, b, k, k - 1, tol, M, k - 1)
        if not ok:  # rounding left the plane's vertices infeasible: enumerate them all
            x, y, r, ok = _best_vertex(G, b, k, anyrow, tol, M, k)
    return x, y, r, steps, False


# size: a compiled (numba) kernel: the cutting-plane loop in one body
@njit(cache=True)
def _edge_contact(q, x, y, lim, V, S):
    """Edge ``q``'s candidate contact at the centre ``(x, y)`` within ``lim`` (m):
    whether there is one, its point, normal, whether it is a vertex and which
    (:func:`._contacts.contact_points`'s arithmetic, edge by edge)."""
    n = V.shape[0]
    wx, wy = x - V[q, 0], y - V[q, 1]
    t = (wx * S[q, 0] + wy * S[q, 1]) / S[q, 2]
    t = min(1.0, max(0.0, t))
    ex, ey = wx - t * S[q, 0], wy - t * S[q, 1]
    dd = np.sqrt(ex * ex + ey * ey)
    if dd > lim:
        return False, 0.0, 0.0, 0.0, 0.0, False, -1
    if 0.0 < t < 1.0:  # the foot on the edge, from the edge (not from the centre)
        return True, V[q, 0] + t * S[q, 0], V[q, 1] + t * S[q, 1], S[q, 3], S[q, 4], \
            False, -1
    v = q if t <= 0.0 else (q + 1 if q + 1 < n else 0)
    if dd > 0.0:
        return True, V[v, 0], V[v, 1], ex / dd, ey / dd, True, v
    # a centre on the vertex (a degenerate circle): the edge's normal
    return True, V[v, 0], V[v, 1], S[q, 3], S[q, 4], True, v


# size: one compiled pass over the ring's edges, each contact test an early branch
@njit(cache=True)
def _ring_contacts(x, y, lim, V, S, out):
    """The contacts of a convex ring's circle into ``out[1:k + 1]`` as ``(px, py, nx,
    ny, is_vertex, gap, 0)`` sorted by angle (``out[1, 6]``: the vertex count): the
    values of :func:`._contacts.contact_points` without its arrays (two passes over
    the edges: the angles and the first in order, then the rows in place; a vertex
    reached from both its edges is kept once). Returns ``k``, or -1 when the boundary
    order is not the angular order up to a rotation (not a convex ring's)."""
    n = V.shape[0]
    k = np.int64(0)
    descents, first, kk = 0, 0, np.int64(1)
    for p in range(2):  # 0: count and find the first in angular order; 1: write
        k = 0
        prev_v, v0 = -1, False  # the vertex recorded by the last edge; vertex 0's record
        for q in range(n):
            hit, px, py, nx, ny, isv, v = _edge_contact(q, x, y, lim, V, S)
            rec = -1
            if hit and isv and (v == prev_v or (v == 0 and v0 and q == n - 1)):
                hit = False  # the vertex is kept once
            if hit:
                if isv:
                    rec = v
                    if q == 0 and v == 0:
                        v0 = True
                if p == 0:
                    out[k + 1, 6] = atan2(-ny, -nx)
                else:  # (row k + 1's column 6 is written by neither pass 1 nor below)
                    i = (k - first) % kk + 1
                    out[i, 0], out[i, 1], out[i, 2], out[i, 3] = px, py, nx, ny
                    out[i, 4], out[i, 5] = 1.0 if isv else 0.0, out[k + 1, 6]
                k += 1
            prev_v = rec
        if p == 0:
            kk = k
            for i in range(k):
                if out[i + 1, 6] < out[(i - 1 if i > 0 else k - 1) + 1, 6]:
                    descents += 1
                    first = i
            if descents > 1 or k == 0:
                return -1
    nv = 0.0
    a0 = out[1, 5]
    for i in range(k):  # angles to gaps, cyclically
        nxt = out[i + 2, 5] if i + 1 < k else a0 + 2.0 * np.pi
        nv += out[i + 1, 4]
        out[i + 1, 5] = nxt - out[i + 1, 5]
        out[i + 1, 6] = 0.0
    out[1, 6] = nv
    return k


@njit(cache=True)
def _edge_table(V, S):
    """Fill ``S (n, 6)`` with each edge's direction, squared length and inward unit
    normal (columns 0-4) of the ring ``V (n, 2)``; returns its bounding box."""
    n = V.shape[0]
    x0, y0, x1, y1 = np.inf, np.inf, -np.inf, -np.inf
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        x0, y0 = min(x0, V[i, 0]), min(y0, V[i, 1])
        x1, y1 = max(x1, V[i, 0]), max(y1, V[i, 1])
        dx, dy = V[j, 0] - V[i, 0], V[j, 1] - V[i, 1]
        S[i, 0], S[i, 1] = dx, dy
        S[i, 2] = dx * dx + dy * dy
        ln = np.sqrt(S[i, 2])
        S[i, 3], S[i, 4] = -dy / ln, dx / ln
    return x0, y0, x1, y1


@njit(cache=True)
def _offsets(V, S, x0, y0, x1, y1):
    """The edges' offsets ``h_j`` about the local origin (the bounding box's centre)
    into ``S[:, 5]``; returns the origin, the size (the box's diagonal) and the largest
    magnitude among the coordinates and the size (m)."""
    ox, oy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    L = np.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2)
    big = max(-x0, -y0, x1, y1, L)
    for j in range(V.shape[0]):
        S[j, 5] = S[j, 3] * (V[j, 0] - ox) + S[j, 4] * (V[j, 1] - oy)
    return ox, oy, L, big


#: The largest gap (rad) from which the general route resolves a possible slide
#: (``pi - 1e3 GAP_TOL``, :data:`graspopt.mic.result.GAP_TOL`).
SLIDE_GAP = np.pi - 1e3 * 1e-9


@njit(cache=True)
def ring_circle_into(V, out):
    """The exact MIC of a hole-free ring ``V (n, 2)`` (CCW, absolute coordinates, may
    be read-only) and its contacts, into ``out (n + 1, 7)`` (allocated by the caller:
    numba's conversion of a returned array costs more than a triangle's solve).

    The local origin is the bounding box's centre; the LP's tolerance is 64 ulps of
    the size, contacts are within ``min(1e-9 size, max(1e-6 r, 1e-12 size))`` plus 128
    ulps of the largest coordinate. Row 0 of ``out`` is ``(x, y, r, steps, 1, max_gap,
    gap_tol)``; rows ``1..k`` the contacts ``(px, py, nx, ny, is_vertex, gap, 0)``
    sorted by angle, except that ``out[1, 6]`` holds the number of vertex contacts.

    Returns ``(k, r, max_gap, code)``: ``k`` the number of contacts, 0 when the
    general route must decide (a reflex vertex, a failed LP) and ``-k`` when a slide
    is possible (a gap of at least :data:`SLIDE_GAP`: :func:`ring_slide_into` resolves
    it from ``out``); ``r`` the radius (m); ``max_gap``
    the largest gap (rad); ``code`` the separation class (0 inseparable, 1 improper,
    2 separable: :func:`graspopt.mic.result.classify`'s rule at ``out[0, 6]``).
    """
    n = V.shape[0]
    S = np.empty((n, 6))  # per edge: direction (2), squared length, normal (2), offset
    x0, y0, x1, y1 = _edge_table(V, S)
    for i in range(n):
        p = i - 1 if i > 0 else n - 1
        if S[p, 0] * S[i, 1] < S[p, 1] * S[i, 0]:  # a reflex vertex: not convex
            return 0, 0.0, 0.0, 0
    ox, oy, L, big = _offsets(V, S, x0, y0, x1, y1)
    eps = 2.220446049250313e-16
    x, y, r, steps, ok = convex_mic(S, x0 - ox, y0 - oy, x1 - ox, y1 - oy, 64.0 * eps * L)
    if not (ok and r > 0):
        return 0, 0.0, 0.0, 0
    k, max_gap, code = _circle_into(x + ox, y + oy, r, steps, V, S, L, big, out)
    if k < 0:  # cannot happen for a convex ring with its centre inside
        return 0, 0.0, 0.0, 0
    if max_gap >= SLIDE_GAP:
        return -k, r, max_gap, 0
    return k, r, max_gap, code


@njit(cache=True)
def _circle_into(x, y, r, steps, V, S, L, big, out):
    """The circle ``(x, y, r)`` (m) of a convex ring ``V`` (its edge table ``S``, size
    ``L`` and largest magnitude ``big``, m) into ``out`` (:func:`ring_circle_into`'s
    layout): its contacts, largest gap and class. Returns ``(k, max_gap, code)``, ``k
    = -1`` when the contacts are not in angular order (not a convex ring's)."""
    eps = 2.220446049250313e-16
    lim = r + min(1e-9 * L, max(1e-6 * r, 1e-12 * L)) + 128.0 * eps * big
    k = _ring_contacts(x, y, lim, V, S, out)
    if k < 0:
        return -1, 0.0, 0
    max_gap = 2.0 * np.pi
    if k > 1:
        max_gap = 0.0
        for i in range(k):
            max_gap = max(max_gap, out[i + 1, 5])
    # the class's angular tolerance (graspopt.mic.result.gap_tolerance)
    tol = max(1e-9, 64.0 * eps * big / r)
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = x, y, r, steps
    out[0, 4], out[0, 5], out[0, 6] = 1.0, max_gap, tol
    code = 0 if max_gap < np.pi - tol else (1 if max_gap <= np.pi + tol else 2)
    return k, max_gap, code


@njit(cache=True)
def rings_circles_into(X, starts, ring, C, R, K):
    """:func:`ring_circle_into` on many rings, the ring ``i`` being
    ``X[starts[i]:starts[i + 1]]`` (m) and solved where ``ring[i]`` (a convex hole-free
    ring): its centre into ``C[i]`` (m), its radius into ``R[i]`` (m) and its ``k`` into
    ``K[i]`` (``K[i] <= 0``: the general route must decide, ``C[i]`` and ``R[i]`` are
    left as they are)."""
    m = starts.shape[0] - 1
    nmax = 0
    for i in range(m):
        nmax = max(nmax, starts[i + 1] - starts[i])
    out = np.empty((nmax + 1, 7))
    for i in range(m):
        if not ring[i]:
            continue
        k, r, _, _ = ring_circle_into(X[starts[i]:starts[i + 1]], out)
        K[i] = k
        if k > 0:
            C[i, 0], C[i, 1], R[i] = out[0, 0], out[0, 1], r


#: ``|gap - pi|`` (rad) within which two antiparallel edge contacts may slide
#: (``1e3 GAP_TOL``, as :func:`graspopt.mic.exact._resolve_slide` tests it).
SLIDE_TOL = 1e3 * 1e-9


@njit(cache=True)
def _edge_of(S, nx, ny):
    """The edge whose inward normal is ``(nx, ny)`` bit for bit (an edge contact's), or
    -1."""
    for q in range(S.shape[0]):
        if S[q, 3] == nx and S[q, 4] == ny:
            return q
    return -1


@njit(cache=True)
def _slide_end(S, qa, qb, lx, ly, r, ex, ey, L, big):
    """The far end of the slide of the circle ``(lx, ly, r)`` (local coordinates, m)
    along the unit direction ``(ex, ey)`` between the antiparallel edges ``qa`` and
    ``qb``: the vertex (Cramer) of their lines and of the edge line that stops it
    first (the least ``t`` at which its slack, falling as ``t n . e``, reaches ``r``).
    Returns the vertex's local ``x, y`` and ok (False when no edge stops it beyond
    ``1e-12 L``, or when the vertex's radius is below ``r (1 - 1e-10)`` by more than 16
    ulps of ``big``, the largest coordinate: the two edges converge, the circle cannot
    slide)."""
    jb, tb = -1, np.inf
    rr = r * (1 - 1e-10)  # the tangent edges' slack stays at r along the slide
    for j in range(S.shape[0]):
        ne = S[j, 3] * ex + S[j, 4] * ey
        if j == qa or j == qb or ne >= 0.0:
            continue
        t = (S[j, 3] * lx + S[j, 4] * ly - S[j, 5] - rr) / -ne
        if t < tb:
            jb, tb = j, t
    if jb < 0 or not tb > 1e-12 * L:
        return 0.0, 0.0, False
    G = np.empty((3, 3))
    b = np.empty(3)
    for i in range(3):
        q = qa if i == 0 else (qb if i == 1 else jb)
        G[i, 0], G[i, 1], G[i, 2], b[i] = -S[q, 3], -S[q, 4], 1.0, -S[q, 5]
    x, y, z, ok = _solve3(G, b, 0, 1, 2)
    # edges that converge (not antiparallel to rounding) shrink the circle: no slide
    return x, y, ok and z >= rr - 16.0 * 2.220446049250313e-16 * big


@njit(cache=True)
def _close(a, b):
    """``numpy.isclose(a, b)``'s default rule."""
    return abs(a - b) <= 1e-8 + 1e-5 * abs(b)


# size: exact.py's slide resolution compiled, each candidate rule one branch
@njit(cache=True)
def ring_slide_into(V, out, k, rx, ry):
    """Resolve the slide :func:`ring_circle_into` left in ``out`` (its return ``-k``):
    both ends of the slide between antiparallel edges, and the tie rule of
    :func:`graspopt.mic.exact._resolve_slide` (the candidates: the centre when it has
    three contacts, then the far end of every gap of pi; the one nearest the point
    ``(rx, ry)`` wins (m, the area centroid or the caller's), the first of equals; a
    symmetric strip's ends are equally near its centroid but for rounding).

    An end is the vertex of the two edge lines and the line that stops the slide (the
    LP's other optimal vertex, Cramer's rule in local coordinates). The winner's
    circle is written into ``out`` as :func:`ring_circle_into` writes it (its radius
    its clearance).

    Returns ``(k, r, max_gap, code)`` as :func:`ring_circle_into` (``k = 0``: the
    general route must decide), then the number of ties (0 to 2) and their centres
    ``x0, y0, x1, y1`` (m; scalars: a returned array costs more than the solve).
    """
    n = V.shape[0]
    S = np.empty((n, 6))
    x0, y0, x1, y1 = _edge_table(V, S)
    ox, oy, L, big = _offsets(V, S, x0, y0, x1, y1)
    x, y, r, max_gap, tol = out[0, 0], out[0, 1], out[0, 2], out[0, 5], out[0, 6]
    code = 0 if max_gap < np.pi - tol else (1 if max_gap <= np.pi + tol else 2)
    C = np.empty((3, 2))  # the candidates
    nc = 0
    if k >= 3:
        C[0, 0], C[0, 1], nc = x, y, 1
    for i in range(k):
        ia, ib = i + 1, (i + 1) % k + 1
        if abs(out[ia, 5] - np.pi) > SLIDE_TOL or out[ia, 4] > 0.5 or out[ib, 4] > 0.5 \
                or out[ia, 2] * out[ib, 2] + out[ia, 3] * out[ib, 3] > -1 + 1e-12:
            continue
        ux, uy = out[ia, 0] - x, out[ia, 1] - y
        h = math.hypot(ux, uy)  # into the empty half: a's outward direction turned +90 deg
        qa, qb = _edge_of(S, out[ia, 2], out[ia, 3]), _edge_of(S, out[ib, 2], out[ib, 3])
        if qa < 0 or qb < 0 or nc == 3:
            return 0, 0.0, 0.0, 0, 0, 0.0, 0.0, 0.0, 0.0
        ex, ey, ok = _slide_end(S, qa, qb, x - ox, y - oy, r, -uy / h, ux / h, L, big)
        if ok:
            C[nc, 0], C[nc, 1], nc = ex + ox, ey + oy, nc + 1
    if nc == (1 if k >= 3 else 0):  # no slide: the circle stays
        return k, r, max_gap, code, 0, 0.0, 0.0, 0.0, 0.0
    best, bd = 0, np.inf
    for i in range(nc):
        d = math.hypot(C[i, 0] - rx, C[i, 1] - ry)
        if d < bd:
            best, bd = i, d
    bx, by = C[best, 0], C[best, 1]
    moved = not (_close(bx, x) and _close(by, y))
    nt = 0
    for i in range(nc):  # the ties, in place in C
        if i != best and not (k < 3 and moved and _close(C[i, 0], x) and _close(C[i, 1], y)):
            C[nt, 0], C[nt, 1], nt = C[i, 0], C[i, 1], nt + 1
    if not moved:
        return k, r, max_gap, code, nt, C[0, 0], C[0, 1], C[1, 0], C[1, 1]
    r = np.inf  # the new centre's clearance (Segments.closest's arithmetic)
    for q in range(n):
        t = ((bx - V[q, 0]) * S[q, 0] + (by - V[q, 1]) * S[q, 1]) / S[q, 2]
        t = min(1.0, max(0.0, t))
        dx, dy = bx - (V[q, 0] + t * S[q, 0]), by - (V[q, 1] + t * S[q, 1])
        r = min(r, np.sqrt(dx ** 2 + dy ** 2))
    k, max_gap, code = _circle_into(bx, by, r, out[0, 3], V, S, L, big, out)
    if k < 0:
        return 0, 0.0, 0.0, 0, 0, 0.0, 0.0, 0.0, 0.0
    return k, r, max_gap, code, nt, C[0, 0], C[0, 1], C[1, 0], C[1, 1]
