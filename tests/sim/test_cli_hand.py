"""``graspopt simulate OBJECT --hand NAME|FILE``: another hand's grasp run in MuJoCo from
its own MJCF, from the shell: a polygon (its pipeline, slip ramps from a squeeze, the
shake), a mesh file (its mesh route, the shake, the weight ramp), the JSON document, and
the options that do not apply refused (exit 2, one line)."""

import json

import pytest

pytest.importorskip("mujoco")
trimesh = pytest.importorskip("trimesh")

from graspopt.cli import main  # noqa: E402


def test_a_polygon_with_another_hand_is_simulated(capsys):
    code = main(["simulate", "rectangle_4x1", "--hand", "parallel_jaw", "--directions", "1",
                 "--json", "-"])
    doc = json.loads(capsys.readouterr().out)
    assert doc["grasp"]["success"] and doc["simulation"]["hand"] == "parallel_jaw"
    (slip,) = doc["simulation"]["slip"]
    assert abs(slip["error"]) < 0.10  # the ramp from a squeeze meets its prediction
    assert code == (0 if doc["simulation"]["shake"]["passed"] else 1)


def test_a_mesh_file_with_another_hand_is_shaken_and_ramped(capsys, tmp_path):
    path = tmp_path / "box.stl"
    trimesh.creation.box((0.05, 0.04, 0.06)).export(path)
    code = main(["simulate", str(path), "--hand", "parallel_jaw", "--torques", "shake",
                 "--ramp"])
    out = capsys.readouterr().out
    assert "SUCCESS" in out and "parallel_jaw on box" in out, out
    assert "ramp along [0.0, 0.0, -1.0] (cone)" in out and "shake:" in out, out
    assert code == (0 if "shake: PASSED" in out else 1)


@pytest.mark.parametrize(("argv", "needle"), [
    (["simulate", "rectangle_4x1", "--hand", "parallel_jaw", "--laws", "fixed"], "--laws"),
    (["simulate", "rectangle_4x1", "--hand", "parallel_jaw", "--image", "x.png"], "--image"),
    (["simulate", "rectangle_4x1", "--hand", "parallel_jaw", "--ramp"], "--ramp"),
    (["simulate", "rectangle_4x1", "--torques", "shake"], "--torques"),
    (["simulate", "rectangle_4x1", "--ramp"], "--ramp"),
    (["simulate", "rectangle_4x1", "--fingertips", "a,b"], "--fingertips"),
    (["simulate", "rectangle_4x1", "--hand", "nohand"], "nohand"),
    (["simulate", "ycb:004_sugar_box", "--hand", "parallel_jaw", "--directions", "3"],
     "--directions"),
])
def test_options_that_do_not_apply_are_refused(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_the_mdh_routes_are_unchanged_by_the_new_options(capsys):
    """No --hand (or --hand mdh): the thesis hand's simulate, as before."""
    assert main(["simulate", "triangle_345", "--directions", "0"]) == 0
    a = capsys.readouterr().out
    assert main(["simulate", "triangle_345", "--directions", "0", "--hand", "mdh"]) == 0
    b = capsys.readouterr().out
    assert "squeeze forces" in a and a.splitlines()[:3] == b.splitlines()[:3]
