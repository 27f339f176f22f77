"""The thesis's MIC growth algorithm (section 3.3), as published: the reference.

1. Densify the boundary so that consecutive points are at most
   ``delta = 0.05 * r0_max`` apart, ``r0_max = min(x_max - x_min, y_max - y_min)``
   (the thesis derives r/r0 ~ 0.9997 from this spacing).
2. Start at the centroid of the boundary points (eq. 3.9, taken over the
   densified points) with the radius to the nearest point (eq. 3.10).
3. Second contact (eq. 3.11): move the centre from the contact ``p_i``
   along ``c - p_i``, radius growing, until another point is equidistant:
   ``s = |p_j - p_i|^2 / (2 u . (p_j - p_i))``, the smallest over ``j``.
4. While the largest angular gap between consecutive contacts exceeds pi,
   move the centre along the perpendicular bisector of the two contacts
   bounding that gap, away from their midpoint, until a new point is
   equidistant (eq. 3.12): ``s = (h^2 - |m - p_j|^2) / (2 w . (m - p_j))``.
5. Stop when the contacts are inseparable or improperly separated.

Limits, kept on purpose: the circle is the MIC of the *points*, so it is
exact only up to the densification; the method is correct for convex
polygons, and for non-convex ones only when the MIC centre lies in the same
convex piece as the centroid (otherwise a local maximum). The returned
radius is the true clearance of the returned centre to the polygon, so the
circle is never outside the object. A start point outside the object (a C
shape's centroid) makes the method inapplicable: :class:`MethodError`.
"""

from __future__ import annotations

import numpy as np

from .._validate import as_count, as_scalar
from ..errors import InvalidInputError, MethodError
from ..geometry import Object2D
from .result import Contact, InscribedCircle, gap_tolerance, make_circle

__all__ = ["thesis_mic", "densify"]


def densify(obj: Object2D, delta: float) -> tuple[np.ndarray, np.ndarray]:
    """Boundary points at most ``delta`` (m) apart; returns points and a vertex mask."""
    seg = obj.segments
    L = np.sqrt(seg.length2)
    k = np.maximum(1, np.ceil(L / delta).astype(int))
    idx = np.repeat(np.arange(len(L)), k)
    starts = np.cumsum(k) - k
    frac = (np.arange(k.sum()) - np.repeat(starts, k)) / np.repeat(k, k)
    pts = seg.a[idx] + frac[:, None] * seg.d[idx]
    return pts, frac == 0


def _gaps(c, pts, K):
    v = pts[K] - c
    ang = np.arctan2(v[:, 1], v[:, 0])
    order = np.argsort(ang)
    a = ang[order]
    gaps = np.diff(np.concatenate((a, a[:1] + 2 * np.pi)))
    return order, gaps


#: Most boundary points the densification may create (a few tens of MB).
MAX_POINTS = 2_000_000


def _check_options(obj: Object2D, delta_factor: object, rel_tol: object,
                   max_iter: object) -> None:
    """Refuse options that are not numbers in range (InvalidInputError naming them)."""
    for name, v in (("delta_factor", delta_factor), ("rel_tol", rel_tol)):
        as_scalar(f"thesis MIC: {name} (thesis: delta_factor 0.05)", v, low=0.0,
                  strict_low=True)
    as_count("thesis MIC: max_iter", max_iter, low=1)
    x0, y0, x1, y1 = obj.bounds
    delta = float(delta_factor) * min(x1 - x0, y1 - y0)
    n = float(np.sqrt(obj.segments.length2).sum() / delta) + len(obj.segments.a)
    if n > MAX_POINTS:
        raise InvalidInputError(
            f"thesis MIC: delta_factor={delta_factor!r} would densify the boundary into "
            f"{n:.3g} points (at most {MAX_POINTS:.0e}); use a larger delta_factor "
            "(thesis: 0.05)")


def thesis_mic(obj: Object2D, delta_factor: float = 0.05, rel_tol: float = 1e-9,
               max_iter: int = 10000) -> InscribedCircle:
    """The thesis's growth algorithm; see the module docstring.

    Parameters
    ----------
    obj : Object2D
        The object (holes are boundary points like any other).
    delta_factor : float
        Densification spacing as a fraction of ``r0_max`` (thesis: 0.05).
    rel_tol : float
        Relative tolerance for "equidistant" (contacts) in the growth steps.
    """
    _check_options(obj, delta_factor, rel_tol, max_iter)
    x0, y0, x1, y1 = obj.bounds
    o = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])
    if float(np.abs(o).max()) > obj.size:  # far from its frame's origin: grow about o
        return _far(obj, o, delta_factor, rel_tol, max_iter)
    delta = delta_factor * min(x1 - x0, y1 - y0)
    pts, is_vertex = densify(obj, delta)
    c = pts.mean(axis=0)
    if not obj.contains(c):
        raise MethodError(
            "the thesis MIC method starts at the centroid of the boundary points, which lies "
            "outside this object; it handles convex polygons and non-convex ones whose MIC "
            "shares the centroid's convex piece. Use method='exact'."
        )
    tol = rel_tol * obj.size
    d = np.hypot(*(pts - c).T)
    i = int(np.argmin(d))
    r = float(d[i])
    # step 3: the second contact, moving away from p_i along c - p_i
    u = (c - pts[i]) / r
    w = pts - pts[i]
    den = 2.0 * (w @ u)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(den > 1e-300, (w * w).sum(axis=1) / den, np.inf)
    s[i] = np.inf
    s = np.where(s >= r - tol, s, np.inf)
    j = int(np.argmin(s))
    r = float(s[j])
    c = pts[i] + r * u
    steps = 1
    while steps <= max_iter:
        steps += 1  # noqa: B007 (reported)
        d = np.hypot(*(pts - c).T)
        K = np.flatnonzero(d <= r + tol)
        order, gaps = _gaps(c, pts, K)
        g = int(np.argmax(gaps))
        if gaps[g] <= np.pi + 1e-12 or len(K) < 2:
            break
        # step 4: contacts a, b bound the largest gap; move along their bisector
        a_, b_ = pts[K[order[g]]], pts[K[order[(g + 1) % len(K)]]]
        m = 0.5 * (a_ + b_)
        h2 = float(((b_ - a_) ** 2).sum()) / 4.0
        wv = c - m
        nw = np.hypot(*wv)
        if nw <= 1e-15 * obj.size:
            break
        wv = wv / nw
        s0 = nw
        q = m - pts
        den = 2.0 * (q @ wv)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (h2 - (q * q).sum(axis=1)) / den
        s = np.where((den < 0) & (s > s0 + tol), s, np.inf)  # points ahead of the centre
        s[K] = np.inf
        j = int(np.argmin(s))
        if not np.isfinite(s[j]):
            break
        c = m + s[j] * wv
        r = float(np.sqrt(h2 + s[j] ** 2))
    clearance = float(obj.segments.closest(c)[0].min())
    d = np.hypot(*(pts - c).T)
    K = np.flatnonzero(d <= r + tol)
    contacts = []
    for k in K:
        v = c - pts[k]
        contacts.append(Contact(pts[k].copy(), v / np.hypot(*v),
                                "vertex" if is_vertex[k] else "edge"))
    circle: InscribedCircle = make_circle(
        c, clearance, contacts, "thesis",
        info={"point_radius": r, "delta": delta, "n_points": len(pts), "steps": steps},
    )
    return circle


def _far(obj: Object2D, o: np.ndarray, delta_factor: float, rel_tol: float,
         max_iter: int) -> InscribedCircle:
    """The growth algorithm on ``obj`` moved by ``-o`` (m, its bounding box's centre),
    the circle moved back: the growth's squared distances and bisectors lose every
    digit of a sliver's size at 1e6 m (GEOS's thin quad at (1.16e6, 6.14e6) grew to a
    radius of 4e9 m)."""
    loc = thesis_mic(obj.transformed(translation=-o), delta_factor, rel_tol, max_iter)
    contacts = [Contact(c.point + o, c.normal, c.kind) for c in loc.contacts]
    return make_circle(loc.center + o, loc.radius, contacts, "thesis",
                       info=dict(loc.info, local_origin=o),
                       gap_tol=gap_tolerance(obj, loc.radius))
