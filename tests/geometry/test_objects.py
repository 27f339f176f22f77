"""Object input, validation with clear errors, normalisation of harmless defects."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

import graspopt as go

SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]


@pytest.mark.parametrize(
    ("bad", "match"),
    [
        ([], "empty"),
        ([[0, 0], [1, 0]], "fewer than 3"),
        ([[0, 0], [1, 0], [1, 0], [0, 0]], "fewer than 3"),
        ([[0, 0], [1, 0], [2, 0]], "collinear"),
        ([[0, 0], [1, 1], [1, 0], [0, 1]], "self-intersection"),  # bow-tie
        ([[0, 0], [2, 2], [2, 0], [0, 1]], "self-intersection"),  # unequal bow-tie
        ([[0, 0], [2, 0], [2, 2], [1, 1], [0, 2], [1, 1]], "self-intersection"),  # figure-8
        ([[0, 0], [1, np.nan], [0, 1]], "NaN"),
        ([[0, 0], [1, np.inf], [0, 1]], "NaN"),
        ([[0, 0], [1, 0], [1, 1e-11], [0, 1e-11]], "fewer than 3|zero"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "shape"),
        ("not a file.txt", "no such object file"),
        (None, "no object"),
    ],
)
def test_invalid_objects_raise(bad, match):
    with pytest.raises(go.InvalidObjectError, match=match):
        go.as_object(bad)


def test_holes_outside_or_overlapping():
    with pytest.raises(go.InvalidObjectError, match="outside"):
        go.as_object({"exterior": [[0, 0], [4, 0], [4, 4], [0, 4]],
                      "holes": [[[5, 5], [6, 5], [6, 6]]]})
    with pytest.raises(go.InvalidObjectError, match="self-intersection|overlap"):
        go.as_object({"exterior": [[0, 0], [4, 0], [4, 4], [0, 4]],
                      "holes": [[[1, 1], [2, 1], [2, 2], [1, 2]],
                                [[1.5, 1.5], [3, 1.5], [3, 3], [1.5, 3]]]})
    with pytest.raises(go.InvalidObjectError):
        go.as_object({"exterior": [[0, 0], [4, 0], [4, 4], [0, 4]],
                      "holes": [[[1, 1], [3, 1], [3, 3], [1, 3]],
                                [[1.5, 1.5], [2, 1.5], [2, 2], [1.5, 2]]]})  # nested


def test_multipolygon_refused():
    mp = shapely.MultiPolygon([Polygon(SQUARE), Polygon(np.array(SQUARE) + 3)])
    with pytest.raises(go.InvalidObjectError, match="MultiPolygon"):
        go.as_object(mp)


def test_harmless_defects_are_normalised():
    clockwise = SQUARE[::-1]
    messy = [[0, 0], [0.5, 0], [1, 0], [1, 0], [1, 1], [0, 1], [0, 0]]  # collinear, repeat, closed
    for v in (clockwise, messy):
        o = go.as_object(v)
        assert len(o.exterior) == 4
        assert o.area == pytest.approx(1.0)
        assert o.segments.normal[0] @ (o.centroid - o.exterior[0]) > 0  # inward


def test_inputs_agree(tmp_path):
    ref = go.as_object({"exterior": [[0, 0], [4, 0], [4, 4], [0, 4]],
                        "holes": [[[1, 1], [2, 1], [2, 2], [1, 2]]]})
    poly = Polygon([[0, 0], [4, 0], [4, 4], [0, 4]], [[[1, 1], [2, 1], [2, 2], [1, 2]]])
    (tmp_path / "o.wkt").write_text(poly.wkt)
    (tmp_path / "o.geojson").write_text(json.dumps(shapely.geometry.mapping(poly)))
    (tmp_path / "o.json").write_text(json.dumps({"units": "cm", "exterior": [[0, 0], [400, 0],
                                     [400, 400], [0, 400]], "holes": [[[100, 100], [200, 100],
                                     [200, 200], [100, 200]]]}))
    for x in (poly, tmp_path / "o.wkt", str(tmp_path / "o.geojson")):
        o = go.as_object(x)
        assert o.area == pytest.approx(ref.area)
        assert len(o.holes) == 1
    # 400 cm = 4 m: the file in centimetres is the 4 x 4 square with its 1 x 1 hole, in m
    cm = go.as_object(tmp_path / "o.json")
    assert cm.area == pytest.approx(16.0 - 1.0) and ref.area == pytest.approx(16.0 - 1.0)
    assert cm.size == pytest.approx(ref.size)


def test_bad_files(tmp_path):
    (tmp_path / "a.json").write_text("{not json")
    (tmp_path / "b.wkt").write_text("POLYGON ((0 0, 1")
    (tmp_path / "c.txt").write_text("")
    (tmp_path / "d.json").write_text(json.dumps({"exterior": SQUARE, "units": "furlong"}))
    for name, match in (("a.json", "JSON"), ("b.wkt", "WKT"), ("c.txt", "file type"),
                        ("d.json", "units")):
        with pytest.raises(go.InvalidObjectError, match=match):
            go.as_object(tmp_path / name)


def test_queries():
    o = go.as_object({"exterior": [[0, 0], [4, 0], [4, 4], [0, 4]],
                      "holes": [[[1, 1], [2, 1], [2, 2], [1, 2]]]})
    assert o.contains([[0.5, 0.5], [1.5, 1.5], [5, 5]]).tolist() == [True, False, False]
    np.testing.assert_allclose(o.clearance([[0.5, 0.5], [3, 3], [1.5, 1.5]]), [0.5, 1.0, -0.5])
    assert len(o.reflex_vertices) == 4 and not o.is_convex
    pts, nrm = o.sample_boundary(0.1)
    assert np.all(o.segments.distance(pts) < 1e-12)
    np.testing.assert_allclose(np.linalg.norm(nrm, axis=1), 1.0)
    assert o.offset(0.1).area > o.area > o.offset(-0.1).area
    t = o.transformed(rotation=0.3, translation=(1, 2), scale=2.0)
    assert t.area == pytest.approx(4 * o.area)


def test_boundary_walk():
    o = go.as_object([[0, 0], [1, 0], [1, 1], [0, 1]])
    j, t = o.locate([0.5, -0.2])
    assert t == pytest.approx(0.5)
    p, n = o.walk(j, t, 0.7)  # past the corner (1, 0), up the right side
    np.testing.assert_allclose(p, [1.0, 0.2])
    np.testing.assert_allclose(n, [-1.0, 0.0])
    p, n = o.walk(j, t, -0.7)  # back past (0, 0), down the left side's end
    np.testing.assert_allclose(p, [0.0, 0.2])
    p, _ = o.walk(j, t, 4.0)  # once round
    np.testing.assert_allclose(p, [0.5, 0.0], atol=1e-12)


def test_bundled_objects_and_tasks_go_by_name_in_python_too():
    """From any folder: a bare name that is no file is the bundled object or task; an
    unknown one lists the names."""
    import os

    import graspopt as go

    here = os.getcwd()
    try:
        os.chdir(os.path.dirname(here) or "/")  # outside the repository root
        o = go.as_object("triangle_345")
        assert o.name == "triangle_345" and len(o.exterior) == 3
        task, _ = go.forces.load_task("lift_300g")
        assert task.mass == pytest.approx(0.3)
        with pytest.raises(go.InvalidInputError, match="bundled objects: .*triangle_345"):
            go.as_object("no_such_object")
        with pytest.raises(go.InvalidInputError, match="bundled tasks: .*lift_300g"):
            go.forces.load_task("no_such_task")
    finally:
        os.chdir(here)
