"""Batched geometry of :func:`graspopt.pipeline.candidates.touch_once`'s trial slides.

Each function evaluates, for many query points at once, exactly the floating-point
operations its one-point counterpart performs (:meth:`Segments.closest`,
:meth:`Object2D.walk`, the fixed point of
:func:`graspopt.pipeline.placement.reachable`), element by element in the same
order, so every row is bit-identical to the one-point result; only the Python
overhead per point is gone. :func:`clear_candidates` is a necessary condition for
:func:`~graspopt.pipeline.candidates.contact_fault` to return ``""``: it never rejects a
contact the exact check accepts, so the first accepted row, confirmed by the exact
check, is the first clear trial.

On a large boundary (:data:`PRUNE_MIN` segments or more) the nearest segment and the
near local minima are found among the segments of the blocks of :data:`BLOCK`
consecutive segments whose bounding box can hold them (a box nearer than the nearest
segment of the nearest box, with a margin far above rounding): the same segments
are evaluated by the same operations, in increasing index order, so the nearest is
the same first minimum and every value the same bits.
"""

from __future__ import annotations

import weakref

import numpy as np
import shapely

from ..geometry import Object2D

__all__ = ["closest_many", "nearest_many", "contains_many", "walk_many", "reach_many",
           "clear_candidates", "BLOCK", "PRUNE_MIN"]

#: Consecutive boundary segments per bounding box of the pruned queries.
BLOCK = 32
#: Boundaries with at least this many segments are queried through the boxes.
PRUNE_MIN = 512
#: Relative and absolute (to the object size) margins of the box tests: a box is kept
#: when its distance is within them of the bound (rounding is ~1e-16 relative).
_REL, _ABS = 1e-9, 1e-12
_boxes: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class _Boxes:
    """Bounding boxes of blocks of :data:`BLOCK` consecutive segments of one object."""

    def __init__(self, obj: Object2D) -> None:
        s = obj.segments
        E = len(s.a)
        nb = -(-E // BLOCK)
        #: segment indices of each block, shape (nb, BLOCK); the last block repeats E - 1
        self.idx = np.minimum(np.arange(nb * BLOCK), E - 1).reshape(nb, BLOCK)
        b = s.a + s.d
        lo, hi = np.minimum(s.a, b)[self.idx], np.maximum(s.a, b)[self.idx]
        self.lo, self.hi = lo.min(axis=1), hi.max(axis=1)
        self.eps = _ABS * obj.size
        #: an indexed (prepared) copy of the polygon, the same coordinates
        self.polygon = shapely.from_wkb(shapely.to_wkb(obj.polygon))
        shapely.prepare(self.polygon)


def _boxes_of(obj: Object2D) -> _Boxes:
    """The object's boxes, built once per object (and dropped with it)."""
    bx = _boxes.get(obj)
    if bx is None:
        bx = _boxes[obj] = _Boxes(obj)
    return bx


def contains_many(obj: Object2D, C: np.ndarray) -> np.ndarray:
    """:meth:`Object2D.contains` of points ``C`` (K, 2), bool (K,); on a large boundary
    by the same exact predicate on an indexed copy of the polygon."""
    if len(obj.segments.a) < PRUNE_MIN:
        return np.asarray(obj.contains(C), dtype=bool)
    return np.asarray(shapely.covers(_boxes_of(obj).polygon, shapely.points(C)), dtype=bool)


def _box_distance(bx: _Boxes, C: np.ndarray) -> np.ndarray:
    """Distance (m) from each of ``C`` (K, 2) to each box (K, nb): below every segment's."""
    dx = np.maximum(np.maximum(bx.lo[:, 0] - C[:, 0:1], C[:, 0:1] - bx.hi[:, 0]), 0.0)
    dy = np.maximum(np.maximum(bx.lo[:, 1] - C[:, 1:2], C[:, 1:2] - bx.hi[:, 1]), 0.0)
    return np.hypot(dx, dy)


def _gather(obj: Object2D, C: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`closest_many`'s distances and parameters at segments ``idx`` (K, M) only."""
    s = obj.segments
    a0, a1, d0, d1 = s.a[idx, 0], s.a[idx, 1], s.d[idx, 0], s.d[idx, 1]
    w0 = C[:, 0:1] - a0
    w1 = C[:, 1:2] - a1
    t = np.clip((w0 * d0 + w1 * d1) / s.length2[idx], 0.0, 1.0)
    e0 = C[:, 0:1] - (a0 + t * d0)
    e1 = C[:, 1:2] - (a1 + t * d1)
    return np.sqrt(e0 ** 2 + e1 ** 2), t


def _kept_segments(bx: _Boxes, keep: np.ndarray) -> np.ndarray:
    """Segment indices (K, M BLOCK) of each row's kept boxes ``keep`` (K, nb), in
    increasing order; a row with fewer boxes repeats its last (only repeats follow)."""
    K = len(keep)
    counts = keep.sum(axis=1)
    M = int(counts.max())
    order = np.argsort(~keep, axis=1, kind="stable")[:, :M]
    last = order[np.arange(K), np.maximum(counts, 1) - 1]
    blocks = np.where(np.arange(M) < counts[:, None], order, last[:, None])
    return bx.idx[blocks].reshape(K, M * BLOCK)


def closest_many(obj: Object2D, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distances and segment parameters from each of ``C`` (K, 2) (m) to every segment.

    Returns
    -------
    dist, t : ndarray, shape (K, E)
        Row ``i`` equals ``obj.segments.closest(C[i])``'s distances and parameters.
    """
    s = obj.segments
    w0 = C[:, 0:1] - s.a[:, 0]
    w1 = C[:, 1:2] - s.a[:, 1]
    t = np.clip((w0 * s.d[:, 0] + w1 * s.d[:, 1]) / s.length2, 0.0, 1.0)
    e0 = C[:, 0:1] - (s.a[:, 0] + t * s.d[:, 0])
    e1 = C[:, 1:2] - (s.a[:, 1] + t * s.d[:, 1])
    return np.sqrt(e0 ** 2 + e1 ** 2), t


def nearest_many(obj: Object2D, C: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The nearest segment of each of ``C`` (K, 2) (m), as ``argmin`` of
    :meth:`Segments.closest`'s distances picks it (the first of equals).

    Returns
    -------
    j : ndarray of int, shape (K,)
    t, dist : ndarray, shape (K,)
        The parameter on it and the distance (m), bit for bit as the full scan's.
    """
    r = np.arange(len(C))
    if len(obj.segments.a) < PRUNE_MIN:
        d, t = closest_many(obj, C)
        j = np.argmin(d, axis=1)
        return j, t[r, j], d[r, j]
    bx = _boxes_of(obj)
    lb = _box_distance(bx, C)
    d0, _ = _gather(obj, C, bx.idx[np.argmin(lb, axis=1)])
    bound = d0.min(axis=1)  # at least the least distance: every nearest segment's box is kept
    idx = _kept_segments(bx, lb <= bound[:, None] * (1 + _REL) + bx.eps)
    d, t = _gather(obj, C, idx)
    k = np.argmin(d, axis=1)
    return idx[r, k], t[r, k], d[r, k]


def _near_minima(obj: Object2D, C: np.ndarray, reach: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The local minima of the distance from each of ``C`` (K, 2) nearer than ``reach``
    (m), as :func:`graspopt.hand.touch.disc_touches` finds them: rows, segments and
    parameters (a minimum may be listed more than once)."""
    s = obj.segments
    if len(s.a) < PRUNE_MIN:
        d, t = closest_many(obj, C)
        local = ((t > 0) & (t < 1)) | ((t >= 1) & (t[:, s.next] <= 0))
        ii, jj = np.nonzero(local & (d < reach))
        return ii, jj, t[ii, jj]
    bx = _boxes_of(obj)
    keep = _box_distance(bx, C) <= reach * (1 + _REL) + bx.eps
    if not keep.any():
        return np.empty(0, dtype=int), np.empty(0, dtype=int), np.empty(0)
    idx = _kept_segments(bx, keep)
    d, t = _gather(obj, C, idx)
    _, tn = _gather(obj, C, s.next[idx])
    local = ((t > 0) & (t < 1)) | ((t >= 1) & (tn <= 0))
    ii, kk = np.nonzero(local & (d < reach))
    return ii, idx[ii, kk], t[ii, kk]


def _points(obj: Object2D, j: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points at parameters ``t`` of segments ``j`` (as :meth:`Segments.closest` forms them)."""
    s = obj.segments
    return s.a[j] + t[:, None] * s.d[j]


def walk_many(obj: Object2D, segment: int, t: float, ds: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`Object2D.walk` from one start for every slide of ``ds`` (K,) (m).

    Returns
    -------
    points, normals : ndarray, shape (K, 2)
    """
    s = obj.segments
    lo, hi, L, cum = obj.ring_arcs(segment)
    pos = (cum[segment - lo] + float(t) * L[segment - lo] + ds) % cum[-1]
    k = np.minimum(np.maximum(np.searchsorted(cum, pos, side="left") - 1, 0), hi - lo - 1)
    tt = np.minimum(1.0, np.maximum(0.0, (pos - cum[k]) / L[k]))
    return s.a[lo + k] + tt[:, None] * s.d[lo + k], s.normal[lo + k].copy()


def reach_many(obj: Object2D, P: np.ndarray, N: np.ndarray, tip_radius: float,
               iterations: int, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """The fixed point of :func:`graspopt.pipeline.placement.reachable` for every row of
    ``P``, ``N`` (K, 2): contacts, normals.

    A row whose centre comes back, bit for bit, to where it was two iterations
    before cycles with period 2 (the iteration is a function of the centre alone):
    its answer after ``iterations`` is then known from the parity of what is left,
    and the row stops early (a fingertip in a hole narrower than it oscillates so).
    """
    seg = obj.segments
    C = P - tip_radius * N
    K = len(C)
    Pout, Out = np.empty((K, 2)), np.empty((K, 2))
    # the previous iteration's centre and answer of each row (period-2 cycles)
    Cb, Pb, Ob = np.full((K, 2), np.nan), np.empty((K, 2)), np.empty((K, 2))
    active = np.arange(K)
    stop = tol * obj.size
    for it in range(iterations):
        c = C[active]
        j, tj, _ = nearest_many(obj, c)
        p = _points(obj, j, tj)
        v = c - p
        dist = np.hypot(v[:, 0], v[:, 1])
        inside = contains_many(obj, c)
        small = dist < tol
        v = np.where(small[:, None], -seg.normal[j], v)
        dist = np.where(small, 1.0, dist)
        out = np.where(inside[:, None], -v, v) / dist[:, None]
        c_new = p + tip_radius * out
        step = c_new - c
        done = np.hypot(step[:, 0], step[:, 1]) < stop
        Pout[active], Out[active] = p, out
        cyc = ~done & np.all(c_new == Cb[active], axis=1)
        if cyc.any() and (iterations - 1 - it) % 2:
            # the last iteration would start from the previous centre: its answer
            rows = active[cyc]
            Pout[rows], Out[rows] = Pb[rows], Ob[rows]
        done |= cyc
        Cb[active], Pb[active], Ob[active] = c, p, out
        C[active[~done]] = c_new[~done]
        active = active[~done]
        if not active.size:
            break
    return Pout, -Out


def clear_candidates(obj: Object2D, P: np.ndarray, N: np.ndarray, tip_radius: float,
                     clearance: float, end_margin: float, separation: float,
                     smooth_turn: float) -> np.ndarray:
    """Which rows of contacts ``P`` with normals ``N`` (K, 2) may be free of a fault.

    A necessary condition for ``contact_fault(...) == ""`` (bool, shape (K,)): the
    fingertip does not cut into the object (exact); every local minimum of the
    distance within ``tip_radius + clearance`` lies within ``2 separation`` of the
    contact (each touch group is within ``separation`` of the contact when none
    faults, and each minimum within ``separation`` of its group); and the contact
    is ``end_margin`` from the ends of its edge unless the vertex may be smooth
    (turn tested with a margin, so that only the exact check decides near a bound).
    ``clearance`` includes the exact check's numerical margin.
    """
    seg = obj.segments
    C = P - tip_radius * N
    _, _, least = nearest_many(obj, C)
    ok = ~contains_many(obj, C)
    ok &= ~(least < tip_radius * (1 - 1e-9))
    ii, jj, tt = _near_minima(obj, C, tip_radius + clearance)
    if ii.size:
        q = _points(obj, jj, tt)
        far = np.hypot(*(q - P[ii]).T) > 2 * separation * (1 + 1e-9)
        ok[ii[far]] = False
    rows = np.flatnonzero(ok)
    if not rows.size or end_margin <= 0:
        return ok
    j, tj, _ = nearest_many(obj, P[rows])
    L = np.sqrt(seg.length2[j])
    prev = np.empty(len(seg.next), dtype=int)
    prev[seg.next] = np.arange(len(seg.next))
    for gap, ea, eb in ((tj * L, prev[j], j), ((1 - tj) * L, j, seg.next[j])):
        da, db = seg.d[ea], seg.d[eb]
        turn = np.arctan2(da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0],
                          np.einsum("ij,ij->i", da, db))
        longest = np.sqrt(np.maximum(seg.length2[ea], seg.length2[eb]))
        smooth = (longest < 2 * end_margin) & (turn >= -1e-9) & (turn < smooth_turn + 1e-9)
        ok[rows[(gap < end_margin) & ~smooth]] = False
    return ok
