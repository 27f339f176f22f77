"""The mesh route's check that a hand's links and palm clear the mesh
(graspopt.pipeline.hand_links.link_clearance), and the two-finger chord along the load.

Issue 29: the barrett and allegro grasps of YCB meshes that the mesh route certified had
proximal links 5 to 25 mm inside the object at the placement (the 2-D run checks the
fingertips against the section only), so they fell out in MuJoCo. The reference here is
MuJoCo's own signed distance (``mj_geomDistance``) between each link geom of the hand's
MJCF and a box geom written into the same model, over a family of random rigid motions
and box positions (it shares no code with the sampling of ``link_clearance``).

The parallel jaw's capacity on every mesh section was ~1e-17: two point contacts hold no
moment about the line through them, and the lift's weight at a centre of mass off the
section plane has one about every chord but those along the weight's in-plane force.
The reference is the moment of the task's wrench about the chosen contacts' line,
computed here from the contacts, the centre of mass and the weight.
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
trimesh = pytest.importorskip("trimesh")

import graspopt as go  # noqa: E402
from graspopt.hand import Placement  # noqa: E402
from graspopt.pipeline.hand_links import link_clearance  # noqa: E402

from ..hand_refs import box_distances, random_rotation  # noqa: E402

BOX = np.array([0.03, 0.05, 0.02])  # full sizes (m)


@pytest.mark.parametrize("name", ["parallel_jaw", "barrett"])
def test_link_clearance_matches_mujoco_under_rigid_motions(name):
    hand = go.load_hand(name)
    rng = np.random.default_rng(3)
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    q = lo + 0.4 * (hi - lo)
    base = hand.fingertips(q).mean(axis=0)  # boxes about the fingers, some through links
    seen = {"in": 0, "out": 0}
    for _ in range(8):
        centre = base + rng.uniform(-0.06, 0.06, 3)
        Rb = random_rotation(rng)
        ref = min(box_distances(hand, q, centre, Rb, BOX).values())
        R, t = random_rotation(rng), rng.uniform(-0.3, 0.3, 3)  # the rigid motion of both
        tm = trimesh.creation.box(BOX)
        tm.apply_transform(np.r_[np.c_[R @ Rb, R @ centre + t], [[0.0, 0.0, 0.0, 1.0]]])
        p = Placement(q, R, t, (), 0.0, (), float("nan"), True, "", {})
        got, geom = link_clearance(go.as_mesh(tm), hand, p)
        if ref < -2e-3:  # well inside: found, about as deep (sampled 2 mm apart)
            assert got < 0 and geom, (ref, got)
            assert got == pytest.approx(ref, abs=2.5e-3)
            seen["in"] += 1
        elif ref > 2e-3:  # clear: a lower bound, never a false collision
            assert 0 < got <= ref + 1e-6, (ref, got)
            seen["out"] += 1
    assert seen["in"] and seen["out"], seen  # the family has both kinds


def test_jaw_chord_along_the_load_holds_an_off_plane_weight():
    """A section whose centre of mass is off the plane with the weight in it (the lift on a
    vertical section): the jaw's contacts lie on a line along the load, so the load has no
    moment about it and the jaw holds it (before: 1e-18 times, every chord across it).
    A family of weights tilted in the plane and out of it, centres of mass moved."""
    jaw = go.load_hand("parallel_jaw")
    obj = go.as_object("problems/objects/rectangle_2x1.json")
    c = np.asarray(obj.centroid, dtype=float)
    rng = np.random.default_rng(5)
    for _ in range(2):
        # the weight within 17 deg of the long sides' normal: that chord is in both cones
        a = rng.choice([-1.0, 1.0]) * np.pi / 2 + rng.uniform(-0.3, 0.3)
        g = np.array([np.cos(a), np.sin(a), rng.uniform(-0.02, 0.02)])
        com = np.r_[c + rng.uniform(-2e-3, 2e-3, 2), rng.uniform(-3e-3, 3e-3)]
        task = {"mass": 0.2, "com": list(com), "gravity": list(g)}
        r = go.run_pipeline(obj, hand=jaw, task=task)
        assert r.success, r.message
        P = np.c_[np.asarray(r.grasp["points"] if isinstance(r.grasp, dict)
                             else r.state.grasp.points), np.zeros(2)]
        u = (P[1] - P[0]) / np.linalg.norm(P[1] - P[0])
        F = 0.2 * 9.81 * g / np.linalg.norm(g)
        assert abs(np.cross(com - P[0], F) @ u) < 1e-9  # no moment about the contact line
        assert min(r.state.hand.forces.capacity) >= 2.0
