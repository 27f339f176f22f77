"""Meshes refused or repaired, never silently wrong (issue 31, and issue 27's NaN mesh)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import example, given, settings
from hypothesis import strategies as st

import graspopt as go

BOX = trimesh.creation.box((0.04, 0.06, 0.1))
V, F = np.asarray(BOX.vertices), np.asarray(BOX.faces)


def _file(tmp_path, ext, V_):
    p = tmp_path / f"bad.{ext}"
    trimesh.Trimesh(V_, F, process=False).export(p)
    return p


@pytest.mark.parametrize("ext", ["stl", "ply", "obj"])
@pytest.mark.parametrize("value, word", [(np.nan, "NaN"), (np.inf, "inf")])
def test_non_finite_vertex_in_a_file_is_refused(tmp_path, ext, value, word):
    """trimesh's processing drops such a vertex and its faces; the hole was then filled
    and a cube with a corner cut off grasped."""
    V_ = V.copy()
    V_[0, 0] = value
    with pytest.raises(go.InvalidObjectError, match=word):
        go.as_mesh(_file(tmp_path, ext, V_))


@pytest.mark.parametrize("x, match", [
    ((V + 1e-3j, F), "complex"),
    ((V * 1e200, F), "at most 1e\\+12 m"),
    ({"vertices": V, "faces": [[0, 1, 2], [0, 1]]}, "rectangular|ragged"),
    ((V, "abc"), "faces must be numbers"),
    ((V, [["a", "b", "c"]]), "faces must be numbers"),
    ((V, np.r_[F, [[0, 1, 99]]]), "outside 0..7"),
    ((V, F.astype(bool)), "faces must be numbers"),
    ((V.tolist()[:-1] + [[0, 0]], F), "rectangular|ragged"),
])
def test_bad_arrays_are_clear_errors(x, match):
    with pytest.raises(go.InvalidObjectError, match=match):
        go.as_mesh(x)


def test_units_must_be_a_unit_name():
    with pytest.raises(go.InvalidInputError, match="units"):
        go.as_mesh((V, F), units=["mm"])


def test_missing_vertex_in_an_obj_file(tmp_path):
    p = tmp_path / "miss.obj"
    p.write_text("".join(f"v {a} {b} {c}\n" for a, b, c in V)
                 + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in F) + "f 1 2 99\n")
    with pytest.raises(go.InvalidObjectError):
        go.as_mesh(p)


def test_degenerate_and_duplicate_faces_beyond_the_share_refused():
    from graspopt.geometry.mesh_repair import MAX_BAD_FACE_SHARE

    assert MAX_BAD_FACE_SHARE == 0.05
    with pytest.raises(go.InvalidObjectError, match="duplicate"):
        go.as_mesh((V, np.r_[F, F, F]))
    with pytest.raises(go.InvalidObjectError, match="degenerate"):
        go.as_mesh((V, np.r_[F, np.tile([[0, 0, 1]], (4, 1))]))
    # within the share: removed, the box as it is
    fine = BOX.subdivide().subdivide()  # 192 faces
    Vf, Ff = np.asarray(fine.vertices), np.asarray(fine.faces)
    m = go.as_mesh((Vf, np.r_[Ff, Ff[:3], [[0, 0, 1]] * 3]))  # 6 of 198: 3 %
    assert len(m.faces) == 192 and m.watertight
    assert m.volume() == pytest.approx(0.04 * 0.06 * 0.1, rel=1e-9)


def test_one_reversed_triangle_is_repaired():
    """Reversed, it halved volume() and moved center_mass() 15 mm (the lift task's com)."""
    Fr = F.copy()
    Fr[0] = Fr[0][::-1]
    m = go.as_mesh((V, Fr))
    assert m.trimesh.is_winding_consistent
    assert m.volume() == pytest.approx(0.04 * 0.06 * 0.1, rel=1e-9)
    assert np.allclose(m.center_mass(), 0.0, atol=1e-12)


def test_mesh_turned_inside_out_is_repaired():
    m = go.as_mesh((V, F[:, ::-1]))
    assert m.trimesh.volume > 0
    assert bool(m.contains([0.0, 0.0, 0.0]))
    n = m.trimesh.face_normals
    c = m.triangles.mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", n, c) > 0)  # outward


def test_overlapping_bodies_refused():
    """Two overlapping boxes were sliced by the even-odd rule (the overlap cut out) and
    reported watertight."""
    b2 = BOX.copy()
    b2.apply_translation([0.02, 0.01, 0.02])
    u = trimesh.util.concatenate([BOX, b2])
    with pytest.raises(go.InvalidObjectError, match="overlap"):
        go.as_mesh((u.vertices, u.faces))


def test_nested_bodies_cavity_kept_solid_dropped():
    inner = trimesh.creation.box((0.02, 0.03, 0.05))
    hollow = trimesh.util.concatenate([BOX, trimesh.Trimesh(inner.vertices,
                                                            inner.faces[:, ::-1])])
    m = go.as_mesh((hollow.vertices, hollow.faces))
    assert m.volume() == pytest.approx(0.04 * 0.06 * 0.1 - 0.02 * 0.03 * 0.05, rel=1e-9)
    assert not bool(m.contains([0.0, 0.0, 0.0]))
    solid = trimesh.util.concatenate([BOX, inner])  # a solid inside a solid: the union
    m2 = go.as_mesh((solid.vertices, solid.faces))
    assert len(m2.faces) == 12 and m2.volume() == pytest.approx(0.04 * 0.06 * 0.1)
    # the same, turned inside out as a whole: repaired to the same solids
    m3 = go.as_mesh((hollow.vertices, hollow.faces[:, ::-1]))
    assert m3.volume() == pytest.approx(m.volume(), rel=1e-9)


def test_disjoint_bodies_kept():
    b2 = BOX.copy()
    b2.apply_translation([0.1, 0.0, 0.0])
    u = trimesh.util.concatenate([BOX, b2])
    m = go.as_mesh((u.vertices, u.faces[::-1]))
    assert m.volume() == pytest.approx(2 * 0.04 * 0.06 * 0.1, rel=1e-9)


def test_crossing_bars_refused():
    """A plus sign of two bars: no vertex of either inside the other, the surfaces cross."""
    a = trimesh.creation.box((0.1, 0.02, 0.02))
    b = trimesh.creation.box((0.02, 0.1, 0.02))
    u = trimesh.util.concatenate([a, b])
    with pytest.raises(go.InvalidObjectError, match="overlap"):
        go.as_mesh((u.vertices, u.faces))


def test_touching_boxes_kept():
    """Two boxes sharing a face do not overlap (the even-odd slice is right there)."""
    b2 = trimesh.creation.box((0.04, 0.03, 0.05))  # no shared vertices
    b2.apply_translation([0.04, 0.0, 0.0])
    u = trimesh.util.concatenate([BOX, b2])
    m = go.as_mesh((u.vertices, u.faces))
    assert m.volume() == pytest.approx(0.04 * 0.06 * 0.1 + 0.04 * 0.03 * 0.05, rel=1e-9)


def test_far_mesh_is_not_collapsed():
    """Merged on trimesh's absolute grid 1e11 m out, every face was "degenerate"."""
    m = go.as_mesh((V + 1e11, F))
    assert m.watertight and len(m.faces) == 12


def test_transformed_refuses_strings():
    m = go.as_mesh((V, F))
    with pytest.raises(go.InvalidInputError, match="translation"):
        m.transformed(np.eye(3), ["a", "b", "c"])
    with pytest.raises(go.InvalidInputError, match="rotation"):
        m.transformed("x")


def test_cli_nan_mesh_is_one_line_exit_2(tmp_path, capsys):
    """issue 27: `graspopt grasp` reported SUCCESS on the cube with a NaN corner."""
    from graspopt.cli import main

    V_ = V.copy()
    V_[3] = np.nan
    p = _file(tmp_path, "stl", V_)
    assert main(["grasp", str(p)]) == 2
    err = capsys.readouterr().err
    assert "NaN" in err and len(err.strip().splitlines()) == 1


_ATOMS = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10),
                   st.just("a"), st.just(None), st.booleans(),
                   st.complex_numbers(max_magnitude=1.0), st.floats(1e100, 1e300))


_ROWS3 = st.lists(st.lists(_ATOMS, min_size=3, max_size=3), min_size=1, max_size=6)


@settings(max_examples=150, deadline=None)
@example(V.tolist(), [[1, 2, "a"]])
@example(V.tolist(), [[1, 2, None]])
@example(V.tolist(), [[0, 1, 2], [0, 1]])
@example((V * 1e200).tolist(), F.tolist())
@given(st.one_of(st.lists(st.lists(_ATOMS, max_size=4), max_size=6), _ATOMS, _ROWS3,
                 st.just(V.tolist())),
       st.one_of(st.lists(st.lists(_ATOMS, max_size=4), max_size=6), _ATOMS, _ROWS3,
                 st.just(F.tolist()), st.lists(st.lists(st.integers(-2, 9), min_size=3,
                                                         max_size=3), max_size=14)))
def test_any_arrays_give_a_mesh_or_a_graspopt_error(vertices, faces):
    """No raw TypeError, ValueError or OverflowError from numpy or trimesh."""
    try:
        m = go.as_mesh((vertices, faces))
    except go.GraspOptError:
        return
    assert np.all(np.isfinite(m.vertices)) and len(m.faces) > 0
