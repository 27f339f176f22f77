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

from . import _kernels
from .certify import certify_segments, screen_params, screen_segments
from .cspace import CSpace
from .path import PATH_COST, SEGMENT_COST

__all__ = ["relax", "densify", "via_point", "shortcut", "tighten", "bisect", "line_of_sight"]


def line_of_sight(cs: CSpace, W, margin: float) -> list:
    """Greedy shortening of a waypoint sequence (p, 3): from each kept point jump to
    the farthest one it reaches by a segment certified above ``margin`` (m) (the next
    one when none is); returns the kept points as a list."""
    W = [np.asarray(w, float) for w in W]
    out = [W[0]]
    i = 0
    while i < len(W) - 1:
        cand = np.arange(len(W) - 1, i, -1)
        ok = certify_segments(cs, np.repeat(W[i][None], len(cand), 0),
                              np.array([W[j] for j in cand]), margin)
        j = int(cand[np.argmax(ok)]) if ok.any() else i + 1
        out.append(W[j])
        i = j
    return out


def shortcut(cs: CSpace, W, metric: str, margin: float, tau: float,
             max_rounds: int = 8) -> np.ndarray | None:
    """The shortest certified path through a subsequence of the waypoints (p, 3).

    Chords between non-consecutive waypoints are screened by sampling (clearance
    above ``tau`` at 15 points); a dynamic programme picks the shortest path in
    ``metric`` over the screened chords and the consecutive segments; that path's
    segments, and only those, are then certified above ``margin`` (m). A failed
    chord is dropped and the programme rerun. Returns a certified path, or None when
    a consecutive segment itself fails (the input was not certified) or after
    ``max_rounds`` reruns.
    """
    W = np.ascontiguousarray(W, dtype=float)
    C = chord_costs(cs, W, metric, tau)
    known = np.zeros(C.shape, dtype=bool)  # chords already certified
    for _ in range(max_rounds):
        path, total = _kernels.cheapest_chain(C)
        if not np.isfinite(total):
            return None
        a, b = path[:-1], path[1:]
        todo = ~known[a, b]
        ok = certify_segments(cs, W[a[todo]], W[b[todo]], margin)
        known[a[todo][ok], b[todo][ok]] = True
        if ok.all():
            return W[path]
        fa, fb = a[todo][~ok], b[todo][~ok]
        if np.any(fb == fa + 1):
            return None
        C[fa, fb] = np.inf
    return None


def chord_costs(cs: CSpace, W: np.ndarray, metric: str, tau: float,
                samples: int = 15) -> np.ndarray:
    """Costs (m, m) in ``metric`` of the segments ``W[i] -> W[j]``, ``i < j``, of a
    waypoint sequence (m, 3): every consecutive one, and the chords whose sampled
    clearance (``samples`` interior points) stays above ``tau`` (m); ``inf`` elsewhere."""
    m = len(W)
    if not cs.objects:
        kn = cs.kernel
        return _kernels.chord_costs(W, metric == "euclidean", screen_params(samples), kn.ax,
                                    kn.ay, kn.beta, kn.lf, kn.contact, float(tau))
    cost = SEGMENT_COST[metric]
    C = np.full((m, m), np.inf)
    k = np.arange(m - 1)
    C[k, k + 1] = cost(W[1:] - W[:-1])
    if m > 2:
        i, j = np.triu_indices(m, 2)
        free = screen_segments(cs, W[i], W[j], tau, samples)
        i, j = i[free], j[free]
        C[i, j] = cost(W[j] - W[i])
    return C


def bisect(W) -> np.ndarray:
    """Insert the midpoint of every segment: (p, 3) -> (2p - 1, 3)."""
    W = np.asarray(W, float)
    out = np.empty((2 * len(W) - 1, 3))
    out[0::2] = W
    out[1::2] = 0.5 * (W[:-1] + W[1:])
    return out


def _local_optimum(a: np.ndarray, w: np.ndarray, b: np.ndarray, metric: str) -> np.ndarray:
    """For each triple (rows), a point x near w minimising ``c(x - a) + c(b - x)``: the
    nearest point of the chord ``a b`` (Euclidean); for L-infinity, w clipped into the
    set where ``|x - a| + |b - x| = |b - a|`` (the dominant joint between its ends, the
    others within reach of both ends at its pace)."""
    d = b - a
    if metric == "euclidean":
        t = np.clip(((w - a) * d).sum(1) / np.maximum((d * d).sum(1), 1e-300), 0.0, 1.0)
        return a + t[:, None] * d
    r = np.arange(len(w))
    k = np.abs(d).argmax(1)
    D = np.abs(d)[r, k]
    xk = np.clip(w[r, k], np.minimum(a[r, k], b[r, k]), np.maximum(a[r, k], b[r, k]))
    t = np.abs(xk - a[r, k])[:, None]
    x = np.clip(w, np.maximum(a - t, b - (D[:, None] - t)), np.minimum(a + t, b + (D[:, None] - t)))
    x[r, k] = xk
    return x


def tighten(cs: CSpace, W, metric: str, tau: float, sweeps: int = 1,
            steps=(1.0, 0.5, 0.25)) -> np.ndarray:
    """Block coordinate descent on a path (p, 3): every other interior waypoint moves,
    all at once, towards the point minimising its two segments' cost
    (:func:`_local_optimum`), by the largest of ``steps`` whose two segments pass the
    sampled screen at ``tau`` (m); then the other half. The cost is convex in each
    waypoint, so every accepted move shortens the path. Not a proof: the caller
    certifies the result (:func:`shortcut` does)."""
    W = np.array(W, float)
    ns = len(steps)
    for _ in range(sweeps):
        for parity in (1, 0):
            idx = np.arange(2 - parity, len(W) - 1, 2)  # odd, then even, interior points
            if not len(idx):
                continue
            X = _local_optimum(W[idx - 1], W[idx], W[idx + 1], metric)
            if not cs.objects:  # compiled: the same screens, in place
                kn = cs.kernel
                _kernels.move_points(W, idx, X, np.asarray(steps, dtype=float),
                                     screen_params(15), kn.ax, kn.ay, kn.beta, kn.lf,
                                     kn.contact, float(tau))
                continue
            C = np.concatenate([W[idx] + f * (X - W[idx]) for f in steps])
            n = len(C)
            ok = screen_segments(cs, np.concatenate([np.tile(W[idx - 1], (ns, 1)), C]),
                         np.concatenate([C, np.tile(W[idx + 1], (ns, 1))]), tau)
            ok = (ok[:n] & ok[n:]).reshape(ns, len(idx))
            has = ok.any(0)
            pick = C.reshape(ns, len(idx), 3)[np.argmax(ok, 0), np.arange(len(idx))]
            W[idx[has]] = pick[has]
    return W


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
    Ss, Gs = np.broadcast_to(S, C.shape), np.broadcast_to(G, C.shape)
    C = C[screen_segments(cs, Ss, C, 2 * margin) & screen_segments(cs, C, Gs, 2 * margin)]
    C = C[:tries]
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
    cost = PATH_COST[metric]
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
