"""Any hand through the mesh-contact (6-D) force calls: ``distribute_forces_mesh``,
``check_task_mesh``, ``max_wrench_scale_mesh`` with ``hand=``/``ik=`` (issue 29, item 3).

The reference shares no code with what it checks: 3-D contacts on the Barrett-like hand's
and the parallel jaw's fingertips at known joints (squeezing towards their middle), moved
by a random rigid motion; the contact points' Jacobian and the fingertips' angular
velocity by central finite differences of the MJCF's forward kinematics (``fingertips``,
``tip_frames``); the SOCP written in Cartesian forces (and torsions) with cvxpy.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import graspopt as go
from graspopt.contacts.contacts3d import Grasp3D
from graspopt.forces import check_task_mesh, distribute_forces_mesh, max_wrench_scale_mesh
from graspopt.hand import Placement

pytest.importorskip("mujoco")
cp = pytest.importorskip("cvxpy")
MU, RHO = 0.5, 0.004


@pytest.fixture(scope="module", params=[("barrett", 0), ("parallel_jaw", 1)])
def setup(request):
    name, seed = request.param
    hand = go.load_hand(name)
    rng = np.random.default_rng(seed)
    lo, hi = hand.joint_range.T
    q = lo + (hi - lo) * rng.uniform(0.3, 0.7, hand.n_joints)
    c = hand.fingertips(q)
    mid = c.mean(axis=0) + rng.normal(size=3) * 0.003
    n_hand = (mid - c) / np.linalg.norm(mid - c, axis=1)[:, None]
    p_hand = c + hand.tip_radii[:, None] * n_hand
    R = Rotation.random(random_state=seed).as_matrix()
    t = rng.normal(size=3) * 0.2
    pl = Placement(q, R, t, tuple(range(hand.n_fingers)), 0.0, (), float("nan"), True, "")
    k, n = hand.n_fingers, hand.n_joints
    fr0 = hand.tip_frames(q)
    local = [fr0[j].T @ (p_hand[j] - c[j]) for j in range(k)]
    Jv, Jw = np.zeros((k, 3, n)), np.zeros((k, 3, n))
    for i in range(n):
        e = np.zeros(n)
        e[i] = 1e-6
        fu, fd = hand.tip_frames(q + e), hand.tip_frames(q - e)
        cu, cd = hand.fingertips(q + e), hand.fingertips(q - e)
        for j in range(k):
            Jv[j, :, i] = (cu[j] + fu[j] @ local[j] - cd[j] - fd[j] @ local[j]) / 2e-6
            W = (fu[j] - fd[j]) / 2e-6 @ fr0[j].T  # [omega]_x
            Jw[j, :, i] = [W[2, 1], W[0, 2], W[1, 0]]
    return hand, pl, p_hand @ R.T + t, n_hand @ R.T, Jv, Jw, R


def _reference(setup, w, soft, objective="squeeze"):
    """min sum f_n (or max s along w) with the exact cones and |tau| <= tau_max."""
    hand, _, p, nrm, Jv, Jw, R = setup
    k = len(p)
    f = cp.Variable((k, 3))
    m = cp.Variable(k) if soft else None
    s = cp.Variable() if objective == "scale" else None
    force = cp.sum(f, axis=0)
    moment = sum(cp.hstack([p[j, 1] * f[j, 2] - p[j, 2] * f[j, 1],
                            p[j, 2] * f[j, 0] - p[j, 0] * f[j, 2],
                            p[j, 0] * f[j, 1] - p[j, 1] * f[j, 0]]) for j in range(k))
    if soft:
        moment = moment + sum(m[j] * nrm[j] for j in range(k))
    wrench = cp.hstack([force, moment])
    tau = sum(Jv[j].T @ (R.T @ f[j]) for j in range(k))
    if soft:
        tau = tau + sum(Jw[j].T @ (R.T @ nrm[j]) * m[j] for j in range(k))
    cons = [cp.abs(tau) <= hand.torque_limits]
    for j in range(k):
        fn = nrm[j] @ f[j]
        ft = f[j] - fn * nrm[j]
        cons.append(cp.norm(cp.hstack([ft, m[j] / RHO]) if soft else ft) <= MU * fn)
    if objective == "scale":
        cons += [wrench + s * w == 0, s >= 0]
        prob = cp.Problem(cp.Maximize(s), cons)
    else:
        cons.append(wrench == -w)
        prob = cp.Problem(cp.Minimize(sum(nrm[j] @ f[j] for j in range(k))), cons)
    prob.solve(solver="CLARABEL")
    return prob.status, prob.value


@pytest.mark.parametrize("soft", [False, True])
def test_mesh_forces_against_a_written_socp(setup, soft):
    hand, pl, p, nrm, *_ = setup
    g = Grasp3D(p, nrm, MU, "soft_finger" if soft else "point_friction", RHO)
    rng = np.random.default_rng(3)
    u = rng.normal(size=6) * np.r_[np.full(3, 1.0), np.full(3, 0.01)]
    u /= np.linalg.norm(u)
    got = max_wrench_scale_mesh(g, u, hand=hand, ik=pl)[0]
    st, ref = _reference(setup, u, soft, "scale")
    assert st == "optimal" and got == pytest.approx(ref, rel=1e-4, abs=1e-5)
    for frac in (0.6, 1.3):  # inside the largest scale, and beyond it
        w = frac * max(ref, 0.1) * u
        st, ref_sq = _reference(setup, w, soft)
        d = distribute_forces_mesh(g, w, hand=hand, ik=pl)
        assert d.feasible == (st == "optimal")
        if d.feasible:
            assert d.objective == pytest.approx(ref_sq, rel=1e-4, abs=1e-5)
            assert d.torques.shape == (hand.n_joints,) and d.axial is None
            assert np.all(np.abs(d.torques) <= hand.torque_limits * (1 + 1e-5) + 1e-7)


def test_check_task_mesh_and_refusals(setup):
    hand, pl, p, nrm, *_ = setup
    g = Grasp3D(p, nrm, MU)
    task = go.forces.Task(mass=0.02, com=tuple(p.mean(axis=0)))
    chk = check_task_mesh(g, task, hand=hand, ik=pl)
    assert chk.margins.shape == (len(chk.wrenches),)
    with pytest.raises(go.InvalidInputError, match="does not place"):
        distribute_forces_mesh(Grasp3D(p + 0.01, nrm, MU), np.zeros(6), hand=hand, ik=pl)
    with pytest.raises(go.InvalidInputError, match="not both"):
        distribute_forces_mesh(g, np.zeros(6), axes=object(), hand=hand, ik=pl)
