"""An independent MIC by enumeration, for the tests only (shares no code with graspopt).

The clearance of a polygon (distance to the boundary, inside) is the lower envelope
of the distances to its features: the edge lines (where the foot lies inside the
edge) and the reflex vertices. Its maximum is a point equidistant from three
features (or a slide whose ends are), so the candidates are every triple's
equidistant points, each computed about a local origin of its own (a vertex of the
triple) so that thin slivers far from the origin keep their digits, and each scored
by its true clearance (distance to every segment, inside the polygon by shapely's
``covers``). The best score is the MIC radius. ``O(F^3)`` in the number of features:
small polygons only.
"""

from __future__ import annotations

import itertools

import numpy as np
import shapely


def _rings(exterior, holes):
    """Rings about a local origin (the first vertex), exterior CCW and holes CW."""
    ext = np.asarray(exterior, dtype=np.float64)
    origin = ext[0].copy()
    rings = [ext - origin] + [np.asarray(h, dtype=np.float64) - origin for h in holes]
    out = []
    for k, r in enumerate(rings):
        x, y = r[:, 0], r[:, 1]
        twice_area = float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        ccw = twice_area > 0
        out.append(r if ccw == (k == 0) else r[::-1])
    return origin, out


def _features(rings):
    """Segments (starts, ends), edge lines (unit inward normal n, offset n . a) and
    reflex vertices."""
    S, T, lines, points = [], [], [], []
    for r in rings:
        nxt = np.roll(r, -1, axis=0)
        prv = np.roll(r, 1, axis=0)
        S.append(r)
        T.append(nxt)
        d = nxt - r
        n = np.stack([-d[:, 1], d[:, 0]], axis=1) / np.hypot(d[:, 0], d[:, 1])[:, None]
        lines += [(n[i], float(n[i] @ r[i])) for i in range(len(r))]
        u, w = r - prv, nxt - r
        turn = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]  # interior on the left: < 0 is reflex
        points += [r[i] for i in np.flatnonzero(turn < 0)]
    return np.vstack(S), np.vstack(T), lines, points


def _solve_triple(feats):
    """Points (x, y, r) with r > 0 equidistant (signed for lines) from three features,
    each ``("L", n, h)`` or ``("P", p)``, about a local origin at a point if any."""
    pts = [f for f in feats if f[0] == "P"]
    o = pts[0][1] if pts else np.zeros(2)
    rows, rhs = [], []
    for f in feats:
        if f[0] == "L":
            rows.append([f[1][0], f[1][1], -1.0])
            rhs.append(f[2] - f[1] @ o)
    if not pts:
        M = np.array(rows)
        if abs(np.linalg.det(M)) < 1e-14:
            return []
        x = np.linalg.solve(M, np.array(rhs))
        return [x] if x[2] > 0 else []
    for f in pts[1:]:
        q = f[1] - o
        rows.append([2 * q[0], 2 * q[1], 0.0])
        rhs.append(float(q @ q))
    M = np.array(rows)
    h = np.array(rhs)
    w = np.cross(M[0], M[1])
    if np.linalg.norm(w) < 1e-14 * np.linalg.norm(M[0]) * np.linalg.norm(M[1]):
        return []
    z = np.linalg.lstsq(M, h, rcond=None)[0]  # the solution of least norm
    # |(z + t w)_xy|^2 = (z + t w)_r^2  (distance to the point at the local origin)
    a = w[0] ** 2 + w[1] ** 2 - w[2] ** 2
    b = 2 * (z[0] * w[0] + z[1] * w[1] - z[2] * w[2])
    c = z[0] ** 2 + z[1] ** 2 - z[2] ** 2
    ts = np.roots([a, b, c]) if abs(a) > 1e-300 or abs(b) > 1e-300 else []
    out = []
    for t in np.atleast_1d(ts):
        if abs(np.imag(t)) > 1e-9 * (1 + abs(t)):
            continue
        x = z + np.real(t) * w
        if x[2] > 0:
            out.append(x + np.array([o[0], o[1], 0.0]))
    return out


def reference_mic(exterior, holes=()):
    """The MIC ``(center (2,), radius)`` of the polygon, by enumeration (module doc)."""
    origin, rings = _rings(exterior, holes)
    S, T, lines, points = _features(rings)
    feats = [("L", n, h) for n, h in lines] + [("P", p) for p in points]
    cands = []
    for tri in itertools.combinations(feats, 3):
        cands += _solve_triple(tri)
    C = np.array(cands)[:, :2]
    poly = shapely.Polygon(rings[0], rings[1:])
    inside = shapely.covers(poly, shapely.points(C))
    C = C[inside]
    d = T - S
    L2 = (d * d).sum(axis=1)
    w = C[:, None, :] - S[None]
    t = np.clip((w * d[None]).sum(axis=2) / L2[None], 0.0, 1.0)
    e = w - t[..., None] * d[None]
    clear = np.sqrt((e * e).sum(axis=2)).min(axis=1)
    k = int(np.argmax(clear))
    return C[k] + origin, float(clear[k])


def clearance(exterior, holes, p):
    """Distance from point ``p`` to the polygon's boundary (m), about a local origin."""
    origin, rings = _rings(exterior, holes)
    S = np.vstack(rings)
    T = np.vstack([np.roll(r, -1, axis=0) for r in rings])
    q = np.asarray(p, dtype=np.float64) - origin
    d = T - S
    t = np.clip(((q - S) * d).sum(axis=1) / (d * d).sum(axis=1), 0.0, 1.0)
    e = q - S - t[:, None] * d
    return float(np.sqrt((e * e).sum(axis=1)).min())
