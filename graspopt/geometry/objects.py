"""Planar objects: polygons with holes, validated and normalised.

Conventions: coordinates in metres; the exterior ring is counter-clockwise
and every hole clockwise, so that the object's interior lies to the *left*
of every directed boundary edge and the inward unit normal of edge
``a -> b`` is ``rot90(b - a) / |b - a|``. Rings are stored open (the first
vertex is not repeated).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.validation import explain_validity

from .._validate import as_array, as_count, as_scalar
from ..errors import InvalidInputError, InvalidObjectError
from ._simple import (
    convex_once,
    inside_far,
    prepare_ring,
    ring_stats,
    rings_are_valid,
    segment_arrays,
)

__all__ = ["Object2D", "Segments", "normalize_ring", "as_points"]


def as_points(name: str, x: object, dim: int, finite: bool = True) -> np.ndarray:
    """Points ``(..., dim)`` (m) as a float array: real numbers (no strings, complex or
    ragged rows), the last axis of length ``dim``, finite unless ``finite=False`` (then a
    NaN point gives a NaN answer, as before).

    Raises
    ------
    InvalidInputError
        Naming ``name`` and the shape it got.
    """
    p = as_array(name, x, finite=finite)
    if p.ndim == 0 or p.shape[-1] != dim:
        raise InvalidInputError(f"{name} must have shape (..., {dim}) (m), got {p.shape}")
    return p

#: Relative tolerance (to the object's size) for merging vertices and
#: dropping collinear ones.
REL_TOL = 1e-12
#: A vertex is dropped as straight-on when its turn is below this (relative: sine of
#: the angle), a few ulps: dropping it moves the boundary by no more than rounding
#: (a looser 1e-10 shrank a hull by 9e-13 m and its MIC radius by 2e-12 relative).
STRAIGHT_TOL = 16 * 2.220446049250313e-16
#: Hole-free rings of at least this many vertices are checked by the compiled test.
FAST_SIMPLE_MIN = 3
EPS = 2.220446049250313e-16
#: Largest coordinate magnitude accepted (m): beyond it squared lengths in the
#: geometric predicates approach overflow, and no graspable object is that far away.
MAX_COORD = 1e12
#: :meth:`Object2D.clearance` locates points farther than this times their largest
#: coordinate (and the rings') from the boundary by a compiled ray parity (its crossing
#: abscissae err by ~1e-15 of it), the others by GEOS's covers: the same answers.
FAR_REL = 1e-12
#: Smallest object size accepted (m): below it relative tolerances reach denormals.
MIN_SIZE = 1e-9
#: The object must span at least this many units in the last place of its largest
#: coordinate (else its shape is lost to rounding: move the origin nearer).
MIN_ULPS = 256


@dataclass(frozen=True)
class Segments:
    """The boundary as directed segments, laid out for vectorised distance queries.

    Attributes
    ----------
    a : ndarray, shape (E, 2)
        Start points (m).
    d : ndarray, shape (E, 2)
        ``b - a`` (m).
    length2 : ndarray, shape (E,)
        ``|d|^2`` (m^2).
    normal : ndarray, shape (E, 2)
        Inward unit normals.
    ring : ndarray, shape (E,)
        Ring index of each segment (0 the exterior, ``k`` the k-th hole).
    next : ndarray of int, shape (E,)
        Index of the segment that starts where each one ends.
    reflex_start : ndarray of bool, shape (E,)
        Whether each segment starts at a reflex vertex (interior angle above pi).
    """

    a: np.ndarray
    d: np.ndarray
    length2: np.ndarray
    normal: np.ndarray
    ring: np.ndarray
    next: np.ndarray
    reflex_start: np.ndarray

    def closest(self, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Distances, closest points and segment parameters from a point.

        Parameters
        ----------
        c : ndarray, shape (2,)
            Query point (m).

        Returns
        -------
        dist : ndarray, shape (E,)
        point : ndarray, shape (E, 2)
        t : ndarray, shape (E,)
            Position of the closest point along each segment, in [0, 1].
        """
        w = c - self.a
        t = np.clip((w[:, 0] * self.d[:, 0] + w[:, 1] * self.d[:, 1]) / self.length2, 0.0, 1.0)
        p = self.a + t[:, None] * self.d
        e = c - p
        return np.sqrt(e[:, 0] ** 2 + e[:, 1] ** 2), p, t

    @cached_property
    def columns(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``a`` and ``d`` by coordinate, contiguous: ``(ax, ay, dx, dy)``, each (E,)."""
        return tuple(np.ascontiguousarray(x) for x in (self.a[:, 0], self.a[:, 1],
                                                       self.d[:, 0], self.d[:, 1]))

    def closest_columns(self, c: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`closest` with the closest points by coordinate: ``(dist, px, py, t)``,
        each (E,). The same operations on each segment in the same order, so the same
        bits, on contiguous columns and in place (about 3x faster on 10,000 segments)."""
        ax, ay, dx, dy = self.columns
        cx, cy = c[0], c[1]
        t = (cx - ax) * dx
        t += (cy - ay) * dy
        t /= self.length2
        np.clip(t, 0.0, 1.0, out=t)
        px, py = t * dx, t * dy
        px += ax
        py += ay
        ex, ey = cx - px, cy - py
        ex *= ex
        ey *= ey
        ex += ey
        return np.sqrt(ex, out=ex), px, py, t

    def distance(self, pts: np.ndarray) -> np.ndarray:
        """Unsigned distance from points ``(..., 2)`` to the boundary (m), shape ``(...)``."""
        pts = np.asarray(pts, dtype=float)
        flat = pts.reshape(-1, 2)
        out = np.empty(flat.shape[0])
        for i0 in range(0, flat.shape[0], 256):
            q = flat[i0 : i0 + 256, None, :] - self.a[None]
            t = np.clip(np.einsum("kej,ej->ke", q, self.d) / self.length2, 0.0, 1.0)
            e = q - t[..., None] * self.d[None]
            out[i0 : i0 + 256] = np.sqrt(np.min(np.einsum("kej,kej->ke", e, e), axis=1))
        return out.reshape(pts.shape[:-1])


def _next(a: np.ndarray) -> np.ndarray:
    """``np.roll(a, -1, axis=0)``, without its overhead."""
    return np.concatenate((a[1:], a[:1]))


def _prev(a: np.ndarray) -> np.ndarray:
    """``np.roll(a, 1, axis=0)``."""
    return np.concatenate((a[-1:], a[:-1]))


def normalize_ring(ring: object, what: str, scale: float | None = None) -> np.ndarray:
    """Validate one ring's numbers and normalise its harmless defects (see
    :func:`_normalize`); returns the ring."""
    return _normalize(ring, what, scale)[0]


# size: one ring's every defect checked in order, a message each
def _normalize(ring: object, what: str, scale: float | None = None,
               orient: float = 0.0) -> tuple[np.ndarray, tuple]:
    """Validate one ring's numbers and normalise its harmless defects.

    Drops a repeated closing vertex, repeated consecutive vertices and
    collinear vertices where the boundary runs straight on. Raises
    :class:`InvalidObjectError` for NaN/inf, wrong shapes and fewer than
    three distinct vertices.

    Parameters
    ----------
    ring : array_like, shape (N, 2)
        Vertices (m), either orientation.
    what : str
        Name used in messages ("exterior", "hole 2").
    scale : float, optional
        Size used for the relative tolerances (defaults to the ring's own).
    orient : float
        1 (-1): the ring returned is counter-clockwise (clockwise); 0: as given. The
        stats are those of the ring as given (its signed area).
    """
    if type(ring) is np.ndarray and ring.dtype == np.float64:
        arr = ring  # the common case, without a conversion
    elif isinstance(ring, (str, bytes, dict)) or ring is None:
        raise InvalidObjectError(f"{what}: expected an (N, 2) list of [x, y] points, got "
                                 f"{type(ring).__name__} {ring!r:.60}")
    else:
        try:
            arr = np.asarray(ring)
            if arr.dtype.kind == "c":
                raise InvalidObjectError(f"{what}: vertices are complex numbers; pass real "
                                         "(N, 2) coordinates in metres")
            arr = arr.astype(np.float64, copy=False)
        except InvalidObjectError:
            raise
        except (TypeError, ValueError) as e:
            raise InvalidObjectError(f"{what}: vertices must be numbers, got "
                                     f"{ring!r:.80}") from e
        except OverflowError as e:
            raise InvalidObjectError(f"{what}: a coordinate is too large for a float "
                                     f"(beyond 1.8e308); coordinates are in metres") from e
        except RecursionError as e:
            raise InvalidObjectError(f"{what}: nested too deeply to be (N, 2) points") from e
    if arr.size == 0:
        raise InvalidObjectError(f"{what}: no vertices (empty input)")
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InvalidObjectError(f"{what}: vertices must have shape (N, 2), got {arr.shape}")
    arr = np.ascontiguousarray(arr)
    # compiled, one call: bounds, area, then repeated consecutive vertices (the closing
    # one too, within 1e-9 of the size) and collinear vertices where the boundary runs
    # straight on are dropped (spikes are kept: GEOS reports them as self-intersections)
    finite, x0, y0, x1, y1, area, arr, distinct = prepare_ring(
        arr, -1.0 if scale is None else float(scale), MAX_COORD, REL_TOL * 1e3, STRAIGHT_TOL,
        orient)
    stats = (finite, x0, y0, x1, y1, area)
    if not finite:
        raise InvalidObjectError(f"{what}: vertices contain NaN or inf")
    big = max(-x0, -y0, x1, y1)
    if big > MAX_COORD:
        raise InvalidObjectError(
            f"{what}: a coordinate of {big:.3g} m is beyond the supported {MAX_COORD:.0e} m; "
            "express the object in metres about a nearby origin")
    if distinct < 3:
        raise InvalidObjectError(f"{what}: fewer than 3 distinct vertices ({distinct})")
    if len(arr) < 3:
        raise InvalidObjectError(f"{what}: all vertices are collinear (zero area)")
    return arr, stats


def _stacked(ext: np.ndarray, holes: list[np.ndarray]):
    """The rings stacked about a local origin (the exterior's first vertex) for
    :func:`rings_are_valid`: vertices, the next vertex on each one's ring, the ring of
    each, and the number of rings."""
    if not holes:  # one ring: its rolled indices, all of ring 0
        n = len(ext)
        NX = np.arange(1, n + 1)
        NX[n - 1] = 0
        return ext - ext[0], NX, np.zeros(n, dtype=np.int64), 1
    V = np.vstack([ext, *holes]) - ext[0]
    sizes = [len(ext)] + [len(h) for h in holes]
    n = len(V)
    NX = np.arange(1, n + 1)
    RG = np.empty(n, dtype=np.int64)
    s = 0
    for k, m in enumerate(sizes):
        NX[s + m - 1] = s
        RG[s:s + m] = k
        s += m
    return V, NX, RG, len(sizes)


@dataclass(frozen=True, eq=False)
class Object2D:
    """A validated planar object: a simple polygon, possibly with holes.

    Build one with :func:`graspopt.as_object`, which accepts arrays, shapely
    polygons, dicts and files; the constructor expects already-normalised
    rings (exterior CCW, holes CW, open) and checks them again.

    Attributes
    ----------
    exterior : ndarray, shape (N, 2)
        Counter-clockwise outer ring (m).
    holes : tuple of ndarray, each shape (M_k, 2)
        Clockwise inner rings (m).
    name : str
        Label.
    convex_ring : bool
        Set by validation: hole-free and certainly convex (left turns only, one
        winding); the MIC then takes its one-call convex route.
    """

    exterior: np.ndarray
    holes: tuple[np.ndarray, ...] = ()
    name: str = ""

    # size: the object's every invariant checked once, in order, a message each
    def __post_init__(self) -> None:
        # bounds and area are those of the ring as given: dropping repeated and straight-on
        # vertices changes neither
        ext, (_, x0, y0, x1, y1, area) = _normalize(self.exterior, "exterior", None, 1.0)
        size = math.hypot(x1 - x0, y1 - y0)
        big = max(-x0, -y0, x1, y1)
        ulp = big * EPS  # within a factor 2 of np.spacing(big)
        if not size >= MIN_SIZE:
            raise InvalidObjectError(
                f"exterior: the object is {size:.3g} m across, below the supported "
                f"{MIN_SIZE:.0e} m; coordinates are in metres")
        if size < MIN_ULPS * ulp:
            raise InvalidObjectError(
                f"exterior: the object is {size:.3g} m across at {big:.3g} m from the origin, "
                "too small for the precision of its coordinates; subtract a nearby origin")
        if area < 0:  # the area is computed about a local origin: robust at any offset
            area = -area  # (and the ring came out reversed: counter-clockwise)
        holes = []
        hole_list = self.holes
        if type(hole_list) is tuple and not hole_list:
            pass  # the common case, without the checks below
        elif hole_list is None or isinstance(hole_list, (str, bytes, dict)) or \
                not hasattr(hole_list, "__iter__") or isinstance(hole_list, np.ndarray) and \
                hole_list.ndim == 2:
            raise InvalidObjectError(
                f"holes: expected a list of rings (each an (M, 2) list of points), got "
                f"{type(hole_list).__name__} {hole_list!r:.60}")
        for k, h in enumerate(hole_list):
            hh, (_, _, _, _, _, ha) = _normalize(h, f"hole {k}", size, -1.0)  # clockwise
            holes.append(hh)
            area -= abs(ha)
        ext.setflags(write=False)
        for h in holes:
            h.setflags(write=False)
        # frozen: fields set through the instance dict (one update, not one
        # object.__setattr__ per field: a microsecond per object for planners)
        self.__dict__.update(exterior=ext, holes=tuple(holes))
        # a compiled one-sided test first (shapely's validity check takes 50 ms on a
        # spiky 10^4-vertex ring); GEOS decides (and explains) the rest (three distinct
        # vertices of non-zero area always make a simple ring)
        # (with holes, the compiled test of the rings together: holes inside, apart or
        # touching at shared vertices without crossing, the interior connected)
        convex = not holes and len(ext) == 3
        if not holes and not convex:
            # differences only: the absolute coordinates' are the correctly rounded ones
            convex = convex_once(ext, 0.0)
        # read by the MIC: a convex ring takes its one-call route, others never compile it
        self.__dict__["convex_ring"] = convex
        if convex:
            fast = True
        else:  # the rings together (touching at shared vertices as lakes' islands do);
            # one ring too: one compiled signature for both
            fast = rings_are_valid(*_stacked(ext, holes), 1e-10, 1.0)
        if not fast and not self.polygon.is_valid:
            poly = self.polygon
            why = explain_validity(poly)
            kind = "self-intersection" if "intersection" in why.lower() else "invalid polygon"
            if "hole" in why.lower() and "outside" in why.lower():
                kind = "hole outside the exterior"
            elif "nested" in why.lower() or ("interior" in why.lower() and "disconnected"
                                              in why.lower()):
                kind = "holes overlap or nest"
            elif "self-intersection" in why.lower() and holes:
                kind = "self-intersection or overlapping rings"
            raise InvalidObjectError(f"{kind}: {why}")
        if not area > 1e-9 * size * size:
            raise InvalidObjectError(
                f"zero or near-zero area ({area:.3g} m^2 for a size of {size:.3g} m)"
            )
        if not area > MIN_ULPS * ulp * size:
            raise InvalidObjectError(
                f"the object is {area / size:.3g} m thin at {big:.3g} m from the origin, "
                "below the precision of its coordinates; subtract a nearby origin")
        # what validation computed anyway, for the cached properties below
        # (the bounds as numbers: their array is built on first use, see ``bounds``)
        self.__dict__.update(_bounds=(x0, y0, x1, y1), size=size, area=float(area))

    # ------------------------------------------------------------- properties
    @cached_property
    def polygon(self) -> Polygon:
        """The shapely polygon (for GEOS operations and plotting)."""
        return Polygon(self.exterior, [h for h in self.holes])

    @cached_property
    def area(self) -> float:
        """Area (m^2)."""
        return sum(ring_stats(r)[5] for r in self.rings)  # holes are clockwise

    @cached_property
    def centroid(self) -> np.ndarray:
        """Area centroid (m), shape (2,)."""
        c = self.polygon.centroid
        return np.array([c.x, c.y])

    @cached_property
    def vertex_centroid(self) -> np.ndarray:
        """Mean of the exterior vertices (m), shape (2,): the thesis's start point."""
        return self.exterior.mean(axis=0)

    @cached_property
    def bounds(self) -> np.ndarray:
        """``(xmin, ymin, xmax, ymax)`` (m)."""
        if "_bounds" in self.__dict__:  # validation's, from the ring as given
            return np.array(self.__dict__["_bounds"])
        lo, hi = self.exterior.min(axis=0), self.exterior.max(axis=0)
        return np.array([lo[0], lo[1], hi[0], hi[1]])

    @cached_property
    def size(self) -> float:
        """Diagonal of the bounding box (m): the scale of relative tolerances."""
        b = self.bounds
        return float(np.hypot(b[2] - b[0], b[3] - b[1]))

    @property
    def rings(self) -> tuple[np.ndarray, ...]:
        """Exterior then holes."""
        return (self.exterior, *self.holes)

    @cached_property
    def segments(self) -> Segments:
        """All boundary edges, interior on their left."""
        if not self.holes:  # a writable copy: one compiled signature for every kernel
            A = self.exterior.copy()
            starts = np.array([0, len(A)])
        else:
            A = np.vstack(self.rings)
            starts = np.cumsum([0] + [len(r) for r in self.rings])
        d, L2, n, ring, nxt, reflex = segment_arrays(A, starts)
        return Segments(A, d, L2, n, ring, nxt, reflex)

    @cached_property
    def is_convex(self) -> bool:
        """Whether the object is a convex polygon (no holes, no reflex vertex)."""
        return not self.holes and not self.segments.reflex_start.any()

    @cached_property
    def reflex_vertices(self) -> np.ndarray:
        """Vertices where the interior angle exceeds pi, shape (R, 2) (m)."""
        seg = self.segments
        return seg.a[seg.reflex_start]

    @property
    def n_vertices(self) -> int:
        """Number of vertices over all rings."""
        return sum(len(r) for r in self.rings)

    # ----------------------------------------------------------------- queries
    def contains(self, pts: object) -> np.ndarray:
        """Whether points ``(..., 2)`` lie in the closed object, shape ``(...)``."""
        return self._covers(as_points("pts", pts, 2, finite=False))

    def _covers(self, p: np.ndarray) -> np.ndarray:
        inside = shapely.covers(self.polygon, shapely.points(p.reshape(-1, 2)))
        return np.asarray(inside).reshape(p.shape[:-1])

    def clearance(self, pts: object) -> np.ndarray:
        """Signed distance to the boundary (m): positive inside, negative outside."""
        p = as_points("pts", pts, 2, finite=False)
        d = self.segments.distance(p)
        return np.where(self._covers_far(p, d), d, -d)

    def _covers_far(self, p: np.ndarray, d: np.ndarray) -> np.ndarray:
        """:meth:`_covers` of points ``p`` (..., 2) at boundary distances ``d`` (...)
        (m): the compiled ray parity where it is decided, GEOS for the rest."""
        flat = np.ascontiguousarray(p.reshape(-1, 2), dtype=float)
        dist = np.ascontiguousarray(d.reshape(-1), dtype=float)
        if not (np.isfinite(flat).all() and np.isfinite(dist).all()):
            return self._covers(p)
        s = self.segments
        code = inside_far(flat, s.a, s.next, dist, FAR_REL)
        out = code == 1
        near = np.flatnonzero(code == 2)
        if near.size:
            out[near] = self._covers(flat[near])
        return out.reshape(p.shape[:-1])

    def transformed(self, rotation: float = 0.0, translation: object = (0.0, 0.0),
                    scale: float = 1.0) -> Object2D:
        """The object rotated by ``rotation`` (rad) about the origin, scaled, then
        translated by ``translation`` (m)."""
        rotation = as_scalar("rotation", rotation, unit="rad")
        scale = as_scalar("scale", scale, low=0.0, strict_low=True)
        t = as_array("translation (m)", translation, (2,))
        c, s = np.cos(rotation), np.sin(rotation)
        R = scale * np.array([[c, -s], [s, c]])
        return Object2D(self.exterior @ R.T + t, tuple(h @ R.T + t for h in self.holes),
                        self.name)

    def locate(self, p: object) -> tuple[int, float]:
        """The boundary segment nearest to point ``p`` (m) and the parameter in [0, 1]
        of the nearest point on it."""
        d, _, t = self.segments.closest(as_array("p (m)", p, (2,)))
        j = int(np.argmin(d))
        return j, float(t[j])

    def boundary_point(self, segment: int, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Point at parameter ``t`` of a boundary segment (m) and its inward unit normal."""
        s = self.segments
        if not (type(segment) is int and type(t) is float and 0 <= segment < len(s.a) and
                0.0 <= t <= 1.0):  # the fast path: a valid int and float as the callers pass
            segment = as_count("segment (an index)", segment, 0, len(s.a) - 1)
            t = as_scalar("t", t, 0.0, 1.0)
        return s.a[segment] + t * s.d[segment], s.normal[segment].copy()

    def walk(self, segment: int, t: float, ds: float) -> tuple[np.ndarray, np.ndarray]:
        """Move ``ds`` metres along the boundary (positive: the ring's direction, interior
        on the left) from parameter ``t`` of ``segment``; point and inward normal.

        The walk stays on the segment's ring and wraps round it (any ``ds``, in
        constant time); ``t`` must lie in [0, 1] and ``ds`` be finite."""
        s = self.segments
        E = len(s.next)
        try:  # the one normaliser's checks, raised as the object's error (as before)
            segment = as_count("walk: segment (an index)", segment, 0, E - 1)
            t = as_scalar("walk: t", t, 0.0, 1.0)
            ds = as_scalar("walk: ds", ds, unit="m")
        except InvalidInputError as e:
            raise InvalidObjectError(str(e)) from None
        lo, hi, L, cum = self.ring_arcs(segment)
        pos = (cum[segment - lo] + t * L[segment - lo] + ds) % cum[-1]
        k = min(max(int(np.searchsorted(cum, pos, side="left")) - 1, 0), hi - lo - 1)
        return self.boundary_point(lo + k, min(1.0, max(0.0, (pos - cum[k]) / L[k])))

    def ring_arcs(self, segment: int) -> tuple[int, int, np.ndarray, np.ndarray]:
        """The ring of boundary segment ``segment``: ``(lo, hi, L, cum)``, its segments'
        index range ``[lo, hi)``, their lengths ``L`` (m) and the arc length ``cum`` (m,
        ``hi - lo + 1`` values from 0 to the ring's perimeter) at each one's start."""
        s = self.segments
        if not (type(segment) is int and 0 <= segment < len(s.ring)):
            segment = as_count("segment (an index)", segment, 0, len(s.ring) - 1)
        ring = s.ring[segment]
        lo = int(np.searchsorted(s.ring, ring, side="left"))
        hi = int(np.searchsorted(s.ring, ring, side="right"))
        L = np.sqrt(s.length2[lo:hi])
        return lo, hi, L, np.concatenate(([0.0], np.cumsum(L)))

    def sample_boundary(self, spacing: float) -> tuple[np.ndarray, np.ndarray]:
        """Points along the boundary at most ``spacing`` (m) apart, with inward normals.

        Returns
        -------
        points : ndarray, shape (K, 2)
        normals : ndarray, shape (K, 2)
            Inward unit normals of the edge each point lies on (at a vertex,
            the normal of the edge that starts there).
        """
        try:  # the one normaliser's check, raised as the object's error (as before)
            spacing = as_scalar("spacing", spacing, low=0.0, strict_low=True, unit="m")
        except InvalidInputError as e:
            raise InvalidObjectError(str(e)) from None
        seg = self.segments
        L = np.sqrt(seg.length2)
        k = np.maximum(1, np.ceil(L / spacing).astype(int))
        idx = np.repeat(np.arange(len(L)), k)
        frac = np.concatenate([np.arange(n) / n for n in k])
        pts = seg.a[idx] + frac[:, None] * seg.d[idx]
        return pts, seg.normal[idx]

    def offset(self, distance: float) -> Object2D:
        """The object grown (``distance > 0``) or shrunk (< 0) by ``distance`` (m), mitred."""
        distance = as_scalar("distance", distance, unit="m")
        g = self.polygon.buffer(distance, join_style="mitre")
        if g.is_empty or g.geom_type != "Polygon":
            raise InvalidObjectError(f"offsetting by {distance} m does not leave one polygon")
        return Object2D(np.asarray(g.exterior.coords)[:-1],
                        tuple(np.asarray(h.coords)[:-1] for h in g.interiors), self.name)
