"""Why graspopt's contact settings: under no load MuJoCo's defaults let a grasped
object creep out (soft friction constraints, pyramidal cones); ours hold it."""

import numpy as np

import graspopt as go
from graspopt.forces import force_model
from graspopt.sim.model import CONTACT, DEFAULT_CONTACT, build_model
from graspopt.sim.predict import max_margin_squeeze
from graspopt.sim.run import object_pose, settle

OBJ = str(__import__("pathlib").Path(__file__).resolve().parents[2] / "problems" / "objects") + "/"


def _drift(settings_, r):
    g, ik, h = r.objects["grasp_obj"], r.objects["ik_obj"], r.objects["hand"]
    fm = force_model(g, h, ik)
    sm = build_model(h, r.objects["object"], ik, mu=0.5, settings=settings_)
    d = sm.data(ik.theta)
    d.ctrl[:] = 0.5 * (fm.T @ max_margin_squeeze(fm))
    settle(sm, d, 0.2)
    p0 = object_pose(sm, d)
    settle(sm, d, 0.5)
    return float(np.hypot(*(object_pose(sm, d)[:2] - p0[:2])))


def _triangle():
    """triangle_345's pipeline grasp: force model, max-margin squeeze (N m), sim model, IK."""
    r = go.run_pipeline(OBJ + "triangle_345.json")
    g, ik, h = r.objects["grasp_obj"], r.objects["ik_obj"], r.objects["hand"]
    fm = force_model(g, h, ik)
    return fm, fm.T @ max_margin_squeeze(fm), build_model(h, r.objects["object"], ik,
                                                         mu=0.5), ik


def test_defaults_creep_ours_hold():
    r = go.run_pipeline(OBJ + "square.json")
    assert _drift(DEFAULT_CONTACT, r) > 1e-2  # more than 10 mm in half a second
    assert _drift(CONTACT, r) < 1e-4  # less than 0.1 mm


def test_slip_load_does_not_depend_on_the_ramp_rate():
    """With these settings a 4x slower ramp finds the same slip load (no creep)."""
    from graspopt.sim.predict import fixed_torque_scale
    from graspopt.sim.slip import slip_test

    fm, tau, sm, ik = _triangle()
    d = np.array([-1.0, 0.0, 0.0])
    pred, _ = fixed_torque_scale(fm, tau, d)
    fast = slip_test(sm, ik.theta, d, pred, tau, slow_rate=0.4).simulated
    slow = slip_test(sm, ik.theta, d, pred, tau, slow_rate=0.1).simulated
    assert abs(fast / slow - 1) < 0.01


def test_squeeze_ramped_in_leaves_the_object_where_it_was():
    """A squeeze switched on at once strikes the free object, which settles displaced
    (and the ramp then measures the grasp at that pose); ramped in over 0.1 s (the
    default ``close``) it moves several times less."""
    from graspopt.sim.slip import SLIP_DEFAULTS, slip_test

    assert SLIP_DEFAULTS["close"] == 0.1
    fm, tau, sm, ik = _triangle()
    d = np.array([-1.0, 0.0, 0.0])
    step = slip_test(sm, ik.theta, d, 1.0, tau, close=0.0, stop=0.01).settled_motion
    ramped = slip_test(sm, ik.theta, d, 1.0, tau, stop=0.01).settled_motion
    assert ramped < 0.5 * step, (ramped, step)
