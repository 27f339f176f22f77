"""Locally maximal inscribed circles other than the MIC (the pipeline's candidates).

The thesis's proposal for general polygons (section 3.3.1): one growth per piece
of a decomposition, here the triangles of a constrained Delaunay triangulation,
each grown by the exact route's SLP (:mod:`.exact`). A growth that stops on a
plateau is resolved to the plateau's ends, so the circles do not depend on where
the object is placed.
"""

from __future__ import annotations

import numpy as np
import shapely

from ..geometry.objects import Object2D
from .exact import _slide_ends, _slp
from .result import GAP_TOL, InscribedCircle, contact_arrays, make_circle

__all__ = ["local_circles"]


def local_circles(obj: Object2D, max_circles: int = 6, min_ratio: float = 0.3,
                  max_starts: int = 24) -> list[InscribedCircle]:
    """Locally maximal inscribed circles other than the MIC, largest first.

    The thesis's proposal for general polygons (section 3.3.1): one growth per
    piece of a decomposition. Here the pieces are the triangles of a
    constrained Delaunay triangulation; the exact local solve starts at the
    incentres of the ``max_starts`` triangles with the largest incircles, and
    distinct local maxima with a radius of at least ``min_ratio`` times the
    largest are returned (each exact in its basin).

    A growth that ends on a plateau (a circle between two antipodal contacts,
    free to slide, as in an arm of an L) is replaced by the plateau's ends that
    are local maxima (:func:`_plateau_maxima`), and an end that opens into a
    wider region is grown on, so the circles are geometric points: the same
    wherever the object is placed (tested over rigid motions to 1e7 m).
    """
    L = obj.size
    tris = shapely.constrained_delaunay_triangles(obj.polygon)
    T = _corners(tris)
    if not len(T):
        return []
    a = np.linalg.norm(T[:, 1] - T[:, 2], axis=1)
    b = np.linalg.norm(T[:, 0] - T[:, 2], axis=1)
    c = np.linalg.norm(T[:, 0] - T[:, 1], axis=1)
    per = np.maximum(a + b + c, 1e-300)
    inc = (a[:, None] * T[:, 0] + b[:, None] * T[:, 1] + c[:, None] * T[:, 2]) / per[:, None]
    # the triangles with the largest incircles (2 area / perimeter) start the growths
    u, v = T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]
    area = 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    starts = inc[np.argsort(-2 * area / per, kind="stable")[:max_starts]]
    found: list[tuple[float, np.ndarray]] = []
    for s in starts:
        for c, r in _grow(obj, s):
            if all(np.hypot(*(c - q)) > 1e-6 * L for _, q in found):
                found.append((r, c))
    # largest first; equal radii (the two legs of an L) lowest centre first, then leftmost:
    # the order of the starts among equal incircles is numpy's argsort's and changed with
    # numpy 2.0, so ties are broken here, not by it
    found.sort(key=lambda x: (-round(x[0] / L, 9), round(x[1][1] / L, 9), round(x[1][0] / L, 9)))
    if not found:
        return []
    rmax = found[0][0]
    out = []
    for r, c in found[:max_circles]:
        if r < min_ratio * rmax:
            break
        out.append(make_circle(c, r, contact_arrays(obj, c, r), "local"))
    return out


def _corners(tris) -> np.ndarray:
    """The corners of the triangles of ``tris`` (a GeometryCollection), shape (n, 3, 2)
    (m), in GEOS's order: every triangle's closed ring of 4 coordinates read in one
    call, the first 3 kept (one ring at a time where a part has other than 4).

    The collection's coordinates are read whole when there are 4 per part and every 4
    close a ring (a part of other than 4 would shift the rings after it); else per
    part."""
    n = shapely.get_num_geometries(tris)
    if n and shapely.get_num_coordinates(tris) == 4 * n:
        X = shapely.get_coordinates(tris).reshape(-1, 4, 2)
        if (X[:, 0] == X[:, 3]).all():
            return X[:, :3]
    parts = shapely.get_parts(tris)
    if len(parts) and (shapely.get_num_coordinates(parts) == 4).all():
        return shapely.get_coordinates(parts).reshape(-1, 4, 2)[:, :3]
    return np.array([np.asarray(t.exterior.coords)[:3] for t in getattr(tris, "geoms", [])])


def _grow(obj: Object2D, start: np.ndarray, depth: int = 3) -> list[tuple[np.ndarray, float]]:
    """The local maxima a growth from ``start`` (shape (2,), m) reaches: the SLP's
    circle, or the ends of its plateau, a plateau's open end grown on in turn."""
    L = obj.size
    c, r, _ = _slp(obj, start, rho0=0.05 * L, max_iter=60)
    out: list[tuple[np.ndarray, float]] = []
    todo = [(c, r, 0)]
    while todo:
        c, r, d = todo.pop()
        kept, opened = _plateau_maxima(obj, c, r)
        out += kept
        for q in opened if d < depth else ():
            c2, r2, _ = _slp(obj, q, rho0=0.05 * L, max_iter=60)
            if r2 > r * (1 + 1e-9):  # it grew: a circle of its own further up
                todo.append((c2, r2, d + 1))
    return out


def _plateau_maxima(obj: Object2D, c: np.ndarray, r: float):
    """The local maxima on the plateau of the circle (c, r) and the plateau's open ends:
    two lists of (centre (2,) m, radius m) and of centres (2,) (m).

    A circle between two antipodal contacts can slide, and the SLP stops anywhere
    on that plateau, where depends on rounding and so on the object's placement
    (rounded far out, the strip's edges are not exactly parallel). The plateau's
    two ends are computed instead, sliding a disc smaller by the coordinates'
    precision, and an end is kept when its contacts leave no gap wider than pi
    (the end of an L's leg, both ends of a closed strip); an end that opens into
    a wider region leads up to another circle, which its own growth finds.
    """
    arrays = contact_arrays(obj, c, r)
    P, gaps = arrays[0], arrays[3]
    pair = np.flatnonzero(np.abs(gaps - np.pi) <= _far_gap_tol(obj, c, r))
    if len(P) < 2 or not len(pair):
        # no plateau: a maximum when held on every side, else the SLP stopped short
        # (a gap wider than pi, or two contacts all but antipodal): grow on from it
        return ([(c, r)], []) if _plateau_end(obj, c, r, arrays) else ([], [c])
    # two antipodal contacts (edges or vertices): the circle may move across the line
    # through them without shrinking to first order
    n = (P[pair[0]] - c) / np.hypot(*(P[pair[0]] - c))
    u = np.array([-n[1], n[0]])
    L = obj.size
    slack = max(1e-7 * r, 16 * np.finfo(float).eps * (float(np.abs(c).max()) + L))
    out: list[tuple[np.ndarray, float]] = []
    opened: list[np.ndarray] = []
    for e in (u, -u):
        t = _slide_ends(obj, c, r, e, slack)
        if not np.isfinite(t):
            continue
        end, rq, held = _end_of_slide(obj, c, r, e, t)
        if held:
            out.append((end, rq))
        else:
            opened.append(end)
    return out, opened


def _end_of_slide(obj: Object2D, c: np.ndarray, r: float, e: np.ndarray, t: float):
    """The end of the slide from c (m) along the unit e after t (m): its centre (2,)
    (m), clearance (m) and whether it is a plateau's end (:func:`_plateau_end`).

    The SLP's own point when it stopped there; else the end polished by the LP (its
    vertex there has the third contact), or, when that slid along the plateau, the
    last point of the slide line at clearance r (bisection to the coordinates'
    precision)."""
    L = obj.size
    clear = lambda q: float(obj.segments.closest(q)[0].min())  # noqa: E731
    if t <= 1e-6 * L:
        tries = [c]
    else:
        q = c + t * e
        end, _, _ = _slp(obj, q, rho0=1e-9 * L, max_iter=20)
        tries = [end] if np.hypot(*(end - q)) <= 1e-6 * L else []
        lo, hi = 0.0, t
        eps = 16 * np.finfo(float).eps * (float(np.abs(c).max()) + L)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if clear(c + mid * e) >= r - eps else (lo, mid)
        tries.append(c + lo * e)
    for end in tries:
        rq = clear(end)
        if _plateau_end(obj, end, rq, contact_arrays(obj, end, rq)):
            return end, rq, True
    return tries[0], clear(tries[0]), False


def _plateau_end(obj: Object2D, c: np.ndarray, r: float, arrays) -> bool:
    """Whether contacts (``contact_arrays`` of the circle (c, r), m) hold it at a local
    maximum: three or more, no gap wider than pi, and a gap of pi only between two
    antiparallel edges touched inside, once (a vertex across a gap of pi, whether the
    contact is listed as the vertex or as an edge's end, lets the circle grow to
    second order; two gaps of about pi leave it free to slide both ways)."""
    P, Nrm, isv, gaps = arrays
    k = len(P)
    if k < 3:
        return False
    near = 1e-9 * obj.size + 16 * np.finfo(float).eps * float(np.abs(P).max())
    distinct = np.linalg.norm(P[:, None] - P[None], axis=2) > near
    tol = _far_gap_tol(obj, c, r)
    # two points, one of them listed twice (a vertex and the edge ending there): it
    # can still slide
    if np.triu(distinct).any(axis=0).sum() < 2 or gaps.max() > np.pi + tol:
        return False
    if (gaps > np.pi - 1e-3).sum() >= 2:  # open on both sides (no cap): it slides on
        return False
    V = obj.segments.a
    for i in np.flatnonzero(np.abs(gaps - np.pi) <= tol):
        j = (i + 1) % k
        if isv[i] or isv[j] or Nrm[i] @ Nrm[j] > -1 + 1e-12:
            return False
        if np.linalg.norm(V[:, None, :] - P[[i, j]][None], axis=2).min() <= near:
            return False
    return True


def _far_gap_tol(obj: Object2D, c: np.ndarray, r: float) -> float:
    """The tolerance (rad) on a gap of pi between contacts of a circle of radius ``r``
    (m) at ``c`` (m): GAP_TOL's, widened by the coordinates' precision there."""
    far = 64 * np.finfo(float).eps * (float(np.abs(c).max()) + obj.size)
    return 1e3 * GAP_TOL + far / max(r, 1e-300)
