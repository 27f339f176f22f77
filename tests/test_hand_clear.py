"""clear_placement (graspopt.hand.place): a placement steered along its fingertips' null
space raises a given clearance while every fingertip stays on its target. The clearance
here is the palm's height above a plane through the contacts (a stand-in for a mesh the
palm is inside), under random rigid motions of the targets; the fingertips are checked
against the targets by the hand's own forward kinematics."""

import numpy as np
import pytest

from graspopt.hand.place import PLACE_TOL, clear_placement

from .hand_refs import barrett_targets


@pytest.mark.parametrize("seed", [3, 4])
def test_the_palm_is_steered_clear_and_the_fingertips_stay(seed):
    hand, (pts, nrm), R, p = barrett_targets(np.random.default_rng(seed))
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
