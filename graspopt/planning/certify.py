"""Certified collision checks of straight joint-space segments.

A segment ``a -> b`` is certified when its clearance is proven above a
margin everywhere, not only at samples: on a piece ``[s0, s1]`` of the
segment parameter with end clearances ``d0, d1`` and Lipschitz constant
``L`` (:meth:`CSpace.lipschitz`), the clearance is at least
``(d0 + d1) / 2 - L (s1 - s0) / 2``. Pieces that pass are done; pieces
with an end at or below the margin fail the segment; the rest are split in
two, all pieces of all segments at once, up to ``max_depth`` halvings.
"""

from __future__ import annotations

import numpy as np

from .cspace import CSpace

__all__ = ["certify_segments", "certify_path", "min_clearance_on"]


def certify_segments(cs: CSpace, A: np.ndarray, B: np.ndarray, margin: float = 0.0,
                     max_depth: int = 30) -> np.ndarray:
    """Whether each segment ``A[k] -> B[k]`` (n, 3) keeps clearance > ``margin`` (m)."""
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.atleast_2d(np.asarray(B, dtype=float))
    n = A.shape[0]
    ok = np.ones(n, dtype=bool)
    L = cs.lipschitz(B - A)
    seg = np.arange(n)
    s0 = np.zeros(n)
    s1 = np.ones(n)
    d0 = cs.clearance(A)
    d1 = cs.clearance(B)
    for _ in range(max_depth + 1):
        bad = (np.minimum(d0, d1) <= margin)
        ok[seg[bad]] = False
        lower = 0.5 * (d0 + d1) - 0.5 * L[seg] * (s1 - s0)
        open_ = ~bad & (lower <= margin) & ok[seg]
        if not open_.any():
            return ok
        seg, s0, s1, d0, d1 = seg[open_], s0[open_], s1[open_], d0[open_], d1[open_]
        sm = 0.5 * (s0 + s1)
        dm = cs.clearance(A[seg] + sm[:, None] * (B[seg] - A[seg]))
        seg = np.r_[seg, seg]
        s0, s1 = np.r_[s0, sm], np.r_[sm, s1]
        d0, d1 = np.r_[d0, dm], np.r_[dm, d1]
    ok[seg] = False  # could not be proven within max_depth
    return ok


def certify_path(cs: CSpace, waypoints: np.ndarray, margin: float = 0.0) -> bool:
    """Every segment of a waypoint sequence (p, 3) certified above ``margin``."""
    W = np.asarray(waypoints, dtype=float)
    if len(W) < 2:
        return bool(cs.clearance(W).min() > margin)
    return bool(certify_segments(cs, W[:-1], W[1:], margin).all())


def min_clearance_on(cs: CSpace, a: np.ndarray, b: np.ndarray, samples: int = 64):
    """Sampled minimum clearance along a segment: (value, parameter s, point)."""
    s = np.linspace(0.0, 1.0, samples)
    P = a + s[:, None] * (b - a)
    d = cs.clearance(P)
    k = int(np.argmin(d))
    return float(d[k]), float(s[k]), P[k]
