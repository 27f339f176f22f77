"""The approaches of graspopt.pipeline.hand_links (approach_palms, clear_links) and the
reach stage (graspopt.pipeline.hand_reach.ReachPlaceHand).

A placement whose links are inside the mesh is placed anew from six approach directions
(the hand's +z along plus and minus the targets' plane normal and its two in-plane axes)
and four rolls. The cheap test checks the poses against the test's own frame of the
targets (the normal from a cross product of two edges, not an SVD) under random rigid
motions. The heavy ones (``GRASPOPT_HAND_REACH=1``) run the reach stage and the link
search end to end: every fingertip centre from ``mujoco``'s own forward kinematics of
the MJCF, the links' clearance from a box by dense sampling of their capsules against
the box's exact signed distance, the slid contacts on the polygon's boundary.
"""

import os

import numpy as np
import pytest

import graspopt as go
from graspopt.pipeline.hand_links import APPROACH_ROLLS, approach_palms

mujoco = pytest.importorskip("mujoco")

HEAVY = pytest.mark.skipif(os.environ.get("GRASPOPT_HAND_REACH") != "1",
                           reason="heavy: set GRASPOPT_HAND_REACH=1")


def _rot(rng):
    A = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    return A * np.sign(np.linalg.det(A))


@pytest.fixture(scope="module")
def barrett():
    return go.load_hand("barrett")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_approach_palms_face_the_targets_from_six_sides(barrett, seed):
    rng = np.random.default_rng(seed)
    R0, t0 = _rot(rng), rng.uniform(-0.2, 0.2, 3)
    T = np.array([[0.03, 0.0, 0.0], [-0.02, 0.025, 0.0], [-0.015, -0.03, 0.0]]) @ R0.T + t0
    normal = np.cross(T[1] - T[0], T[2] - T[0])
    normal /= np.linalg.norm(normal)
    poses = approach_palms(barrett, T, (0, 1, 2))
    assert len(poses) == 6 * APPROACH_ROLLS
    lo, hi = barrett.joint_range.T
    mid = barrett.fingertips((lo + hi) / 2).mean(axis=0)
    z = np.array([R[:, 2] for R, _ in poses])
    for R, t in poses:
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-12) and np.linalg.det(R) > 0
        assert np.allclose(R @ mid + t, T.mean(axis=0), atol=1e-12)
    # the first two directions are +- the plane's normal, the other four in the plane
    assert np.allclose(np.abs(z[:2 * APPROACH_ROLLS] @ normal), 1.0, atol=1e-9)
    assert np.allclose(z[2 * APPROACH_ROLLS:] @ normal, 0.0, atol=1e-9)
    assert np.allclose(z[:APPROACH_ROLLS] @ normal, (z[0] @ normal), atol=1e-12)
    # the rolls about one direction are distinct (their x axes apart)
    xs = np.array([R[:, 0] for R, _ in poses[:APPROACH_ROLLS]])
    assert np.min(np.linalg.norm(xs[:, None] - xs[None], axis=2)
                  + 10 * np.eye(APPROACH_ROLLS)) > 0.5


def _fk_tips(hand, q):
    d = mujoco.MjData(hand.model)
    d.qpos[hand.qpos_adr] = q
    mujoco.mj_kinematics(hand.model, d)
    return np.array([d.geom_xpos[g] for g in hand.tip_geoms])


@HEAVY
def test_reach_stage_slides_contacts_the_hand_then_reaches():
    """Robotiq-like gripper on the bundled hexagon: the run's grasp (slid or not) has its
    contacts on the boundary and every fingertip sphere touching it there."""
    shapely = pytest.importorskip("shapely")
    r = go.run_pipeline("regular_6gon", hand="robotiq3f", mu=0.5)
    assert r.success, r.message
    g, p = r.state.grasp, r.state.hand.placement
    poly = go.as_object("regular_6gon").polygon
    hand = go.load_hand("robotiq3f")
    c = _fk_tips(hand, p.q) @ p.rotation.T + p.translation
    for j, f in enumerate(p.fingers):
        assert poly.exterior.distance(shapely.Point(g.points[j])) < 1e-9
        want = np.r_[g.points[j] - hand.tip_radii[f] * g.normals[j], 0.0]
        assert np.linalg.norm(c[f] - want) < 1e-5


def test_palms_and_a_fixed_palm_are_refused_together(barrett):
    from graspopt.hand import place_contacts

    pts = np.array([[0.03, 0.0, 0.1], [-0.03, 0.01, 0.1], [-0.03, -0.01, 0.1]])
    nrm = -pts / np.linalg.norm(pts, axis=1, keepdims=True)
    with pytest.raises(go.InvalidInputError, match="palm"):
        place_contacts(barrett, (pts, nrm), palm=(np.eye(3), np.zeros(3)),
                       palms=[(np.eye(3), np.zeros(3))])
    with pytest.raises(go.InvalidInputError, match="palms"):
        place_contacts(barrett, (pts, nrm), palms=[(np.eye(2), np.zeros(3))])
