"""Enumeration of the MIC of small polygons against the GEOS-seeded exact solve."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import graspopt as go
from graspopt.mic.exact import exact_mic

from ..references.brute_mic import MAX_FEATURES, brute_mic


def _small_polygons(k, seed):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < k:
        n = int(rng.integers(3, 11))
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
        r = 0.04 * (1 + 0.5 * rng.uniform(-1, 1, n)) if rng.random() < 0.7 else np.full(n, 0.04)
        v = np.c_[r * np.cos(a), r * np.sin(a) * rng.uniform(0.3, 1.0)] + rng.normal(0, 1, 2)
        try:
            o = go.as_object(v)
        except go.InvalidObjectError:
            continue
        if len(o.segments.a) + len(o.reflex_vertices) <= MAX_FEATURES:
            out.append(o)
    return out


POLYS = _small_polygons(150, 5)


def test_enumeration_matches_the_local_solve_and_is_never_below_geos():
    for o in POLYS:
        c, r = brute_mic(o)
        ref = exact_mic(o, global_tol=1e-6 * o.size)  # GEOS basin search + SLP
        assert r == pytest.approx(ref.radius, rel=1e-12)
        g = shapely.maximum_inscribed_circle(o.polygon, 1e-7 * o.size).length
        assert r >= g - 1e-12 * o.size
        # the centre's true clearance is the radius
        assert float(o.segments.closest(c)[0].min()) == pytest.approx(r, rel=1e-13)


def test_closed_forms_and_holes():
    tri = go.as_object([[0, 0], [3, 0], [0, 4]])  # incircle radius (a + b - c) / 2 = 1
    c, r = brute_mic(tri)
    assert r == pytest.approx(1.0, rel=1e-14)
    np.testing.assert_allclose(c, [1.0, 1.0], atol=1e-14)
    sq = go.as_object({"exterior": [[0, 0], [4, 0], [4, 4], [0, 4]],
                       "holes": [[[1.5, 1.5], [2.5, 1.5], [2.5, 2.5], [1.5, 2.5]]]})
    c, r = brute_mic(sq)  # in a corner region, between the hole's corner and two walls
    ref = exact_mic(sq, global_tol=1e-7 * sq.size)
    assert r == pytest.approx(ref.radius, rel=1e-12)


def test_exact_routes_convex_polygons_to_the_dense_lp():
    small = go.maximal_inscribed_circle([[0, 0], [3, 0], [0, 4]])
    assert small.info["global"] == "convex-lp" and small.radius == pytest.approx(1.0)
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    big = go.as_object(np.c_[np.cos(t), 0.5 * np.sin(t)])
    assert brute_mic(big) is None
    assert go.maximal_inscribed_circle(big).info["global"] == "convex-lp"
    notch = go.maximal_inscribed_circle([[0, 0], [3, 0], [3, 3], [1.5, 1], [0, 3]])
    assert notch.info["global"] == "enumeration"
