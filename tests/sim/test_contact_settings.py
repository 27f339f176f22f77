"""Why graspopt's contact settings: under no load MuJoCo's defaults let a grasped
object creep out (soft friction constraints, pyramidal cones); ours hold it, and with
the noslip post-solve also under a load near the slip load, so the slip load does not
depend on how fast the load is ramped."""

import numpy as np

import graspopt as go
from graspopt.forces import force_model
from graspopt.sim.model import CONTACT, DEFAULT_CONTACT, build_model
from graspopt.sim.predict import max_margin_squeeze
from graspopt.sim.run import object_pose, settle

OBJ = str(__import__("pathlib").Path(__file__).resolve().parents[2] / "problems" / "objects") + "/"


def _drift(settings_, r):
    g, ik, h = r.state.grasp, r.state.ik, r.context.hand
    fm = force_model(g, h, ik)
    sm = build_model(h, r.context.obj, ik, mu=0.5, settings=settings_)
    d = sm.data(ik.theta)
    d.ctrl[:] = 0.5 * (fm.T @ max_margin_squeeze(fm))
    settle(sm, d, 0.2)
    p0 = object_pose(sm, d)
    settle(sm, d, 0.5)
    return float(np.hypot(*(object_pose(sm, d)[:2] - p0[:2])))


def _triangle(settings_=None):
    """triangle_345's pipeline grasp: force model, max-margin squeeze (N m), sim model, IK."""
    r = go.run_pipeline(OBJ + "triangle_345.json")
    g, ik, h = r.state.grasp, r.state.ik, r.context.hand
    fm = force_model(g, h, ik)
    return fm, fm.T @ max_margin_squeeze(fm), build_model(h, r.context.obj, ik,
                                                         mu=0.5, settings=settings_), ik


def _ramps(settings_=None, rates=(0.4, 0.1, 0.025)):
    """The triangle's fixed-torque slip load along -x at each ramp rate (predicted loads
    per second), over the prediction."""
    from graspopt.sim.predict import fixed_torque_scale
    from graspopt.sim.slip import slip_test

    fm, tau, sm, ik = _triangle(settings_)
    d = np.array([-1.0, 0.0, 0.0])
    pred, _ = fixed_torque_scale(fm, tau, d)
    return [slip_test(sm, ik.theta, d, pred, tau, slow_rate=r).simulated / pred for r in rates]


def _creep(settings_, share=0.9, hold=1.0):
    """Motion (m) of the triangle in ``hold`` s under a held load of ``share`` of its
    fixed-torque slip load (along -x, the max-margin squeeze), after 0.2 s to settle."""
    from graspopt.sim.predict import fixed_torque_scale
    from graspopt.sim.run import apply_wrench
    from graspopt.sim.slip import _close, _moved

    fm, tau, sm, ik = _triangle(settings_)
    d = np.array([-1.0, 0.0, 0.0])
    pred, _ = fixed_torque_scale(fm, tau, d)
    data = sm.data(ik.theta)
    _close(sm, data, tau, 0.3, 0.1)
    for k in range(300):  # the load ramped in over 0.3 s
        apply_wrench(sm, data, (k + 1) / 300 * share * pred * d)
        settle(sm, data, sm.model.opt.timestep)
    settle(sm, data, 0.2)
    p0 = object_pose(sm, data)
    settle(sm, data, hold)
    return _moved(object_pose(sm, data), p0, 0.5 * sm.obj.size)


def test_defaults_creep_ours_hold():
    r = go.run_pipeline(OBJ + "square.json")
    assert _drift(DEFAULT_CONTACT, r) > 1e-2  # more than 10 mm in half a second
    assert _drift(CONTACT, r) < 1e-4  # less than 0.1 mm


def test_slip_load_does_not_depend_on_the_ramp_rate():
    """With these settings 4x and 16x slower ramps find the same slip load (no creep)."""
    fast, slow, slowest = _ramps()
    assert abs(fast / slow - 1) < 0.01
    assert abs(fast / slowest - 1) < 0.01


def test_without_noslip_the_slow_ramp_slips_early():
    """The ramp-rate test can fail: without the noslip post-solve the held triangle creeps
    (0.27 mm/s at 90 % of the slip load) and the 16x slower ramp slips 40 % early
    (measured: 0.4 and 0.025 predicted loads per second, +1.8 % and -40 %)."""
    fast, slowest = _ramps({"noslip_iterations": 0}, rates=(0.4, 0.025))
    assert fast / slowest - 1 > 0.1, (fast, slowest)


def test_no_creep_under_load():
    """Held at 90 % of its slip load, the triangle moves less than 0.01 mm in a second
    (measured 0.002 mm); without the noslip post-solve more than 0.1 mm (0.27 mm): the
    friction constraints of the solver alone yield under load (``impratio = 100`` only
    removes the creep at no load, the square test above)."""
    assert CONTACT["noslip_iterations"] > 0
    assert _creep(CONTACT) < 1e-5
    assert _creep({"noslip_iterations": 0}) > 1e-4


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
