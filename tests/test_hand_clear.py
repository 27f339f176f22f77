"""clear_placement (graspopt.hand.place): a placement steered along its fingertips' null
space raises a given clearance while every fingertip stays on its target. The clearance
here is the palm's height above a plane through the contacts (a stand-in for a mesh the
palm is inside), under random rigid motions of the targets; the fingertips are checked
against the targets by the hand's own forward kinematics."""

import numpy as np
import pytest

import graspopt as go
from graspopt.hand import place_contacts
from graspopt.hand.place import PLACE_TOL, clear_placement


def _rot(rng):
    A = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    return A * np.sign(np.linalg.det(A))


@pytest.mark.parametrize("seed", [3, 4])
def test_the_palm_is_steered_clear_and_the_fingertips_stay(seed):
    hand = go.load_hand("barrett")
    rng = np.random.default_rng(seed)
    R, t = _rot(rng), rng.uniform(-0.2, 0.2, 3)
    q = np.array([1.0, 0.5, 0.8, 0.3, 1.2, 0.6])
    c = hand.fingertips(q)  # hand frame: a reachable set of fingertip centres
    nrm = c.mean(axis=0) - c
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    pts = (c + hand.tip_radii[:, None] * nrm) @ R.T + t
    nrm = nrm @ R.T
    p = next(x for x in place_contacts(hand, (pts, nrm), seeds=2) if x.reachable)
    up = R @ [0.0, 0.0, -1.0]  # away from the palm's side of the contacts
    h0 = float(p.translation @ up)
    want = h0 + 5e-3  # the palm 5 mm further back than where it was placed

    def clearance(x):
        return float(x.translation @ up) - want

    p2 = clear_placement(hand, p, (pts, nrm), clearance, margin=1e-3, rounds=10)
    assert p2.reachable, p2.reason
    assert clearance(p2) > clearance(p)
    tips = hand.fingertips(p2.q) @ p2.rotation.T + p2.translation
    assert np.max(np.linalg.norm(tips - (pts - hand.tip_radii[:, None] * nrm), axis=1)) \
        <= PLACE_TOL
