"""The thesis's direct planner (section 5.2), every stage.

1. The straight line, if it keeps out of ``O'``.
2. A feasible roadmap path: from the start along a direction that does not
   decrease any fingertip distance to a face of the cube, then along a face
   direction to an edge, along cube edges (vertices labelled by 3-bit codes:
   bit k is 1 when joint k is at its upper limit) to the goal's edge, and
   back out symmetrically: ``S -> SF -> SE -> V ... V -> GE -> GF -> G``.
3. The projected path: roadmap points projected onto the straight line
   ``S G``; a projection inside ``O''`` is replaced by the point where the
   way back to its roadmap point crosses the ``O''`` surface.
4. Augmentation: the minimum-clearance point of each segment that violates
   ``O'`` is pushed along an escape direction to the ``O''`` surface and
   both halves are treated again (the depth is recorded).
5. Line-of-sight shortening.

Direction tables (derived here; Table 5.1 of the scan is damaged, 5.2
missing). With ``s_ij = sign(theta_i + theta_j - 2 pi)`` (the pairwise
obstacles' symmetry planes), five of the eight octants have a constant
direction that never decreases any fingertip distance near the obstacle,
verified on a 41^3 grid of the cube: ``(-,-,-) -> (-1,-1,-1)``,
``(+,+,+) -> (1,1,1)``, ``(-,+,+) -> (0,0,1)``, ``(+,-,+) -> (1,0,0)``,
``(+,+,-) -> (0,1,0)`` (signs listed for pairs 01, 12, 20). In the other
three no constant direction exists (an exhaustive search over 20,000
directions finds none); there, and on the faces, the planner takes the
direction of {-1, 0, 1}^3 (in-face for faces) whose move to the boundary
is certified with the largest clearance. ``tests/planning`` re-verifies
the table.
"""

from __future__ import annotations

import itertools

import numpy as np

from .certify import certify_segments, min_clearance_on
from .cspace import PAIRS, CSpace
from .shorten import line_of_sight

__all__ = ["OCTANT_DIRECTIONS", "thesis_plan", "octant", "line_of_sight"]

OCTANT_DIRECTIONS = {
    (-1, -1, -1): (-1, -1, -1),
    (1, 1, 1): (1, 1, 1),
    (-1, 1, 1): (0, 0, 1),
    (1, -1, 1): (1, 0, 0),
    (1, 1, -1): (0, 1, 0),
}
_ALL = [np.array(d, float) for d in itertools.product([-1, 0, 1], repeat=3) if any(d)]


def octant(theta: np.ndarray) -> tuple[int, int, int]:
    return tuple(int(np.sign(theta[i] + theta[j] - 2 * np.pi) or 1) for i, j in PAIRS)


def _to_boundary(cs: CSpace, p: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Move from p along d until some free joint hits its limit."""
    lo, hi = cs.lower, cs.upper
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(d > 0, (hi - p) / d, np.where(d < 0, (lo - p) / d, np.inf))
    return np.clip(p + t.min() * d, lo, hi)


def _escape(cs: CSpace, p: np.ndarray, fixed: np.ndarray, margin: float) -> np.ndarray | None:
    """Certified straight move from p to the boundary, never along fixed joints."""
    cands = []
    if not fixed.any():
        d = OCTANT_DIRECTIONS.get(octant(p))
        if d is not None:
            cands.append(np.array(d, float))
    cands += [d for d in _ALL if not np.any(d[fixed] != 0)]
    ends = []
    for d in cands:
        q = _to_boundary(cs, p, d)
        if np.allclose(q, p):
            continue
        ends.append(q)
    if not ends:
        return None
    E = np.array(ends)
    ok = certify_segments(cs, np.repeat(p[None], len(E), 0), E, margin)
    if not ok.any():
        return None
    if ok[0] and not fixed.any() and OCTANT_DIRECTIONS.get(octant(p)) is not None:
        return E[0]  # the table's direction
    good = E[ok]
    # prefer the move whose sampled clearance stays largest
    score = [min_clearance_on(cs, p, q, 16)[0] for q in good]
    return good[int(np.argmax(score))]


def _to_edge(cs: CSpace, p: np.ndarray, margin: float):
    """p -> face -> edge (two joints at limits); returns the list of points."""
    lo, hi = cs.lower, cs.upper
    pts = [p]
    for _ in range(2):
        at = np.isclose(pts[-1], lo) | np.isclose(pts[-1], hi)
        if at.sum() >= 2:
            break
        q = _escape(cs, pts[-1], at, margin)
        if q is None:
            return None
        pts.append(q)
    return pts


def _code(p, lo, hi):
    return tuple(int(np.isclose(p[k], hi[k])) for k in range(3))


def _roadmap(cs: CSpace, S: np.ndarray, G: np.ndarray, margin: float):
    lo, hi = cs.lower, cs.upper
    a = _to_edge(cs, S, margin)
    b = _to_edge(cs, G, margin)
    if a is None or b is None:
        return None
    SE, GE = a[-1], b[-1]

    def ends(E):
        free = int(np.flatnonzero(~(np.isclose(E, lo) | np.isclose(E, hi)))[0]) if not (
            (np.isclose(E, lo) | np.isclose(E, hi)).all()) else None
        if free is None:
            return [E.copy()]
        out = []
        for val in (lo[free], hi[free]):
            v = E.copy()
            v[free] = val
            out.append(v)
        return out

    best = None
    for vs in ends(SE):
        for vg in ends(GE):
            cs_, cg = _code(vs, lo, hi), _code(vg, lo, hi)
            ham = sum(x != y for x, y in zip(cs_, cg, strict=True))
            dist = np.linalg.norm(vs - SE) + np.linalg.norm(vg - GE)
            key = (ham, dist)
            if best is None or key < best[0]:
                best = (key, vs, vg)
    _, vs, vg = best
    # along cube edges: flip differing bits one at a time
    verts = [vs]
    cur = vs.copy()
    for k in range(3):
        if not np.isclose(cur[k], vg[k]):
            cur = cur.copy()
            cur[k] = vg[k]
            verts.append(cur)
    return a + verts + b[::-1]


def _project(cs: CSpace, S, G, road, tau1):
    d = G - S
    L2 = float(d @ d)
    out = []
    for p in road[1:-1]:
        t = np.clip((p - S) @ d / L2, 0.0, 1.0) if L2 > 0 else 0.0
        q = S + t * d
        if cs.clearance(q) < tau1:
            lo_, hi_ = 0.0, 1.0  # along q -> p: find the O'' surface
            if cs.clearance(p) < tau1:
                q = p
            else:
                for _ in range(40):
                    m = 0.5 * (lo_ + hi_)
                    if cs.clearance(q + m * (p - q)) >= tau1:
                        hi_ = m
                    else:
                        lo_ = m
                q = q + hi_ * (p - q)
        out.append((t, q))
    out.sort(key=lambda x: x[0])
    return [S] + [q for _, q in out] + [G]


def _push(cs: CSpace, p: np.ndarray, tau1: float) -> np.ndarray:
    """Move p along an escape direction until its clearance reaches tau1."""
    d = OCTANT_DIRECTIONS.get(octant(p))
    dirs = [np.array(d, float)] if d is not None else []
    g = cs.gradient(p)
    if np.linalg.norm(g) > 0:
        dirs.append(g / np.abs(g).max())
    dirs += _ALL
    lo, hi = cs.lower, cs.upper
    for dv in dirs:
        q = p.copy()
        for _ in range(200):
            if cs.clearance(q) >= tau1:
                return q
            q = np.clip(q + 0.02 * dv, lo, hi)
    return p


def _augment(cs, W, tau0, tau1, depth=0, stats=None):
    stats = stats if stats is not None else {"max_depth": 0}
    stats["max_depth"] = max(stats["max_depth"], depth)
    out = [W[0]]
    for a, b in zip(W[:-1], W[1:], strict=True):
        dmin, _, p = min_clearance_on(cs, a, b, 64)
        if dmin < tau0 and depth < 12:
            q = _push(cs, p, tau1)
            left = _augment(cs, [a, q], tau0, tau1, depth + 1, stats)
            right = _augment(cs, [q, b], tau0, tau1, depth + 1, stats)
            out += left[1:] + right[1:]
        else:
            out.append(b)
    return out


def thesis_plan(cs: CSpace, S: np.ndarray, G: np.ndarray, tau0: float, tau1: float,
                margin: float):
    """Waypoints of the thesis planner and its stage record (see the module docstring)."""
    info = {"stage": "straight"}
    if certify_segments(cs, S[None], G[None], tau0)[0]:
        return [S, G], info
    road = _roadmap(cs, S, G, margin)
    if road is None:
        info["stage"] = "no roadmap"
        return None, info
    info["roadmap_points"] = len(road)
    proj = _project(cs, S, G, road, tau1)
    stats = {"max_depth": 0}
    aug = _augment(cs, proj, tau0, tau1, 0, stats)
    info["augment_depth"] = stats["max_depth"]
    if not all(certify_segments(cs, np.array(aug[:-1]), np.array(aug[1:]), margin)):
        info["stage"] = "roadmap"
        aug = road  # the roadmap itself is certified piece by piece
    else:
        info["stage"] = "projected+augmented"
    short = line_of_sight(cs, aug, margin)
    return short, info
