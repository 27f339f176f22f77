"""A slow, independent count of the MDH's IK solutions for a fingertip triangle.

It checks :func:`graspopt.hand.triangle.solve_triangles` and shares no code or arithmetic
with it: the hand's layout is written here from its documented rule (crank bases on a
circle of radius ``rho`` crank lengths at 90, 210 and 330 degrees; each fingertip centre
one crank length from its base, at angle ``beta_j + theta_j``), the four-bar partners are
circle-circle intersections in vector form (the package uses arccos of the law of
cosines), and ``theta_0`` is scanned uniformly (the package samples arcs at
Chebyshev-Lobatto points and bisects with its own bracketing).

Each run of solvable ``theta_0`` is closed by its exact end, found by bisection on
solvability (where the two branches of a four-bar meet), and the sign changes of the four
branches of ``|c1 - c2| - l12`` are counted.
"""

from __future__ import annotations

import numpy as np

__all__ = ["dense_scan_count", "crank_bases"]


def crank_bases(rho: float) -> np.ndarray:
    """The three crank bases ``(3, 2)`` in crank units (90, 210, 330 degrees)."""
    beta = np.deg2rad([90.0, 210.0, 330.0])
    return rho * np.c_[np.cos(beta), np.sin(beta)]


def _tip0(th0: np.ndarray, rho: float) -> np.ndarray:
    b0 = crank_bases(rho)[0]
    a = np.deg2rad(90.0) + th0
    return b0 + np.c_[np.cos(a), np.sin(a)]


def _partners(c0: np.ndarray, base: np.ndarray, l: float) -> tuple[np.ndarray, np.ndarray]:
    """Points one crank length from ``base`` and ``l`` from ``c0``, as ``(plus, minus)``
    ``(n, 2)`` each: the intersection of two circles in vector form (NaN where none)."""
    v = c0 - base
    D = np.linalg.norm(v, axis=1)
    u = v / D[:, None]
    perp = np.c_[-u[:, 1], u[:, 0]]
    a = (D * D + 1.0 - l * l) / (2.0 * D)  # along u, from the base
    h = np.sqrt(np.maximum(1.0 - a * a, 0.0))
    h = np.where(np.abs(a) <= 1.0, h, np.nan)
    foot = base + a[:, None] * u
    return foot + h[:, None] * perp, foot - h[:, None] * perp


def _solvable(th0: np.ndarray, L: np.ndarray, rho: float) -> np.ndarray:
    c0 = _tip0(th0, rho)
    B = crank_bases(rho)
    ok = np.ones(len(th0), dtype=bool)
    for j, l in ((1, L[0]), (2, L[2])):
        D = np.linalg.norm(c0 - B[j], axis=1)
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


def _g4(th0: np.ndarray, L: np.ndarray, rho: float) -> np.ndarray:
    """``|c1 - c2| - l12`` on the four branch pairs, ``(n, 4)``."""
    c0 = _tip0(th0, rho)
    B = crank_bases(rho)
    c1 = _partners(c0, B[1], L[0])
    c2 = _partners(c0, B[2], L[2])
    return np.stack([np.linalg.norm(p - q, axis=1) - L[1] for p in c1 for q in c2], -1)


def _runs(L: np.ndarray, rho: float, n: int) -> list[np.ndarray]:
    """The runs of solvable ``theta_0`` of a uniform scan, each closed by its exact ends."""
    th0 = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ok = _solvable(th0, L, rho)
    if ok.all():
        return [th0]
    if not ok.any():
        return []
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
    return runs


def dense_scan_count(L: object, rho: float = 1.0, n: int = 100_000) -> int:
    """Number of solutions of one triangle ``(l01, l12, l20)`` (crank units)."""
    L = np.asarray(L, dtype=float)
    count = 0
    for seg in _runs(L, rho, n):
        sg = np.sign(_g4(seg, L, rho))
        count += int(((sg[:-1] * sg[1:]) < 0).sum() + (sg[1:-1] == 0).sum())
    return count
