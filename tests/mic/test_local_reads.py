"""The local circles' inputs read faster, the same values: the triangulation's corners
read from the collection at once (``mic/local.py:_corners``) and the SLP's feature
selection deduplicated without sorting its keys (``mic/exact.py:_select``), each
against the plain reading it replaces."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import graspopt as go
from graspopt.mic import exact
from graspopt.mic.local import _corners

OBJECTS = ("noisy_star_1000", "square_with_hole", "C_shape", "fig3_2a_arcs", "cross",
           "ellipse_64")


@pytest.mark.parametrize("name", OBJECTS)
def test_the_corners_are_each_triangles_first_three(name):
    obj = go.as_object(name).transformed(0.3, (5.0, -7.0), 2.0)
    tris = shapely.constrained_delaunay_triangles(obj.polygon)
    ref = np.array([np.asarray(t.exterior.coords)[:3] for t in tris.geoms])
    got = _corners(tris)
    assert got.shape == ref.shape and got.tobytes() == ref.tobytes()


def test_a_part_of_other_than_four_coordinates_is_read_per_part():
    tri = shapely.Polygon([(0, 0), (1, 0), (0, 1)])
    quad = shapely.Polygon([(2, 0), (3, 0), (3, 1), (2, 1)])
    got = _corners(shapely.GeometryCollection([tri, quad, tri]))
    assert got.tolist() == [[[0, 0], [1, 0], [0, 1]], [[2, 0], [3, 0], [3, 1]],
                            [[0, 0], [1, 0], [0, 1]]]
    # a pentagon's 6 coordinates beside a triangle's 4: not 4 per part
    five = shapely.Polygon([(0, 0), (2, 0), (2, 2), (1, 3), (0, 2)])
    assert _corners(shapely.GeometryCollection([tri, five])).tolist() == [
        [[0, 0], [1, 0], [0, 1]], [[0, 0], [2, 0], [2, 2]]]
    # 12 coordinates, 4 per part on average (a pentagon's 6 and a degenerate
    # triangle's 2 would not be valid; a hexagon and a point stand for them): the rings
    # do not close every 4, so they are read per part
    six = shapely.Polygon([(0, 0), (2, 0), (3, 1), (2, 2), (0, 2), (-1, 1)])
    coll = shapely.GeometryCollection([six, tri, shapely.Point(9, 9)])
    assert shapely.get_num_coordinates(coll) == 12
    with pytest.raises(AttributeError):  # the plain reading has no ring for a point
        _corners(coll)


def _select_by_unique(d, t, nxt, r, band):
    idx = np.flatnonzero(d <= r + band)
    idx = idx[np.argsort(d[idx], kind="stable")]
    if len(idx) > 1:
        ti = t[idx]
        key = np.where(ti >= 1.0, nxt[idx], idx) * 2 + ((ti > 0.0) & (ti < 1.0))
        _, first = np.unique(key, return_index=True)
        idx = idx[np.sort(first)]
    return idx


@pytest.mark.parametrize("name", ("noisy_star_1000", "square_with_hole", "L_shape"))
def test_the_selection_keeps_the_first_of_each_closest_point(name):
    obj = go.as_object(name)
    seg = obj.segments
    rng = np.random.default_rng(3)
    lo, hi = obj.bounds[:2], obj.bounds[2:]
    pts = lo + rng.random((40, 2)) * (hi - lo)
    # points on vertices and edges too: closest points at segment ends (t = 0, t = 1)
    pts = np.r_[pts, seg.a[:10], seg.a[:10] + 0.5 * seg.d[:10]]
    shared = 0
    for c in pts:
        d, _, t = seg.closest(c)
        r = float(d.min())
        for band in (0.0, 1e-3 * obj.size, 0.1 * obj.size, 10 * obj.size):
            got = exact._select(d, t, seg.next, r, band)
            ref = _select_by_unique(d, t, seg.next, r, band)
            assert got.dtype == ref.dtype and got.tobytes() == ref.tobytes()
            shared += len(np.flatnonzero(d <= r + band)) - len(got)
    assert shared > 0  # some keys were shared (a vertex reached from both its edges)


def test_the_most_violated_rows_are_a_stable_sorts_first():
    """``_cuts`` adds the rows a vertex violates most (``_most``: a partition, then a
    stable sort of the values up to the m-th): a stable argsort's first m, ties included."""
    rng = np.random.default_rng(11)
    for it in range(3000):
        n, m = int(rng.integers(1, 400)), int(rng.integers(1, 20))
        v = rng.integers(0, 4, n).astype(float) if it % 2 else -rng.random(n)
        assert exact._most(v, m).tolist() == np.argsort(v, kind="stable")[:m].tolist()


@pytest.mark.parametrize("name", ("noisy_star_1000", "square_with_hole", "fig3_2a_arcs"))
def test_the_closest_points_by_column_are_closests(name):
    """The SLP's distances (``Segments.closest_columns``) are :meth:`Segments.closest`'s
    to the bit, on the object and on a copy 1e6 m away, at points inside, outside, on
    vertices and on edges."""
    for obj in (go.as_object(name), go.as_object(name).transformed(1.0, (1e6, -3e5))):
        seg = obj.segments
        rng = np.random.default_rng(5)
        lo, hi = obj.bounds[:2], obj.bounds[2:]
        pts = np.r_[lo - 0.2 * (hi - lo) + rng.random((30, 2)) * 1.4 * (hi - lo),
                    seg.a[:5], seg.a[:5] + 0.5 * seg.d[:5]]
        for c in pts:
            d, p, t = seg.closest(c)
            dc, px, py, tc = seg.closest_columns(c)
            assert dc.tobytes() == d.tobytes() and tc.tobytes() == t.tobytes()
            assert px.tobytes() == p[:, 0].copy().tobytes()
            assert py.tobytes() == p[:, 1].copy().tobytes()


def test_the_stable_order_is_a_stable_sorts():
    """``_stable_order``: numpy's stable argsort, on values with many ties (the band's
    distances: a vertex is the closest point of both its edges), signed zeros, and none."""
    rng = np.random.default_rng(13)
    for n in (1, 2, 255, 256, 257, 1000, 5000):
        for x in (rng.random(n), rng.integers(0, 7, n).astype(float),
                  np.round(rng.random(n), 2), np.where(rng.random(n) < 0.5, -0.0, 0.0)):
            assert exact._stable_order(x).tolist() == np.argsort(x, kind="stable").tolist()
