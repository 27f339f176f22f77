"""The slip detector finds where a grasp starts to slide, whatever the ramp: a stable
slide (the object moving in step with the load, slower than any fixed speed threshold at a
slow ramp) is caught by its motion per unit of load, not when it has covered 1 mm."""

import json
from pathlib import Path

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import InvalidInputError
from graspopt.forces import force_model
from graspopt.sim.experiments import planar_directions
from graspopt.sim.model import build_model
from graspopt.sim.predict import fixed_torque_scale, max_margin_squeeze, scale_lp
from graspopt.sim.slip import SLIP_DEFAULTS, slip_test

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def cups():
    """065-a_cups at mid-height (the physics benchmark's section): grasp, model, squeeze."""
    secs = json.loads((ROOT / "problems/ycb/sections.json").read_text())["sections"]
    s = min((s for s in secs if s["mesh"] == "065-a_cups"),
            key=lambda s: abs(s["height_fraction"] - 0.5))
    o = go.as_object({"exterior": s["exterior"], "holes": s["holes"]}, name="065-a_cups")
    r = go.run_pipeline(o)
    h, g, ik = r.context.hand, r.state.grasp, r.state.ik
    fm = force_model(g, h, ik, f_max=h.tip_force_limit)
    sm = build_model(h, o, ik, mu=float(g.mu[0]))
    return fm, fm.T @ max_margin_squeeze(fm), sm, ik, planar_directions(6, o.centroid)


def test_a_stable_slide_is_caught_where_it_starts(cups):
    """The cup's fixed-torque ramp along +x: one contact reaches its cone at the predicted
    load and then slides in step with the load (5.5 mm of object motion per predicted
    load, against 0.14 mm before), so 1 mm of motion comes 18 % late; the detector's
    motion per unit of load finds the start. Without it (``slip_slide`` huge: only the
    1 mm trigger) the test fails."""
    fm, tau, sm, ik, D = cups
    pred, _ = fixed_torque_scale(fm, tau, D[0])
    r = slip_test(sm, ik.theta, D[0], pred, tau)
    assert abs(r.error) < 0.03, r
    late = slip_test(sm, ik.theta, D[0], pred, tau, slip_slide=1e3)
    assert late.trigger == "object motion" and late.error > 0.1, late


def test_a_finger_letting_go_is_slip(cups):
    """The scheduled ramp along 60 degrees: at the predicted load one fingertip's force
    reaches zero (the optimum's bound) and it lets go; the scheduled torques beyond it swing
    that finger across the cup's hole onto the far wall, which held the object 15 % longer
    before the object had moved 1 mm. The let-go is a fast slide (the object moves 0.2 mm
    in 25 ms), found at the predicted load."""
    fm, tau, sm, ik, D = cups
    s_lp, x = scale_lp(fm, D[1])
    r = slip_test(sm, ik.theta, D[1], s_lp, tau, fm.T @ x, law="scheduled")
    assert abs(r.error) < 0.02, r


def test_unknown_options_are_refused(cups):
    fm, tau, sm, ik, D = cups
    assert "slip_speed" not in SLIP_DEFAULTS
    with pytest.raises(InvalidInputError, match="slip_speed"):
        slip_test(sm, ik.theta, D[0], 1.0, tau, slip_speed=5e-3)
    with pytest.raises(InvalidInputError, match="slip_slide"):
        slip_test(sm, ik.theta, D[0], 1.0, tau, slip_slide=-1.0)
    assert np.isfinite(slip_test(sm, ik.theta, D[0], 1.0, tau, stop=0.01).settled_motion)
