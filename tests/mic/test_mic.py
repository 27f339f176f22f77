"""The maximal inscribed circle: closed forms, agreement across methods, invariances."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.mic.thesis import densify

from ..conftest import library

KNOWN = [(n, d, p) for n, d, p in library() if d["mic"] is not None]
SMALL = library(max_vertices=1000)


@pytest.mark.parametrize(("name", "data", "path"), KNOWN, ids=[k[0] for k in KNOWN])
def test_exact_closed_forms(name, data, path):
    m = go.maximal_inscribed_circle(path)
    assert m.method == "exact"
    r = data["mic"]["radius"]
    assert m.radius == pytest.approx(r, rel=1e-12)
    if data["mic"]["centers"] is not None:
        err = min(np.hypot(*(np.array(c) - m.center)) for c in data["mic"]["centers"])
        assert err <= 1e-12 * go.as_object(path).size
    # every contact is on the boundary at distance r from the centre, normal towards it
    obj = go.as_object(path)
    for c in m.contacts:
        assert obj.segments.distance(c.point) <= 1e-13 * obj.size
        assert np.hypot(*(c.point - m.center)) == pytest.approx(m.radius, rel=1e-11)
        np.testing.assert_allclose(c.normal, (m.center - c.point) / m.radius, atol=1e-10)


@pytest.mark.parametrize(
    ("name", "n_contacts", "separation"),
    [("triangle_345", 3, "inseparable"), ("square", 4, "inseparable"),
     ("regular_6gon", 6, "inseparable"), ("L_shape", 3, "inseparable"),
     ("cross", 4, "inseparable"), ("star_5", 5, "inseparable"),
     ("rectangle_2x1", 3, "improper"), ("fig3_6_parallel_arcs", 4, "improper")],
)
def test_contact_sets(objects_dir, name, n_contacts, separation):
    m = go.maximal_inscribed_circle(objects_dir / f"{name}.json")
    assert len(m.contacts) == n_contacts
    assert m.separation == separation
    kinds = {c.kind for c in m.contacts}
    if name in ("cross", "star_5"):
        assert kinds == {"vertex"}


def test_slide_tie_is_reported(objects_dir):
    m = go.maximal_inscribed_circle(objects_dir / "rectangle_2x1.json")
    assert len(m.ties) == 1
    both = sorted([tuple(np.round(m.center, 12)), tuple(np.round(m.ties[0], 12))])
    assert both == [(0.02, 0.02), (0.06, 0.02)]
    # the rule: the end nearest the centroid; shift the preference to choose the other end
    m2 = go.maximal_inscribed_circle(objects_dir / "rectangle_2x1.json", prefer=[0.08, 0.02])
    np.testing.assert_allclose(m2.center, [0.06, 0.02], atol=1e-14)


def test_near_antipodal_is_visible(objects_dir):
    m = go.maximal_inscribed_circle(objects_dir / "ellipse_256.json")
    assert m.separation == "inseparable"
    assert 0 < m.antipodal_margin < 0.05


@pytest.mark.parametrize(("name", "data", "path"), SMALL, ids=[k[0] for k in SMALL])
def test_exact_agrees_with_lp_and_geos(name, data, path):
    obj = go.as_object(path)
    m = go.maximal_inscribed_circle(obj)
    tol = 1e-7 * obj.size
    g = go.maximal_inscribed_circle(obj, "geos", tolerance=tol)
    assert g.radius <= m.radius * (1 + 1e-12)
    assert g.radius >= m.radius - 2 * tol
    if obj.is_convex:
        lp = go.maximal_inscribed_circle(obj, "lp")
        assert lp.radius == pytest.approx(m.radius, rel=1e-7)
        if not m.ties:
            np.testing.assert_allclose(lp.center, m.center, atol=1e-7 * obj.size)
            # an interior-point LP cannot tell edges apart closer than its tolerance:
            # its active set holds the exact contacts, perhaps with near-active neighbours
            for c in m.contacts:
                assert min(np.hypot(*(c.point - q.point)) for q in lp.contacts) < 1e-6 * obj.size
    else:
        with pytest.raises(go.MethodError, match="convex"):
            go.maximal_inscribed_circle(obj, "lp")


@pytest.mark.parametrize("solver", go.solvers.available_solvers("lp"))
def test_lp_on_every_backend(objects_dir, solver):
    m = go.maximal_inscribed_circle(objects_dir / "triangle_345.json", "lp", solver=solver)
    assert m.radius == pytest.approx(0.02, rel=1e-7)
    assert len(m.contacts) == 3 and m.separation == "inseparable"
    assert m.solver_result.solver == solver


@pytest.mark.parametrize(("name", "data", "path"), SMALL, ids=[k[0] for k in SMALL])
def test_thesis_within_its_error_bound(name, data, path):
    obj = go.as_object(path)
    try:
        t = go.maximal_inscribed_circle(obj, "thesis")
    except go.MethodError:
        assert not obj.contains(densify(obj, 1.0 * min(np.ptp(obj.exterior, 0)))[0].mean(0))
        return
    m = go.maximal_inscribed_circle(obj)
    # never outside the object: the radius is the centre's true clearance
    assert obj.clearance(t.center) == pytest.approx(t.radius, abs=1e-15)
    assert t.radius <= m.radius * (1 + 1e-12)
    if obj.is_convex:
        # points at spacing delta: the circle through them bulges at most delta^2 / (8 r)
        delta = t.info["delta"]
        assert t.radius >= m.radius - delta**2 / (8 * t.radius) * (1 + 1e-9)


def test_thesis_refuses_a_centroid_outside(objects_dir):
    with pytest.raises(go.MethodError, match="outside"):
        go.maximal_inscribed_circle(objects_dir / "C_shape.json", "thesis")


@pytest.mark.parametrize("name", ["triangle_345", "L_shape", "cross", "square_with_hole",
                                  "noisy_star_100", "notched_square"])
@pytest.mark.parametrize(("rot", "shift", "scale"), [(0.7, (0.3, -0.2), 1.0),
                                                      (2.0, (0, 0), 10.0), (-1.1, (5, 5), 0.01)])
def test_invariance(objects_dir, name, rot, shift, scale):
    obj = go.as_object(objects_dir / f"{name}.json")
    m = go.maximal_inscribed_circle(obj)
    t = go.maximal_inscribed_circle(obj.transformed(rot, shift, scale))
    R = np.array([[np.cos(rot), -np.sin(rot)], [np.sin(rot), np.cos(rot)]])
    assert t.radius == pytest.approx(scale * m.radius, rel=1e-12)
    np.testing.assert_allclose(t.center, scale * R @ m.center + shift,
                               atol=1e-12 * scale * obj.size + 1e-15 * np.abs(shift).max())
    assert len(t.contacts) == len(m.contacts) and t.separation == m.separation


def test_unknown_method_and_option():
    with pytest.raises(go.InvalidInputError, match="choose one of"):
        go.maximal_inscribed_circle([[0, 0], [1, 0], [0, 1]], method="magic")
    with pytest.raises(go.InvalidInputError, match="unexpected keyword"):
        go.maximal_inscribed_circle([[0, 0], [1, 0], [0, 1]], method="thesis", tolerance=3)
    with pytest.raises(go.InvalidInputError, match="no setting"):  # lp passes them to the solver
        go.maximal_inscribed_circle([[0, 0], [1, 0], [0, 1]], method="lp", tolerance=3)


def test_invalid_object_never_gets_an_answer():
    for bad in ([[0, 0], [1, 1], [1, 0], [0, 1]], [[0, 0], [1, 0], [2, 0]]):
        for method in ("exact", "thesis", "lp", "geos"):
            with pytest.raises(go.InvalidObjectError):
                go.maximal_inscribed_circle(bad, method)


def test_local_circles_are_exact_local_maxima(objects_dir):
    from graspopt.mic.local import local_circles

    obj = go.as_object(objects_dir / "L_shape.json")
    cs = local_circles(obj)
    assert len(cs) >= 2
    assert cs[0].radius == pytest.approx(go.maximal_inscribed_circle(obj).radius, rel=1e-12)
    for c in cs:  # each is inscribed (its clearance is its radius) and has >= 2 contacts
        assert obj.clearance(c.center) == pytest.approx(c.radius, rel=1e-12)
        assert len(c.contacts) >= 2
    # the arms' ends: strips of width u = 0.03 m hold circles of radius u / 2
    assert any(c.radius == pytest.approx(0.015, rel=1e-12) for c in cs[1:])
