"""The forces layer's any-hand capacity (``hand_capacity``, ``frames_capacity``) that the
hand pipeline computes through, planar and locally prismatic.

References share no code with what they check: the planar scale is
:func:`graspopt.max_wrench_scale` (the withstand layer's own LP) and the hand's torques
come from the test's finite-difference Jacobian (``tests/hand/test_any_hand_forces.py``'s
setup: random joints, random rigid motions); in 6-D the forces at ``s*`` are checked in
the test's own grasp map, Coulomb cones and joint torques ``J^T R^T f``.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.forces.hand_torques import hand_capacity, hand_contact_frames, hand_load_factor

from .test_any_hand_forces import CASES, MU, _setup

pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def setups():
    hands = {n: go.load_hand(n) for n in ("parallel_jaw", "barrett")}
    return {(n, s): (hands[n], *_setup(hands[n], s)) for n, s in CASES}


@pytest.mark.parametrize("case", CASES)
def test_planar_capacity_is_max_wrench_scale(setups, case):
    hand, grasp, pl, _, _ = setups[case]
    rng = np.random.default_rng(case[1] + 10)
    for _ in range(2):
        w = rng.normal(size=3) * np.r_[1.0, 1.0, 0.02]
        ref = go.max_wrench_scale(grasp, w, hand=hand, ik=pl, f_max=40.0)[0]
        got = hand_capacity(grasp, w, hand, pl, f_max=40.0)
        assert got.factor == pytest.approx(min(ref, 1e3), rel=1e-6, abs=1e-9)
        old = hand_load_factor(grasp, w, hand, pl, f_max=40.0)
        assert old.factor == pytest.approx(got.factor, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("case", CASES)
def test_spatial_capacity_forces_hold_the_wrench(setups, case):
    """A wrench leaving the plane: the forces at s* balance s* w (the test's grasp map
    about the origin), lie in the Coulomb cones and load the joints within their limits
    (J^T R^T f by the test's finite differences)."""
    hand, grasp, pl, J, R = setups[case]
    rng = np.random.default_rng(case[1] + 20)
    w = np.r_[rng.normal(size=3), rng.normal(size=3) * 0.02]
    got = hand_capacity(grasp, w, hand, pl, f_max=40.0)
    assert 0 < got.factor < 1e3
    c = hand_contact_frames(grasp, hand, pl, True, f_max=40.0)
    X = got.x.reshape(grasp.k, 3)
    f = np.einsum("kc,kci->ki", X, c.frames)  # Cartesian forces on the object
    p = np.c_[grasp.points, np.zeros(grasp.k)]
    total = np.r_[f.sum(axis=0), np.cross(p, f).sum(axis=0)]
    assert np.allclose(total + got.factor * w, 0.0, atol=1e-6 * (1 + got.factor))
    nrm = np.einsum("ki,ki->k", f, np.c_[grasp.normals, np.zeros(grasp.k)])
    tang = np.linalg.norm(f - nrm[:, None] * np.c_[grasp.normals, np.zeros(grasp.k)], axis=1)
    assert np.all(tang <= MU * nrm + 1e-6)
    tau = np.einsum("kin,ki->n", J, f @ R)  # J_j^T R^T f_j
    assert np.allclose(tau, got.torques, atol=1e-5 * (1 + np.abs(tau).max()))
    assert np.all(np.abs(tau) <= hand.torque_limits * (1 + 1e-5) + 1e-7)


def test_an_unbounded_scale_is_the_cap_with_forces(setups):
    """No torque or force limit bounds a wrench the friction cones hold: the capacity is
    FACTOR_CAP (the block factor_cap) with forces balancing the cap times the wrench."""
    hand, grasp, pl, _, _ = setups[CASES[2]]
    w = -grasp.normals.sum(axis=0)  # pushing along the squeeze: in the cones at any size
    w = np.r_[w, 0.0] if np.linalg.norm(w) > 1e-6 else np.r_[1e-3, 0.0, 0.0]
    got = hand_capacity(grasp, w, hand, pl, tau_max=np.inf)
    with pytest.warns(go.errors.UnboundedForcesWarning):
        ref = go.max_wrench_scale(grasp, w, hand=hand, ik=pl, tau_max=np.inf)[0]
    assert got.factor == pytest.approx(min(ref, 1e3), rel=1e-6)
    assert ref == np.inf and got.factor == pytest.approx(1e3, rel=1e-6)  # the cap binds
    X = got.x.reshape(grasp.k, 2)  # (f_n, f_t): the test's own planar grasp map
    tang = np.c_[-grasp.normals[:, 1], grasp.normals[:, 0]]
    f = X[:, :1] * grasp.normals + X[:, 1:] * tang
    total = np.r_[f.sum(axis=0), np.sum(grasp.points[:, 0] * f[:, 1]
                                        - grasp.points[:, 1] * f[:, 0])]
    assert np.allclose(total + got.factor * w, 0.0, atol=1e-6 * np.abs(got.x).max())


def test_a_wrench_of_another_size_is_refused(setups):
    hand, grasp, pl, _, _ = setups[CASES[0]]
    with pytest.raises(go.errors.InvalidInputError, match="wrench"):
        hand_capacity(grasp, np.ones(4), hand, pl)
