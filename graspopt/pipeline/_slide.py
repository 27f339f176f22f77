"""Batched geometry of :func:`graspopt.pipeline.candidates.touch_once`'s trial slides.

Each function evaluates, for many query points at once, exactly the floating-point
operations its one-point counterpart performs (:meth:`Segments.closest`,
:meth:`Object2D.walk`, ``candidates._reach_point``), element by element in the same
order, so every row is bit-identical to the one-point result; only the Python
overhead per point is gone. :func:`clear_candidates` is a necessary condition for
:func:`~graspopt.pipeline.candidates.contact_fault` to return ``""``: it never rejects a
contact the exact check accepts, so the first accepted row, confirmed by the exact
check, is the first clear trial.
"""

from __future__ import annotations

import numpy as np

from ..geometry import Object2D

__all__ = ["closest_many", "walk_many", "reach_many", "clear_candidates"]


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
    ring = s.ring[segment]
    lo = int(np.searchsorted(s.ring, ring, side="left"))
    hi = int(np.searchsorted(s.ring, ring, side="right"))
    L = np.sqrt(s.length2[lo:hi])
    cum = np.concatenate(([0.0], np.cumsum(L)))
    per = cum[-1]
    pos = (cum[segment - lo] + float(t) * L[segment - lo] + ds) % per
    k = np.minimum(np.maximum(np.searchsorted(cum, pos, side="left") - 1, 0), hi - lo - 1)
    tt = np.minimum(1.0, np.maximum(0.0, (pos - cum[k]) / L[k]))
    return s.a[lo + k] + tt[:, None] * s.d[lo + k], s.normal[lo + k].copy()


def reach_many(obj: Object2D, P: np.ndarray, N: np.ndarray, tip_radius: float,
               iterations: int, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """``candidates._reach_point`` for every row of ``P``, ``N`` (K, 2): contacts, normals.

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
        d, t = closest_many(obj, c)
        j = np.argmin(d, axis=1)
        p = _points(obj, j, t[np.arange(len(j)), j])
        v = c - p
        dist = np.hypot(v[:, 0], v[:, 1])
        inside = np.asarray(obj.contains(c), dtype=bool)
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
    d, t = closest_many(obj, C)
    ok = ~np.asarray(obj.contains(C), dtype=bool)
    ok &= ~(d.min(axis=1) < tip_radius * (1 - 1e-9))
    local = ((t > 0) & (t < 1)) | ((t >= 1) & (t[:, seg.next] <= 0))
    ii, jj = np.nonzero(local & (d < tip_radius + clearance))
    if ii.size:
        q = _points(obj, jj, t[ii, jj])
        far = np.hypot(*(q - P[ii]).T) > 2 * separation * (1 + 1e-9)
        ok[ii[far]] = False
    rows = np.flatnonzero(ok)
    if not rows.size or end_margin <= 0:
        return ok
    dp, tp = closest_many(obj, P[rows])
    j = np.argmin(dp, axis=1)
    tj = tp[np.arange(len(j)), j]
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
