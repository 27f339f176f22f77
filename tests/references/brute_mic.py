"""The MIC of a small polygon by enumeration, in numpy: the tests' reference.

The compiled search (:mod:`.search`) does the same enumeration in production;
this vectorised version is kept as its independent check.

The clearance of a polygon is the smallest distance to its *features*: the
edges (as lines, where the closest point is inside the edge) and the reflex
vertices (as points; a convex vertex cannot touch an inscribed circle of
positive radius). A maximum of the clearance is equidistant from three
features, or lies on a slide between two parallel edges whose ends are
again equidistant from three. So the candidates are the points equidistant
from every triple of features, in closed form:

- three lines: ``n_i . x - r = n_i . a_i``, a 3x3 linear system (its
  differences, a 2x2 system for ``x``, by Cramer's rule);
- with points: each line, and each pair of points (``2 (v_j - v_1) . x =
  |v_j|^2 - |v_1|^2``), is a linear equation in ``(x, y, r)``; two of them
  leave a line of solutions ``z0 + t w``, and ``|x - v_1|^2 = r^2`` is a
  quadratic in ``t`` (both roots kept).

Every candidate's *true* clearance (distance to all segments, inside the
polygon) is an inscribed radius, and the candidate at the MIC centre has
clearance equal to its ``r``; so the candidate of largest clearance is the
MIC. Cost: ``O(F^3)`` candidates for ``F`` features, so this is used
for small polygons only (:data:`MAX_FEATURES`).
"""

from __future__ import annotations

import itertools
from functools import lru_cache

import numpy as np
import shapely

from graspopt.geometry import Object2D

__all__ = ["brute_mic", "MAX_FEATURES"]

#: Polygons with at most this many features (edges + reflex vertices) are enumerated.
MAX_FEATURES = 16


@lru_cache(maxsize=256)
def _layout(E: int, R: int):
    """Feature triples for E edges and R reflex vertices (features 0..E-1 are edges):
    the all-edge triples (k, 3), and for the others the two features giving linear rows
    and the point giving the quadratic (its first point), each (k,)."""
    T = np.array(list(itertools.combinations(range(E + R), 3)), dtype=np.intp).reshape(-1, 3)
    pts = T >= E
    L3 = T[~pts.any(axis=1)]
    S = T[pts.any(axis=1)]
    first = np.argmax(S >= E, axis=1)  # lines come first in a sorted combination
    quad = S[np.arange(len(S)), first]
    keep = np.ones_like(S, dtype=bool)
    keep[np.arange(len(S)), first] = False
    others = S[keep].reshape(-1, 2)
    return L3, others[:, 0], others[:, 1], quad


def _line_of_solutions(R: np.ndarray, h: np.ndarray):
    """For two rows per problem ``R (k, 2, 3)``, ``h (k, 2)``: a point z0 and direction w
    of the solution line (w = R0 x R1), and which problems are not degenerate."""
    p, q = R[:, 0], R[:, 1]
    w = np.stack([p[:, 1] * q[:, 2] - p[:, 2] * q[:, 1], p[:, 2] * q[:, 0] - p[:, 0] * q[:, 2],
                  p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]], axis=1)
    G = np.einsum("kij,klj->kil", R, R)  # R R^T (k, 2, 2)
    det = G[:, 0, 0] * G[:, 1, 1] - G[:, 0, 1] * G[:, 1, 0]
    ok = np.abs(det) > 1e-24 * np.maximum((G * G).sum(axis=(1, 2)), 1e-300)
    det = np.where(ok, det, 1.0)
    y0 = (G[:, 1, 1] * h[:, 0] - G[:, 0, 1] * h[:, 1]) / det
    y1 = (G[:, 0, 0] * h[:, 1] - G[:, 1, 0] * h[:, 0]) / det
    z0 = R[:, 0] * y0[:, None] + R[:, 1] * y1[:, None]
    return z0, w, ok


def _quadratic_roots(z0, w, v):
    """Points of ``z0 + t w`` with ``|x - v| = r``: (2k, 3) candidates and validity."""
    dx = z0[:, :2] - v
    A = (w[:, :2] ** 2).sum(1) - w[:, 2] ** 2
    B = 2 * ((dx * w[:, :2]).sum(1) - z0[:, 2] * w[:, 2])
    C = (dx * dx).sum(1) - z0[:, 2] ** 2
    disc = B * B - 4 * A * C
    ok = disc >= 0
    sq = np.sqrt(np.where(ok, disc, 0.0))
    # stable roots: q = -(B + sign(B) sq) / 2, t1 = q / A, t2 = C / q
    q = -0.5 * (B + np.where(B >= 0, sq, -sq))
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = np.where(np.abs(A) > 1e-300, q / A, np.where(np.abs(B) > 1e-300, -C / B, np.nan))
        t2 = np.where(np.abs(q) > 1e-300, C / q, np.nan)
    Z = np.concatenate([z0 + t1[:, None] * w, z0 + t2[:, None] * w])
    return Z, np.concatenate([ok, ok]) & np.isfinite(Z).all(axis=1)


def _candidates(n: np.ndarray, a: np.ndarray, P: np.ndarray) -> np.ndarray:
    """All equidistant points (x, y, r) of feature triples, shape (m, 3): edges with
    inward normals ``n (E, 2)`` through ``a (E, 2)``, reflex vertices ``P (R, 2)``."""
    E, R = len(n), len(P)
    L3, f1, f2, q = _layout(E, R)
    out = []
    if len(L3):  # three lines n_i . x - r = c_i: differences give a 2x2 system for x
        c = (n * a).sum(axis=1)
        i0, i1, i2 = L3.T
        u, w = n[i1] - n[i0], n[i2] - n[i0]
        hu, hw = c[i1] - c[i0], c[i2] - c[i0]
        det = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
        ok = np.abs(det) > 1e-12
        det = np.where(ok, det, 1.0)
        x = (hu * w[:, 1] - hw * u[:, 1]) / det
        y = (u[:, 0] * hw - w[:, 0] * hu) / det
        r = n[i0, 0] * x + n[i0, 1] * y - c[i0]
        out.append(np.stack([x, y, r], axis=1)[ok])
    if len(q):  # two linear rows, then |x - v|^2 = r^2 for the first point v
        v = P[q - E]
        # feature rows: a line's own; a point's difference with v
        pts = np.zeros((E + R, 2))
        pts[E:] = P
        line_row = np.concatenate([n, -np.ones((E, 1))], axis=1)
        line_rhs = (n * a).sum(axis=1)
        rows, rhs = [], []
        for f in (f1, f2):
            is_pt = (f >= E)[:, None]
            fl = np.minimum(f, E - 1)
            vp = pts[f]
            r_pt = np.concatenate([2 * (vp - v), np.zeros((len(f), 1))], axis=1)
            rows.append(np.where(is_pt, r_pt, line_row[fl]))
            rhs.append(np.where(is_pt[:, 0], (vp * vp).sum(1) - (v * v).sum(1), line_rhs[fl]))
        z0, w, ok = _line_of_solutions(np.stack(rows, axis=1), np.stack(rhs, axis=1))
        Z, okz = _quadratic_roots(z0[ok], w[ok], v[ok])
        out.append(Z[okz])
    if not out:
        return np.zeros((0, 3))
    Z = np.concatenate(out)
    return Z[np.isfinite(Z).all(axis=1) & (Z[:, 2] > 0)]


def brute_mic(obj: Object2D) -> tuple[np.ndarray, float] | None:
    """The MIC centre (m) and radius (m) by enumeration, or None when the polygon has
    more than :data:`MAX_FEATURES` features."""
    seg = obj.segments
    if len(seg.a) + len(obj.reflex_vertices) > MAX_FEATURES:
        return None
    o = 0.5 * (obj.bounds[:2] + obj.bounds[2:])  # local coordinates: no cancellation
    a = seg.a - o
    Z = _candidates(seg.normal, a, obj.reflex_vertices - o)
    if not len(Z):
        return None
    X = Z[:, :2]
    if obj.is_convex:  # the clearance inside a convex polygon: the smallest line distance
        d = (X @ seg.normal.T - (seg.normal * a).sum(axis=1)).min(axis=1)
    else:
        q = X[:, None, :] - a[None]
        t = np.clip(np.einsum("kej,ej->ke", q, seg.d) / seg.length2, 0.0, 1.0)
        e = q - t[..., None] * seg.d[None]
        d = np.sqrt(np.einsum("kej,kej->ke", e, e).min(axis=1))
        d = np.where(shapely.contains_xy(obj.polygon, X[:, 0] + o[0], X[:, 1] + o[1]), d, -1.0)
    k = int(np.argmax(d))
    if not d[k] > 0:
        return None
    return X[k] + o, float(d[k])
