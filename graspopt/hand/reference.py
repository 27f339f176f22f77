"""A slow, independent count of IK solutions: a uniform dense scan of theta_0.

Used to check :func:`graspopt.hand.triangle.solve_triangles`: it shares no
sampling, bracketing or arc arithmetic with it. Each run of solvable
``theta_0`` is closed by its exact end, found by bisection on solvability
(where the two branches of a four-bar meet), and the sign changes of the
four branches of ``|c1 - c2| - l12`` are counted.
"""

from __future__ import annotations

import numpy as np

from .triangle import BETA, _g_all

__all__ = ["dense_scan_count"]


def _solvable(th0: np.ndarray, L: np.ndarray, rho: float) -> np.ndarray:
    ok = np.ones_like(th0, dtype=bool)
    for j, l in ((1, L[0]), (2, L[2])):
        cx = rho * np.cos(BETA[0]) + np.cos(BETA[0] + th0) - rho * np.cos(BETA[j])
        cy = rho * np.sin(BETA[0]) + np.sin(BETA[0] + th0) - rho * np.sin(BETA[j])
        D = np.hypot(cx, cy)
        ok &= (D >= abs(l - 1)) & (D <= l + 1)
    return ok


def _edge(bad: float, good: float, L, rho) -> float:
    for _ in range(60):
        m = 0.5 * (bad + good)
        if _solvable(np.array([m]), L, rho)[0]:
            good = m
        else:
            bad = m
    return good


def dense_scan_count(L: object, rho: float = 1.0, n: int = 100_000) -> int:
    """Number of solutions of one triangle ``(l01, l12, l20)`` (crank units)."""
    L = np.asarray(L, dtype=float)
    th0 = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ok = _solvable(th0, L, rho)
    if ok.all():
        runs = [th0]
    elif not ok.any():
        return 0
    else:
        k0 = int(np.flatnonzero(~ok)[0])
        th0, ok = np.roll(th0, -k0), np.roll(ok, -k0)
        th0 = np.where(np.arange(n) >= n - k0, th0 + 2 * np.pi, th0) if k0 else th0
        d = np.diff(ok.astype(int))
        starts = np.flatnonzero(d == 1) + 1
        ends = np.flatnonzero(d == -1)
        if ok[-1]:
            ends = np.r_[ends, n - 1]
        step = 2 * np.pi / n
        runs = []
        for s, e in zip(starts, ends, strict=True):
            ts = _edge(th0[s] - step, th0[s], L, rho)
            te = _edge(th0[e] + step, th0[e], L, rho)
            runs.append(np.r_[ts, th0[s : e + 1], te])
    count = 0
    for seg in runs:
        g = _g_all(seg, np.broadcast_to(L, (len(seg), 3)), rho)[0].reshape(len(seg), 4)
        sg = np.sign(g)
        count += int(((sg[:-1] * sg[1:]) < 0).sum() + (sg[1:-1] == 0).sum())
    return count
