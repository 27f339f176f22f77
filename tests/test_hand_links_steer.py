"""Issue 29: the links' clearance per geom (graspopt.pipeline.hand_links.link_clearances)
and the max-min steering of clear_placement over several clearances at once.

The references are independent of the code they check: each link's clearance from a box
is MuJoCo's own signed distance (``mj_geomDistance``) between that geom of the hand's
MJCF and a box geom written into the same model, under random rigid motions of hand and
box together; the steering's clearances are heights of the palm above two planes through
the contacts, computed here from the placement's pose, and its fingertips are checked
against the targets by the hand's forward kinematics.
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
trimesh = pytest.importorskip("trimesh")

import graspopt as go  # noqa: E402
from graspopt.hand import Placement  # noqa: E402
from graspopt.hand.place import PLACE_TOL, clear_placement  # noqa: E402
from graspopt.pipeline.hand_links import link_clearance, link_clearances  # noqa: E402

from .hand_refs import barrett_targets, box_distances, random_rotation  # noqa: E402

BOX = np.array([0.03, 0.05, 0.02])  # full sizes (m)


def test_each_link_clearance_matches_mujoco_under_rigid_motions():
    hand = go.load_hand("robotiq3f")
    rng = np.random.default_rng(11)
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    q = lo + 0.3 * (hi - lo)
    base = hand.fingertips(q).mean(axis=0)
    seen = {"in": 0, "out": 0}
    for _ in range(4):
        centre, Rb = base + rng.uniform(-0.05, 0.05, 3), random_rotation(rng)
        ref = box_distances(hand, q, centre, Rb, BOX)
        R, t = random_rotation(rng), rng.uniform(-0.3, 0.3, 3)  # the rigid motion of both
        tm = trimesh.creation.box(BOX)
        tm.apply_transform(np.r_[np.c_[R @ Rb, R @ centre + t], [[0.0, 0.0, 0.0, 1.0]]])
        p = Placement(q, R, t, (), 0.0, (), float("nan"), True, "", {})
        mesh = go.as_mesh(tm)
        got, names = link_clearances(mesh, hand, p)
        assert sorted(names) == sorted(ref)  # the same geoms, each once
        for c, name in zip(got, names, strict=True):
            r = ref[name] if ref[name] < 1.0 else np.inf  # beyond the query's 1 m cutoff
            if r < -2e-3:  # well inside: found, about as deep (spheres 2 mm apart)
                assert c == pytest.approx(r, abs=2.5e-3), (name, r, c)
                seen["in"] += 1
            elif r > 2e-3:  # clear: a lower bound, never a false collision
                assert 0 < c <= r + 1e-6, (name, r, c)
                seen["out"] += 1
        least = link_clearance(mesh, hand, p)
        assert least == (float(np.min(got)), names[int(np.argmin(got))])
    assert seen["in"] and seen["out"], seen  # the family has both kinds


@pytest.mark.parametrize("seed", [5, 6])
def test_the_steering_raises_the_least_of_several_clearances(seed):
    """Two clearances that pull the palm two ways (its height above two planes through the
    contacts, tilted against each other): the least of them is raised, not traded, and
    the fingertips stay on their targets, under random rigid motions of the targets."""
    hand, (pts, nrm), R, p = barrett_targets(np.random.default_rng(seed))
    back = R @ [0.0, 0.0, -1.0]  # away from the palm's side of the contacts
    side = R @ [1.0, 0.0, 0.0]
    ups = [back + 0.8 * side, back - 0.8 * side]
    ups = [u / np.linalg.norm(u) for u in ups]
    want = [float(p.translation @ u) + 3e-3 for u in ups]  # both 3 mm short at the start

    def heights(x):
        return np.array([float(x.translation @ u) - w for u, w in zip(ups, want, strict=True)])

    p2 = clear_placement(hand, p, (pts, nrm), heights, margin=1e-3, rounds=6)
    assert p2.reachable, p2.reason
    h0, h2 = heights(p), heights(p2)
    assert np.min(h2) > np.min(h0) + 1e-3  # the least raised by more than a millimetre
    tips = hand.fingertips(p2.q) @ p2.rotation.T + p2.translation
    assert np.max(np.linalg.norm(tips - (pts - hand.tip_radii[:, None] * nrm), axis=1)) \
        <= PLACE_TOL
