"""``go.simulate``'s ``torques`` for another hand: one vocabulary on both routes
(graspopt.sim.hand_run.TORQUES). A polygon report and a mesh report each take
``"report"`` (the report's own torques) and ``"squeeze"`` (the route's own squeeze: a
polygon's squeeze_torques, a mesh's shake_torques); the mesh route also takes ``"shake"``,
its squeeze's older name; anything else is refused naming the accepted values. The
defaults are unchanged (polygon: the squeeze; mesh: the report's).

The reports are assembled from their parts (as tests/sim/test_hand_sim.py and
test_hand_mesh_report.py do) and simulated without the shake: only the torques commanded
are read."""

from types import SimpleNamespace

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import InvalidInputError
from graspopt.hand import place_contacts
from graspopt.sim.hand_mesh import hand_mesh_report_fields
from graspopt.sim.hand_run import TORQUES, squeeze_torques
from graspopt.sim.hand_servo import shake_torques
from graspopt.sim.shake import SHAKE_DEFAULTS

MU, W, H, MASS, G = 0.5, 0.05, 0.04, 0.2, 9.81
REPORT_TAU = np.array([-20.0, -20.0])  # N m (the jaw's slides: N): the polygon report's


@pytest.fixture(scope="module")
def jaw():
    return go.load_hand("parallel_jaw")


@pytest.fixture(scope="module")
def polygon(jaw):
    """A rectangle between the jaws and a report of its grasp (placement, torques)."""
    box = np.array([[-H / 2, -W / 2], [H / 2, -W / 2], [H / 2, W / 2], [-H / 2, W / 2]])
    obj = go.as_object(box)
    g = go.Grasp(points=[[0.0, W / 2], [0.0, -W / 2]], normals=[[0.0, -1.0], [0.0, 1.0]],
                 mu=MU)
    p = place_contacts(jaw, g, seeds=2)[0]
    rep = SimpleNamespace(success=True, hand=jaw, placement=p, torques=REPORT_TAU, grasp=g,
                          obj=obj)
    squeeze = squeeze_torques(jaw, p, g)
    assert not np.allclose(squeeze, REPORT_TAU)  # the two names differ here
    return rep, squeeze


@pytest.fixture(scope="module")
def mesh(jaw):
    """A box mesh between the jaws and a live HandMeshReport of its grasp (the lift)."""
    from tests.sim.test_hand_mesh_report import jaw_box_report

    box, jaw, rep = jaw_box_report(np.eye(3), np.zeros(3))
    p, com = rep.placement, box.center_mass()
    f = hand_mesh_report_fields(rep, box)  # the seated grasp the route reads
    st = shake_torques(jaw, p, f["grasp"], MASS, com, SHAKE_DEFAULTS["accel"], MASS * G)
    assert st.feasible  # the squeeze is the model's, not the report's fallback
    assert not np.allclose(st.torques, rep.forces.torques[0])  # the two names differ here
    return box, rep, np.asarray(rep.forces.torques[0]), np.asarray(st.torques)


def test_one_vocabulary():
    assert TORQUES == ("report", "squeeze")


@pytest.mark.parametrize("torques", [None, "report", "squeeze"])
def test_a_polygon_report_takes_each_name(polygon, torques):
    rep, squeeze = polygon
    kw = {} if torques is None else {"torques": torques}
    out = go.simulate(None, report=rep, directions=0, shake=False, **kw)
    assert out.success, out.summary()
    want = REPORT_TAU if torques == "report" else squeeze  # default: the squeeze
    assert np.allclose(out.torques, want)


@pytest.mark.parametrize("torques", [None, "report", "squeeze", "shake"])
def test_a_mesh_report_takes_each_name(mesh, torques):
    box, rep, report_tau, squeeze = mesh
    kw = {} if torques is None else {"torques": torques}
    out = go.simulate(box, report=rep, shake=False, pieces="hull", **kw)
    assert out.success, out.message
    want = report_tau if torques in (None, "report") else squeeze  # default: the report's
    assert np.allclose(out.torques, want)


@pytest.mark.parametrize("bad", ["shake", "fixed", "Squeeze", 3, None])
def test_a_polygon_report_refuses_anything_else(polygon, bad):
    with pytest.raises(InvalidInputError, match="torques.*'report', 'squeeze'") as e:
        go.simulate(None, report=polygon[0], directions=0, shake=False, torques=bad)
    assert "'shake'" not in str(e.value).split("got")[0]


@pytest.mark.parametrize("bad", ["fixed", "Shake", 3, None])
def test_a_mesh_report_refuses_anything_else(mesh, bad):
    box, rep, _, _ = mesh
    with pytest.raises(InvalidInputError, match="torques.*'report', 'squeeze', 'shake'"):
        go.simulate(box, report=rep, shake=False, pieces="hull", torques=bad)


def test_the_command_line_takes_the_same_names(capsys):
    """``--torques report|squeeze|shake`` (with --hand on a mesh); another value: exit 2."""
    from graspopt.cli import build_parser, main

    for name in ("report", "squeeze", "shake"):
        args = build_parser().parse_args(["simulate", "box.stl", "--torques", name])
        assert args.torques == name
    assert main(["simulate", "box.stl", "--hand", "parallel_jaw", "--torques", "fixed"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--torques" in err[0] and "'squeeze'" in err[0]
