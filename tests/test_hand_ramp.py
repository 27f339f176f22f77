"""The weight ramp of any hand on a mesh (graspopt.sim.hand_mesh_ramp, through
``simulate_hand_mesh_report(..., ramp=True)``): the parallel jaw on a box mesh, turned and
moved by random rigid motions about the vertical (the weight stays along -z).

Reference, written here: the jaws' two slides push along the contacts' normals only, so
both contacts press with the mean of the commanded slide forces ``F`` (the object's
balance across the jaws with equal servo springs) and share the load in the contact
plane equally (the box's centre of mass on the contacts' line); the grasp slips when
that share ``|W_0 + s d| / 2`` reaches ``mu F``. Along the weight the load at slip is
``2 mu F`` (in weights ``2 mu F / (m g)``); along a horizontal tangent ``d`` on top of the
weight, ``s = sqrt((2 mu F)^2 - (m g)^2)``."""

from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("mujoco")
trimesh = pytest.importorskip("trimesh")

import graspopt as go  # noqa: E402
from graspopt.contacts.contacts3d import Grasp3D  # noqa: E402
from graspopt.errors import InvalidInputError  # noqa: E402
from graspopt.hand import place_contacts  # noqa: E402
from graspopt.pipeline.hand_forces import contact_forces  # noqa: E402
from graspopt.pipeline.hand_mesh import HandMeshReport  # noqa: E402
from graspopt.sim.hand_mesh import simulate_hand_mesh_report  # noqa: E402
from graspopt.sim.hand_mesh_ramp import servo_ramp_scale  # noqa: E402

MU, W, MASS, G = 0.5, 0.05, 0.2, 9.81  # friction; box width between the jaws (m); kg; m/s^2
SIM_TOL = 0.03  # the simulated multiple within 3 % of the predicted one


@pytest.fixture(scope="module")
def jaw():
    return go.load_hand("parallel_jaw")


def _case(jaw, seed: int):
    """The box turned by a random angle about the vertical and moved; the jaw on it."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-np.pi, np.pi)
    R = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0, 0, 1.0]])
    t = rng.uniform(-0.2, 0.2, 3)
    tm = trimesh.creation.box((0.04, W, 0.06))
    tm.apply_transform(np.r_[np.c_[R, t], [[0.0, 0.0, 0.0, 1.0]]])
    pts = np.array([[0.0, W / 2, 0.0], [0.0, -W / 2, 0.0]]) @ R.T + t
    nrm = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]]) @ R.T
    p = place_contacts(jaw, (pts, nrm), seeds=2)[0]
    return go.as_mesh(tm, name="box"), p, Grasp3D(points=pts, normals=nrm, mu=MU), R


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_servo_model_s_ramp_against_the_jaws_friction(jaw, seed):
    box, p, g, R = _case(jaw, seed)
    com = box.center_mass()
    rng = np.random.default_rng(100 + seed)
    for F in rng.uniform(2.5, 6.0, 2):  # N per slide (2 mu F > m g); unequal, the mean presses
        u = -np.array([F * 1.2, F * 0.8])
        s = servo_ramp_scale(jaw, p, g, u, [0.0, 0.0, -1.0], MASS, com)
        assert (MASS * G + s) == pytest.approx(2 * MU * F, rel=1e-3)
        tang = R @ [1.0, 0.0, 0.0]  # horizontal, in the contacts' plane
        s = servo_ramp_scale(jaw, p, g, u, 3.0 * tang, MASS, com)
        assert s == pytest.approx(np.sqrt((2 * MU * F) ** 2 - (MASS * G) ** 2), rel=1e-3)
    # too little squeeze for the weight: lost at once
    assert servo_ramp_scale(jaw, p, g, [-0.5, -0.5], [0, 0, -1.0], MASS, com) == 0.0


def _lift_report(jaw):
    """The jaw on case 7's box with the report's own torques (the lift task with safety
    2): ``box, grasp, hand forces, report`` (a HandMeshReport of those parts)."""
    box, p, g, _ = _case(jaw, 7)
    f = np.array([0.0, 0.0, -MASS * (G + 1.0)])
    com = box.center_mass()
    hf = contact_forces(g.points, g.normals, MU, np.r_[f, np.cross(com, f)][None], jaw, p,
                        safety=2.0, f_min=0.5)
    two_d = SimpleNamespace(context=SimpleNamespace(hand=jaw, task=SimpleNamespace(mass=MASS)),
                            state=SimpleNamespace(grasp=SimpleNamespace(mu=np.full(2, MU))))
    rep = HandMeshReport("box", {"name": "parallel_jaw"}, True, "", report=two_d,
                         points=g.points, normals=g.normals, placement=p, forces=hf,
                         seat_residual=0.0)
    return box, g, hf, rep


def test_the_weight_ramp_in_mujoco_meets_the_prediction(jaw):
    """Through the report's simulation (``ramp=True``): the report's own torques (the lift
    task with safety 2), settled, the load along the weight ramped until slip."""
    box, g, hf, rep = _lift_report(jaw)
    out = simulate_hand_mesh_report(rep, box, shake=False, pieces="hull", ramp=True)
    assert out.success, out.message
    (r,) = out.ramp
    F = float(np.mean(np.abs(hf.torques[0])))  # N: the slides' commanded forces
    assert r.predicted == pytest.approx(2 * MU * F / (MASS * G), rel=1e-3)
    assert r.slip is not None and r.trigger != "none"
    assert abs(r.error) <= SIM_TOL, out.summary()
    # MuJoCo's fingertip contacts as the ramp starts, read back: on the box's faces with
    # their normals (a flipped or swapped normal would be 180 or 90 deg off), and the
    # model on them the jaws' friction again (the box's contacts' positions do not enter)
    dg = r.diagnosis
    assert dg["normal_offset"] < np.radians(1.0) and dg["contact_offset"] < 5e-3
    assert dg["contacts_model"] == pytest.approx(2 * MU * F / (MASS * G), rel=SIM_TOL)
    assert dg["simulated"] == pytest.approx(r.simulated)
    assert "ramp along" in out.summary() and out.to_dict()["ramp"][0]["trigger"] == r.trigger
    with pytest.raises(InvalidInputError, match="ramp"):
        simulate_hand_mesh_report(rep, box, shake=False, ramp=[[0.0, 0.0, 0.0]])


@pytest.mark.parametrize("direction", [[0.0, 0.0, 0.0], [0.0, np.nan, 1.0]])
def test_a_zero_or_nan_ramp_direction_is_refused(direction):
    with pytest.raises(InvalidInputError, match="direction"):
        servo_ramp_scale(None, None, None, [0.0], direction, 0.2, [0.0, 0.0, 0.0])


# --- the ramp's flags (graspopt.sim.hand_mesh_ramp.ramp_flags) on constructed records ----

from graspopt.sim.hand_mesh_ramp import (  # noqa: E402
    CREEP,
    MODEL_MOTION,
    TIP_DEPTH,
    ramp_flags,
)

CLEAN = {"settled_motion": 0.05e-3, "extra": [], "tip_depth": 0.2e-3, "model_motion": 0.4e-3,
         "limit_joints": [], "locked": float("nan"), "predicted": 2.2, "start_cone_use": 0.4,
         "model_start_use": 0.5}


@pytest.mark.parametrize("error", [0.0, 0.099, -0.1])
def test_a_ramp_within_10_percent_carries_no_flag_whatever_its_record(error):
    bad = {**CLEAN, "settled_motion": 5e-3, "extra": ["hand/palm/object_0"]}
    assert ramp_flags(error, bad) == ()


@pytest.mark.parametrize("error", [-0.53, 0.3, float("inf"), float("nan")])
def test_each_cause_is_named_and_none_is_unexplained(error):
    assert ramp_flags(error, CLEAN)[0].startswith("unexplained")
    cases = {"creep": {"settled_motion": CREEP * 2}, "extra contacts": {"extra": ["hand/palm/o"]},
             "inside the mesh": {"tip_depth": TIP_DEPTH * 2},
             "range limit": {"limit_joints": ["f2_j2"], "locked": 104.7},
             "small-motion": {"model_motion": MODEL_MOTION * 2},
             "under the weight alone": {"start_cone_use": 0.995}}
    for word, change in cases.items():
        (flag,) = ramp_flags(error, {**CLEAN, **change})
        assert word in flag
    both = ramp_flags(error, {**CLEAN, **cases["creep"], **cases["extra contacts"]})
    assert len(both) == 2 and "hand/palm/o" in both[1]
    # just under each threshold: not flagged
    edge = {"settled_motion": CREEP * 0.99, "tip_depth": TIP_DEPTH * 0.99,
            "model_motion": MODEL_MOTION * 0.99}
    assert ramp_flags(error, {**CLEAN, **edge})[0].startswith("unexplained")
    # a joint at its limit whose locking leaves the prediction within 10 %: not the cause
    same = {"limit_joints": ["f1_j2"], "locked": 2.2 * 1.05}
    assert ramp_flags(error, {**CLEAN, **same})[0].startswith("unexplained")
    # the model's own contacts at the cone too: the detector's start is the model's
    at_cone = {"start_cone_use": 0.995, "model_start_use": 1.0}
    assert ramp_flags(error, {**CLEAN, **at_cone})[0].startswith("unexplained")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_ramp_held_to_its_end_is_reported_as_censored(seed):
    """A ramp that reaches its upper end with no slip (trigger ``none``): its multiple is a
    lower bound, ``held_to`` (the weight plus the last load, in weights), and its error
    the bound's (finite), worded as held to the ramp's end; a ramp that slipped is not."""
    from graspopt.sim.hand_mesh_ramp import WEIGHT_DOWN, HandRamp
    from graspopt.sim.slip import SlipResult

    rng = np.random.default_rng(seed)
    w, s_p = rng.uniform(1.0, 5.0), rng.uniform(1.0, 20.0)
    end = 2.5 * s_p * rng.uniform(1.0, 1.01)
    held = HandRamp(WEIGHT_DOWN, w, SlipResult(WEIGHT_DOWN, "fixed", s_p, float("inf"),
                                               "none", 1e-6, end), s_p)
    assert held.censored and held.simulated == float("inf")
    assert held.held_to == pytest.approx(1.0 + end / w)
    pred = 1.0 + s_p / w
    assert held.predicted == pytest.approx(pred)
    assert held.error == pytest.approx((1.0 + end / w) / pred - 1.0)
    assert np.isfinite(held.error) and held.error > 0.10
    assert "held to the ramp's end" in held.describe() and "at least" in held.describe()
    assert held.to_dict()["censored"] is True
    s_sim = 0.9 * s_p
    slip = HandRamp(WEIGHT_DOWN, w, SlipResult(WEIGHT_DOWN, "fixed", s_p, s_sim,
                                               "friction cone", 1e-6, s_sim), s_p)
    assert not slip.censored
    assert slip.error == pytest.approx((1.0 + s_sim / w) / pred - 1.0)
    assert "held to" not in slip.describe()


@pytest.mark.parametrize("sim", [21.0, 26.2, 100.0, 17.0, 200.0])
def test_a_range_limit_is_the_cause_only_within_the_limit_models_span(sim):
    """Joints at a limit, the model free of it 20.8, with the soft limit 32.6 (the
    prediction), locked 161.6 weights: the limit named as the cause exactly where the
    simulated multiple lies in [20.8, 161.6]."""
    rec = {**CLEAN, "limit_joints": ["f1_j2"], "free": 20.8, "predicted": 32.6,
           "locked": 161.6}
    (flag,) = ramp_flags(sim / 32.6 - 1.0, rec)
    assert ("range limit" in flag) == (20.8 <= sim <= 161.6)
    narrow = {**rec, "free": 32.0, "locked": 33.0}  # the limit moves nothing: no cause
    assert ramp_flags(26.2 / 32.6 - 1.0, narrow)[0].startswith("unexplained")


def test_creep_names_the_torques_imbalance_only_where_the_model_moves_too():
    """The creep flag adds the model's own motion under the weight alone (the commanded
    torques' imbalance, which each reset of the servo's reference re-applies) only where
    that motion is over the creep threshold itself."""
    creep = {**CLEAN, "settled_motion": 5.04e-3}
    (plain,) = ramp_flags(-0.5, {**creep, "model_start_motion": 0.1e-3})
    (own,) = ramp_flags(-0.5, {**creep, "model_start_motion": 5.02e-3})
    assert plain.startswith("creep") and "own motion" not in plain
    assert own.startswith("creep") and "5.02 mm" in own and "do not balance" in own
    assert ramp_flags(-0.5, {**CLEAN, "model_start_motion": 5.02e-3})[0].startswith(
        "unexplained")  # the model's motion alone, no creep in MuJoCo: not this flag


@pytest.mark.parametrize("sim", [1.80, 1.85, 2.0, 2.15, 2.7, float("inf")])
def test_mujoco_s_contacts_are_the_cause_only_where_the_model_on_them_agrees(sim):
    """The model on the route's contacts 2.423 weights, on MuJoCo's contacts as the ramp
    starts 2.027 (the Barrett-like hand's soup can): those contacts named as the cause
    exactly where the simulated multiple is within 10 % of 2.027; a censored ramp
    (``simulated`` inf) and a fingertip touching nothing (nan) never."""
    rec = {**CLEAN, "predicted": 2.423, "contacts_model": 2.027, "simulated": sim,
           "contact_offset": 1.84e-3, "normal_offset": np.radians(4.26)}
    err = sim / 2.423 - 1.0
    (flag,) = ramp_flags(err, rec)
    agrees = np.isfinite(sim) and abs(sim / 2.027 - 1.0) <= 0.10
    assert ("fingertip contacts" in flag) == agrees, flag
    if agrees:
        assert "1.8 mm" in flag and "4.3 deg" in flag and "2.027" in flag
    none = {**rec, "contacts_model": float("nan")}
    assert ramp_flags(err, none)[0].startswith("unexplained")


def test_the_model_reference_gives_the_models_torques_at_the_settled_pose(jaw):
    """``reference="model"``: the servo's reference the settled pose less the model's own
    deflection under the weight, so MuJoCo's slide forces at the settled pose are the
    model's under the weight. Reference, written here: the jaws press with the mean of
    the commanded slide forces (1.2 F and 0.8 F), F each; the settled reference gives
    the commanded forces back, unequal."""
    import mujoco

    from graspopt.sim.hand_mesh import simulate_hand_mesh
    from graspopt.sim.hand_mesh_ramp import WEIGHT_DOWN, _own_deflection, _Settled

    box, p, g, _ = _case(jaw, 3)
    F = 4.0
    u = -np.array([F * 1.2, F * 0.8])
    out = simulate_hand_mesh(jaw, p, box, g, u, mass=MASS, shake=False, pieces="hull")
    sc = out.objects["scene"]
    w0 = MASS * G * WEIGHT_DOWN
    for ref, want in (("model", -np.array([F, F])), ("settled", u)):
        shift = _own_deflection(sc, g, u, box.center_mass(), None, None)
        d = _Settled(sc, g, u, w0, ref, shift).data()
        mujoco.mj_forward(sc.model, d)
        got = np.asarray(d.actuator_force, dtype=float)
        assert got == pytest.approx(want, abs=0.02 * F), (ref, got)


def test_a_ramp_predicted_a_sliver_over_the_weight_still_runs_to_its_slip(jaw, monkeypatch):
    """A model that predicts 2 % of the true added load (a grasp said to hold barely more
    than its weight): the ramp is paced and ended by one weight at least
    (``RAMP_FLOOR``), so MuJoCo's slip at the jaws' friction is found, not a ramp
    censored at 2.5 times the sliver (it was, before the floor)."""
    import graspopt.sim.hand_mesh_ramp as hmr

    box, g, hf, rep = _lift_report(jaw)
    F = float(np.mean(np.abs(hf.torques[0])))  # N: the slides' commanded forces
    true = 2 * MU * F - MASS * G  # N added along the weight at slip (the module docstring)
    assert 0.5 * MASS * G < true < 2.0 * MASS * G  # within the floor's 2.5 weights
    real = hmr.servo_ramp_scale
    monkeypatch.setattr(hmr, "servo_ramp_scale",
                        lambda *a, **k: 0.02 * real(*a, **k))
    out = simulate_hand_mesh_report(rep, box, shake=False, pieces="hull", ramp=True)
    (r,) = out.ramp
    assert r.predicted == pytest.approx(1.0 + 0.02 * true / (MASS * G), rel=1e-3)
    assert not r.censored, out.summary()
    assert r.simulated == pytest.approx(1.0 + true / (MASS * G), rel=SIM_TOL)
