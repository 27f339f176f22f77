"""Robust capacity, the conditioning measure and fingertip touches (no MuJoCo needed, but
kept beside the physics tests that motivate them)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspopt as go
from graspopt.forces import force_model
from graspopt.hand.ik import IKSolution
from graspopt.hand.touch import fingertip_touches
from graspopt.withstand.conditioning import conditioning, default_normal_force_limit
from graspopt.withstand.robust import capacities, perturbed_grasps, robust_capacity

OBJ = str(__import__("pathlib").Path(__file__).resolve().parents[2] / "problems" / "objects") + "/"


@pytest.fixture(scope="module")
def tri():
    r = go.run_pipeline(OBJ + "triangle_345.json")
    return r.context.hand, r.context.obj, r.state.grasp, r.state.ik


D = np.array([[1, 0, 0], [0, 1, 0], [-1, -1, 0.01], [0, 0, 0.5], [0.3, -0.2, -0.02]], float)


def test_capacities_equal_max_wrench_scale(tri):
    h, o, g, ik = tri
    for fmax in (None, 20.0):
        kw = {} if fmax is None else {"f_max": fmax}
        np.testing.assert_allclose(capacities(g, D, h, ik, **kw),
                                   go.max_wrench_scale(g, D, hand=h, ik=ik, **kw), rtol=1e-5)


def test_robust_is_below_nominal_and_mu_monotone(tri):
    h, o, g, ik = tri
    rc = robust_capacity(o, g, h, ik, D)
    assert np.all(rc.worst <= rc.nominal + 1e-9) and 0 < rc.retained <= 1
    lo = rc.perturbed[rc.labels.index("mu x0.80")]
    hi = rc.perturbed[rc.labels.index("mu x1.20")]
    assert np.all(lo <= rc.nominal * (1 + 1e-6)) and np.all(hi >= rc.nominal * (1 - 1e-6))
    assert len(rc.labels) == 6 + 2 + 6
    with pytest.raises(go.InvalidInputError, match="directions"):
        robust_capacity(o, g, h, ik, [[1, 0]])
    with pytest.raises(go.InvalidInputError, match="mu_rel"):
        perturbed_grasps(o, g, mu_rel=2.0)


def test_default_normal_force_limit():
    h = go.MDH.thesis()
    assert default_normal_force_limit(h) == pytest.approx(3.5 / (3 * 0.0254))


@settings(max_examples=15, deadline=None)
@given(phi=st.floats(-np.pi, np.pi), x=st.floats(-0.1, 0.1), y=st.floats(-0.1, 0.1))
def test_conditioning_ignores_the_object_frame(tri, phi, x, y):
    h, o, g, ik = tri
    R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    g2 = go.Grasp(g.points @ R.T + [x, y], g.normals @ R.T, mu=g.mu)
    pose = np.r_[R @ ik.palm_pose[:2] + [x, y], ik.palm_pose[2] + phi]
    ik2 = IKSolution(ik.theta, ik.alpha, ik.labeling, pose, ik.mirrored, True, False, False,
                     0.0, 0.0, ik.torque_per_newton)
    assert conditioning(g2, h, ik2).rcond == pytest.approx(conditioning(g, h, ik).rcond,
                                                            rel=1e-9)


def test_ill_conditioned_grasp_has_a_torque_free_internal_force():
    """L_shape: one finger pushes through its own joint axis; the singular direction is
    (nearly) an internal force needing no torque, checked on graspopt's force maps."""
    # in the L's own coordinates (frame="given"): its first passing candidate there is the
    # flagged one (in the canonical frame, the mirror choice, it is not)
    r = go.run_pipeline(OBJ + "L_shape.json", clean_search=0, frame="given")
    h, g, ik = r.context.hand, r.state.grasp, r.state.ik
    with pytest.warns(go.GraspOptWarning, match="mechanism"):
        c = conditioning(g, h, ik, warn=True)
    assert not c.well_conditioned and c.through_axis
    fm = force_model(g, h, ik)
    x = c.singular_direction
    assert np.linalg.norm(fm.T @ x) / h.crank_length < 0.05
    assert np.linalg.norm(fm.G[:2] @ x) < 0.05
    sq_r = go.run_pipeline(OBJ + "square.json")
    sq = conditioning(sq_r.state.grasp, sq_r.context.hand, sq_r.state.ik)
    assert sq.well_conditioned


def test_touches_of_a_disc_in_a_corner():
    """A fingertip pushed into the reflex corner of an L touches both legs; on a flat side
    once. Hand-built configuration: the tip centre placed by hand."""
    h = go.MDH.thesis()
    rt = h.tip_radius
    L = go.as_object([[0, 0], [0.1, 0], [0.1, 0.04], [0.04, 0.04], [0.04, 0.1], [0, 0.1]])
    corner = np.array([0.04 + rt, 0.04 + rt])  # touches x = 0.04 and y = 0.04
    z = np.zeros(3)
    # palm pose chosen so that finger 0's centre lands on `corner`
    c0 = h.fingertip_centers(z)[0]
    ik = IKSolution(z, z, (0, 1, 2), np.r_[corner - c0, 0.0], False, True, False, False, 0, 0,
                    z)
    g = go.Grasp(np.array([[0.04 + rt, 0.04], [0.1, 0.02], [0.02, 0.1]]),
                 np.array([[0, -1.0], [-1, 0], [0, -1]]), mu=0.5)
    t0 = [t for t in fingertip_touches(h, L, g, ik) if t.finger == 0]
    assert len(t0) == 2
    pts = sorted(tuple(np.round(t.point, 9)) for t in t0)
    np.testing.assert_allclose(pts, [[0.04, 0.04 + rt], [0.04 + rt, 0.04]], atol=1e-12)
    for t in t0:  # inward normals: from the fingertip centre towards the object
        np.testing.assert_allclose(t.normal, (t.point - corner) / rt, atol=1e-9)
    assert sum(t.intended for t in t0) == 1


def test_touching_model():
    """Every touch modelled: the intended contacts' torque map equals graspopt's (moments
    about the axes against the Jacobians), no second touch gives max_wrench_scale, and
    extra contacts never lower the capacity (their forces may be zero)."""
    from graspopt.withstand.touching import max_wrench_scale_touching, touch_model

    # the noisy stars' fingertips rest on spike tips: no touch-once place exists, so the
    # pipeline keeps (and flags) their second touches (cross and fig3_2a_arcs: moved clear)
    for name, extra in (("triangle_345", 0), ("noisy_star_100", 1), ("noisy_star_10000", 2)):
        r = go.run_pipeline(OBJ + f"{name}.json", clean_search=0)
        h, o, g, ik = r.context.hand, r.context.obj, r.state.grasp, r.state.ik
        tm = touch_model(o, g, h, ik)
        assert tm.n_contacts == 3 + extra
        fm = force_model(g, h, ik)
        for i in range(3):
            j = ik.labeling[i]
            np.testing.assert_allclose(tm.T[:, 2 * i:2 * i + 2], fm.T[:, 2 * j:2 * j + 2],
                                       atol=1e-12)
        one = go.max_wrench_scale(g, D, hand=h, ik=ik, f_max=h.tip_force_limit)
        every = max_wrench_scale_touching(o, g, h, ik, D)
        if extra == 0:
            np.testing.assert_allclose(every, one, rtol=1e-6)
        assert np.all(every >= one * (1 - 1e-6))
        if extra:
            assert np.any(every > one * 1.05)
