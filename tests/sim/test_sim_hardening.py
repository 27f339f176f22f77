"""The simulation the same wherever the object is, and its options checked before any
work (issue 31): "held" was judged by the motion of the object frame's origin (the
triangle moved 30 m was not held: a rotation of 2e-4 rad read as millimetres), and at
1 km MuJoCo refused the model with a raw ValueError."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import graspopt as go
from graspopt.forces import DEFAULT_TASK
from graspopt.sim.experiments import execute, planar_directions, slip_tests

TRI = go.as_object("problems/objects/triangle_345.json")
SQUARE = go.as_object([[0, 0], [0.05, 0], [0.05, 0.05], [0, 0.05]])
#: Placement tolerance of the simulated answers: motion within 1e-5 m (the held
#: threshold is 2e-3 m), slip loads within 0.1 % (measured: 1e-8 relative at 1 km).
MOTION_TOL, SLIP_RTOL = 1e-5, 1e-3


@pytest.fixture(scope="module")
def report():
    return go.run_pipeline(TRI)


def _moved(r, t):
    ob = r.objects
    g, ik = ob["grasp_obj"], ob["ik_obj"]
    t = np.asarray(t, dtype=float)
    return (go.as_object(TRI.exterior + t),
            go.Grasp(g.points + t, g.normals, mu=g.mu),
            dataclasses.replace(ik, palm_pose=np.r_[ik.palm_pose[:2] + t, ik.palm_pose[2]]))


def test_same_grasp_moved_30_m_and_1_km_same_answers(report):
    ob = report.objects
    h, torques = ob["hand"], report.forces["torques"]
    out = {}
    for off in (0.0, 30.0, 1000.0):
        o, g, ik = _moved(report, (off, -0.5 * off))
        ex = execute(h, o, g, ik, torques, DEFAULT_TASK)  # com None: the centroid
        D = planar_directions(1, o.centroid)
        row = slip_tests(h, o, g, ik, D, laws=("scheduled",))[0]["scheduled"]
        out[off] = (ex.held, ex.motion, row.simulated / row.predicted, row.trigger)
    for off in (30.0, 1000.0):
        assert out[off][0] == out[0.0][0] is True
        assert abs(out[off][1] - out[0.0][1]) < MOTION_TOL
        assert out[off][2] == pytest.approx(out[0.0][2], rel=SLIP_RTOL)
        assert out[off][3] == out[0.0][3]


def test_simulate_far_triangle_is_held():
    r = go.simulate(go.as_object(TRI.exterior + 30.0), directions=0)
    assert r.success and r.execution["held"], r.summary()
    r = go.simulate(go.as_object(TRI.exterior + 1000.0), directions=0)  # raw ValueError
    assert r.success and r.execution["held"], r.summary()


@pytest.fixture()
def no_physics(monkeypatch):
    """The options must be refused before any simulation: these would fail the test."""
    import graspopt.sim.experiments as ex

    def boom(*a, **k):
        raise AssertionError("simulated before the options were checked")

    monkeypatch.setattr(ex, "execute", boom)
    monkeypatch.setattr(ex, "geometry_check", boom)


@pytest.mark.parametrize("kw, match", [
    ({"directions": -3}, "directions"),
    ({"directions": True}, "directions"),
    ({"directions": [[1.0, 0.0]]}, "directions"),
    ({"directions": "x"}, "directions"),
    ({"laws": ()}, "laws"),
    ({"laws": "scheduled"}, "laws"),
    ({"hand": "x"}, "hand"),
])
def test_simulate_refuses_bad_options(kw, match, no_physics):
    with pytest.raises(go.InvalidInputError, match=match):
        go.simulate(TRI, **kw)


def test_image_in_a_missing_folder_refused_before_the_simulation(tmp_path, no_physics):
    with pytest.raises(go.InvalidInputError, match="image"):
        go.simulate(TRI, image=str(tmp_path / "no" / "such" / "grasp.png"))


def test_report_of_another_object_refused(report, no_physics):
    with pytest.raises(go.InvalidInputError, match="another object"):
        go.simulate(SQUARE, report=report)


def test_report_read_back_from_json_is_a_clear_error(report, no_physics):
    d = json.loads(json.dumps(report.to_dict()))
    with pytest.raises(go.InvalidInputError, match="JSON"):
        go.simulate(TRI, report=d)


def test_cli_no_law_refused(capsys):
    from graspopt.cli import main

    assert main(["simulate", "problems/objects/triangle_345.json", "--laws", ","]) == 2
    assert "laws" in capsys.readouterr().err


def test_mesh_model_the_same_1_km_out():
    """The mesh route's model was in the plane frame about the plane origin (the mesh
    origin's projection): 1 km out the simulated contacts were 2e-5 m off and the weight
    ramp slipped at 1 % of the prediction (30 m: 9 %). Now about the section's centroid:
    contacts within 1e-8 m, slip loads within 0.1 % of the origin's."""
    import trimesh

    from graspopt.forces import Task
    from graspopt.sim.mesh3d import geometry_check_3d, slip_tests_6d

    c = trimesh.creation.cylinder(0.035, 0.15, sections=64)
    out = []
    for off in (0.0, 1000.0):
        t = np.array([off, -0.5 * off, 0.0])
        m = go.as_mesh((c.vertices + t, c.faces), name="cylinder")
        task = Task(mass=0.2, com=tuple(t), gravity=(0, 0, -1), accel=(0, 0, 1))
        r = go.grasp_mesh(m, task=task, directions=[[0, 0, 1]], max_planes=1)
        assert r.success, r.summary()
        g = geometry_check_3d(r)
        D = np.r_[[0.0, 0.0, -1.0], np.cross(t, [0.0, 0.0, -1.0])][None]
        row = slip_tests_6d(r, D)[0]
        out.append((g.contact_error, row["scheduled"].simulated / row["predicted"]))
    assert np.all(out[1][0] < 1e-8)
    assert out[1][1] == pytest.approx(out[0][1], rel=SLIP_RTOL)


def test_report_with_another_hand_refused(report, no_physics):
    other = dataclasses.replace(go.MDH.thesis(), tip_radius=0.01)
    with pytest.raises(go.InvalidInputError, match="hand"):
        go.simulate(TRI, report=report, hand=other)


def test_mujoco_refusal_is_one_clear_error():
    from graspopt.sim.model import build_model

    with pytest.raises(go.InvalidInputError, match="MuJoCo refused"):
        build_model(go.MDH.thesis(), TRI, mass=1e-300)
