"""The mesh route's shake prediction where MuJoCo may disagree (#27): the resting pose's
loads, the settle-sensitive and crowded-fingertip flags, against references written here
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
from graspopt.pipeline.mesh_pushes import (
    SETTLE_SHIFT,
    SETTLE_TURN,
    displaced_held,
    push_prediction,
    rest_axes,
    tip_gaps,
)
from graspopt.pipeline.mesh_report import TIP_GAP, MeshGraspReport

G, MU, MASS, TIP = 9.81, 0.5, 0.2, 0.0127
PUSHES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1.0]])


def setup(seed: int, radius: float = 0.03, squeeze: float = 4.0):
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
    P, N, B, a, tau, R, t = setup(seed)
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


@pytest.mark.parametrize("seed", [6, 7])
def test_displaced_held_is_the_displaced_grasps_answer(seed):
    """Each of the 12 displacements (+-shift along x, y, z; +-angle about them through the
    centre of mass): the pushes held up to 1 x (the cones at the weight and at the weight
    plus the push, concave in between) and the weight alone, by the reference forces."""
    P, N, B, a, tau, R, t = setup(seed, squeeze=2.5)
    g, ax = objects(P, N, B, a)
    com = P.mean(axis=0)
    grav = np.array([0.0, 0.0, -G])
    got = displaced_held(g, ax, tau, MASS, com, grav, G, shift=3e-3, angle=0.05)
    moves = [(s * e, np.eye(3)) for e in np.eye(3) for s in (3e-3, -3e-3)] + \
        [(np.zeros(3), Rotation.from_rotvec(s * e).as_matrix()) for e in np.eye(3)
         for s in (0.05, -0.05)]
    assert got.shape == (12, 7)
    for k, (dt, Rm) in enumerate(moves):
        Pk, Nk, ck = (P - com) @ Rm.T + com + dt, N @ Rm.T, com + dt
        zero = inside(Pk, Nk, reference_forces(Pk, Nk, B, a, tau, np.zeros(3), ck))
        w = MASS * grav
        wt = zero and inside(Pk, Nk, reference_forces(Pk, Nk, B, a, tau, w, ck))
        ref = [wt and inside(Pk, Nk, reference_forces(Pk, Nk, B, a, tau,
                                                      w + MASS * G * e, ck)) for e in PUSHES]
        assert list(got[k]) == ref + [wt], k
    assert not got.all() and got.any()  # the family is on the edge: both answers occur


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
    P, N, B, a, tau, R, t = setup(8)
    rng = np.random.default_rng(int(abs(gap) * 1e5) + 7)
    rc = (2 * TIP + gap) / np.sqrt(3.0)
    ang = np.radians(90.0 + 120.0 * np.arange(3))
    centers = (rc * np.c_[np.cos(ang), np.sin(ang), np.zeros(3)]
               + rng.uniform(-2e-4, 2e-4, (3, 3))) @ R.T + t
    rep = report_of(P, N, B, a, tau, centers, P.mean(axis=0))
    d = min(np.linalg.norm(centers[i] - centers[j]) for i in range(3) for j in range(i))
    crowded = any(f.startswith("crowded fingertips") for f in rep.flags)
    assert crowded == (d - 2 * TIP < TIP_GAP)


@pytest.mark.parametrize("seed", [6, 8, 12])
def test_the_settle_flag_names_the_pushes_that_turn(seed):
    """report.settle_sensitive: the pushes whose held answer differs at some displacement
    (by the reference of the displaced grasp, the default 2 mm / 2 deg), split into held
    here and slips here; the flag is set exactly where one is named (seeds with both,
    neither, one)."""
    P, N, B, a, tau, R, t = setup(seed, squeeze=3.0)
    com, w = P.mean(axis=0), MASS * np.array([0.0, 0.0, -G])
    rep = report_of(P, N, B, a, tau, P - 0.03 * N, com)
    moves = [(s * e, np.eye(3)) for e in np.eye(3) for s in (SETTLE_SHIFT, -SETTLE_SHIFT)] + \
        [(np.zeros(3), Rotation.from_rotvec(s * e).as_matrix()) for e in np.eye(3)
         for s in (SETTLE_TURN, -SETTLE_TURN)]

    def held(Pk, Nk, ck):
        ok = inside(Pk, Nk, reference_forces(Pk, Nk, B, a, tau, np.zeros(3), ck)) and \
            inside(Pk, Nk, reference_forces(Pk, Nk, B, a, tau, w, ck))
        return [ok and inside(Pk, Nk, reference_forces(Pk, Nk, B, a, tau, w + MASS * G * e,
                                                       ck)) for e in PUSHES] + [ok]

    here = held(P, N, com)
    moved = np.array([held((P - com) @ Rm.T + com + dt, N @ Rm.T, com + dt)
                      for dt, Rm in moves])
    labels = ("+x", "-x", "+y", "-y", "+z", "-z", "weight")
    slip = tuple(lab for k, lab in enumerate(labels) if here[k] and not moved[:, k].all())
    hold = tuple(lab for k, lab in enumerate(labels) if not here[k] and moved[:, k].any())
    assert rep.settle_sensitive == (slip, hold)
    assert any(f.startswith("settle-sensitive") for f in rep.flags) == bool(slip or hold)


def test_a_stable_pose_planes_shake_is_predicted_in_its_resting_pose():
    """A plane with a resting pose: shake_pushes is rest_pushes (gravity and pushes along
    the pose's axes, rest_axes = pose^T), which the record's pushes hold; another plane:
    the pushes as placed."""
    P, N, B, a, tau, R, t = setup(11)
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


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("GRASPOPT_MESH_SIM") != "1",
                    reason="a minute of MuJoCo: GRASPOPT_MESH_SIM=1 runs it")
def test_the_toy_airplane_is_flagged_where_the_shake_contradicts_it():
    """ycb3d_shake.md's toy airplane (072-a): its fingertips touch each other in MuJoCo
    (contacts the three-contact model lacks, seen by the shake), the report flags crowded
    fingertips and a settle-sensitive prediction, and the weight the simulation holds
    (below the 2.16 x predicted) is no silent "holds"."""
    import graspopt as go
    from graspopt.pipeline.mesh_contacts import lift_task
    from graspopt.sim.shake import shake_test

    m = go.as_mesh("ycb:072-a_toy_airplane")
    task = lift_task(m)
    r = go.grasp_mesh(m, task=task, max_planes=4)
    assert r.success
    kinds = " ".join(r.flags)
    assert "crowded fingertips" in kinds and "settle-sensitive" in kinds
    s = shake_test(r, mass=task.mass, seconds=0.5)
    assert s.settled_extra > 0 and np.all(s.extra_contacts > 0)
