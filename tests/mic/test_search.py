"""The compiled global search of the exact MIC against independent routes."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import graspopt as go
from graspopt.mic import _kernels as K
from graspopt.mic import search
from graspopt.mic.exact import exact_mic

from ..references.brute_mic import brute_mic

RNG = np.random.default_rng(21)


def _star(n, seed, hole=False, noise=0.3):
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = 0.04 * (1 + noise * rng.uniform(-1, 1, n))
    ext = np.c_[r * np.cos(a), r * np.sin(a)] + rng.normal(0, 0.5, 2)
    if not hole:
        return ext
    c = ext.mean(axis=0) + rng.normal(0, 0.004, 2)
    t = np.linspace(0, 2 * np.pi, int(rng.integers(3, 9)), endpoint=False)
    return {"exterior": ext.tolist(),
            "holes": [(c + 0.008 * np.c_[np.cos(t), np.sin(t)]).tolist()]}


def _objects(k, seed):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < k:
        n = int(rng.integers(12, 400))
        try:
            out.append(go.as_object(_star(n, int(rng.integers(1 << 30)), hole=rng.random() < 0.3,
                                          noise=rng.uniform(0.05, 0.45))))
        except go.InvalidObjectError:
            continue
    return out


OBJS = _objects(60, 3)


def test_signed_clearance_kernel_matches_shapely():
    """The nearest-feature sign rule against shapely's point-in-polygon and distance."""
    for o in OBJS[:20]:
        o_, A, D, L2, RS, NX, _ = search._arrays(o)
        lo, hi = o.bounds[:2] - o_, o.bounds[2:] - o_
        pts = RNG.uniform(lo - 0.01, hi + 0.01, (300, 2))
        ALL, tmp = np.arange(len(A)), np.empty(len(A))
        got = np.array([K.clearance(x, y, A, D, L2, RS, NX, ALL, tmp) for x, y in pts])
        P = pts + o_
        ref = shapely.distance(o.polygon.exterior, shapely.points(P))
        for h in o.polygon.interiors:
            ref = np.minimum(ref, shapely.distance(h, shapely.points(P)))
        inside = shapely.contains_xy(o.polygon, P[:, 0], P[:, 1])
        np.testing.assert_allclose(np.abs(got), ref, rtol=1e-12, atol=1e-15)
        clear = ref > 1e-9 * o.size
        assert np.array_equal((got > 0)[clear], inside[clear])


def test_branch_and_bound_route_matches_the_geos_seeded_solve():
    routes = set()
    for o in OBJS:
        m = exact_mic(o)
        routes.add(m.info["global"])
        ref = exact_mic(o, global_tol=1e-7 * o.size)  # GEOS basin search + SLP
        assert m.radius >= ref.radius * (1 - 1e-12)
        assert m.radius == pytest.approx(ref.radius, rel=1e-12)
        assert float(o.segments.closest(m.center)[0].min()) == pytest.approx(m.radius, rel=1e-13)
        assert o.contains(m.center[None])[0]
        if "radius_bound" in m.info:  # the search proves an upper bound on the radius
            assert m.radius <= m.info["radius_bound"] * (1 + 1e-12)
            assert m.info["radius_bound"] - m.radius <= 1e-6 * o.size
    assert "branch-and-bound" in routes


def test_enumeration_route_matches_the_numpy_enumeration():
    rng = np.random.default_rng(8)
    done = 0
    while done < 80:
        n = int(rng.integers(3, 15))
        try:
            o = go.as_object(_star(n, int(rng.integers(1 << 30)), noise=rng.uniform(0, 0.5)))
        except go.InvalidObjectError:
            continue
        if len(o.segments.a) + len(o.reflex_vertices) > search.MAX_ENUMERATED:
            continue
        m = exact_mic(o)
        assert m.info["global"] == ("convex-lp" if o.is_convex else "enumeration")
        found = brute_mic(o)
        if found is not None:  # the numpy enumeration stops at 16 features
            assert m.radius == pytest.approx(found[1], rel=1e-12)
        done += 1


def test_fallbacks_out_of_budget_and_crowded_bands(monkeypatch):
    o = OBJS[0]
    ref = exact_mic(o, global_tol=1e-7 * o.size)
    monkeypatch.setattr(search, "MAX_ENUMERATED", 0)
    monkeypatch.setattr(search, "MAX_LOCAL", 2)  # every band too crowded: SLP from the point
    m = exact_mic(o)
    assert m.info["global"] == "branch-and-bound" and m.info["iterations"] > 0
    assert m.radius == pytest.approx(ref.radius, rel=1e-12)
    monkeypatch.setattr(search, "MAX_CELLS", 5)  # out of budget: GEOS at the baseline's 1e-6
    m = exact_mic(o)
    assert m.info["global"] == "geos"
    assert m.radius == pytest.approx(ref.radius, rel=1e-12)


def test_grid_clearance_matches_shapely_and_the_list_search():
    """The grid index (for large polygons): signed clearances equal shapely's distance
    and containment at random points; its branch and bound equals the list one."""
    import json
    from pathlib import Path

    import shapely

    from graspopt.mic._grid import build_grid, grid_branch_and_bound, grid_clearance
    from graspopt.mic.search import _arrays

    rings = json.loads((Path(__file__).parent / "data" / "polylabel_water2.json")
                       .read_text())["rings"]
    o = go.as_object({"exterior": rings[0], "holes": rings[1:]})
    oo, A, D, L2, RS, NX, _ = _arrays(o)
    b = o.bounds - np.r_[oo, oo]
    gx, gy, cs, start, segs = build_grid(A, D, b[0], b[1], b[2] - b[0], b[3] - b[1], 6)
    rng = np.random.default_rng(3)
    pts = rng.uniform(b[:2], b[2:], (300, 2))
    poly = o.polygon
    for p in pts:
        d = grid_clearance(p[0], p[1], A, D, L2, RS, NX, b[0], b[1], cs, gx, gy, start, segs,
                           0.0)[0]
        q = shapely.Point(p + oo)
        ref = poly.exterior.distance(q)
        ref = min([ref] + [h.distance(q) for h in poly.interiors])
        assert abs(d) == pytest.approx(ref, rel=1e-9, abs=1e-9 * o.size)
        if abs(d) > 1e-9 * o.size:
            assert (d > 0) == poly.contains(q)
    args = (A, D, L2, RS, NX, b[0], b[1], b[2], b[3], 0.0, 0.0, 1e-7 * o.size, 200_000)
    g = grid_branch_and_bound(*args, 0.1, 1024, 6)
    k = K.branch_and_bound(*args)
    assert g[4] > 0 and g[2] == pytest.approx(k[2], rel=1e-12)


def test_grid_and_list_searches_agree_and_report_true_clearances():
    """On 150 random stars (holed or not, 12 to 400 vertices) both branch and bounds
    (grid index with segment lists and certificate discs; per-cell lists) return a
    point whose clearance (shapely's) is the value they report, within the search
    tolerance of each other, with a bound above both."""
    from graspopt.mic._grid import grid_branch_and_bound
    from graspopt.mic.search import _arrays

    for o in OBJS + _objects(90, 11):
        oo, A, D, L2, RS, NX, _ = _arrays(o)
        b = o.bounds - np.r_[oo, oo]
        eps = 1e-7 * o.size
        args = (A, D, L2, RS, NX, b[0], b[1], b[2], b[3], 0.0, 0.0, eps, 200_000)
        k = K.branch_and_bound(*args)
        g = grid_branch_and_bound(*args, 0.1, 1024, 16)
        results = [k] if g[4] < 0 else [k, g]
        for x, y, d, _, _ in results:
            p = shapely.Point(x + oo[0], y + oo[1])
            ref = min([o.polygon.exterior.distance(p)] +
                      [h.distance(p) for h in o.polygon.interiors])
            assert d == pytest.approx(ref, rel=1e-9) and o.polygon.contains(p)
        for _, _, d, _, _ in results:
            assert all(d <= bound * (1 + 1e-12) for _, _, _, bound, _ in results)
            assert all(abs(d - r[2]) <= eps * 1.01 for r in results)
