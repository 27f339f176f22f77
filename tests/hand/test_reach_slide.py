"""place_sliding (graspopt.hand.place) and the reach stage's boundary slide
(graspopt.pipeline.hand_reach): a hand that misses fixed contacts reaches slid ones.

The Robotiq-like gripper's fingers B and C close in parallel planes 73 mm apart and A in
the plane between them, so its fingertip centres cannot sit at three contacts 120 degrees
apart on a 30 mm disc (the centres' chord is 69.3 mm, less than 73 mm). Sliding each
contact along the circle (arc length, at most ``bound``) they can. The reference is the
test's own: the fingertip spheres' centres from the MJCF through ``mujoco``
(``mj_kinematics``, the tip geoms' ``geom_xpos``) placed by the palm pose, the slid
contacts from the circle's own arc-length parametrisation, every sphere's distance from
the circle sampled densely (touching, not cutting), over random rigid motions."""

import numpy as np
import pytest

import graspopt as go
from graspopt.hand import place_contacts
from graspopt.hand.place import PLACE_TOL, place_sliding

mujoco = pytest.importorskip("mujoco")

RADIUS = 0.03  # m: the disc
ANGLES = np.radians([90.0, 210.0, 330.0])  # the three contacts, 120 degrees apart


def _rot(rng):
    A = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    return A * np.sign(np.linalg.det(A))


def _circle(s, R, t):
    """Points on the disc's rim at arc lengths s from ANGLES, inward normals; moved."""
    a = ANGLES + np.asarray(s) / RADIUS
    P = np.c_[RADIUS * np.cos(a), RADIUS * np.sin(a), np.zeros(3)]
    N = -P / RADIUS
    return P @ R.T + t, N @ R.T


@pytest.fixture(scope="module")
def robotiq():
    return go.load_hand("robotiq3f")


def _tip_centres(hand, q):
    """The fingertip spheres' centres (hand frame) straight from MuJoCo."""
    d = mujoco.MjData(hand.model)
    d.qpos[hand.qpos_adr] = q
    mujoco.mj_kinematics(hand.model, d)
    names = [mujoco.mj_id2name(hand.model, mujoco.mjtObj.mjOBJ_GEOM, g)
             for g in range(hand.model.ngeom)]
    return np.array([d.geom_xpos[names.index(f"{f}_tip")] for f in ("b", "c", "a")])


@pytest.mark.parametrize("seed", [0, 1])
def test_slid_contacts_are_reached_on_the_rim(robotiq, seed):
    rng = np.random.default_rng(seed)
    R, t = _rot(rng), rng.uniform(-0.1, 0.1, 3)
    fingers = (0, 1, 2)
    fixed = place_contacts(robotiq, _circle(np.zeros(3), R, t), fingers=fingers, seeds=2)
    assert not any(p.reachable for p in fixed)  # the fixed contacts are out of reach
    bound = 0.025
    p, s, P, N = place_sliding(robotiq, lambda x: _circle(x, R, t), fixed[0], bound)
    assert p.reachable, p.reason
    assert np.all(np.abs(s) <= bound + 1e-12)
    P_ref, N_ref = _circle(s, R, t)  # the test's own slid contacts
    assert np.allclose(P, P_ref, atol=1e-9) and np.allclose(N, N_ref, atol=1e-9)
    r = robotiq.tip_radii
    c = _tip_centres(robotiq, p.q) @ p.rotation.T + p.translation
    assert np.max(np.linalg.norm(c - (P_ref - r[:, None] * N_ref), axis=1)) <= 10 * PLACE_TOL
    # every sphere touches the rim (dense samples of the circle) and cuts nothing
    a = np.linspace(0, 2 * np.pi, 20001)
    rim = np.c_[RADIUS * np.cos(a), RADIUS * np.sin(a), np.zeros(len(a))] @ R.T + t
    d = np.linalg.norm(c[:, None] - rim[None], axis=2).min(axis=1)
    assert np.all(d >= r - 1e-6) and np.all(d <= r + 1e-5)
    lo, hi = robotiq.joint_range.T
    assert np.all(p.q >= lo - 1e-12) and np.all(p.q <= hi + 1e-12)


def test_nothing_to_slide_keeps_a_reachable_placement(robotiq):
    """Targets already reached need no slide: the offsets stay at zero."""
    q = np.array([0.6, 0.7, 0.1] * 3)
    c = robotiq.fingertips(q)
    n = c.mean(axis=0) - c
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    pts = c + robotiq.tip_radii[:, None] * n
    start = place_contacts(robotiq, (pts, n), seeds=1)[0]
    assert start.reachable
    p, s, _, _ = place_sliding(robotiq, lambda x: (pts + 0.0 * x[:, None], n), start, 0.01)
    assert p.reachable and np.allclose(s, 0.0)
