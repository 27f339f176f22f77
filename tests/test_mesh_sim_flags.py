"""The mesh route's shake prediction where MuJoCo may disagree (#27): the resting pose's
loads, the low-margin and crowded-fingertip flags, against references written here
(Cartesian forces, no grasp matrix or contact frames of the package).

Cheap: synthetic three-finger grasps, no mesh route and no MuJoCo; the one simulated
regression (the YCB toy airplane, about a minute) runs with ``GRASPOPT_MESH_SIM=1``.
"""

from __future__ import annotations

import os
import types

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspopt.contacts.contacts3d import Grasp3D
from graspopt.forces.mesh_axes import HandAxes
from graspopt.pipeline.mesh_contacts import Contacts3DResult
from graspopt.pipeline.mesh_pushes import LOW_MARGIN, push_prediction, rest_axes, tip_gaps
from graspopt.pipeline.mesh_report import TIP_GAP, MeshGraspReport

G, MU, MASS, TIP = 9.81, 0.5, 0.2, 0.0127
PUSHES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1.0]])


def scene(seed: int, radius: float = 0.03, squeeze: float = 4.0):
    """Three contacts on a circle (z = 0) with inward normals, joint axes along z through
    points offset out and sideways, the torques of an equal squeeze (written here:
    ``tau = (a x (p - b)) . f``): points, normals, axis points, direction, torques; the
    whole turned and moved by the seed's rigid motion."""
    rng = np.random.default_rng(seed)
    ang = np.radians(90.0 + 120.0 * np.arange(3)) + rng.uniform(-0.3, 0.3, 3)
    out = np.c_[np.cos(ang), np.sin(ang), np.zeros(3)]
    side = np.c_[-np.sin(ang), np.cos(ang), np.zeros(3)]
    P = radius * out + rng.uniform(-4e-3, 4e-3, (3, 3)) * [0, 0, 1]
    N = -out
    B = P + 0.05 * out + 0.04 * side
    a = np.array([0.0, 0.0, 1.0])
    tau = np.einsum("ki,ki->k", np.cross(a, P - B), squeeze * N)
    R = Rotation.random(random_state=seed).as_matrix()
    t = rng.uniform(-0.2, 0.2, 3)
    return P @ R.T + t, N @ R.T, B @ R.T + t, R @ a, tau, R, t


def reference_forces(P, N, B, a, tau, force, com):
    """Cartesian contact forces (k, 3) for a force ``force`` at ``com`` with the torques
    fixed: equilibrium (forces and moments about the origin) and the joint torques."""
    A = np.zeros((9, 9))
    for i in range(3):
        A[0:3, 3 * i:3 * i + 3] = np.eye(3)
        px = np.array([[0, -P[i, 2], P[i, 1]], [P[i, 2], 0, -P[i, 0]],
                       [-P[i, 1], P[i, 0], 0]])
        A[3:6, 3 * i:3 * i + 3] = px
        A[6 + i, 3 * i:3 * i + 3] = np.cross(a, P[i] - B[i])
    rhs = np.r_[-force, -np.cross(com, force), tau]
    return np.linalg.solve(A, rhs).reshape(3, 3)


def inside(P, N, f) -> bool:
    fn = np.einsum("ki,ki->k", f, N)
    ft = np.linalg.norm(f - fn[:, None] * N, axis=1)
    return bool(np.all(fn > 0) and np.all(ft <= MU * fn))


def objects(P, N, B, a, tau_max=3.5):
    return Grasp3D(P, N, MU), HandAxes(B, a, (0, 1, 2), tau_max, 0.05)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tip_gaps_are_the_sphere_clearances(seed):
    rng = np.random.default_rng(seed)
    C = rng.uniform(-0.03, 0.03, (4, 3))
    r = rng.uniform(0.005, 0.015)
    got = tip_gaps(C, r)
    ref = [np.sqrt(((C[i] - C[j]) ** 2).sum()) - 2 * r for i in range(4) for j in range(i + 1, 4)]
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-15)


@pytest.mark.parametrize("seed", [3, 4])
def test_the_resting_poses_pushes_are_the_cone_edges_along_its_axes(seed):
    """push_prediction(turn=R): gravity along R's -z, the pushes along R's columns; each
    multiple is where the reference forces leave a cone (inside just below, not above)."""
    P, N, B, a, tau, R, t = scene(seed)
    g, ax = objects(P, N, B, a)
    com = P.mean(axis=0) + 0.003
    turn = Rotation.random(random_state=seed + 10).as_matrix()
    down = turn @ [0.0, 0.0, -G]
    pw = push_prediction(g, ax, tau, MASS, com, down, G, turn=turn)
    assert pw.rest and pw.to_dict()["frame"] == "rest"
    assert not push_prediction(g, ax, tau, MASS, com).rest
    checked = 0
    for k, e in enumerate(PUSHES):
        s = pw.multiples[k]
        if not (np.isfinite(s) and s > 0.01):
            continue
        for scale, want in ((0.999, True), (1.001, False)):
            f = MASS * down + scale * s * MASS * G * (turn @ e)
            assert inside(P, N, reference_forces(P, N, B, a, tau, f, com)) == want
        checked += 1
    assert checked >= 3


def report_of(P, N, B, a, tau, centers, com, plane=None) -> MeshGraspReport:
    """A live mesh report of the synthetic grasp (the fields the flags read; the mesh
    only its centre of mass ``com``)."""
    g, ax = objects(P, N, B, a)
    c3 = Contacts3DResult(True, "", g, centers, axes=ax)
    pw = push_prediction(g, ax, tau, MASS, com)
    mesh = types.SimpleNamespace(watertight=True, center_mass=lambda hull=False: com)
    return MeshGraspReport("synthetic", True, "", plane, 0, None, c3, None,
                           types.SimpleNamespace(torques=tau), (), mesh=mesh,
                           hand=types.SimpleNamespace(tip_radius=TIP), pushes=pw)


@pytest.mark.parametrize("gap", [-5e-4, 1.5e-3, 2.5e-3])
def test_crowded_fingertips_are_flagged_under_the_gap(gap):
    """Fingertip centres a little off an equilateral triangle whose sides are two radii
    and ``gap`` apart: flagged exactly where the closest two are under two radii and
    TIP_GAP apart."""
    P, N, B, a, tau, R, t = scene(8)
    rng = np.random.default_rng(int(abs(gap) * 1e5) + 7)
    rc = (2 * TIP + gap) / np.sqrt(3.0)
    ang = np.radians(90.0 + 120.0 * np.arange(3))
    centers = (rc * np.c_[np.cos(ang), np.sin(ang), np.zeros(3)]
               + rng.uniform(-2e-4, 2e-4, (3, 3))) @ R.T + t
    rep = report_of(P, N, B, a, tau, centers, P.mean(axis=0))
    d = min(np.linalg.norm(centers[i] - centers[j]) for i in range(3) for j in range(i))
    crowded = any(f.startswith("crowded fingertips") for f in rep.flags)
    assert crowded == (d - 2 * TIP < TIP_GAP)


@pytest.mark.parametrize("seed", [6, 7, 12])
def test_the_low_margin_flag_names_the_pushes_held_to_just_under_one(seed):
    """A push held to a multiple in [LOW_MARGIN, 1) is marginal and named in the flag, with
    whether every slipping push is; the multiples themselves at the reference's cone edge
    (just below held, just above not); no flag where none is in the band."""
    P, N, B, a, tau, R, t = scene(seed, squeeze=3.0)
    com, w = P.mean(axis=0), MASS * np.array([0.0, 0.0, -G])
    rep = report_of(P, N, B, a, tau, P - 0.03 * N, com)
    pw = rep.pushes
    labels = ("+x", "-x", "+y", "-y", "+z", "-z")
    for k, e in enumerate(PUSHES):
        s = pw.multiples[k]
        if 0.01 < s < 1e3:
            for scale, want in ((0.999, True), (1.001, False)):
                f = w + scale * s * MASS * G * e
                assert inside(P, N, reference_forces(P, N, B, a, tau, f, com)) == want
    band = [lab for lab, x in zip(labels, pw.multiples, strict=True) if LOW_MARGIN <= x < 1]
    flag = [f for f in rep.flags if f.startswith("low margin")]
    assert bool(flag) == bool(band)
    if flag:
        named = flag[0].split("push(es) ")[1].split(" held to")[0]
        assert [c.split()[0] for c in named.split(", ")] == band
        every = all(LOW_MARGIN <= x for x in pw.multiples if x < 1)
        assert ("; every push predicted to slip is marginal" in flag[0]) == every
    np.testing.assert_array_equal(pw.marginal, [lab in band for lab in labels])


def test_a_stable_pose_planes_shake_is_predicted_in_its_resting_pose():
    """A plane with a resting pose: shake_pushes is rest_pushes (gravity and pushes along
    the pose's axes, rest_axes = pose^T), which the record's pushes hold; another plane:
    the pushes as placed."""
    P, N, B, a, tau, R, t = scene(11)
    pose = Rotation.random(random_state=12).as_matrix()
    plane = types.SimpleNamespace(info={"pose": pose})
    np.testing.assert_allclose(rest_axes(plane), pose.T)
    assert rest_axes(types.SimpleNamespace(info={})) is None
    com = P.mean(axis=0)
    rep = report_of(P, N, B, a, tau, P - 0.03 * N, com, plane=plane)
    g, ax = objects(P, N, B, a)
    ref = push_prediction(g, ax, tau, MASS, com, pose.T @ [0, 0, -G], G, turn=pose.T)
    assert rep.shake_pushes is rep.rest_pushes and rep.shake_pushes.rest
    np.testing.assert_allclose(rep.shake_pushes.multiples, ref.multiples)
    assert rep.shake_predicted == ref.passes
    flat = report_of(P, N, B, a, tau, P - 0.03 * N, com)
    assert flat.rest_pushes is None and flat.shake_pushes is flat.pushes


@pytest.mark.parametrize("seed", [13, 14])
def test_the_shake_turns_gravity_and_the_pushes_to_the_resting_pose(seed):
    """shake_loads (what shake_test applies): for a stable-pose plane the weight along the
    pose's down turned into the mesh frame (pose^T (0, 0, -m g)) and the pushes along the
    pose's axes (pose^T e); as placed for another plane or rest=False; rest=True refused
    without a pose."""
    from graspopt.errors import InvalidInputError
    from graspopt.sim.shake import shake_loads

    pose = Rotation.random(random_state=seed).as_matrix()
    plane = types.SimpleNamespace(info={"pose": pose})
    w, D, rest = shake_loads(plane, MASS)
    assert rest
    np.testing.assert_allclose(w, pose.T @ [0.0, 0.0, -MASS * G], atol=1e-15)
    np.testing.assert_allclose(pose @ D.T, PUSHES.T, atol=1e-12)  # the table's axes
    w0, D0, rest0 = shake_loads(plane, MASS, rest=False)
    assert not rest0
    np.testing.assert_array_equal(D0, PUSHES)
    np.testing.assert_allclose(w0, [0.0, 0.0, -MASS * G])
    assert np.all(shake_loads(plane, MASS, gravity=False)[0] == 0)
    flat = types.SimpleNamespace(info={})
    assert not shake_loads(flat, MASS)[2]
    with pytest.raises(InvalidInputError, match="rest"):
        shake_loads(flat, MASS, rest=True)


SIM = pytest.mark.skipif(os.environ.get("GRASPOPT_MESH_SIM") != "1",
                         reason="MuJoCo, a minute or more: GRASPOPT_MESH_SIM=1 runs it")


@pytest.mark.slow
@SIM
def test_a_resting_pose_turned_about_z_pushes_along_the_turned_axes():
    """A box's grasp given a resting pose a quarter turn about z (its down still the
    mesh's -z): the shake in the pose pushes along the mesh's +y where it says +x, so its
    "+x" is the placed shake's "+y" (the same simulation), and its prediction is the
    report's rest_pushes."""
    import dataclasses

    import trimesh

    import graspopt as go
    from graspopt.forces import Task
    from graspopt.sim.shake import shake_test

    m = go.as_mesh(trimesh.creation.box((0.07, 0.06, 0.15)), name="box")
    task = Task(mass=0.2, com=(0, 0, 0), gravity=(0, 0, -1), accel=(0, 0, 1))
    r = go.grasp_mesh(m, task=task, directions=[[0, 0, 1]], max_planes=1)
    pose = Rotation.from_rotvec([0.0, 0.0, -np.pi / 2]).as_matrix()  # mesh +y -> table +x
    plane = dataclasses.replace(r.plane, info={**r.plane.info, "pose": pose})
    rp = dataclasses.replace(r, plane=plane)
    s_rest = shake_test(rp, seconds=0.3, check_every=20)
    s_flat = shake_test(r, seconds=0.3, check_every=20)
    assert s_rest.rest and not s_flat.rest
    np.testing.assert_allclose(s_rest.directions[0], [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(s_rest.translation[0], s_flat.translation[2], rtol=1e-6,
                               atol=1e-9)
    np.testing.assert_array_equal(s_rest.predicted, rp.shake_pushes.held)


@pytest.mark.slow
@SIM
def test_the_toy_airplanes_fingertips_no_longer_touch():
    """ycb3d_shake.md's toy airplane (072-a): its fingertips used to end 0.1 mm apart and
    touch each other in MuJoCo (contacts the three-contact model lacks); the route now
    refuses seatings under TIP_CLEARANCE, so its grasp's tip spheres are at least that far
    apart, not flagged crowded, and the settled shake sees no extra contact."""
    import graspopt as go
    from graspopt.pipeline.mesh_contacts import lift_task
    from graspopt.pipeline.mesh_stages import TIP_CLEARANCE
    from graspopt.sim.shake import shake_test

    m = go.as_mesh("ycb:072-a_toy_airplane")
    task = lift_task(m)
    r = go.grasp_mesh(m, task=task, max_planes=16, n_evaluate=48)
    assert r.success
    C = r.contacts.centers
    gaps = [np.linalg.norm(C[i] - C[j]) - 2 * r.hand.tip_radius
            for i in range(3) for j in range(i)]
    assert min(gaps) >= TIP_CLEARANCE
    assert not any("crowded fingertips" in f for f in r.flags)
    s = shake_test(r, mass=task.mass, seconds=0.5)
    assert s.settled_extra == 0


@pytest.mark.slow
@SIM
def test_the_hammers_torque_limited_weight_ramp_holds_its_prediction():
    """Issue #27 (benchmarks/results/ycb3d_ramp_limits.md): the hammer's squeeze sits at the
    3.5 N m motor limit and its object creeps under it, so the weight ramp's motion checks
    (slip at 1 mm) fell 40 % short; read at the friction cone (CONE_RAMP) the ramp holds
    the rigid fixed-torque prediction within 10 %."""
    import graspopt as go
    from graspopt.pipeline.mesh_contacts import lift_task
    from graspopt.pipeline.mesh_pushes import fixed_torque_scale_6d
    from graspopt.sim.mesh3d import apply_wrench_6d, build_mesh_model, pose_6d
    from graspopt.sim.slip import CONE_RAMP, slip_test

    m = go.as_mesh("ycb:048_hammer")
    task = lift_task(m)
    r = go.grasp_mesh(m, task=task, max_planes=16, n_evaluate=48)
    assert r.success
    c3, fr = r.contacts, r.plane.frame
    tau = np.asarray(r.forces.torques, dtype=float)
    assert np.max(np.abs(tau)) >= r.hand.torque_limit * (1 - 1e-6)  # at the motor limit
    turn = rest_axes(r.plane)
    down = np.array([0.0, 0.0, -1.0]) if turn is None else turn @ [0.0, 0.0, -1.0]
    dvec = np.r_[down, np.cross(m.center_mass(hull=not m.watertight), down)]
    s_p = fixed_torque_scale_6d(c3.grasp, c3.axes, tau, dvec)
    w = np.r_[fr.vectors_to_plane(dvec[:3]),
              fr.vectors_to_plane(dvec[3:] + np.cross(-fr.origin, dvec[:3]))]
    sm = build_mesh_model(r, mass=task.mass)
    res = slip_test(sm, c3.ik.theta, w, s_p, tau, law="fixed", pose=pose_6d,
                    load=apply_wrench_6d, **CONE_RAMP)
    assert abs(res.error) < 0.10 and res.trigger == "friction cone", res
