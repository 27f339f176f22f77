"""Certified collision checks of straight joint-space segments.

A segment ``a -> b`` is certified when its clearance is proven above a
margin everywhere, not only at samples. Each channel of
:meth:`CSpace.channels` (a fingertip distance ``D`` or an object
clearance) on a piece ``[s0, s1]`` of the segment parameter, of length
``h``, with end values ``D0, D1``, is bounded below by the larger of

- ``(D0 + D1) / 2 - L h / 2`` (``L``: its Lipschitz constant), and
- ``sqrt(min(D0^2, D1^2) - M h^2 / 8)`` (``-M``: a lower bound on ``Q''`` of
  its square ``Q = D^2``, so that ``Q`` stays above its chord minus
  ``M h^2 / 8``),

(:meth:`CSpace.bounds`). Pieces whose every channel bound clears the
margin are done; pieces with an end at or below the margin fail the
segment; the rest are split in two, all pieces of all segments at once, up
to ``max_depth`` halvings.
"""

from __future__ import annotations

import numpy as np

from .._jit import jit_mode
from ..errors import InvalidInputError
from . import _kernels
from .cspace import CSpace

__all__ = ["certify_segments", "certify_path", "min_clearance_on", "screen_segments",
           "screen_params"]


def certify_segments(cs: CSpace, A: np.ndarray, B: np.ndarray, margin: float = 0.0,
                     max_depth: int = 30, typical: float = 2e-3) -> np.ndarray:
    """Whether each segment ``A[k] -> B[k]`` (n, 3) keeps clearance > ``margin`` (m)
    and every joint in its range (:meth:`CSpace.segments_in_range`: no pin crossing).

    Each segment starts split into as many pieces as the second-order bound needs
    to prove a clearance of ``typical`` (m) in one pass (1 to 64), so that most
    segments are decided in two or three rounds of halving.
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.atleast_2d(np.asarray(B, dtype=float))
    n = A.shape[0]
    ok = cs.segments_in_range(A, B)  # a segment across the index pin is never certified
    if n == 0:
        return ok
    if not cs.objects and jit_mode() == "compile":  # the kernel: the same pieces, decisions
        kn = cs.kernel
        _kernels.certify_pairs(np.ascontiguousarray(A), np.ascontiguousarray(B), kn.ax,
                               kn.ay, kn.beta, kn.lf, kn.contact, kn.dmax, float(margin),
                               int(max_depth), float(typical), ok)
        return ok
    return _certify_arrays(cs, A, B, ok, margin, max_depth, typical)


def _certify_arrays(cs: CSpace, A, B, ok, margin, max_depth, typical) -> np.ndarray:
    """:func:`certify_segments` on arrays, breadth first over all pieces (any channels)."""
    n = A.shape[0]
    V = B - A
    L, M = cs.bounds(V)
    off = cs.offsets
    need = off + margin
    # initial pieces: M h^2 / 8 <= 2 D typical for the pairs' squared distances
    k = np.ceil(np.sqrt(M[:, :3].max(axis=1) * (1.0 / (16.0 * max(off[0], 1e-9) * typical))))
    k = np.clip(k, 1, 64).astype(np.intp)
    seg = np.repeat(np.arange(n), k)
    h = 1.0 / k[seg]
    last = np.cumsum(k) - 1
    s0 = (np.arange(len(seg)) - (last - k + 1)[seg]) * h
    d = cs.channels(np.concatenate([A[seg] + s0[:, None] * V[seg], B]))
    d0 = d[: len(seg)]
    d1 = d[1: len(seg) + 1].copy()
    d1[last] = d[len(seg):]
    hL = (0.5 * h)[:, None] * L[seg]
    hM = (0.125 * h * h)[:, None] * M[seg]
    for _ in range(max_depth + 1):
        dmin = np.minimum(d0, d1)
        lower = np.maximum(0.5 * (d0 + d1) - hL, np.sqrt(np.maximum(dmin * dmin - hM, 0.0)))
        open_ = (lower <= need).any(axis=1)
        if not open_.any():
            return ok
        bad = open_ & (dmin <= need).any(axis=1)
        if bad.any():
            ok[seg[bad]] = False
            open_ &= ok[seg]
            if not open_.any():
                return ok
        seg, s0, h = seg[open_], s0[open_], 0.5 * h[open_]
        d0, d1, hL, hM = d0[open_], d1[open_], 0.5 * hL[open_], 0.25 * hM[open_]
        sm = s0 + h
        dm = cs.channels(A[seg] + sm[:, None] * V[seg])
        seg = np.concatenate((seg, seg))
        s0 = np.concatenate((s0, sm))
        h = np.concatenate((h, h))
        hL = np.concatenate((hL, hL))
        hM = np.concatenate((hM, hM))
        d0, d1 = np.concatenate((d0, dm)), np.concatenate((dm, d1))
    ok[seg] = False  # could not be proven within max_depth
    return ok


def screen_params(samples: int) -> np.ndarray:
    """The ``samples`` interior parameters of the sampled screen, ``k / (samples + 1)``
    (as ``np.linspace(0, 1, samples + 2)[1:-1]``)."""
    if samples == 15:
        return _SCREEN_15
    return np.arange(1, samples + 1) * (1.0 / (samples + 1))


_SCREEN_15 = np.arange(1, 16) * (1.0 / 16)  # the default screen's parameters (constant)
_SCREEN_15.setflags(write=False)


def screen_segments(cs: CSpace, A: np.ndarray, B: np.ndarray, tau: float,
                    samples: int = 15) -> np.ndarray:
    """Sampled check, *not* a proof, that segments ``A[k] -> B[k]`` (n, 3) keep
    clearance > ``tau`` (m) at ``samples`` interior points: a cheap filter before
    :func:`certify_segments`."""
    s = screen_params(samples)
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if not cs.objects and A.ndim == 2:
        kn = cs.kernel
        out = np.empty(len(A), dtype=bool)
        _kernels.screen_pairs(np.ascontiguousarray(A), np.ascontiguousarray(B), s, kn.ax,
                              kn.ay, kn.beta, kn.lf, kn.contact, float(tau), out)
        return out
    s = s[:, None, None]
    return cs.clearance(A + s * (B - A)).min(axis=0) > tau


def certify_path(cs: CSpace, waypoints: np.ndarray, margin: float = 0.0) -> bool:
    """Every segment of a waypoint sequence (p, 3) certified above ``margin`` (m) and
    inside the joint range (no pin crossing); non-finite waypoints are never certified."""
    try:
        W = np.asarray(waypoints, dtype=float)
    except (TypeError, ValueError):
        W = None
    if W is None or W.ndim != 2 or W.shape[1] != 3 or len(W) == 0:
        raise InvalidInputError(f"waypoints must be joint angles of shape (p, 3) (rad), got "
                                f"{waypoints!r:.60}")
    if len(W) < 2:
        return bool(cs.clearance(W).min() > margin and cs.segments_in_range(W, W).all())
    return bool(certify_segments(cs, W[:-1], W[1:], margin).all())


def min_clearance_on(cs: CSpace, a: np.ndarray, b: np.ndarray, samples: int = 64):
    """Sampled minimum clearance along a segment: (value, parameter s, point)."""
    s = np.linspace(0.0, 1.0, samples)
    P = a + s[:, None] * (b - a)
    d = cs.clearance(P)
    k = int(np.argmin(d))
    return float(d[k]), float(s[k]), P[k]
