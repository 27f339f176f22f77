"""The compiled simplicity test is one-sided: it never accepts what GEOS rejects."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import graspopt as go
from graspopt.geometry._simple import ring_is_simple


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
