"""The hand model: conventions, forward kinematics, Jacobians, torques."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.hand import INCH, MDH

H = MDH.thesis()
RNG = np.random.default_rng(7)


def test_thesis_values_in_si():
    assert H.axis_radius == pytest.approx(3 * 0.0254)
    assert H.crank_length == pytest.approx(3 * 0.0254)
    assert H.tube_height == pytest.approx(4.25 * 0.0254)
    assert H.tip_radius == pytest.approx(0.5 * INCH)
    assert H.torque_limit == 3.5 and H.pin_occlusion == 0.797
    assert H.tip_force_limit == pytest.approx(45.93, abs=0.01)  # 3.5 N m at 3 in
    lo, hi = H.joint_limits
    assert hi - lo == pytest.approx(2 * np.pi - 0.797)
    assert hi - lo == pytest.approx(5.486, abs=1e-3)  # the thesis's cube side


def test_all_fingertips_at_the_palm_centre():
    np.testing.assert_allclose(H.fingertip_centers([np.pi] * 3), 0.0, atol=1e-15)


def test_theta_zero_points_outward():
    c = H.fingertip_centers([0.0, 0.0, 0.0])
    np.testing.assert_allclose(np.linalg.norm(c, axis=1), H.axis_radius + H.crank_length)


def test_batch_shapes():
    th = RNG.uniform(0, 2 * np.pi, (4, 5, 3))
    al = RNG.uniform(-1, 1, (4, 5, 3))
    assert H.fingertip_centers(th).shape == (4, 5, 3, 2)
    assert H.contact_points(th, al).shape == (4, 5, 3, 2)
    assert H.jacobians(th, al).shape == (4, 5, 3, 2)
    assert H.joint_torques(th, al, np.ones((4, 5, 3, 2))).shape == (4, 5, 3)
    assert H.in_range(th).shape == (4, 5)


def test_jacobians_match_finite_differences():
    th = RNG.uniform(0, 2 * np.pi, (50, 3))
    al = RNG.uniform(-np.pi, np.pi, (50, 3))
    J = H.jacobians(th, al)
    eps = 1e-6
    for i in range(3):
        d = np.zeros(3)
        d[i] = eps
        fd = (H.contact_points(th + d, al) - H.contact_points(th - d, al)) / (2 * eps)
        np.testing.assert_allclose(J[:, i], fd[:, i], atol=1e-9)
        others = [j for j in range(3) if j != i]
        np.testing.assert_allclose(fd[:, others], 0.0, atol=1e-12)  # fingers are independent


def test_torque_is_the_moment_about_the_joint_axis():
    th = RNG.uniform(0, 2 * np.pi, (40, 3))
    al = RNG.uniform(-np.pi, np.pi, (40, 3))
    f = RNG.normal(size=(40, 3, 2)) * 10
    tau = H.joint_torques(th, al, f)
    r = H.contact_points(th, al) - H.axes
    moment = r[..., 0] * f[..., 1] - r[..., 1] * f[..., 0]
    np.testing.assert_allclose(tau, moment, atol=1e-12)
    # virtual work: tau . dtheta = f . dr
    dth = RNG.normal(size=(40, 3)) * 1e-7
    dr = H.contact_points(th + dth, al) - H.contact_points(th, al)
    np.testing.assert_allclose((tau * dth).sum(-1), (f * dr).sum((-1, -2)), rtol=1e-5,
                               atol=1e-12)


def test_normals_tangents_contact_geometry():
    th = RNG.uniform(0, 2 * np.pi, (10, 3))
    al = RNG.uniform(-np.pi, np.pi, (10, 3))
    n, t = H.contact_normals(th, al), H.contact_tangents(th, al)
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0)
    np.testing.assert_allclose((n * t).sum(-1), 0.0, atol=1e-15)
    np.testing.assert_allclose(H.contact_points(th, al) - H.fingertip_centers(th),
                               H.tip_radius * n, atol=1e-15)


def test_cube_mapping_and_range():
    q = np.array([0.0, 2.0, 2 * np.pi - 0.797])
    th = H.from_cube(q)
    np.testing.assert_allclose(H.to_cube(th), q)
    assert H.in_range(th)
    assert not H.in_range([0.1, np.pi, np.pi])  # behind the pin


def test_bad_input():
    with pytest.raises(go.InvalidInputError, match="shape"):
        H.fingertip_centers([0.0, 1.0])
    with pytest.raises(go.InvalidInputError, match="NaN"):
        H.fingertip_centers([0.0, np.nan, 1.0])
    with pytest.raises(go.InvalidInputError, match="positive"):
        MDH(crank_length=-1.0)
