"""Any hand executed from its own MJCF (graspopt.sim.hand_scene, hand_run): the parallel jaw
on a rectangle. The other bundled hands run only in benchmarks/hands.py (cost)."""

from types import SimpleNamespace

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import InvalidInputError
from graspopt.hand import Placement, place_contacts
from graspopt.hand.mjcf import hand_path
from graspopt.sim.hand_run import settle_grasp, simulate_hand
from graspopt.sim.hand_scene import build_hand_scene

MU, W, H = 0.5, 0.05, 0.04  # friction; the rectangle's width between the jaws, its depth (m)
TIP_TOL = 3e-4  # m: a settled fingertip centre from where the placement put it
SLIP_TOL = 0.02  # the slip multiple against the prediction


def _case(angle: float, shift: tuple):
    """The rectangle and its two-jaw grasp, moved by the planar rigid motion (angle, shift)."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    box = np.array([[-H / 2, -W / 2], [H / 2, -W / 2], [H / 2, W / 2], [-H / 2, W / 2]])
    obj = go.as_object(box @ R.T + shift)
    pts = np.array([[0.0, W / 2], [0.0, -W / 2]]) @ R.T + shift
    nrm = np.array([[0.0, -1.0], [0.0, 1.0]]) @ R.T
    return obj, go.Grasp(points=pts, normals=nrm, mu=MU)


@pytest.fixture(scope="module")
def jaw():
    return go.load_hand("parallel_jaw")


@pytest.fixture(scope="module", params=[(0.0, (0.0, 0.0)), (2.1, (0.3, -0.7))])
def placed(request, jaw):
    obj, g = _case(*request.param)
    p = place_contacts(jaw, g, seeds=2)[0]
    assert p.reachable
    return obj, g, p


def _fk_tips(q, placement):
    """Fingertip centres (object frame) from the hand's own file: MuJoCo's mj_forward on
    barely the MJCF, then the palm pose (independent of the scene's assembly)."""
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(hand_path("parallel_jaw")))
    d = mujoco.MjData(m)
    d.qpos[:] = q
    mujoco.mj_forward(m, d)
    tips = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n) for n in ("left_tip", "right_tip")]
    return d.geom_xpos[tips] @ placement.rotation.T + placement.translation


def test_settled_fingertips_at_the_contacts(jaw, placed):
    obj, g, p = placed
    sc = build_hand_scene(jaw, p, obj, mu=MU)
    d, geom = settle_grasp(sc, g, [-35.0, -35.0])
    want = np.c_[g.points, np.zeros(2)] - 0.008 * np.c_[g.normals, np.zeros(2)]
    got = _fk_tips(sc.hand_q(d), p)[list(p.fingers)]
    assert np.max(np.linalg.norm(got - want, axis=1)) < TIP_TOL
    assert np.max(geom["tip_error"]) < TIP_TOL and geom["touching"].all()
    assert not geom["link_contacts"] and geom["motion"] < 1e-4


def test_slip_multiple_matches_the_prediction(jaw):
    obj, g = _case(2.1, (0.3, -0.7))  # a moved rectangle: the answer is the origin's
    p = place_contacts(jaw, g, seeds=2)[0]
    t = np.r_[np.c_[g.normals[0][1], -g.normals[0][0]][0], 0.0]  # along the jaws' faces
    # the reference: both jaws at their 70 N limit, friction mu on each face
    ref = 2 * MU * 70.0
    r = simulate_hand(jaw, p, obj, g, torques=[-35.0, -35.0],
                      directions=np.r_[t[:2], obj.centroid[0] * t[1] - obj.centroid[1] * t[0]],
                      shake=False, slip_opts={"slow_rate": 1.0})
    (s,) = r.slip
    assert s.predicted == pytest.approx(ref, rel=1e-6)
    assert abs(s.simulated / ref - 1) < SLIP_TOL, r.summary()


@pytest.fixture(scope="module")
def base(jaw):
    obj, g = _case(0.0, (0.0, 0.0))
    return obj, g, place_contacts(jaw, g, seeds=2)[0]


def test_go_simulate_dispatches_a_hand_report(jaw, base):
    obj, g, p = base
    rep = SimpleNamespace(success=True, hand=jaw, placement=p, torques=np.array([-20.0, -20.0]),
                          grasp=g, obj=obj)
    out = go.simulate(None, report=rep, directions=0, shake=False, torques="report")
    assert isinstance(out, go.HandSimReport) and out.success and out.slip == []
    assert "parallel_jaw" in out.summary()
    assert np.array_equal(out.torques, [-20.0, -20.0])  # the report's, as asked
    with pytest.raises(InvalidInputError, match="torques"):
        go.simulate(None, report=rep, directions=0, shake=False, torques="fixed")


def test_go_simulate_takes_a_pipeline_report_of_the_hand():
    """A real run_pipeline report (its ``hand`` is the JSON part, its grasp a dict): the
    live hand, the chosen placement and the task load's torques are read from its typed
    parts, and the settled fingertips sit at that placement's contacts."""
    r = go.run_pipeline("problems/objects/rectangle_4x1.json", hand="parallel_jaw")
    assert r.success, r.summary()
    out = go.simulate(None, report=r, directions=0, shake=False)
    assert isinstance(out, go.HandSimReport) and out.success, out.summary()
    assert out.hand_name == "parallel_jaw"
    assert np.max(out.geometry["tip_error"]) < 1e-3, out.summary()


def test_a_pipeline_reports_ramps_start_from_a_squeeze():
    """go.simulate of a run_pipeline report of the Barrett-like hand: the ramps' scheduled
    prediction holds from a squeeze (no net wrench), so that is what it commands by
    default (squeeze_torques of the report's placement and grasp). The report's task-load
    torques (``torques="report"``, the default before) hold the lift, a load the planar
    scene does not apply: commanded, the object moves as the ramps start and they slip at
    a small share of the prediction (-97.6 % on rectangle_2x1's both directions with the
    default lift), the squeeze's ramps far closer to it. The scene's object has the task's
    mass."""
    from graspopt.sim.hand_run import squeeze_torques
    from graspopt.sim.simulate import hand_report_fields

    r = go.run_pipeline("rectangle_2x1", hand="barrett", task="lift_300g")
    assert r.success, r.summary()
    f = hand_report_fields(r)
    out = go.simulate(None, report=r, directions=2, shake=False)
    assert out.success, out.summary()
    assert np.allclose(out.torques, squeeze_torques(f["hand"], f["placement"], f["grasp"]))
    rep = go.simulate(None, report=r, directions=2, shake=False, torques="report")
    assert np.array_equal(rep.torques, f["torques"])
    scene = out.objects["scene"]  # the task's object mass (0.3 kg), not the default 0.2
    assert scene.mass == pytest.approx(r.context.task.mass) and scene.mass != 0.2
    sq = max(abs(s.error) for s in out.slip)
    assert len(out.slip) == 2 and sq < 0.5, out.summary()
    assert sq < 0.5 * max(abs(s.error) for s in rep.slip), (out.summary(), rep.summary())


def test_clear_errors(jaw, base, tmp_path):
    obj, g, p = base
    bare = tmp_path / "jaw_no_motors.xml"
    text = hand_path("parallel_jaw").read_text()
    bare.write_text(text[:text.index("<actuator>")] + "</mujoco>\n")
    with pytest.raises(InvalidInputError, match="no actuator"):
        build_hand_scene(go.load_hand(str(bare)), p, obj)
    other = Placement(np.zeros(6), p.rotation, p.translation, (0, 1, 2), 0.0, (), 1.0, True, "")
    with pytest.raises(InvalidInputError, match="another hand"):
        simulate_hand(jaw, other, obj, g)
    moved = Placement(p.q, p.rotation, p.translation + 0.01, p.fingers, 0.0, (), 1.0, True, "")
    with pytest.raises(InvalidInputError, match="does not put"):
        simulate_hand(jaw, moved, obj, g)
    with pytest.raises(InvalidInputError, match="MDH"):
        build_hand_scene(go.MDH(), p, obj)
    with pytest.raises(InvalidInputError, match="MDH"):
        simulate_hand(go.MDH(), p, obj, g)


def test_mesh_torques_and_settle_on_a_box(jaw):
    """The jaw holding a box mesh against twice its weight: the minimum squeeze presses each
    face with the weight's share over mu (reference by hand), and the settled tips sit on
    the contacts."""
    import trimesh

    from graspopt.contacts.contacts3d import Grasp3D
    from graspopt.sim.hand_mesh import mesh_hand_torques, simulate_hand_mesh

    box = go.as_mesh(trimesh.creation.box((0.04, W, 0.06)), name="box")
    g = Grasp3D(points=[[0.0, W / 2, 0.0], [0.0, -W / 2, 0.0]],
                normals=[[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]], mu=MU)
    p = place_contacts(jaw, (g.points, g.normals), seeds=2)[0]
    weight = np.array([0.0, 0.0, -0.2 * 9.81])
    tq = mesh_hand_torques(jaw, p, g, np.r_[weight, 0.0, 0.0, 0.0], safety=2.0, f_min=0.0)
    fn = 2.0 * 0.2 * 9.81 / 2 / MU  # N per face: twice the weight shared by two faces
    assert tq.feasible and np.allclose(tq.torques, [-fn, -fn], rtol=1e-4, atol=1e-4)
    r = simulate_hand_mesh(jaw, p, box, g, tq.torques, pieces="hull", shake=False)
    assert r.success and np.max(r.geometry["tip_error"]) < TIP_TOL
    assert r.geometry["motion"] < 1e-3  # held under its weight (m)
