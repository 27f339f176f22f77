"""The mesh route's grasps in MuJoCo: convex pieces, contacts where predicted, 6-D slip
loads against max_wrench_scale_6d."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

import graspopt as go
from graspopt.errors import InvalidInputError
from graspopt.forces import Task
from graspopt.forces.stability3d import (
    max_margin_torques_6d,
    max_wrench_scale_6d,
    wrench_scale_optimum_6d,
)
from graspopt.sim.mesh3d import geometry_check_3d, mesh_pieces, slip_tests_6d, task_directions_6d
from tests.mesh.shapes import prism

R_CYL, H_CYL = 0.035, 0.15


@pytest.fixture(scope="module")
def cylinder():
    c = trimesh.creation.cylinder(R_CYL, H_CYL, sections=64)
    m = go.as_mesh((c.vertices, c.faces), name="cylinder")
    task = Task(mass=0.2, com=(0, 0, 0), gravity=(0, 0, -1), accel=(0, 0, 1))
    r = go.grasp_mesh(m, task=task, directions=[[0, 0, 1]], max_planes=1)
    assert r.success, r.summary()
    return r


@pytest.fixture(scope="module")
def frustum():
    prof = np.array([[0, 0], [0.05, 0], [0.026, 0.06], [0, 0.06]])  # 21.8 deg side
    m = go.as_mesh(trimesh.creation.revolve(prof, sections=48), watertight="require")
    task = Task(mass=0.1, com=(0, 0, 0.02), gravity=(0, 0, -1))
    r = go.grasp_mesh(m, task=task, directions=[[0, 0, 1]], max_planes=4)
    assert r.success, r.summary()
    return r


@settings(max_examples=8, deadline=None)
@given(st.floats(0.02, 0.06), st.floats(0.005, 0.05), st.floats(-0.03, 0.03))
def test_convex_pieces_of_an_l_prism_have_its_volume(a, half, z0):
    """An L-shaped prism: the pieces do not overlap and fill the band (area x thickness),
    and every piece is convex (its vertices are its hull's)."""
    xy = np.array([[0, 0], [a, 0], [a, 0.01], [0.01, 0.01], [0.01, a], [0, a]])
    area = a * 0.01 + 0.01 * (a - 0.01)
    top = 0.2
    V, F = prism(xy, 2 * top, z0 - top)
    P = mesh_pieces(V, F, half, core=min(half, 0.0127))
    vol = sum(ConvexHull(p).volume for p in P)
    assert vol == pytest.approx(area * 2 * half, rel=1e-6)
    assert len(P) >= 2  # not the hull of the L


def test_convex_pieces_of_a_cylinder_are_its_band():
    c = trimesh.creation.cylinder(R_CYL, H_CYL, sections=64)
    V, F = np.asarray(c.vertices), np.asarray(c.faces)
    P = mesh_pieces(V, F, 0.05)
    polygon_area = 0.5 * 64 * R_CYL**2 * np.sin(2 * np.pi / 64)  # the 64-gon, closed form
    assert sum(ConvexHull(p).volume for p in P) == pytest.approx(polygon_area * 0.1,
                                                                 rel=1e-9)
    # one piece spans the fingertip's reach about the plane
    assert any(p[:, 2].min() <= -0.0127 + 1e-9 and p[:, 2].max() >= 0.0127 - 1e-9
               for p in P)


def test_scale_optimum_and_squeeze_6d(cylinder):
    c3 = cylinder.contacts
    D = task_directions_6d(cylinder)
    s_all = max_wrench_scale_6d(c3.grasp, D, c3.axes)
    for dvec, s_ref in zip(D, s_all, strict=True):
        s, tau = wrench_scale_optimum_6d(c3.grasp, dvec, c3.axes)
        assert s == pytest.approx(s_ref, rel=1e-6)
        assert np.all(np.abs(tau) <= c3.axes.tau_max * (1 + 1e-6))
    tau_sq = max_margin_torques_6d(c3.grasp, c3.axes)
    assert np.all(np.sign(tau_sq) == np.sign(tau_sq[0]))  # all fingers close
    assert np.all(np.abs(tau_sq) > 0.1) and np.all(np.abs(tau_sq) < c3.axes.tau_max)


def test_contacts_where_the_mesh_route_predicts(cylinder, frustum):
    for r, tilt in ((cylinder, 0.0), (frustum, np.arctan(0.4))):
        g = geometry_check_3d(r)
        assert g.ok
        assert np.all(g.contact_error < 1e-5), g.contact_error
        assert np.all(g.normal_error < 2e-3), g.normal_error
        assert np.allclose(np.abs(r.contacts.tilt), tilt, atol=0.02)


def test_slip_loads_within_10_percent(cylinder):
    """The weight direction (along the cylinder's axis: friction alone) and a lateral
    push, scheduled torques: the simulated slip load within 10 % of the 6-D prediction."""
    D = task_directions_6d(cylinder)[[0, 2]]
    rows = slip_tests_6d(cylinder, D)
    for x in rows:
        s = x["scheduled"]
        assert np.isfinite(s.predicted) and s.predicted > 0
        assert abs(s.error) < 0.10, (x["direction"], s)


def test_the_cone_ramp_reads_the_models_friction_use_and_slips_at_its_load(cylinder):
    """Issue #27: MuJoCo's fingertip forces at the cone (``tip_cone_use``) against the
    rigid fixed-torque model's friction use, settled and with the weight's load held at
    half the prediction; the ``CONE_RAMP`` weight ramp slips within 10 % of the
    prediction, at a contact's cone. Placed after the cylinder's slip test: the same
    model's pieces (build_mesh_model's cache)."""
    from graspopt.pipeline.mesh_pushes import fixed_torque_forces_6d, fixed_torque_scale_6d
    from graspopt.sim.mesh3d import apply_wrench_6d, build_mesh_model, pose_6d
    from graspopt.sim.run import settle
    from graspopt.sim.slip import CONE_RAMP, slip_test, tip_cone_use

    r = cylinder
    c3, fr = r.contacts, r.plane.frame
    tau = np.asarray(r.forces.torques, dtype=float)
    com = r.mesh.center_mass()
    dvec = np.r_[0.0, 0.0, -1.0, np.cross(com, [0.0, 0.0, -1.0])]
    s_p = fixed_torque_scale_6d(c3.grasp, c3.axes, tau, dvec)
    assert np.isfinite(s_p) and s_p > 0
    w = np.r_[fr.vectors_to_plane(dvec[:3]),
              fr.vectors_to_plane(dvec[3:] + np.cross(-fr.origin, dvec[:3]))]
    sm = build_mesh_model(r, mass=0.2)
    d = sm.data(c3.ik.theta)
    for k in range(100):  # the squeeze ramped in over 0.1 s (1 ms steps)
        d.ctrl[:] = tau * (k + 1) / 100
        settle(sm, d, sm.model.opt.timestep)
    for a in (0.0, 0.5):
        apply_wrench_6d(sm, d, a * s_p * w)
        settle(sm, d, 0.3)
        x = fixed_torque_forces_6d(c3.grasp, c3.axes, tau, a * s_p * dvec)
        ref = np.max(np.hypot(x[:, 1], x[:, 2]) / (0.5 * x[:, 0]))  # independent: mu 0.5
        assert abs(tip_cone_use(sm, d) - ref) < 0.03, (a, tip_cone_use(sm, d), ref)
    res = slip_test(sm, c3.ik.theta, w, s_p, tau, law="fixed", pose=pose_6d,
                    load=apply_wrench_6d, slow_rate=1.0, stop=1.3, **CONE_RAMP)
    assert abs(res.error) < 0.10, res
    with pytest.raises(InvalidInputError, match="cone_use"):
        slip_test(sm, c3.ik.theta, w, s_p, tau, cone_use=1.5)


def test_slip_on_tilted_contacts_within_10_percent(frustum):
    rows = slip_tests_6d(frustum, task_directions_6d(frustum)[[0]])
    s = rows[0]["scheduled"]
    assert abs(s.error) < 0.10, s


def test_bad_input(cylinder):
    with pytest.raises(InvalidInputError, match="directions"):
        slip_tests_6d(cylinder, np.ones((2, 3)))
    fail = go.grasp_mesh(go.as_mesh(trimesh.creation.box((0.5, 0.5, 0.5))), max_planes=1)
    with pytest.raises(InvalidInputError, match="report"):
        geometry_check_3d(fail)


def test_tangent_plate_touches_the_sphere_at_the_contact():
    """contact_patches(surface="tangent"): a plate whose outer face is the tangent plane
    at the given contact (normal centre -> point), the sphere touching it only there, and
    the convex pieces cut back behind that plane."""
    from graspopt.sim.mesh3d import contact_patches

    V, F = prism(np.array([[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.03, 0.03]]),
                 0.06, -0.03)
    piece = V.copy()  # the box is one convex piece
    r = 0.0127
    n = np.array([np.cos(0.3), 0.0, np.sin(0.3)])  # into the object, tilted 17 deg
    p = np.array([0.03, 0.0, 0.0])
    c = p - r * n
    out = contact_patches(V, F, [piece], c[None], p[None], r, surface="tangent")
    plate = out[-1]
    h = (plate - p) @ n  # 0 on the outer face, up to depth inside
    assert np.allclose(np.sort(h)[:4], 0.0, atol=1e-12) and np.all(h >= -1e-12)
    assert np.linalg.norm(plate - c, axis=1).min() > r  # corners outside the sphere
    # the box piece no longer reaches the tangent plane (cut 1 mm behind it)
    assert np.max((out[0] - p) @ -n) <= -1e-3 + 1e-9
    with pytest.raises(InvalidInputError, match="surface"):
        contact_patches(V, F, [piece], c[None], p[None], r, surface="bogus")


def test_prism_and_mesh_models_put_the_palm_on_the_same_side(cylinder):
    """A cylinder is a prism: the mesh route's model and the prism model of its section at
    the same IK have the hand in the same place (palm, cranks, tubes, tips), the palm on
    the side pipeline3d's clearance check assumes (-n unless mirrored)."""
    import mujoco

    from graspopt.sim.mesh3d import build_mesh_model
    from graspopt.sim.model import build_model

    r = cylinder
    ik = r.contacts.ik
    sm3 = build_mesh_model(r, patches="none")
    sm2 = build_model(r.hand, r.plane.section.obj, ik)
    names = ["palm_plate"] + [f"{k}{i}" for k in ("crank", "tube", "tip") for i in range(3)]
    pos = []
    for sm in (sm3, sm2):
        d = sm.data(ik.theta)
        mujoco.mj_forward(sm.model, d)
        pos.append(np.array([d.geom_xpos[sm.model.geom(n).id] for n in names]))
    np.testing.assert_allclose(pos[0], pos[1], atol=1e-9)
    side = 1.0 if ik.mirrored else -1.0
    assert side * pos[0][0, 2] > r.hand.tube_height  # the palm plate beyond the cranks

