"""A planar object's canonical frame: the same coordinates however the object is turned or
moved.

The pipelines select their grasp in this frame (:mod:`graspopt.pipeline.frame`), so that
every decision of the selection (which contacts of an inscribed circle touching at four
points, which local circle of a tie, the order of the candidates) is the same for an
object and for any rigid motion of it; only the chosen contacts are turned back into the
object's frame. The frame is built from the region alone (neither the vertex order nor
the starting vertex matters):

- origin: the area centroid (computed about a vertex of the exterior, so that an object
  10 km from the origin loses no digits);
- axes: from the region's complex moments about it, ``M_k = integral of z^k dA``
  (``z = x + i y``, exact on a polygon by a fan of triangles), ``k = 2 ..``
  :data:`ORDERS`: the lowest order whose moment is not negligible (relative to
  ``area * radius^k``, above :data:`NEGLIGIBLE`) fixes the x axis up to the ``k``
  turns by ``2 pi / k`` that keep it (order 2 on most shapes: the principal axes; 4 on a
  square or a cross, 5 on a regular pentagon or a five-pointed star), and the next
  non-negligible orders ``j`` that are not multiples of ``k`` choose among those turns
  (the one that makes ``Re M_j`` largest, then ``Im M_j``: on most shapes the third
  moment along the major axis made positive). Among turns no moment up to
  :data:`ORDERS` tells apart (symmetries of the region as far as its moments see; on a
  region whose every moment is negligible, a regular polygon of many sides, the
  directions of its farthest vertices), the one whose rounded copy (below) is
  lexicographically smallest: an exactly symmetric region gives the same copy for each,
  and a nearly symmetric one (an asymmetry under the moments' threshold but above the
  grid) takes the same turn however it is given.

The coordinates in that frame are rounded to a grid (:func:`quantum`: 1 nm, finer for
objects under 1 cm across), and each ring starts at its lowest-then-leftmost vertex, so
that a rigid motion, which changes the frame's coordinates by rounding only (about
1e-17 m at the origin, 1e-12 m at 10 km), leaves the canonical object bit for bit the
same, unless a coordinate lies within that rounding of a half-step of the grid (then it
rounds to the next step: about one coordinate in a thousand at 10 km, none at the
origin; the copy is then the same to one step of the grid). A convex object whose
rounded copy is not convex (edges of a few micrometres on a densely sampled curve) has
no canonical copy: its selection stays in the given frame, on the convex route.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidObjectError
from .canonical import QUANTUM
from .objects import Object2D

__all__ = ["PlaneMotion", "canonical_object", "canonical_turns", "quantum",
           "ORDERS",
           "NEGLIGIBLE"]

#: The highest order of the complex moments read (12: a regular polygon of up to 12
#: sides or a star of up to 12 points is oriented by its own moment).
ORDERS = 12
#: A moment below this (relative to ``area * radius^k``) is negligible: it does not fix
#: the axes, and a difference below it does not choose among turns.
NEGLIGIBLE = 1e-6


@dataclass(frozen=True)
class PlaneMotion:
    """A rigid motion of the plane, ``x -> rotation @ x + translation`` (from the canonical
    frame to the object's).

    Attributes
    ----------
    rotation : ndarray, shape (2, 2)
    translation : ndarray, shape (2,)
        (m)
    """

    rotation: np.ndarray
    translation: np.ndarray

    def points(self, p: np.ndarray) -> np.ndarray:
        """Points ``(..., 2)`` (m) moved: ``R p + t``."""
        return np.asarray(p, dtype=float) @ self.rotation.T + self.translation

    def vectors(self, v: np.ndarray) -> np.ndarray:
        """Directions ``(..., 2)`` turned: ``R v``."""
        return np.asarray(v, dtype=float) @ self.rotation.T

    def points_back(self, p: np.ndarray) -> np.ndarray:
        """The inverse motion of points ``(..., 2)`` (m): ``R^T (p - t)``."""
        return (np.asarray(p, dtype=float) - self.translation) @ self.rotation

    def vectors_back(self, v: np.ndarray) -> np.ndarray:
        """The inverse turn of directions ``(..., 2)``: ``R^T v``."""
        return np.asarray(v, dtype=float) @ self.rotation


def quantum(size: float) -> float:
    """The grid (m) canonical coordinates are rounded to for an object of ``size`` (m; the
    caller's is twice the farthest vertex's distance from the centroid, the same however
    the object is turned): :data:`~graspopt.geometry.canonical.QUANTUM` (1 nm), or the
    power of ten at most 1e-7 of the size for a smaller object (a power of ten, so that a
    rounding of the size changes it only at a power of ten)."""
    return min(QUANTUM, 10.0 ** np.floor(np.log10(1e-7 * size)))


def _fan(rings: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each ring edge's fan triangle about the local origin: its signed area (m^2) and its
    two vertices as complex numbers (holes are clockwise: negative areas)."""
    a = np.concatenate(rings)
    b = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    area = 0.5 * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    return area, a[:, 0] + 1j * a[:, 1], b[:, 0] + 1j * b[:, 1]


def _moments(area: np.ndarray, za: np.ndarray, zb: np.ndarray, orders: int) -> np.ndarray:
    """``M_k = integral of z^k dA`` for ``k = 0 .. orders`` (m^(k+2)): per fan triangle
    ``(0, a, b)`` of signed area ``A``, ``2 A k! / (k + 2)! sum_j a^j b^(k - j)``."""
    out = np.empty(orders + 1, dtype=complex)
    h = np.ones_like(za)  # the complete homogeneous sum of degree k in (a, b)
    bk = np.ones_like(zb)
    for k in range(orders + 1):
        if k:
            bk = bk * zb
            h = za * h + bk
        out[k] = np.sum(area * h) * 2.0 / ((k + 1) * (k + 2))
    return out


def canonical_turns(obj: Object2D) -> tuple[np.ndarray, np.ndarray, float]:
    """The canonical frame's candidate x-axis angles (rad, in the object frame; more than
    one where no moment up to :data:`ORDERS` tells them apart), its origin (2,) (m) and
    the region's radius about it (m, the farthest vertex): module docstring."""
    ref = obj.exterior[0]
    rings = [r - ref for r in obj.rings]
    area, za, zb = _fan(rings)
    A = float(np.sum(area))
    c = np.sum(area[:, None] * np.column_stack([(za + zb).real, (za + zb).imag]),
               axis=0) / (3.0 * A)
    area, za, zb = _fan([r - c for r in rings])
    M = _moments(area, za, zb, ORDERS)
    z = np.concatenate([za, zb])
    rad = float(np.max(np.abs(z)))
    big = np.abs(M) > NEGLIGIBLE * A * rad ** np.arange(ORDERS + 1)
    lead = next((k for k in range(2, ORDERS + 1) if big[k]), None)
    if lead is None:  # no moment tells the turns apart: the farthest vertices
        far = np.flatnonzero(np.abs(z) >= rad * (1.0 - NEGLIGIBLE))
        return np.unique(np.angle(z[far])), ref + c, rad
    phis = (np.angle(M[lead]) + 2.0 * np.pi * np.arange(lead)) / lead
    for k in range(lead + 1, ORDERS + 1):
        if len(phis) == 1:
            break
        if big[k] and k % lead:  # the turns' values of M_k: distinct points of a circle
            w, tol = M[k] * np.exp(-1j * k * phis), NEGLIGIBLE * A * rad ** k
            phis, w = phis[w.real >= w.real.max() - tol], w[w.real >= w.real.max() - tol]
            phis = phis[w.imag >= w.imag.max() - tol]  # two mirror values: the upper
    return phis, ref + c, rad


def _ring(q: np.ndarray) -> np.ndarray:
    """The ring ``q`` (n, 2) started at its lowest, then leftmost, vertex."""
    k = int(np.lexsort((q[:, 0], q[:, 1]))[0])
    return np.ascontiguousarray(np.roll(q, -k, axis=0))


def _rounded(obj: Object2D, phi: float, origin: np.ndarray, h: float
             ) -> tuple[list[np.ndarray], np.ndarray]:
    """The rings turned by ``-phi`` about ``origin``, rounded to ``h`` (m) and started at
    their lowest vertex (the holes in order of theirs), and the rotation by ``phi``."""
    R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    ext, *holes = [_ring(np.round(((r - origin) @ R) / h) * h) for r in obj.rings]
    holes.sort(key=lambda q: (q[0, 1], q[0, 0]))
    return [ext, *holes], R


def _canonical(obj: Object2D) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """The canonical rings, the rotation and the origin: of the candidate turns, the one
    whose rounded rings are lexicographically smallest (so a shape whose asymmetry no
    moment up to :data:`ORDERS` sees, yet coarser than the grid, takes the same turn
    however it is given; an exactly symmetric one gives the same rings for each)."""
    phis, origin, rad = canonical_turns(obj)
    h = quantum(2.0 * rad)
    best = None
    for phi in phis:
        rings, R = _rounded(obj, float(phi), origin, h)
        key = np.concatenate([r.ravel() for r in rings])
        if best is None or _less(key, best[0]):
            best = (key, rings, R)
    return best[1], best[2], origin


def _less(a: np.ndarray, b: np.ndarray) -> bool:
    """``a`` before ``b`` lexicographically (equal lengths)."""
    d = np.flatnonzero(a != b)
    return bool(d.size) and bool(a[d[0]] < b[d[0]])


def canonical_object(obj: Object2D) -> tuple[Object2D, PlaneMotion] | None:
    """``obj`` in its canonical frame (module docstring), and the motion from that frame
    to the object's; None when the rounded rings are not a valid object (a feature
    thinner than the grid), or when a convex object's rounded copy is not convex (the
    grid's rounding of edges of a few micrometres on a densely sampled curve: its MIC
    would leave the convex route): then there is no canonical copy, and the caller keeps
    the object as given.

    Parameters
    ----------
    obj : Object2D

    Returns
    -------
    (Object2D, PlaneMotion) or None
        The canonical object (its name kept) and the motion ``x -> R x + t``.
    """
    (ext, *holes), R, origin = _canonical(obj)
    try:
        can = Object2D(ext, tuple(holes), obj.name)
    except InvalidObjectError:
        return None
    if obj.convex_ring and not can.convex_ring:
        return None
    return can, PlaneMotion(R, np.asarray(origin, dtype=float))
