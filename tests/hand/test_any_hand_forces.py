"""Any hand through the force and withstand calls (issue 29, item 3).

The references share no code with what they check: planar grasps made from known
configurations of the parallel jaw and the Barrett-like hand (random joints, the
fingertips' plane turned onto z = 0 by a random rigid motion, squeezing normals), the
contact Jacobian by central finite differences of the MJCF's forward kinematics
(``fingertips`` and ``tip_frames``: a point fixed to each fingertip, not
``contact_jacobian``), the grasp map written about the object origin, and scipy's
linprog on the LPs written out here. ``distribute_forces``, ``max_wrench_scale``,
``withstands`` and the margin must agree with them; the MDH through the any-hand path
(a wrapper that is no MDH) must give the MDH's answers; bad configurations are refused.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

import graspopt as go
from graspopt.hand import Placement, place_contacts
from graspopt.withstand.robust import robust_capacity

pytest.importorskip("mujoco")
MU = 0.6
CASES = [("parallel_jaw", 0), ("parallel_jaw", 1), ("barrett", 0), ("barrett", 1)]


@pytest.fixture(scope="module")
def hands():
    return {n: go.load_hand(n) for n in ("parallel_jaw", "barrett")}


def _setup(hand, seed):
    """A planar grasp the hand touches at known q, its Placement, and the FD reference."""
    rng = np.random.default_rng(seed)
    lo, hi = hand.joint_range.T
    q = lo + (hi - lo) * rng.uniform(0.3, 0.7, hand.n_joints)
    c = hand.fingertips(q)
    mid = c.mean(axis=0)
    e1 = (c[1] - c[0]) / np.linalg.norm(c[1] - c[0])
    e3 = np.cross(e1, [0.0, 0.0, 1.0]) if len(c) == 2 else np.cross(c[1] - c[0], c[2] - c[0])
    e3 /= np.linalg.norm(e3)
    phi = rng.uniform(-np.pi, np.pi)
    Rz = np.array([[np.cos(phi), -np.sin(phi), 0], [np.sin(phi), np.cos(phi), 0], [0, 0, 1]])
    R = Rz @ np.vstack([e1, np.cross(e3, e1), e3])  # hand -> object: tips onto z = 0
    t = -R @ mid + np.r_[rng.normal(size=2) * 0.3, 0.0]
    n_hand = (mid - c) / np.linalg.norm(mid - c, axis=1)[:, None]
    p_hand = c + hand.tip_radii[:, None] * n_hand
    p, n = p_hand @ R.T + t, n_hand @ R.T
    grasp = go.Grasp(p[:, :2], n[:, :2], mu=MU)
    fingers = tuple(range(hand.n_fingers))
    pl = Placement(q, R, t, fingers, 0.0, (), float("nan"), True, "")
    # the Jacobian of a point fixed to each tip, by central differences of the FK
    frames0 = hand.tip_frames(q)
    local = [frames0[j].T @ (p_hand[j] - c[j]) for j in range(grasp.k)]
    J = np.zeros((grasp.k, 3, hand.n_joints))
    for i in range(hand.n_joints):
        e = np.zeros(hand.n_joints)
        e[i] = 1e-6
        for j in range(grasp.k):
            up = hand.fingertips(q + e)[j] + hand.tip_frames(q + e)[j] @ local[j]
            dn = hand.fingertips(q - e)[j] + hand.tip_frames(q - e)[j] @ local[j]
            J[j, :, i] = (up - dn) / 2e-6
    return grasp, pl, J, R


@pytest.fixture(scope="module")
def cases(hands):
    return {(n, s): _setup(hands[n], s) for n, s in CASES}


def _written(grasp, J, R, tau):
    """The test's own LP pieces over x = (f_n, f_t per contact): grasp map about the
    origin (3, 2k), torque map (n, 2k), friction rows (2k, 2k)."""
    k = grasp.k
    tang = np.c_[-grasp.normals[:, 1], grasp.normals[:, 0]]
    G, T, F = np.zeros((3, 2 * k)), np.zeros((J.shape[2], 2 * k)), np.zeros((2 * k, 2 * k))
    for j in range(k):
        for c, d in enumerate((grasp.normals[j], tang[j])):
            G[:2, 2 * j + c] = d
            G[2, 2 * j + c] = grasp.points[j, 0] * d[1] - grasp.points[j, 1] * d[0]
            T[:, 2 * j + c] = J[j].T @ (R.T @ np.r_[d, 0.0])
        F[2 * j, [2 * j, 2 * j + 1]] = [-MU, 1.0]
        F[2 * j + 1, [2 * j, 2 * j + 1]] = [-MU, -1.0]
    return G, T, F


def _ref_squeeze(G, T, F, tau, w):
    """min sum f_n s.t. G x = -w, friction, f_n >= 0, |T x| <= tau; None if infeasible."""
    n = G.shape[1]
    cost = np.zeros(n)
    cost[0::2] = 1.0
    r = linprog(cost, A_ub=np.vstack([F, T, -T]), b_ub=np.r_[np.zeros(n), tau, tau],
                A_eq=G, b_eq=-w, bounds=[(0, None) if i % 2 == 0 else (None, None)
                                         for i in range(n)], method="highs")
    return r.fun if r.status == 0 else None


def _ref_scale(G, T, F, tau, d):
    """max s >= 0 s.t. G x + s d = 0 within the same limits."""
    n = G.shape[1]
    cost = np.r_[np.zeros(n), -1.0]
    A = np.hstack([np.vstack([F, T, -T]), np.zeros((len(F) + 2 * len(T), 1))])
    r = linprog(cost, A_ub=A, b_ub=np.r_[np.zeros(n), tau, tau], A_eq=np.c_[G, d],
                b_eq=np.zeros(3), bounds=[(0, None) if i % 2 == 0 else (None, None)
                                          for i in range(n)] + [(0, None)], method="highs")
    assert r.status == 0
    return r.x[-1]


@pytest.mark.parametrize("name, seed", CASES)
def test_forces_scales_and_withstands_against_written_lps(hands, cases, name, seed):
    hand = hands[name]
    grasp, pl, J, R = cases[name, seed]
    tau = hand.torque_limits
    G, T, F = _written(grasp, J, R, tau)
    rng = np.random.default_rng(10 + seed)
    scale = 0.3 * float(tau.min()) / np.abs(T).max()  # forces the joints can nearly hold
    W = rng.normal(size=(3, 3)) * np.r_[1.0, 1.0, 0.02] * scale
    for w in W:
        d = go.distribute_forces(grasp, w, hand, pl, method="lp")
        ref = _ref_squeeze(G, T, F, tau, w)
        assert d.feasible == (ref is not None)
        if ref is not None:
            assert d.objective == pytest.approx(ref, rel=1e-6, abs=1e-6)
            x = np.c_[d.normal, d.tangential].ravel()
            assert d.torques.shape == (hand.n_joints,)
            assert np.allclose(d.torques, T @ x, atol=1e-6 * max(1.0, np.abs(d.torques).max()))
            assert np.all(np.abs(d.torques) <= tau * (1 + 1e-6) + 1e-9)
    D = W / np.linalg.norm(W, axis=1)[:, None]
    got = go.max_wrench_scale(grasp, D, hand, pl)
    ref = np.array([_ref_scale(G, T, F, tau, d) for d in D])
    assert np.allclose(got, ref, rtol=1e-6, atol=1e-6)
    # withstands: just inside and just outside the largest scale along each direction
    held = go.withstands(grasp, np.r_[D * (ref * 0.98)[:, None], D * (ref * 1.02)[:, None]],
                         hand, pl)
    assert held.tolist() == [True] * 3 + [False] * 3


@pytest.mark.parametrize("name, seed", CASES[::2])
def test_margin_weights_each_joint_by_its_moment_arm(hands, cases, name, seed):
    """max s with |f_t| + s <= mu f_n and |tau_i| + s l_i <= tau_i, l_i the largest
    |d p_j / d q_i| over the contacts (written from the FD Jacobian)."""
    hand = hands[name]
    grasp, pl, J, R = cases[name, seed]
    tau = hand.torque_limits
    G, T, F = _written(grasp, J, R, tau)
    lev = np.linalg.norm(J, axis=1).max(axis=0)
    w = np.array([0.5, -0.3, 0.004])
    n = G.shape[1]
    A = np.vstack([np.c_[F, np.ones(n)], np.c_[T, lev], np.c_[-T, lev]])
    r = linprog(np.r_[np.zeros(n), -1.0], A_ub=A, b_ub=np.r_[np.zeros(n), tau, tau],
                A_eq=np.c_[G, np.zeros(3)], b_eq=-w, method="highs",
                bounds=[(0, None) if i % 2 == 0 else (None, None) for i in range(n)]
                + [(None, None)])
    d = go.distribute_forces(grasp, w, hand, pl, method="margin")
    assert d.objective == pytest.approx(r.x[-1], rel=1e-6, abs=1e-7)
    assert "limited by" in d.message


def test_locally_prismatic_torques_include_the_out_of_plane_force(hands, cases):
    """The 3-D check's f_z columns are J^T R^T e_z of the FD Jacobian."""
    hand = hands["barrett"]
    grasp, pl, J, R = cases["barrett", 0]
    m = go.forces.force_model(grasp, hand, pl)
    ref = np.stack([J[j].T @ (R.T @ [0.0, 0.0, 1.0]) for j in range(grasp.k)], axis=1)
    assert np.allclose(m.T_spatial[:, 2::4], ref, atol=1e-7)
    assert np.abs(ref).max() > 1e-3  # it matters for this hand (the MDH's is zero)
    chk = go.forces.check_task(grasp, go.forces.Task(mass=0.05, com=(*grasp.points.mean(0),
                                                                      0.0)), hand, pl)
    assert chk.spatial and chk.distributions[0].torques.shape == (hand.n_joints,)


def test_tau_max_per_joint_or_one_number(hands, cases):
    hand = hands["barrett"]
    grasp, pl, _, _ = cases["barrett", 0]
    lim = hand.torque_limits.copy()
    lim[0] = np.inf
    m = go.forces.force_model(grasp, hand, pl, tau_max=lim)
    assert m.torque_joints == tuple(range(1, hand.n_joints))
    assert np.array_equal(go.forces.force_model(grasp, hand, pl, tau_max=0.5).limits.tau_max,
                          np.full(hand.n_joints, 0.5))
    with pytest.raises(go.InvalidInputError, match="tau_max"):
        go.forces.force_model(grasp, hand, pl, tau_max=[1.0, 2.0])


class _Wrapped:
    """The MDH behind the Hand protocol only (no MDH): the any-hand path."""

    def __init__(self, mdh):
        self._h = mdh
        for a in ("name", "n_fingers", "n_joints", "finger_joints", "joint_range",
                  "torque_limits", "tip_radii"):
            setattr(self, a, getattr(mdh, a))

    def fingertips(self, q):
        return self._h.fingertips(q)

    def contact_jacobian(self, q, points, finger_of_point):
        return self._h.contact_jacobian(q, points, finger_of_point)

    def self_clearance(self, q):
        return self._h.self_clearance(q)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_mdh_through_the_any_hand_path_equals_its_own(seed):
    rng = np.random.default_rng(seed)
    mdh = go.MDH.thesis()
    th = np.array([2.4, 2.5, 2.3]) + rng.uniform(-0.1, 0.1, 3)
    al = rng.uniform(-0.2, 0.2, 3)
    g = go.Grasp(mdh.contact_points(th, al), mdh.contact_normals(th, al), mu=0.5)
    ik = go.solve_ik(mdh, g)[0]
    R = np.eye(3)
    R[:2, :2] = ik.rotation
    R[2, 2] = np.linalg.det(ik.rotation)
    fi = tuple(int(np.flatnonzero(np.array(ik.labeling) == j)[0]) for j in range(3))
    pl = Placement(ik.theta, R, np.r_[ik.palm_pose[:2], 0.0], fi, 0.0, (), float("nan"),
                   True, "")
    hand = _Wrapped(mdh)
    assert isinstance(hand, go.Hand) and not isinstance(hand, go.MDH)
    lim = {"f_max": 30.0}
    D = rng.normal(size=(3, 3)) * np.r_[1.0, 1.0, 0.05]
    assert np.allclose(go.max_wrench_scale(g, D, hand, pl, **lim),
                       go.max_wrench_scale(g, D, mdh, ik, **lim), rtol=1e-7)
    w = D[0] * 0.2
    a = go.distribute_forces(g, w, hand, pl, method="lp", **lim)
    b = go.distribute_forces(g, w, mdh, ik, method="lp", **lim)
    assert a.feasible == b.feasible
    if b.feasible:
        assert a.objective == pytest.approx(b.objective, rel=1e-7)
    # the MDH's own placements are its IK solutions: the same answers bit for bit
    mp = next(p for p in place_contacts(mdh, g) if p.info["ik"].labeling == ik.labeling
              and np.array_equal(p.info["ik"].theta, ik.theta))
    c = go.distribute_forces(g, w, mdh, mp, method="qp")
    e = go.distribute_forces(g, w, mdh, ik, method="qp")
    assert np.array_equal(c.forces, e.forces) and np.array_equal(c.torques, e.torques)


def test_bad_configurations_are_refused(hands, cases):
    jaw, bh = hands["parallel_jaw"], hands["barrett"]
    g_jaw, pl_jaw, _, _ = cases["parallel_jaw", 0]
    g_bh, pl_bh, _, _ = cases["barrett", 0]
    with pytest.raises(go.InvalidInputError, match="6 joints but the .* hand has 2"):
        go.distribute_forces(g_jaw, [0, 0, 0], jaw, pl_bh)
    with pytest.raises(go.InvalidInputError, match="does not place"):
        go.distribute_forces(g_bh, [0, 0, 0], bh, Placement(
            pl_bh.q + 0.1, pl_bh.rotation, pl_bh.translation, pl_bh.fingers, 0.0, (),
            float("nan"), True, ""))
    with pytest.raises(go.InvalidInputError, match="must be a Placement"):
        go.withstands(g_jaw, [0, 0, 0], jaw, go.solve_ik)
    with pytest.raises(go.InvalidInputError, match="thesis"):
        go.distribute_forces(g_jaw, [0, 0, 0], jaw, pl_jaw, method="thesis")


def test_score_grasps_and_robust_capacity_take_any_hand(hands, cases):
    jaw = hands["parallel_jaw"]
    g, pl, _, _ = cases["parallel_jaw", 1]
    box = go.as_object(np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]))
    D = np.array([[1.0, 0.0, 0.0], [0.3, 1.0, 0.01]])
    s = go.score_grasps(box, [g, g], jaw, directions=D, placements=[pl, None])
    assert s.n_ik.tolist() == [1, 0] and s.best_ik[0] is pl
    assert np.allclose(s.scale[0], go.max_wrench_scale(g, D, jaw, pl), rtol=1e-9)
    assert np.isnan(s.scale[1]).all()
    placed = go.score_grasps(box, [g], jaw, directions=D)  # placed by place_contacts
    assert placed.n_ik[0] >= 1 and placed.best_ik[0].reachable
    assert np.allclose(placed.scale[0], go.max_wrench_scale(g, D, jaw, placed.best_ik[0]),
                       rtol=1e-9)
    rc = robust_capacity(box, g, jaw, pl, D, shift=0.0, pose_error=(0.0, 0.0, 0.0))
    assert np.allclose(rc.nominal, go.max_wrench_scale(g, D, jaw, pl), rtol=1e-6)
    assert rc.labels == ("mu x0.80", "mu x1.20") and np.all(rc.worst <= rc.nominal + 1e-9)
