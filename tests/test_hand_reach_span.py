"""Issue 29: why a hand cannot reach contacts whatever its palm (graspopt.pipeline.
hand_reach.tip_spans, span_fault), the Robotiq-like gripper on the YCB gelatin box.

The references are the MJCF's own numbers and the hand's forward kinematics: fingers B
and C of ``robotiq3f.xml`` close in planes ``x = -36.5`` and ``+36.5`` mm, so their
fingertip centres are never under 73 mm apart; contacts made from the fingertips at a
random configuration are reachable by construction, so no fault may be named for them;
both under random rigid motions of the contacts in their plane.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

import graspopt as go  # noqa: E402
from graspopt.contacts import Grasp  # noqa: E402
from graspopt.pipeline.hand_reach import span_fault, tip_spans  # noqa: E402


@pytest.fixture(scope="module")
def robotiq():
    hand = go.load_hand("robotiq3f")
    return hand, tip_spans(hand, samples=256)


def _planar(rng) -> tuple[np.ndarray, np.ndarray]:
    a = rng.uniform(-np.pi, np.pi)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]), rng.uniform(-0.2, 0.2, 2)


def test_the_sampled_spans_lie_inside_the_mjcf_geometry(robotiq):
    hand, sp = robotiq
    b, c = hand.tip_names.index("b_tip"), hand.tip_names.index("c_tip")
    assert sp[b, c, 0] >= 0.073 - 1e-9  # the closing planes 73 mm apart
    assert sp[b, c, 0] <= 0.073 + 5e-3  # and the samples come near it
    assert np.all(sp[..., 0] <= sp[..., 1])
    assert np.allclose(sp, np.swapaxes(sp, 0, 1))


def test_a_pair_too_close_for_fingers_b_and_c_is_named(robotiq):
    hand, sp = robotiq
    b, c = hand.tip_names.index("b_tip"), hand.tip_names.index("c_tip")
    a = 3 - b - c
    rng = np.random.default_rng(2)
    for _ in range(3):
        R, t = _planar(rng)
        # three contacts across a 30 mm slot: every fingertip-centre pair under 73 mm
        P = np.array([[0.0, -0.015], [0.02, 0.015], [-0.02, 0.015]]) @ R.T + t
        N = np.array([[0.0, 1.0], [0.0, -1.0], [0.0, -1.0]]) @ R.T
        why = span_fault(hand, Grasp(P, N, mu=0.5), (a, b, c), sp)
        assert f"fingers {b} and {c}" in why and "73" in why, why


def test_reachable_contacts_are_never_faulted(robotiq):
    hand, sp = robotiq
    rng = np.random.default_rng(4)
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    for _ in range(4):
        c = hand.fingertips(lo + rng.uniform(0.3, 0.7, len(lo)) * (hi - lo))  # (3, 3)
        e1 = (c[1] - c[0]) / np.linalg.norm(c[1] - c[0])
        e2 = c[2] - c[0] - ((c[2] - c[0]) @ e1) * e1
        e2 /= np.linalg.norm(e2)
        c2 = (c - c[0]) @ np.array([e1, e2]).T  # the centres in their own plane: same distances
        n = c2.mean(axis=0) - c2
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        R, t = _planar(rng)
        P = (c2 + hand.tip_radii[:, None] * n) @ R.T + t
        assert span_fault(hand, Grasp(P, n @ R.T, mu=0.5), (0, 1, 2), sp) == ""
