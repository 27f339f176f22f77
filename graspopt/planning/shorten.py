"""graspopt's planner: the thesis's path made taut (Euclidean) or time-optimal (L-infinity).

The thesis path "ridge-runs" along the obstacle (its Fig 5.12) and is
measured in the Euclidean metric although the fingers move independently,
so that traversal time follows the L-infinity length. Starting from a
certified path (the straight line when free, else the thesis's), the
waypoints are densified and relaxed like a rubber band:

- ``metric="euclidean"``: each interior waypoint moves towards the midpoint
  of its neighbours (the gradient of the squared length);
- ``metric="time"``: each waypoint moves towards the straight line from
  start to goal, which is time-optimal where free, since the slower joints
  may detour at no cost as long as they keep pace with the slowest;

a waypoint that comes closer than ``tau`` to an obstacle is pushed back out
along the clearance gradient. Line-of-sight shortcuts (certified) remove
the slack, and every segment of the result is certified.
"""

from __future__ import annotations

import numpy as np

from .certify import certify_segments
from .cspace import CSpace
from .path import euclidean_length, linf_length
from .thesis import line_of_sight

__all__ = ["relax", "densify", "via_point"]


def via_point(cs: CSpace, S: np.ndarray, G: np.ndarray, metric: str, margin: float,
              n: int = 4096, tries: int = 64, seed: int = 0):
    """The best certified one-waypoint detour ``S -> W -> G`` over ``n`` candidates.

    Candidates are spread over the cube (fixed seed, reproducible) and ranked by
    the detour's length in ``metric``; the first ``tries`` are certified in one
    batch and the cheapest certified one is returned (or None).
    """
    rng = np.random.default_rng(seed)
    lo, hi = cs.lower, cs.upper
    C = lo + (hi - lo) * rng.random((n, 3))
    if metric == "euclidean":
        cost = np.linalg.norm(C - S, axis=1) + np.linalg.norm(G - C, axis=1)
    else:
        cost = np.abs(C - S).max(axis=1) + np.abs(G - C).max(axis=1)
    order = np.argsort(cost)
    C = C[order]
    C = C[cs.clearance(C) > 2 * margin][: 16 * tries]
    if not len(C):
        return None
    # cheap screen: sampled clearance along both legs, then certify the survivors
    s = np.linspace(0, 1, 17)[1:-1, None, None]
    legs = np.concatenate([S + s * (C - S), C + s * (G - C)])  # (30, c, 3)
    C = C[cs.clearance(legs).min(axis=0) > 2 * margin][:tries]
    if not len(C):
        return None
    ok = certify_segments(cs, np.repeat(S[None], len(C), 0), C, margin) & \
        certify_segments(cs, C, np.repeat(G[None], len(C), 0), margin)
    return C[int(np.argmax(ok))] if ok.any() else None


def densify(W, step: float) -> np.ndarray:
    """Insert points so that no segment is longer than ``step`` (rad, L-infinity)."""
    W = np.asarray(W, float)
    out = [W[0]]
    for a, b in zip(W[:-1], W[1:], strict=True):
        n = max(1, int(np.ceil(np.abs(b - a).max() / step)))
        for k in range(1, n + 1):
            out.append(a + (b - a) * k / n)
    return np.array(out)


def _push_out(cs: CSpace, P: np.ndarray, tau: float, iters: int = 8) -> np.ndarray:
    P = P.copy()
    lo, hi = cs.lower, cs.upper
    for _ in range(iters):
        d = cs.clearance(P)
        bad = d < tau
        if not bad.any():
            break
        g = cs.gradient(P[bad])
        gn = np.maximum((g * g).sum(1), 1e-18)
        step = ((tau - d[bad]) * 1.2 / gn)[:, None] * g
        P[bad] = np.clip(P[bad] + np.clip(step, -0.2, 0.2), lo, hi)
    return P


def relax(cs: CSpace, W, metric: str, tau: float, margin: float, iters: int = 60,
          step: float = 0.08):
    """Rubber-band relaxation of a certified path; returns a certified waypoint list."""
    S, G = np.asarray(W[0], float), np.asarray(W[-1], float)
    P = densify(W, step)
    cost = euclidean_length if metric == "euclidean" else linf_length
    best = [np.asarray(w, float) for w in W]
    best_cost = cost(np.array(best))
    d = G - S
    L2 = float(d @ d) or 1.0
    for it in range(iters):
        inner = P[1:-1]
        if metric == "euclidean":
            target = 0.5 * (P[:-2] + P[2:])
        else:
            t = np.clip((inner - S) @ d / L2, 0, 1)
            target = S + t[:, None] * d
        P[1:-1] = inner + 0.5 * (target - inner)
        P[1:-1] = _push_out(cs, P[1:-1], tau)
        if it % 10 == 9 or it == iters - 1:
            ok = certify_segments(cs, P[:-1], P[1:], margin)
            if ok.all():
                short = line_of_sight(cs, list(P), margin)
                c = cost(np.array(short))
                if c < best_cost:
                    best, best_cost = short, c
            P = densify(line_of_sight(cs, list(P), margin) if ok.all() else P, step)
    return best
