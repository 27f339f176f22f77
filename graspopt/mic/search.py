"""The global search of the exact MIC, compiled: enumeration or branch and bound.

- Small polygons (at most :data:`MAX_ENUMERATED` edges and reflex vertices):
  every point equidistant from three features is computed in closed form and
  scored by its true clearance; the best is the MIC, with no tolerance.
- Non-convex polygons: a branch and bound over squares of the bounding box
  (:func:`._grid.grid_search`, clearances from a grid index (kept per polygon) and
  per-cell segment lists; :func:`._kernels.branch_and_bound`, lists only, when the
  grid is not selective) to ``BNB_EPS`` of the size, which also proves an upper bound on the
  radius (cells bounded by :func:`._kernels.cell_bound`; a cell decided by three
  features solved and certified by :func:`._kernels.cell_optimum`); then the
  features within a band of its answer are enumerated the same way
  (:func:`._kernels.local_solve`), which gives the exact equidistant point. A
  band too narrow to hold the contacts (nothing beats the search's point) is
  widened; one too crowded (a smooth boundary, more than ``MAX_LOCAL`` features)
  leaves the polish to the caller.

Convex polygons are left to the caller: their clearance is concave, a coarse
start and the exact local solve suffice, and a branch and bound spends many
cells on their flat maxima.
"""

from __future__ import annotations

import enum
import math
import weakref
from dataclasses import dataclass, field

import numpy as np

from ..geometry import Object2D
from . import _kernels as K
from ._grid import build_grid, grid_search

__all__ = ["global_search", "MAX_ENUMERATED", "Route", "Search"]

#: Polygons with at most this many features (edges + reflex vertices) are enumerated.
MAX_ENUMERATED = 10
#: Branch-and-bound tolerance, relative to the size.
BNB_EPS = 1e-7
#: At most this many features in the local band.
MAX_LOCAL = 48
#: From this many segments the branch and bound reads clearances from a grid index
#: (:mod:`._grid`, with per-cell segment lists in small cells) instead of per-cell
#: segment lists only; 0: always (as fast on small polygons, and one kernel to compile
#: instead of two; the list search remains for grids that are not selective).
GRID_MIN = 0
#: The grid search's cells switch to segment lists from a half-diagonal of this
#: fraction of their clearance, with at most :data:`LIST_MAX` segments.
LIST_FRAC = 0.1
LIST_MAX = 1024
#: Average cells per segment above which the grid is not used.
MAX_SPREAD = 16
#: Cell budget of the branch and bound (past it, the caller falls back to GEOS).
MAX_CELLS = 200_000


def _arrays(obj: Object2D):
    """The kernels' arrays about the bounding box's centre ``o``: ``o``, segment starts,
    directions, squared lengths, reflex flags, next segments, and the reflex count (the
    segments' arrays are contiguous: built by a kernel)."""
    seg = obj.segments
    x0, y0, x1, y1 = obj.bounds.tolist()
    o = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])
    return o, seg.a - o, seg.d, seg.length2, seg.reflex_start, seg.next, \
        int(np.count_nonzero(seg.reflex_start))


class _Prepared:
    """What :func:`global_search` derives from a polygon before searching, kept per
    object (an ``Object2D`` is immutable): the kernels' arrays (:func:`_arrays`), the
    local box, the rounding tolerance and, once built, the grid index."""

    __slots__ = ("o", "arrays", "n_reflex", "L", "bl", "b", "ctol", "grid")

    def __init__(self, obj: Object2D) -> None:
        o, A, D, L2, RS, NX, self.n_reflex = _arrays(obj)
        self.o, self.arrays, self.L = o, (A, D, L2, RS, NX), obj.size
        x0, y0, x1, y1 = obj.bounds.tolist()
        ox, oy = o.tolist()
        self.bl = (x0 - ox, y0 - oy, x1 - ox, y1 - oy)
        self.b = np.array(self.bl)
        # the rounding of coordinates and distances: a few ulps of the largest coordinate
        self.ctol = 16.0 * math.ulp(max(abs(x0), abs(y0), abs(x1), abs(y1), self.L))
        self.grid: tuple | None = None

    def grid_index(self) -> tuple:
        """:func:`._grid.build_grid`'s grid, built on first use."""
        if self.grid is None:
            (A, D, *_), (lx, ly, hx, hy) = self.arrays, self.bl
            self.grid = build_grid(A, D, lx, ly, hx - lx, hy - ly, MAX_SPREAD)
        return self.grid


_PREPARED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _prepared(obj: Object2D) -> _Prepared:
    p = _PREPARED.get(obj)
    if p is None:
        p = _PREPARED[obj] = _Prepared(obj)
    return p


class Route(enum.Enum):
    """What the caller of :func:`global_search` does with its answer."""

    #: ``Search.center`` and ``Search.radius`` are the MIC (enumeration, branch and bound)
    FOUND = "found"
    #: the local band was too crowded to enumerate: polish ``Search.start`` (within
    #: ``BNB_EPS`` of the optimum in radius) with a local solve
    POLISH = "polish"
    #: the caller's own route (GEOS, then a local solve): a convex polygon beyond
    #: enumeration, or a branch and bound out of budget
    GEOS = "geos"


@dataclass(frozen=True, eq=False)
class Search:
    """The answer of :func:`global_search`: the ``route`` to take, the centre (m) and
    radius (m) where found, the start point (m) to polish, and the record for the
    circle's ``info`` (``info["global"]``: which search ran)."""

    route: Route
    center: np.ndarray | None = None
    radius: float = math.nan
    start: np.ndarray | None = None
    info: dict = field(default_factory=dict)


def global_search(obj: Object2D) -> Search:
    """The exact MIC by enumeration or branch and bound, or the route the caller takes
    (:class:`Route`): ``FOUND`` with the centre (m) and radius (m); ``POLISH`` with the
    search's point to polish; ``GEOS`` when the caller's own route should run (convex
    polygons beyond enumeration, a branch and bound out of budget).
    """
    pre = _prepared(obj)
    (A, D, L2, RS, NX), o, L, bl, b, ctol = pre.arrays, pre.o, pre.L, pre.bl, pre.b, pre.ctol
    ox, oy = float(o[0]), float(o[1])
    nf = len(A) + pre.n_reflex
    if nf <= MAX_ENUMERATED:
        x, y, r, _ = K.local_solve(A, D, L2, RS, NX, 0.0, 0.0, 0.0, np.inf, nf, b, ctol)
        if np.isfinite(r) and r > 0:
            return Search(Route.FOUND, np.array([x + ox, y + oy]), float(r),
                          info={"global": "enumeration"})
    if obj.is_convex:
        return Search(Route.GEOS)
    args = (A, D, L2, RS, NX, *bl, 0.0, 0.0, BNB_EPS * L, MAX_CELLS)
    cells = -1
    if len(A) >= GRID_MIN:
        x0, y0, d0, bound, cells = grid_search(*args, LIST_FRAC, LIST_MAX, *pre.grid_index())
    if cells < 0:  # small, or the grid is not selective (long edges)
        x0, y0, d0, bound, cells = K.branch_and_bound(*args)
    info = {"global": "branch-and-bound", "cells": int(cells), "radius_bound": float(bound)}
    if bound - d0 > 1e-6 * L or not d0 > 0:
        return Search(Route.GEOS)  # out of budget before the GEOS baseline's precision
    band = 1e-4 * L
    while band <= L:
        x, y, r, k = K.local_solve(A, D, L2, RS, NX, x0, y0, d0, band, MAX_LOCAL, b, ctol)
        if np.isfinite(r):
            return Search(Route.FOUND, np.array([x + ox, y + oy]), float(r), info=info)
        if k > MAX_LOCAL:
            break
        band *= 10.0
    return Search(Route.POLISH, radius=float(d0), start=np.array([x0, y0]) + o, info=info)
