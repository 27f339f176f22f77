"""True 3-D contacts and 6-D capacities against closed forms (cone, sphere), the prismatic
special case against the locally prismatic analysis, and rigid-motion invariance."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspopt as go
from graspopt.contacts.contacts3d import Grasp3D, fingertip_contacts, seat_fingertips
from graspopt.forces import Task, check_task, distribute_forces_3d
from graspopt.forces.stability3d import (
    check_task_6d,
    distribute_forces_6d,
    hand_axes,
    max_wrench_scale_6d,
    withstands_6d,
)
from graspopt.geometry.slicing import plane_frame
from graspopt.withstand.set6d import wrench_set_6d

from .shapes import cone, rotation, sphere

RT = 0.0127  # fingertip radius (m)
ANG = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
RHAT = np.c_[np.cos(ANG), np.sin(ANG), np.zeros(3)]
EZ = np.array([0.0, 0.0, 1.0])


@pytest.fixture(scope="module")
def cone_mesh():
    return go.as_mesh(cone())


@pytest.fixture(scope="module")
def sphere_mesh():
    return go.as_mesh(sphere())


@pytest.mark.parametrize("s", [0.02, 0.05])
def test_cone_tilted_normals_and_seating(cone_mesh, s):
    rho0, H = 0.04, 0.1
    psi = np.arctan(rho0 / H)  # outward normal's angle above the horizontal
    rho = rho0 * (1 - s / H)
    # the 2-D section puts the centres r_t from the circle: they penetrate the cone
    C0 = (rho + RT) * RHAT + s * EZ
    _, _, gap0 = fingertip_contacts(cone_mesh, C0, RT)
    assert np.all(gap0 < -1e-4)
    C, t = seat_fingertips(cone_mesh, C0, -RHAT, RT)
    # closed form: the centre r_t from the generator line, R_c = rho + r_t / cos(psi)
    assert np.allclose(t, RT / np.cos(psi) - RT, atol=2e-5)
    P, N, gap = fingertip_contacts(cone_mesh, C, RT)
    assert np.allclose(gap, 0.0, atol=1e-7)
    expect = -(np.cos(psi) * RHAT + np.sin(psi) * EZ)
    assert np.allclose(N[:, 2], expect[:, 2], atol=1e-4)  # the tilt: exact
    assert np.allclose(N, expect, atol=7e-3)  # azimuth: within half a facet (pi / 512)


def test_sphere_tilted_normals(sphere_mesh):
    R, s = 0.04, -0.015
    Rc = np.sqrt((R + RT) ** 2 - s**2)  # closed form: the centre R + r_t from the sphere's
    rho = np.sqrt(R**2 - s**2)
    C, t = seat_fingertips(sphere_mesh, (rho + RT) * RHAT + s * EZ, -RHAT, RT)
    assert np.allclose(t, Rc - rho - RT, atol=5e-5)
    P, N, gap = fingertip_contacts(sphere_mesh, C, RT)
    assert np.allclose(gap, 0.0, atol=1e-7)
    # the normal points at the centre, tilted up by asin(-s / (R + r_t)) = 16.5 deg; the
    # icosphere's facets span about 2 deg, which bounds the agreement
    assert np.allclose(N, -(Rc * RHAT + s * EZ) / (R + RT), atol=0.02)
    assert np.allclose(np.degrees(np.arcsin(N[:, 2])), np.degrees(np.arcsin(-s / (R + RT))),
                       atol=1.2)


@pytest.mark.parametrize("psi, mu", [(0.38, 0.5), (0.2, 0.3), (0.6, 0.8)])
def test_tilted_capacity_closed_form(psi, mu):
    fmax, rho = 10.0, 0.04
    # normals tilted up (a wedge, e.g. a sphere below its equator or a cone apex down)
    g = Grasp3D(rho * RHAT, -np.cos(psi) * RHAT + np.sin(psi) * EZ, mu=mu)
    down = [0, 0, -1, 0, 0, 0]
    up = [0, 0, 1, 0, 0, 0]
    s = max_wrench_scale_6d(g, [down, up], f_max=fmax)
    assert np.isclose(s[0], 3 * fmax * (np.sin(psi) + mu * np.cos(psi)), rtol=1e-6)
    assert np.isclose(s[1], 3 * fmax * max(0.0, mu * np.cos(psi) - np.sin(psi)), rtol=1e-6,
                      atol=1e-6)
    # withstands agrees with the scale on either side of it
    w = np.array(down, float)
    assert withstands_6d(g, [0.99 * s[0] * w, 1.01 * s[0] * w], f_max=fmax).tolist() == \
        [True, False]


def test_cone_capacity_from_the_mesh(cone_mesh):
    """Seated contacts on the cone mesh reproduce the closed form (apex up: the weight
    pulls towards the wide end, friction must beat the wedge)."""
    psi, s, mu, fmax = np.arctan(0.4), 0.04, 0.6, 8.0
    C0 = (0.04 * (1 - s / 0.1) + RT) * RHAT + s * EZ
    C, _ = seat_fingertips(cone_mesh, C0, -RHAT, RT)
    P, N, _ = fingertip_contacts(cone_mesh, C, RT)
    g = Grasp3D(P, N, mu=mu)
    got = max_wrench_scale_6d(g, [[0, 0, -1, 0, 0, 0]], f_max=fmax)[0]
    assert np.isclose(got, 3 * fmax * (mu * np.cos(psi) - np.sin(psi)), rtol=3e-3)


def test_sphere_capacity_from_the_mesh(sphere_mesh):
    """Below the equator the normals tilt up: the weight is held by the wedge and friction,
    3 f_max (sin psi + mu cos psi) with sin psi = -s / (R + r_t)."""
    R, s, mu, fmax = 0.04, -0.015, 0.5, 6.0
    rho = np.sqrt(R**2 - s**2)
    C, _ = seat_fingertips(sphere_mesh, (rho + RT) * RHAT + s * EZ, -RHAT, RT)
    P, N, _ = fingertip_contacts(sphere_mesh, C, RT)
    psi = np.arcsin(-s / (R + RT))
    got = max_wrench_scale_6d(Grasp3D(P, N, mu=mu), [[0, 0, -1, 0, 0, 0]], f_max=fmax)[0]
    # the icosphere's facets tilt the normals by up to about 1 deg
    assert np.isclose(got, 3 * fmax * (np.sin(psi) + mu * np.cos(psi)), rtol=0.03)


def test_soft_finger_torsion_closed_form():
    """Two antipodal contacts: a moment about their line needs torsion, 2 mu rho f_max."""
    P = np.array([[0.03, 0, 0], [-0.03, 0, 0]])
    N = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
    d = [[0, 0, 0, 1.0, 0, 0]]
    soft = Grasp3D(P, N, mu=0.5, model="soft_finger", torsion_radius=0.004)
    assert np.isclose(max_wrench_scale_6d(soft, d, f_max=5.0)[0], 2 * 0.5 * 0.004 * 5.0,
                      rtol=1e-6)
    assert max_wrench_scale_6d(Grasp3D(P, N, mu=0.5), d, f_max=5.0)[0] < 1e-7


def _circle_grasp():
    t = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    return go.select_grasp(0.035 * np.c_[np.cos(t), np.sin(t)] + [0.004, -0.002], mu=0.5)


def test_prismatic_special_case_agrees_with_the_locally_prismatic_analysis():
    hand = go.MDH.thesis()
    g = _circle_grasp()
    g3 = Grasp3D(np.c_[g.points, np.zeros(3)], np.c_[g.normals, np.zeros(3)], mu=g.mu)
    fr = plane_frame(EZ, x_axis=[1, 0, 0])
    task = Task(mass=0.3, com=(0.01, 0, 0.02), gravity=(0.2, 0, -1), accel=(0, 0, 1))
    w = np.array([0.3, 0.2, -2.0, 0.01, -0.02, 0.005])
    sols = go.solve_ik(hand, g, labelings="all")
    assert any(s.mirrored for s in sols) and any(not s.mirrored for s in sols)
    for ik in sols[:: max(1, len(sols) // 6)]:
        a = distribute_forces_3d(g, w, hand=hand, ik=ik)
        b = distribute_forces_6d(g3, w, hand_axes(hand, ik, fr))
        assert a.feasible and b.feasible
        assert np.isclose(a.objective, b.objective, rtol=1e-6)
        assert np.allclose(a.torques, b.torques, atol=1e-6)
        assert np.allclose(a.forces, b.forces, atol=1e-5)
        c2 = check_task(g, task, hand=hand, ik=ik)
        c3 = check_task_6d(g3, task, hand_axes(hand, ik, fr))
        assert np.allclose(c2.margins, c3.margins, rtol=1e-6, atol=1e-7)


def test_joint_torques_and_structure_loads_balance():
    """tau a + bending = (r - b) x f for every finger (the moment at the joint)."""
    hand = go.MDH.thesis()
    g = _circle_grasp()
    ik = go.solve_ik(hand, g)[0]
    fr = plane_frame([0.3, -0.2, 0.9])
    g3 = Grasp3D(fr.to_mesh(g.points), fr.vectors_to_mesh(np.c_[g.normals, np.zeros(3)]))
    ax = hand_axes(hand, ik, fr)
    d = distribute_forces_6d(g3, [0, 0, 0.0, 0, 0, 0.03], ax, f_min=0.5)
    for i, j in enumerate(ik.labeling):
        m = np.cross(g3.points[j] - ax.points[i], d.forces[j])
        assert np.allclose(d.torques[i] * ax.direction + d.bending[i], m, atol=1e-12)
        assert np.isclose(d.axial[i], ax.direction @ d.forces[j])


def _moved_wrench(W, R, t):
    f, m = W[..., :3] @ R.T, W[..., 3:] @ R.T
    return np.concatenate([f, m + np.cross(t, f)], axis=-1)


@settings(max_examples=8, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=3, max_size=3),
       st.lists(st.floats(-0.2, 0.2), min_size=3, max_size=3))
def test_capacity_is_invariant_under_rigid_motions(a, t):
    R, t = rotation(np.array(a)), np.array(t)
    g = Grasp3D(0.04 * RHAT + [0, 0, 0.01], -np.cos(0.3) * RHAT + np.sin(0.3) * EZ, mu=0.4)
    D = np.array([[0, 0, -1, 0, 0, 0], [1, 0, 0, 0, 0, 0.02], [0.2, 0.1, 0.3, 0.01, 0, 0]])
    s0 = max_wrench_scale_6d(g, D, f_max=6.0)
    s1 = max_wrench_scale_6d(g.transformed(R, t), _moved_wrench(D, R, t), f_max=6.0)
    assert np.allclose(s0, s1, rtol=1e-5, atol=1e-7)


def test_6d_set_bounds_are_certified():
    psi, mu, fmax = 0.3, 0.5, 10.0
    g = Grasp3D(0.04 * RHAT, -np.cos(psi) * RHAT + np.sin(psi) * EZ, mu=mu)
    S = wrench_set_6d(g, f_max=fmax, n_directions=60, refine=2)
    assert 0 < S.inner_volume <= S.outer_volume
    r_in, r_out = S.radius_bounds
    assert 0 < r_in <= r_out
    # support along -f_z: the closed form capacity
    j = int(np.argmax(S.directions @ np.r_[0, 0, -1.0, 0, 0, 0]))
    assert np.isclose(S.support[j], 3 * fmax * (np.sin(psi) + mu * np.cos(psi)), rtol=1e-6)
    # the worst direction's exact scale (scaled units) lies inside the radius bracket
    u = S.worst_direction
    s = max_wrench_scale_6d(g, [u], f_max=fmax)[0]
    assert s * np.linalg.norm(S.scale(u)) >= r_in - 1e-9
    # certified answers agree with the SOCP on random wrenches
    W = np.random.default_rng(2).normal(size=(60, 6)) * np.r_[6, 6, 6, 0.15, 0.15, 0.15]
    c = S.bounds_contain(W)
    truth = withstands_6d(g, W, f_max=fmax)
    assert np.all(truth[c == 1]) and not np.any(truth[c == -1])
    assert (S.contains(W) == truth).all()
    with pytest.raises(go.InvalidInputError, match="f_max"):
        wrench_set_6d(g)
