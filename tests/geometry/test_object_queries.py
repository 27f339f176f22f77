"""The public queries of Object2D and Object3D refuse bad arguments with an
InvalidInputError naming them (issue 31's campaigns: strings, scalars, ragged or
wrong-width points, None were raw ValueError/TypeError/IndexError from numpy and
shapely), and still answer valid ones the same."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import graspopt as go

OBJ = go.as_object("problems/objects/triangle_345.json")
_BOX = trimesh.creation.box((0.04, 0.06, 0.1))
MESH = go.as_mesh((_BOX.vertices, _BOX.faces))
BAD_POINTS = [np.nan, -1, 0, "x", True, [], None, [0.1, 0.2, 0.3], [[np.nan, 0.0, 0.0, 1.0]],
              [["a", "b"]], [[0.0, 0.0], [1.0]]]


@pytest.mark.parametrize("bad", BAD_POINTS)
@pytest.mark.parametrize("query", ["contains", "clearance", "locate"])
def test_object2d_point_queries_refuse_bad_points(query, bad):
    with pytest.raises(go.InvalidInputError):
        getattr(OBJ, query)(bad)


@pytest.mark.parametrize("bad", [np.nan, -1, 0, "x", True, [], None, [[0.0, 0.0]],
                                 [[np.nan, 0.0, 0.0]]])
@pytest.mark.parametrize("query", ["contains", "winding_number", "closest_points"])
def test_object3d_point_queries_refuse_bad_points(query, bad):
    with pytest.raises(go.GraspOptError):
        getattr(MESH, query)(bad)


@pytest.mark.parametrize("call", [
    lambda: OBJ.transformed("x"), lambda: OBJ.transformed(None),
    lambda: OBJ.transformed(0.1, [1.0]), lambda: OBJ.transformed(0.1, "ab"),
    lambda: OBJ.transformed(0.1, (0, 0), scale=0), lambda: OBJ.transformed(0.1, (0, 0), "x"),
    lambda: OBJ.offset(np.nan), lambda: OBJ.offset("x"), lambda: OBJ.offset([]),
    lambda: OBJ.ring_arcs(np.nan), lambda: OBJ.ring_arcs(99), lambda: OBJ.ring_arcs(None),
    lambda: OBJ.boundary_point(99, 0.5), lambda: OBJ.boundary_point(0, 2.0),
    lambda: OBJ.boundary_point("x", 0.5), lambda: OBJ.sample_boundary("x"),
    lambda: OBJ.sample_boundary(None), lambda: OBJ.sample_boundary(0.0),
])
def test_object2d_options_refused(call):
    with pytest.raises(go.GraspOptError):
        call()


def test_valid_queries_answer_as_before():
    """Against the object's own arithmetic: a point inside, one outside, a moved copy."""
    rng = np.random.default_rng(3)
    pts = rng.uniform(-0.02, 0.1, size=(50, 2))
    inside = OBJ.contains(pts)
    assert inside.shape == (50,) and inside.any() and not inside.all()
    c = OBJ.clearance(pts)
    assert np.array_equal(c > 0, inside & (c != 0)) or np.all((c > 0) <= inside)
    assert OBJ.contains(pts.reshape(5, 10, 2)).shape == (5, 10)
    th, t, lam = 0.7, np.array([3.0, -2.0]), 2.5
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    moved = OBJ.transformed(np.float64(th), t, scale=lam)
    assert np.array_equal(moved.contains(lam * pts @ R.T + t), inside)
    assert np.allclose(moved.clearance(lam * pts @ R.T + t), lam * c, atol=1e-12)
    j, s = OBJ.locate(np.array([0.01, -0.001]))
    p, n = OBJ.boundary_point(j, s)
    assert np.linalg.norm(p - [0.01, 0.0]) < 1e-3 + 1e-9
    assert OBJ.boundary_point(np.int64(j), np.float64(s))[0] == pytest.approx(p)
    assert MESH.contains([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]).tolist() == [True, False]


@pytest.mark.parametrize("bad", [np.nan, -1, "x", [], None])
def test_object3d_hull_is_a_flag_and_name_a_string(bad):
    """``hull="x"`` (or NaN, -1, [], None) was taken as a flag's truth value."""
    with pytest.raises(go.InvalidInputError, match="hull"):
        MESH.volume(hull=bad)
    with pytest.raises(go.InvalidInputError, match="hull"):
        MESH.center_mass(hull=bad)
    if bad is not None and not isinstance(bad, str):
        with pytest.raises(go.InvalidInputError, match="name"):
            MESH.transformed(name=bad)
    assert MESH.volume(hull=np.bool_(True)) == pytest.approx(0.04 * 0.06 * 0.1)
