"""The compiled simplicity test is one-sided: it never accepts what GEOS rejects."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import graspopt as go
from graspopt.geometry._simple import ring_is_simple, rings_are_valid


def _star(n, seed, noise=0.3):
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = 1 + noise * rng.uniform(-1, 1, n)
    return np.c_[r * np.cos(a), r * np.sin(a)]


def test_never_accepts_an_invalid_ring_and_accepts_clear_valid_ones():
    rng = np.random.default_rng(0)
    accepted_valid = valid = 0
    for s in range(1200):
        n = int(rng.integers(3, 80))
        kind = s % 4
        if kind == 0:
            V = rng.uniform(0, 1, (n, 2))  # random order: mostly self-intersecting
        elif kind == 1:
            V = _star(max(n, 3), s)
        elif kind == 2:  # a vertex moved onto another: a ring that touches itself
            V = _star(max(n, 5), s)
            i = int(rng.integers(0, len(V)))
            V[i] = V[(i + 2) % len(V)]
        else:  # a spike folding back on an edge
            V = _star(max(n, 4), s)
            V = np.insert(V, 1, V[0] + 0.5 * (V[1] - V[0]), axis=0)
            V = np.insert(V, 2, V[0] + 0.2 * (V[1] - V[0]), axis=0)
        ours = ring_is_simple(np.ascontiguousarray(V), 1e-10, 1.0)
        geos = shapely.Polygon(V).is_valid
        assert not (ours and not geos), (s, kind)
        if kind == 1:  # plain stars: clearly simple (GEOS also accepts some folded
            valid += geos  # spikes, kind 3, which the test leaves to GEOS)
            accepted_valid += ours and geos
    assert valid > 250 and accepted_valid == valid


@pytest.mark.parametrize("n", [300, 3000])
def test_large_rings_take_the_fast_path_and_bad_ones_still_fail(n):
    V = _star(n, n)
    assert ring_is_simple(V, 1e-10, 1.0)
    o = go.as_object(V)
    assert o.polygon.is_valid
    bow = V.copy()
    bow[[10, n // 2]] = bow[[n // 2, 10]]  # two far vertices swapped: edges cross
    assert not ring_is_simple(bow, 1e-10, 1.0)
    with pytest.raises(go.InvalidObjectError, match="self-intersection"):
        go.as_object(bow)


def test_convex_once_is_never_wrong():
    """The O(n) convex test says True only for simple convex rings (shapely decides),
    and says False for a pentagram (left turns, two windings)."""
    import shapely

    from graspopt.geometry._simple import convex_once

    a = np.linspace(0, 2 * np.pi, 5, endpoint=False)
    assert not convex_once(np.c_[np.cos(2 * a), np.sin(2 * a)], 1e-10)
    rng = np.random.default_rng(5)
    for _ in range(300):
        n = int(rng.integers(3, 12))
        ang = np.cumsum(rng.uniform(0.1, 2.5, n))  # left turns, any total
        V = np.cumsum(np.c_[np.cos(ang), np.sin(ang)], axis=0)
        V -= V.mean(axis=0)
        if convex_once(np.ascontiguousarray(V), 1e-10) or convex_once(
                np.ascontiguousarray(V), 0.0):
            P = shapely.Polygon(V)
            assert P.is_valid and abs(P.convex_hull.area - P.area) <= 1e-9 * P.area


def _check_rings(ext, holes):
    from graspopt.geometry.objects import _stacked

    ext = np.asarray(ext, dtype=float)
    holes = [np.asarray(h, dtype=float) for h in holes]
    ours = bool(rings_are_valid(*_stacked(ext, holes), 1e-10, 1.0))
    geos = bool(shapely.Polygon(ext, holes).is_valid)
    assert not (ours and not geos)
    return ours, geos


SQ = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)


def _box(x0, y0, x1, y1):  # clockwise, a hole's orientation
    return [[x0, y0], [x0, y1], [x1, y1], [x1, y0]]


@pytest.mark.parametrize("holes, expect", [
    ([_box(1, 1, 3, 3), _box(5, 5, 8, 8)], True),  # apart
    ([[[0, 5], [3, 7], [3, 3]]], True),  # touching the exterior at its vertex (0, 5)?
    ([_box(1, 1, 3, 3), [[3, 3], [3, 5], [5, 5], [5, 3]]], True),  # two holes at a corner
    ([_box(1, 1, 3, 3), _box(2, 2, 5, 5)], False),  # overlapping holes
    ([_box(11, 1, 13, 3)], False),  # outside the exterior
    ([_box(1, 1, 9, 9), _box(3, 3, 5, 5)], False),  # nested holes
    ([_box(1, 1, 3, 3), _box(1, 3, 3, 5)], False),  # two holes sharing an edge
    # a hole and the exterior meeting at two vertices: the interior is cut in two
    ([[[0, 0], [5, 5], [10, 0]]], False),
    # three holes in a loop (corners shared): the square they enclose is cut off
    ([_box(1, 1, 3, 3), [[3, 3], [3, 5], [5, 5], [5, 3]], [[1, 3], [1, 5], [3, 5]]], False),
    # a hole crossing another at a shared vertex (one goes through the other)
    ([_box(2, 2, 6, 6), [[4, 4], [8, 1], [8, 7]]], False),
])
def test_rings_are_valid_on_touching_and_broken_holes(holes, expect):
    ext = SQ.copy()
    if expect and len(holes) == 1 and holes[0][0] == [0, 5]:
        ext = np.array([[0, 0], [10, 0], [10, 10], [0, 10], [0, 5]], dtype=float)
    ours, geos = _check_rings(ext, holes)
    assert geos == expect and ours == expect


def test_rings_are_valid_never_accepts_what_geos_rejects():
    """Random square holes in a noisy star, some touching at shared corners, some
    overlapping or out: the compiled test accepts only what GEOS accepts, and most of
    what GEOS accepts."""
    rng = np.random.default_rng(1)
    accepted = valid = 0
    for s in range(400):
        ext = _star(int(rng.integers(8, 60)), s, noise=0.1) * 10
        holes = []
        for _ in range(int(rng.integers(1, 6))):
            c = rng.uniform(-8, 8, 2)
            a = rng.uniform(0.3, 2.5)
            holes.append(_box(*(c - a), *(c + a)))
        if s % 3 == 0 and len(holes) > 1:  # a corner of hole 1 on a corner of hole 0
            h0 = np.array(holes[0])
            h1 = np.array(holes[1])
            holes[1] = (h1 - h1[0] + h0[2]).tolist()
        ours, geos = _check_rings(ext, holes)
        valid += geos
        accepted += ours
    assert valid > 40 and accepted >= 0.9 * valid


@pytest.mark.parametrize("name", ["polylabel_water1", "polylabel_water2"])
def test_lakes_with_islands_touching_at_vertices_take_the_compiled_path(name):
    """Real lakes: islands touch the shore and each other at shared vertices."""
    import json
    from pathlib import Path

    from graspopt.geometry.objects import _stacked

    path = Path(__file__).parents[1] / "mic" / "data" / f"{name}.json"
    rings = json.loads(path.read_text())["rings"]
    o = go.as_object({"exterior": rings[0], "holes": rings[1:]})
    assert rings_are_valid(*_stacked(o.exterior, list(o.holes)), 1e-10, 1.0)
    assert o.polygon.is_valid
    # an island moved across the shore at its touching vertex: rejected by both
    bad = [np.asarray(h, dtype=float) for h in o.holes]
    bad[0] = bad[0] + (o.exterior.max(axis=0) - o.exterior.min(axis=0)) * 0.3
    ours = rings_are_valid(*_stacked(o.exterior, bad), 1e-10, 1.0)
    assert not (ours and not shapely.Polygon(o.exterior, bad).is_valid)
