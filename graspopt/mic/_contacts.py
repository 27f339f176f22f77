"""Compiled contact extraction: the boundary points at the radius from a centre,
with their angles about it (one small kernel).
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .._libm import atan2


@njit(cache=True)
def contact_points(x, y, lim, A, D, L2, N, NX):
    """The boundary points within ``lim`` (m) of a centre: one per edge whose closest
    point is interior (normal: the edge's), one per vertex where such closest points
    meet (normal: towards the centre). Returns points (k, 2), normals (k, 2), whether
    each is a vertex (k,), the gaps (k,) from each to the next (rad, cyclically; a
    single contact has a gap of 2 pi) and True, all sorted by the angle of the
    direction from the centre (``-normal``, exact for an edge), when the boundary
    order is the angular order up to a rotation (a convex ring; O(k)); otherwise the
    same unsorted, the angles in place of the gaps, and False (the caller sorts: a
    compiled sort costs seconds of first compilation)."""
    E = A.shape[0]
    pts = np.empty((E, 2))
    nrm = np.empty((E, 2))
    isv = np.zeros(E, dtype=np.bool_)
    seen = np.zeros(E, dtype=np.bool_)  # vertices, by the segment starting there
    k = np.int64(0)
    for q in range(E):
        wx, wy = x - A[q, 0], y - A[q, 1]
        t = (wx * D[q, 0] + wy * D[q, 1]) / L2[q]
        t = min(1.0, max(0.0, t))
        ex, ey = wx - t * D[q, 0], wy - t * D[q, 1]
        dd = np.sqrt(ex * ex + ey * ey)
        if dd > lim:
            continue
        if 0.0 < t < 1.0:  # the foot on the edge, from the edge (not from the centre)
            pts[k, 0], pts[k, 1] = A[q, 0] + t * D[q, 0], A[q, 1] + t * D[q, 1]
            nrm[k, 0], nrm[k, 1] = N[q, 0], N[q, 1]
            k += 1
            continue
        v = q if t <= 0.0 else NX[q]
        if seen[v]:
            continue
        seen[v] = True
        pts[k, 0], pts[k, 1] = A[v, 0], A[v, 1]
        if dd > 0.0:
            nrm[k, 0], nrm[k, 1] = ex / dd, ey / dd
        else:  # a centre on the vertex (a degenerate circle): the edge's normal
            nrm[k, 0], nrm[k, 1] = N[q, 0], N[q, 1]
        isv[k] = True
        k += 1
    ang = np.empty(k)
    for i in range(k):
        ang[i] = atan2(-nrm[i, 1], -nrm[i, 0])
    # a convex ring gives its contacts in angular order already, up to a rotation: O(k)
    descents = 0
    first = 0
    for i in range(k):
        if ang[i] < ang[i - 1 if i > 0 else k - 1]:
            descents += 1
            first = i
    order = np.empty(k, dtype=np.int64)
    for i in range(k):
        order[i] = (first + i) % k if descents <= 1 else i
    P = np.empty((k, 2))
    Q = np.empty((k, 2))
    V = np.empty(k, dtype=np.bool_)
    gaps = np.empty(k)
    for i in range(k):
        o = order[i]
        P[i, 0], P[i, 1], V[i] = pts[o, 0], pts[o, 1], isv[o]
        Q[i, 0], Q[i, 1] = nrm[o, 0], nrm[o, 1]
        nxt = ang[order[i + 1]] if i + 1 < k else ang[order[0]] + 2.0 * np.pi
        gaps[i] = nxt - ang[o] if descents <= 1 else ang[o]
    return P, Q, V, gaps, descents <= 1
