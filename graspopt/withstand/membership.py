"""Membership of many wrenches in a wrench set's halfspace form: one compiled pass.

:meth:`graspopt.withstand.WrenchSet.margin` is the smallest signed distance of a
wrench to the set's facet planes; ``withstands`` and ``contains`` only ask on
which side of two thresholds it lies. :func:`classify` answers that for each
wrench in one compiled loop over the wrenches: the wrench moved to the set's
centre and scaled as :meth:`~graspopt.withstand.WrenchSet.margin` does (the
same operations), then its distances to the facet planes (each facet's factor
folded into its normal and offset once: ``off_j fac_j - (fac_j N_j) . w``), their minimum
taken in a branch-free loop that the compiler runs in SIMD lanes (``fastmath``:
a product and a sum may be fused, which moves a margin by a rounding error and
so matters only for a wrench at a threshold itself; ``withstands`` asks the LP
about every wrench within its band of the boundary). A wrench inside a ball
that lies inside the set with room to spare is accepted without the facets. No
array of wrenches by facets is formed.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from ..forces.model import about

__all__ = ["classify", "BELOW", "ABOVE", "BETWEEN"]

#: Per wrench: margin below ``lo``; above ``hi``; in ``[lo, hi]``.
BELOW, ABOVE, BETWEEN = 0, 1, 2


@njit(cache=True, fastmath=True)
def _classify(W, c0, c1, inv_l, K, P, Q, R, lo, hi, ball, out):
    F = K.shape[0]
    b0, b1, b2, r2 = ball[0], ball[1], ball[2], ball[3]
    for i in range(W.shape[0]):
        fx = W[i, 0]
        fy = W[i, 1]
        mz = (W[i, 2] - (c0 * fy - c1 * fx)) * inv_l  # about the centre, over the length
        d0, d1, d2 = fx - b0, fy - b1, mz - b2
        if d0 * d0 + d1 * d1 + d2 * d2 < r2:  # inside the ball: above hi at every facet
            out[i] = ABOVE
            continue
        m = np.inf
        for j in range(F):  # branch-free: the facets' loop runs in SIMD lanes
            m = min(m, K[j] - (P[j] * fx + Q[j] * fy + R[j] * mz))
        out[i] = BELOW if m < lo else (ABOVE if m > hi else BETWEEN)


def classify(S, W: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Where each wrench's margin in the set ``S`` lies: :data:`BELOW` ``lo``,
    :data:`ABOVE` ``hi`` or :data:`BETWEEN` (scaled units, ``lo <= hi``).

    Parameters
    ----------
    S : WrenchSet
        The set (its local facets and centre).
    W : ndarray, shape (n, 3)
        Finite wrenches (fx, fy, mz; N, N, N m) about the object origin.
    lo, hi : float
        Margin thresholds (scaled units, ``(f_x, f_y, m_z / L)``).

    Returns
    -------
    ndarray of int8, shape (n,)
    """
    W = np.ascontiguousarray(W, dtype=float)
    out = np.empty(W.shape[0], dtype=np.int8)
    if S.empty:  # margin -inf everywhere
        out[:] = BELOW
        return out
    N, off, fac = S._facets()
    N = np.asarray(N, dtype=float)
    off = np.asarray(off, dtype=float)
    fac = np.asarray(fac, dtype=float)
    # each facet's margin (off_j - N_j . w) fac_j as K_j - (fac_j N_j) . w: one product
    # fewer per facet, the same margin up to rounding
    K = np.ascontiguousarray(off * fac)
    P, Q, R = (np.ascontiguousarray(N[:, i] * fac) for i in range(3))
    _classify(W, float(S.center[0]), float(S.center[1]), 1.0 / S.length, K, P, Q, R,
              float(lo), float(hi), _ball(S, N, off, fac, hi), out)
    return out


def _ball(S, N: np.ndarray, off: np.ndarray, fac: np.ndarray, hi: float) -> np.ndarray:
    """``(centre, radius^2)`` of a ball (scaled local coordinates) whose every point has a
    margin above ``hi`` at every facet, with room for rounding; radius 0 when none.

    Each facet's margin ``(off_j - N_j . w) fac_j`` falls by at most ``|N_j| fac_j`` per
    unit of distance from the centre (the vertices' mean)."""
    V = about(S.vertices, S.center) * np.array([1.0, 1.0, 1.0 / S.length])
    c = V.mean(axis=0)
    slope = float(np.max(np.linalg.norm(N, axis=1) * fac))
    room = 1e-9 * (1.0 + float(np.max(np.abs(off * fac))) + abs(hi))
    r = (float(np.min((off - N @ c) * fac)) - hi - room) / slope if slope > 0 else 0.0
    return np.r_[c, max(r, 0.0) ** 2]
