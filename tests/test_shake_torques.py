"""The shake's commanded torques (graspopt.sim.hand_servo.shake_torques) on a family of the
Barrett-like hand's closing grasps (random rigid motions, object masses 0.5-6 kg, centres
of mass off the contacts' centroid), against the selection rule written here: the
squeezes in increasing order, those whose commanded torques pass a joint's limit skipped;
feasible exactly when one of them leaves the servo model holding the weight; the first
holding all seven loads within the margin, else the most loads held, then the least
friction use (over all of them: the reference stops nowhere).
The chosen forces are checked on their own: the weight balanced by them (summed here),
each inside its cone, the torques within the limits. No MuJoCo run."""

import numpy as np
import pytest

import graspopt as go
from graspopt.contacts.contacts3d import Grasp3D
from graspopt.forces.joint_map import contact_torque_map
from graspopt.forces.mesh import build_mesh_problem, read_forces
from graspopt.sim.hand_servo import SHAKE_MARGIN, SQUEEZES, servo_pushes, shake_torques

from .hand_refs import barrett_closing_grasp, random_rotation

G = 9.81


@pytest.fixture(scope="module")
def barrett():
    return go.load_hand("barrett")


def _case(hand, seed):
    rng = np.random.default_rng(seed)
    R, t = random_rotation(rng), rng.uniform(-0.2, 0.2, 3)
    p, pts, nrm = barrett_closing_grasp(hand, R, t)
    mass = rng.uniform(0.5, 6.0)
    com = pts.mean(axis=0) + rng.normal(0.0, 0.005, 3)
    return p, Grasp3D(pts, nrm, 0.5), mass, com


def _rule(hand, p, g, mass, com, weight):
    """(feasible, the chosen squeeze's multiple of the weight) by the rule of the docstring,
    over every squeeze (none skipped but those whose torques pass a limit)."""
    T = contact_torque_map(hand, g.points, np.repeat(np.eye(3)[None], 3, axis=0), p)
    lim = np.asarray(hand.torque_limits, dtype=float)
    w0 = np.r_[0.0, 0.0, -weight, np.cross(com, [0.0, 0.0, -weight])]
    rows = []  # (squeeze, loads held, all seven held within the margin, friction use)
    for s in SQUEEZES:
        fp = build_mesh_problem(g, w0, objective="margin", f_max=s * weight)
        res = fp.prepare(None).solve()
        if not res.optimal:
            continue
        u = T @ np.asarray(read_forces(fp, res.x)[0]).ravel()
        if np.any(np.abs(u) > lim * (1 + 1e-9)):
            continue
        sv = servo_pushes(hand, p, g, u, mass, com, G, weight)
        if sv.held[0]:
            fu = float(sv.friction_use.max())
            rows.append((s, int(sv.held.sum()), bool(sv.held.all() and fu <= SHAKE_MARGIN), fu))
    if not rows:
        return False, None
    first = [r for r in rows if r[2]]
    if first:
        return True, first[0][0]
    return True, min(rows, key=lambda r: (-r[1], r[3]))[0]


@pytest.mark.parametrize("seed", range(12))
def test_the_chosen_squeeze_is_the_rules_and_holds_the_weight(barrett, seed):
    p, g, mass, com = _case(barrett, seed)
    weight = mass * G
    st = shake_torques(barrett, p, g, mass, com, G, weight)
    ok, s = _rule(barrett, p, g, mass, com, weight)
    assert st.feasible == ok, st.reason
    if not ok:
        return
    assert st.squeeze == pytest.approx(s * weight, rel=1e-12)
    F = st.model.forces[0]  # (3, 3) N on the object under the weight alone
    assert np.allclose(F.sum(axis=0), [0.0, 0.0, weight], atol=1e-6 * weight)
    moment = np.cross(g.points, F).sum(axis=0) + np.cross(com, [0.0, 0.0, -weight])
    assert np.allclose(moment, 0.0, atol=1e-6 * weight)
    fn = np.einsum("kc,kc->k", F, g.normals)
    ft = np.linalg.norm(F - fn[:, None] * g.normals, axis=1)
    assert np.all(fn > 0) and np.all(ft <= 0.5 * fn * (1 + 1e-9))
    assert np.all(np.abs(st.torques) <= np.asarray(barrett.torque_limits) * (1 + 1e-9))


def test_a_push_beyond_the_limits_does_not_refuse_the_squeeze(barrett):
    """Heavy objects whose pushes drive a servo past a joint's limit at every small squeeze,
    while the commanded torques stay within the limits: the search goes on to the
    squeezes that hold the weight (it stopped at the first such push before)."""
    found = 0
    for seed in range(20):
        p, g, mass, com = _case(barrett, seed)
        st = shake_torques(barrett, p, g, mass, com, G, mass * G)
        if st.feasible and np.max(st.model.torque_use[1:]) > 1.0:
            found += 1
    assert found >= 3
