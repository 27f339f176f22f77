"""The exact MIC against an independent enumeration (tests/mic/reference.py) on every
kind of valid input: slivers, far offsets, tiny and huge scales, rotations, holes;
the reproducers of issue 14 and the test polygons of GEOS's, JTS's and polylabel's
suites."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

import graspopt as go

from .reference import clearance, reference_mic

DATA = Path(__file__).parent / "data"
EPS = np.finfo(float).eps


def _tol(rings, r):
    """1e-12 of the radius, or the coordinates' own precision where that is coarser."""
    big = max(float(np.abs(np.asarray(x, dtype=float)).max()) for x in rings)
    return 1e-12 * r + 64 * EPS * big


def check_against_reference(exterior, holes=(), method="exact"):
    m = go.maximal_inscribed_circle({"exterior": exterior, "holes": list(holes)}, method)
    c_ref, r_ref = reference_mic(exterior, holes)
    tol = _tol([exterior, *holes], r_ref)
    assert abs(m.radius - r_ref) <= tol, (m.radius, r_ref, tol)
    # the circle lies inside: the centre's clearance (computed here) is the radius
    assert clearance(exterior, holes, m.center) >= m.radius - tol
    poly = shapely.Polygon(exterior, list(holes))
    assert poly.covers(shapely.Point(m.center))
    # contacts on the circle, normals inward (towards the centre), unit
    assert len(m.contacts) >= 2
    for c in m.contacts:
        assert np.hypot(*(c.point - m.center)) == pytest.approx(m.radius, abs=8 * tol)
        assert np.hypot(*c.normal) == pytest.approx(1.0, abs=1e-12)
        assert c.normal @ (m.center - c.point) > 0
    assert m.separation in ("inseparable", "improper")
    return m


# ------------------------------------------------------------------ reproducers
def test_thin_dart_sliver_is_exact():
    """Issue 14: 6.71e-6 was returned where the optimum is 9.27e-6."""
    v = [[0, 0], [0.1, 0.2], [0.2, 0], [0.1, 0.19997]]
    m = check_against_reference(v)
    assert m.radius == pytest.approx(9.27050983124e-06, rel=1e-10)


@pytest.mark.parametrize("offset", [1e7, 2.1e7, 1e8])
def test_square_far_from_the_origin_either_orientation(offset):
    """Issue 14: a 10 cm square at 1e7 m was refused; a clockwise one at 2.1e7 m was
    kept clockwise (reflex vertices, outward normals)."""
    sq = np.array([[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]]) + offset
    for ring in (sq, sq[::-1]):
        o = go.as_object(ring)
        assert o.is_convex and len(o.reflex_vertices) == 0
        assert o.area == pytest.approx(0.01, rel=1e-6)
        m = go.maximal_inscribed_circle(o)
        assert m.radius == pytest.approx(0.05, rel=1e-6)
        assert len(m.contacts) == 4 and m.separation == "inseparable"
        for c in m.contacts:
            assert c.normal @ (m.center - c.point) > 0


def test_small_quad_near_6e6_is_accepted():
    """Issue 14 (a JTS-style case): a valid quad of area ~2e-4 m^2 near 6e6 m."""
    q = np.array([[6e6, 2e6], [6e6 + 0.02, 2e6 + 0.001], [6e6 + 0.019, 2e6 + 0.012],
                  [6e6 - 0.001, 2e6 + 0.01]])
    o = go.as_object(q)
    assert o.area == pytest.approx(2.2e-4, rel=0.1)
    check_against_reference(q)


def test_lp_contacts_come_from_the_geometry():
    """Issue 14: lp with HiGHS reported 2 contacts, "improper", on a square."""
    sq = [[0, 0], [1, 0], [1, 1], [0, 1]]
    ex = go.maximal_inscribed_circle(sq)
    for solver in ("highs", "clarabel"):
        m = go.maximal_inscribed_circle(sq, "lp", solver=solver)
        assert len(m.contacts) == len(ex.contacts) == 4
        assert m.separation == ex.separation == "inseparable"


# ------------------------------------------------------- other suites' polygons
# From JTS's MaximumInscribedCircleTest.java and GEOS's MaximumInscribedCircleTest.cpp
# (coordinates and expected values as published, to their tolerance).
JTS_GEOS = [
    ([[1, 1], [1, 9], [9, 1]], [], (3.343, 3.343), 2.343),  # testTriangleRight
    ([[1, 1], [1, 9], [2, 2]], [], (1.485, 2.173), 0.485),  # testTriangleObtuse
    ([[100, 200], [200, 200], [200, 100], [100, 100]], [], (150, 150), 50),  # testSquare
    ([[1, 2], [9, 3], [9, 1], [1, 1]], [], (8.0623, 1.9377), 0.93774),  # testThinQuad
    ([[150, 250], [50, 150], [150, 50], [250, 150]], [], (150, 150), 70.71),  # testDiamond
    ([[1, 1], [6, 9], [3.7, 2.5], [9, 1]], [], (2.82, 2.008), 1.008),  # testChevron
    ([[1, 1], [6, 9], [5.9, 5], [9, 1]], [], (4.7545, 3.0809), 2.081),  # testChevronFat
    ([[100, 0], [200, 200], [300, 200], [300, 100]], [], (238.19, 138.19), 61.80),  # testKite
    ([[100, 0], [200, 200], [300, 200], [300, 100]],  # testKiteWithHole
     [[[200, 150], [200, 100], [260, 100]]], (257.47, 157.47), 42.52),
    ([[400, 250], [300, 150], [400, 50], [560, 150]], [], (411.38, 149.99), 78.75),  # DoubleKite
]


@pytest.mark.parametrize(("ext", "holes", "centre", "radius"), JTS_GEOS)
def test_jts_and_geos_suite_polygons(ext, holes, centre, radius):
    m = check_against_reference(ext, holes)
    assert m.radius == pytest.approx(radius, abs=0.02)
    assert np.hypot(*(m.center - centre)) <= 0.03


def test_jts_very_thin_and_nearly_flat():
    # JTS testVeryThin and testNearlyFlat (a 1e-14-thick rectangle: refused, zero area)
    check_against_reference([[100, 100], [200, 300], [300, 100], [450, 250],
                             [300, 99.999999], [200, 299.99999]])
    with pytest.raises(go.InvalidObjectError):
        go.as_object([[59.3, 100.00000000000001], [99.7, 100.00000000000001], [99.7, 100],
                      [59.3, 100]])


def test_jts_buffered_circle():
    # JTS/GEOS testCircle: POINT (100 100) buffered by 100 with 20 segments per quadrant
    ring = np.asarray(shapely.Point(100, 100).buffer(100, 20).exterior.coords)[:-1]
    m = go.maximal_inscribed_circle(ring)
    assert m.radius == pytest.approx(99.9229, abs=1e-4)
    assert len(m.contacts) == 80 and m.separation == "inseparable"


@pytest.mark.parametrize("name", ["polylabel_water1", "polylabel_water2"])
def test_polylabel_lakes(name):
    rings = json.loads((DATA / f"{name}.json").read_text())["rings"]
    m = go.maximal_inscribed_circle({"exterior": rings[0], "holes": rings[1:]})
    g = shapely.maximum_inscribed_circle(shapely.Polygon(rings[0], rings[1:]), 1e-3)
    assert g.length - 2e-3 <= m.radius  # never below GEOS's lower bound
    # equidistant contacts, inscribed
    assert len(m.contacts) >= 2
    assert clearance(rings[0], rings[1:], m.center) == pytest.approx(m.radius, rel=1e-12)
    for c in m.contacts:
        assert np.hypot(*(c.point - m.center)) == pytest.approx(m.radius, rel=1e-11)


# ----------------------------------------------------------- property tests
def _transform(pts, angle, log_scale, log_offset, sign):
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]]) * 10.0**log_scale
    q = np.asarray(pts, dtype=float) @ R.T
    size = float(np.hypot(*np.ptp(q, axis=0)))
    x, y = q[:, 0], q[:, 1]
    thick = abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))) / size
    # offsets up to 1e8 m, but the object's thickness at least ~1e5 ulps of the offset
    off = min(size * 10.0**log_offset, 1e8, thick * 2.0**52 / 1e5) * np.array(sign)
    return q + off


transforms = st.tuples(st.floats(0, 2 * np.pi), st.floats(-6, 3), st.floats(-3, 12),
                       st.sampled_from([(1, 1), (-1, 1), (1, -1), (-0.3, 1)]))

SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.filter_too_much])


@SETTINGS
@given(pts=st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=3, max_size=14),
       tf=transforms)
def test_convex_hulls(pts, tf):
    p = np.array(pts)
    try:
        hull = p[ConvexHull(p).vertices]
    except Exception:
        return
    x, y = hull[:, 0], hull[:, 1]
    if 0.5 * abs(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) < 1e-3:
        return
    edges = np.hypot(*(np.roll(hull, -1, axis=0) - hull).T)
    if edges.min() < 1e-8 * np.hypot(*np.ptp(hull, axis=0)):
        return  # vertices within 1e-9 of the size are merged by design (docs/mic.md)
    check_against_reference(_transform(hull, *tf))


@SETTINGS
@given(n=st.integers(3, 12), seed=st.integers(0, 2**31), spike=st.floats(0.05, 1.0),
       tf=transforms)
def test_star_shaped(n, seed, spike, tf):
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    if np.min(np.diff(np.r_[a, a[0] + 2 * np.pi])) < 0.05:
        return
    r = 1.0 - spike * rng.uniform(0, 1, n)
    ring = np.c_[r * np.cos(a), r * np.sin(a)]
    if not shapely.Polygon(ring).is_valid:
        return
    check_against_reference(_transform(ring, *tf))


@SETTINGS
@given(n=st.integers(4, 8), seed=st.integers(0, 2**31), hole=st.floats(0.1, 0.3),
       tf=transforms)
def test_holed(n, seed, hole, tf):
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    if np.min(np.diff(np.r_[a, a[0] + 2 * np.pi])) < 0.2:
        return
    r = 1.0 - 0.4 * rng.uniform(0, 1, n)
    ext = np.c_[r * np.cos(a), r * np.sin(a)]
    b = rng.uniform(0, 2 * np.pi, 3)
    h = rng.uniform(-0.1, 0.1, 2) + hole * np.c_[np.cos(np.sort(b)), np.sin(np.sort(b))]
    if not shapely.Polygon(ext, [h]).is_valid or shapely.Polygon(h).area < 1e-3:
        return
    full = _transform(np.vstack([ext, h]), *tf)
    check_against_reference(full[:n], [full[n:]])


@settings(max_examples=15, deadline=None)
@given(tf=transforms)
def test_class_and_contacts_invariant_under_rigid_motion_and_scale(tf):
    ring = np.array([[0, 0], [4, 0], [4, 1], [1, 1], [1, 3], [0, 3]], dtype=float)  # L
    base = go.maximal_inscribed_circle(ring)
    m = check_against_reference(_transform(ring, *tf))
    assert m.separation == base.separation
    assert len(m.contacts) == len(base.contacts)


@settings(max_examples=15, deadline=None)
@given(aspect=st.floats(-6, -1), tf=transforms)
def test_slivers(aspect, tf):
    """Thin triangles and darts with aspect ratios down to 1e-6."""
    h = 10.0**aspect
    tri = np.array([[0, 0], [1, 0], [0.3, h]])
    dart = np.array([[0, 0], [0.5, 1], [1, 0], [0.5, 1 - h]])
    for ring in (tri, dart):
        check_against_reference(_transform(ring, *tf))


@settings(max_examples=30, deadline=None)
@given(n=st.integers(30, 400), seed=st.integers(0, 2**31), noise=st.floats(0.02, 0.45),
       n_holes=st.integers(0, 3), tf=transforms)
def test_branch_and_bound_finds_the_global_basin(n, seed, noise, n_holes, tf):
    """Noisy stars of 30 to 400 vertices, with up to three holes (the list and the grid
    branch and bound): the radius is at least GEOS's at 1e-7 of the size (a lower bound
    on the optimum, computed about a local origin), the centre's clearance (computed
    here) is the radius, and the centre is inside."""
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = 1.0 + noise * rng.uniform(-1, 1, n)
    ext = np.c_[r * np.cos(a), r * np.sin(a)]
    holes = []
    for _ in range(n_holes):
        c = rng.uniform(-0.35, 0.35, 2)
        h = c + 0.06 * np.array([[-1, -1], [-1, 1], [1, 1], [1, -1]])
        if shapely.Polygon(ext, holes + [h]).is_valid:
            holes.append(h)
    if not shapely.Polygon(ext, holes).is_valid:
        return
    full = _transform(np.vstack([ext, *holes]), *tf)
    ext_t = full[:n]
    holes_t = [full[n + 4 * k:n + 4 * k + 4] for k in range(len(holes))]
    m = go.maximal_inscribed_circle({"exterior": ext_t, "holes": holes_t})
    o = ext_t[0]
    poly = shapely.Polygon(ext_t - o, [h - o for h in holes_t])
    size = float(np.hypot(*np.ptp(ext_t, axis=0)))
    r_geos = shapely.maximum_inscribed_circle(poly, 1e-7 * size).length
    tol = _tol([ext_t, *holes_t], m.radius)
    assert m.radius >= r_geos - tol, (m.radius, r_geos, m.info)
    assert m.radius <= r_geos + 1e-7 * size + tol
    assert clearance(ext_t, holes_t, m.center) == pytest.approx(m.radius, abs=tol)
    assert poly.covers(shapely.Point(m.center - o))
