"""Soft-finger fingertips read from the MJCF (issue 29, item 3: "soft-finger contacts where
the fingertip geometry implies them").

- The convention: a fingertip geom with ``condim`` 3 is a point contact, 4 or 6 a soft
  finger with torsion length ``rho = friction[1] / friction[0]``; ``condim`` 1 and a soft
  tip without sliding friction are refused; a soft tip without torsional friction is a
  point contact; a hand mixing both is taken as point contacts.
- The hand force problem with the hand's soft fingers (``contact_forces``, the mesh
  route's, and ``hand_forces``, the 2-D route's with a lift leaving the plane) against an
  SOCP written here: Cartesian forces and torsions, the contact point's velocity and the
  fingertip's angular velocity by central finite differences of the MJCF's forward
  kinematics (``fingertips``, ``tip_frames``), over random rigid motions of the grasp.
  The hand: two fingers of two hinges each (axes along x, then y), so the torsion about
  the contact normal loads the distal joints.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import graspopt as go
from graspopt.contacts import Grasp
from graspopt.hand import Placement
from graspopt.hand.mjcf import hand_path
from graspopt.hand.protocol import contact_model_of
from graspopt.pipeline.hand_forces import contact_forces, hand_forces

pytest.importorskip("mujoco")
cp = pytest.importorskip("cvxpy")
MU = 0.5

FINGERS = """<mujoco model="two_hinge">
<compiler angle="radian" autolimits="true"/>
<worldbody><body name="palm"><geom type="box" size="0.02 0.04 0.01"/>
 <body name="a" pos="0 0.03 0.02"><joint name="a0" type="hinge" axis="1 0 0" range="-1 1"/>
  <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.005"/>
  <body name="a2" pos="0 0 0.05"><joint name="a1" type="hinge" axis="0 1 0" range="-1 1"/>
   <geom name="a_tip" type="sphere" size="0.008" pos="0.004 -0.01 0.03" condim="{ca}"
    friction="{fa}"/></body></body>
 <body name="b" pos="0 -0.03 0.02"><joint name="b0" type="hinge" axis="1 0 0" range="-1 1"/>
  <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.005"/>
  <body name="b2" pos="0 0 0.05"><joint name="b1" type="hinge" axis="0 1 0" range="-1 1"/>
   <geom name="b_tip" type="sphere" size="0.008" pos="-0.003 0.01 0.03" condim="{cb}"
    friction="{fb}"/></body></body>
</body></worldbody>
<actuator><motor joint="a0" forcerange="-0.6 0.6"/><motor joint="a1" forcerange="-0.05 0.05"/>
<motor joint="b0" forcerange="-0.6 0.6"/><motor joint="b1" forcerange="-0.05 0.05"/>
</actuator></mujoco>"""


def _write(tmp: Path, ca=4, fa="0.5 0.003 0.0001", cb=4, fb="0.5 0.003 0.0001") -> Path:
    p = tmp / f"fingers_{ca}_{cb}_{abs(hash((fa, fb)))}.xml"
    p.write_text(FINGERS.format(ca=ca, fa=fa, cb=cb, fb=fb))
    return p


@pytest.fixture(scope="module")
def tmp(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("soft")


@pytest.mark.parametrize("ca, fa, cb, fb, model, rho", [
    (3, "0.5 0.003 0.0001", 3, "0.5 0.003 0.0001", "point_friction", None),
    (4, "0.5 0.003 0.0001", 4, "0.8 0.004 0.0001", "soft_finger", 0.005),  # min(6, 5) mm
    (6, "0.4 0.002 0.001", 6, "0.4 0.002 0.001", "soft_finger", 0.005),
    (4, "0.5 0 0.0001", 4, "0.5 0.003 0.0001", "point_friction", None),  # no torsion: point
    (4, "0.5 0.003 0.0001", 3, "0.5 0.003 0.0001", "point_friction", None),  # mixed
])
def test_condim_gives_the_documented_model(tmp, ca, fa, cb, fb, model, rho):
    h = go.load_hand(_write(tmp, ca, fa, cb, fb))
    assert h.contact_model == model and list(h.tip_condim) == [ca, cb]
    got = contact_model_of(h)
    assert got[0] == model
    if rho is None:
        assert np.isnan(h.torsion_radius) and np.isnan(got[1])
    else:
        assert h.torsion_radius == pytest.approx(rho, rel=1e-12) and got[1] == h.torsion_radius
        fr = [np.array(f.split(), float) for f in (fa, fb)]
        assert np.allclose(h.tip_torsion, [f[1] / f[0] for f in fr], rtol=1e-12)


def test_bad_fingertip_contacts_are_refused(tmp):
    with pytest.raises(go.InvalidInputError, match="condim 1"):
        go.load_hand(_write(tmp, ca=1))
    with pytest.raises(go.InvalidInputError, match="no sliding friction"):
        go.load_hand(_write(tmp, fb="0 0.003 0.0001"))


def test_bundled_hands_contact_models():
    jaw = go.load_hand("parallel_jaw")
    assert jaw.contact_model == "soft_finger" and jaw.torsion_radius == pytest.approx(0.0045)
    # the XML's numbers: mu 0.5, torsional friction 0.5 x 4.5 mm
    assert 'condim="4" friction="0.5 0.00225 0.0001"' in hand_path("parallel_jaw").read_text()
    assert go.load_hand("barrett").contact_model == "point_friction"
    assert contact_model_of(go.load_hand("mdh")) == ("point_friction", pytest.approx(np.nan,
                                                                                    nan_ok=True))


def _fd_jacobians(hand, q, pts_hand):
    """Contact-point velocity ``(k, 3, n)`` and fingertip angular velocity ``(k, 3, n)`` per
    unit joint velocity, by central differences of fingertips() and tip_frames()."""
    k, n = hand.n_fingers, hand.n_joints
    c0, F0 = hand.fingertips(q), hand.tip_frames(q)
    local = [F0[j].T @ (pts_hand[j] - c0[j]) for j in range(k)]
    Jv, Jw = np.zeros((k, 3, n)), np.zeros((k, 3, n))
    h = 1e-6
    for i in range(n):
        e = np.zeros(n)
        e[i] = h
        cu, cd, Fu, Fd = (hand.fingertips(q + e), hand.fingertips(q - e),
                          hand.tip_frames(q + e), hand.tip_frames(q - e))
        for j in range(k):
            Jv[j, :, i] = (cu[j] + Fu[j] @ local[j] - cd[j] - Fd[j] @ local[j]) / (2 * h)
            S = (Fu[j] - Fd[j]) / (2 * h) @ F0[j].T  # the skew matrix of omega
            Jw[j, :, i] = [S[2, 1], S[0, 2], S[1, 0]]
    return Jv, Jw


def _capacity_ref(hand, R, p, nrm, Jv, Jw, w, soft, rho):
    """max s: forces f_j (object frame) and torsions m_j about n_j balance s w, in
    |(f_t, m / rho)| <= mu f_n, every |tau| = |sum Jv^T R^T f + Jw^T R^T n m| <= limit."""
    k = len(p)
    f, s = cp.Variable((k, 3)), cp.Variable()
    m = cp.Variable(k) if soft else np.zeros(k)
    moment = sum(cp.hstack([p[j, 1] * f[j, 2] - p[j, 2] * f[j, 1],
                            p[j, 2] * f[j, 0] - p[j, 0] * f[j, 2],
                            p[j, 0] * f[j, 1] - p[j, 1] * f[j, 0]]) + m[j] * nrm[j]
                 for j in range(k))
    tau = sum(Jv[j].T @ (R.T @ f[j]) + (Jw[j].T @ (R.T @ nrm[j])) * m[j] for j in range(k))
    cons = [cp.abs(tau) <= hand.torque_limits, s >= 0, s <= 1e3,
            cp.hstack([cp.sum(f, axis=0), moment]) + s * w == 0]
    for j in range(k):
        fn = nrm[j] @ f[j]
        ft = f[j] - fn * nrm[j]
        cons.append(cp.norm(cp.hstack([ft, m[j] / rho]) if soft else ft) <= MU * fn)
    prob = cp.Problem(cp.Maximize(s), cons)
    prob.solve(solver="CLARABEL")
    assert prob.status == "optimal"
    return float(s.value)


@pytest.fixture(scope="module")
def fingers(tmp):
    return go.load_hand(_write(tmp, fa="0.5 0.003 0.0001", fb="0.5 0.003 0.0001"))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_soft_finger_hand_forces_against_a_written_socp(fingers, seed):
    hand = fingers
    rng = np.random.default_rng(seed)
    lo, hi = hand.joint_range.T
    q = lo + (hi - lo) * rng.uniform(0.35, 0.65, hand.n_joints)
    c = hand.fingertips(q)
    mid = c.mean(axis=0) + rng.normal(size=3) * 0.002
    n_h = (mid - c) / np.linalg.norm(mid - c, axis=1)[:, None]
    p_h = c + hand.tip_radii[:, None] * n_h
    R = Rotation.random(random_state=seed + 10).as_matrix()
    t = rng.normal(size=3) * 0.3
    pl = Placement(q, R, t, (0, 1), 0.0, (), float("nan"), True, "")
    p, nrm = p_h @ R.T + t, n_h @ R.T
    Jv, Jw = _fd_jacobians(hand, q, p_h)
    # a load with a moment about the line through the contacts (the torsion's work)
    axis = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
    w = np.r_[rng.normal(size=3) * 0.05, 0.004 * axis + rng.normal(size=3) * 1e-4]
    W = np.stack([w, -w])
    hf = contact_forces(p, nrm, MU, W, hand, pl, safety=1.0)
    assert hf.contact == "soft_finger" and hf.torsion is not None
    rho = 0.003 / 0.5  # the fixture's friction="0.5 0.003 0.0001", read here
    for i in range(2):
        ref = _capacity_ref(hand, R, p, nrm, Jv, Jw, W[i], True, rho)
        assert hf.capacity[i] == pytest.approx(ref, rel=2e-4, abs=1e-6)
    # the minimum-norm forces and torsions balance achieved x each wrench, in the cones,
    # with the torques the finite-difference Jacobians give
    s = hf.achieved
    for i in range(2):
        F, M = hf.forces[i], hf.torsion[i]
        assert np.allclose(F.sum(axis=0), -s * W[i, :3], atol=1e-6)
        assert np.allclose(np.cross(p, F).sum(axis=0) + M @ nrm, -s * W[i, 3:], atol=1e-7)
        fn = np.einsum("kc,kc->k", F, nrm)
        ft = np.linalg.norm(F - fn[:, None] * nrm, axis=1)
        assert np.all(np.hypot(ft, M / rho) <= MU * fn * (1 + 1e-5) + 1e-7)
        tau = sum(Jv[j].T @ (R.T @ F[j]) + Jw[j].T @ (R.T @ nrm[j]) * M[j] for j in range(2))
        assert np.allclose(hf.torques[i], tau, atol=1e-6)
    if seed == 0:  # the same grasp with point contacts: the reference without torsion
        pt = go.load_hand(_write(fingers_dir(hand), ca=3, cb=3))
        hp = contact_forces(p, nrm, MU, W[:1], pt, pl, safety=1.0)
        ref = _capacity_ref(pt, R, p, nrm, Jv, Jw, W[0], False, 1.0)
        assert hp.contact == "point_friction" and hp.torsion is None
        assert hp.capacity[0] == pytest.approx(ref, rel=2e-4, abs=1e-6)
        assert hp.capacity[0] < hf.capacity[0]


def fingers_dir(hand) -> Path:
    return Path(hand.path).parent


@pytest.mark.parametrize("seed", [0, 1])
def test_the_2d_route_holds_a_lift_off_the_contact_line_with_soft_pads(tmp, seed):
    """The jaw on a planar antipodal grasp in random in-plane rigid motions, the lift's
    weight off the line through the contacts: soft pads hold it (the reference's
    capacity), the same jaw with point pads (condim 3) holds none of it."""
    jaw = go.load_hand("parallel_jaw")
    rng = np.random.default_rng(seed)
    q = np.full(2, rng.uniform(0.01, 0.03))
    c = jaw.fingertips(q)
    mid = c.mean(axis=0)
    n_h = (mid - c) / np.linalg.norm(mid - c, axis=1)[:, None]
    p_h = c + jaw.tip_radii[:, None] * n_h
    R0 = np.array([[0.0, 1, 0], [0, 0, 1], [1, 0, 0]])  # hand y, z, x -> object x, y, z
    Rz = Rotation.from_euler("z", rng.uniform(-np.pi, np.pi)).as_matrix()
    R = Rz @ R0
    t = -R @ mid + np.r_[rng.normal(size=2) * 0.1, 0.0]
    pl = Placement(q, R, t, (0, 1), 0.0, (), float("nan"), True, "")
    p, nrm = p_h @ R.T + t, n_h @ R.T
    assert np.allclose(p[:, 2], 0, atol=1e-12) and np.allclose(nrm[:, 2], 0, atol=1e-12)
    g = Grasp(p[:, :2], nrm[:, :2], MU)
    com = p.mean(axis=0) + Rz @ np.array([0.0, 0.012, 0.0])  # 12 mm off the contact line
    F = np.array([0.0, 0.0, -0.2 * 9.81])
    W = np.r_[F, np.cross(com, F)][None]
    Jv, Jw = _fd_jacobians(jaw, q, p_h)
    hf = hand_forces(g, W, jaw, pl, safety=1.0, f_min=0.0)
    ref = _capacity_ref(jaw, R, p, nrm, Jv, Jw, W[0], True, 0.00225 / 0.5)  # the XML's
    assert hf.spatial and hf.contact == "soft_finger" and hf.holds
    assert hf.capacity[0] == pytest.approx(ref, rel=2e-4, abs=1e-6) and ref > 1
    text = hand_path("parallel_jaw").read_text().replace('condim="4"', 'condim="3"')
    pt_path = tmp / "jaw_point.xml"
    pt_path.write_text(text)
    pt = go.load_hand(pt_path)
    hp = hand_forces(g, W, pt, pl, safety=1.0, f_min=0.0)
    assert pt.contact_model == "point_friction" and not hp.holds
    assert hp.capacity[0] < 1e-6


@pytest.mark.parametrize("seed", [0, 1])
def test_servo_model_with_torsion_is_consistent(fingers, seed):
    """The servo model (graspopt.sim.hand_servo) with soft fingers: its forces and torsions
    balance the load, its joints balance their command with the finite-difference torque
    map and the servo spring, and the fingertips move with the object (the contact point
    and the turn about the normal, one sign of the reported rotation for both)."""
    from graspopt.sim.hand_servo import servo_forces, servo_gains

    hand = fingers
    rng = np.random.default_rng(seed + 5)
    lo, hi = hand.joint_range.T
    q = lo + (hi - lo) * rng.uniform(0.35, 0.65, hand.n_joints)
    c = hand.fingertips(q)
    n_h = (c.mean(axis=0) - c) / np.linalg.norm(c.mean(axis=0) - c, axis=1)[:, None]
    p_h = c + hand.tip_radii[:, None] * n_h
    R = Rotation.random(random_state=seed + 20).as_matrix()
    t = rng.normal(size=3) * 0.2
    pl = Placement(q, R, t, (0, 1), 0.0, (), float("nan"), True, "")
    p, nrm = p_h @ R.T + t, n_h @ R.T
    Jv, Jw = _fd_jacobians(hand, q, p_h)
    T = np.stack([Jv[j].T @ R.T for j in range(2)], axis=1)  # (n, k, 3): f -> tau
    Tt = np.stack([Jw[j].T @ (R.T @ nrm[j]) for j in range(2)], axis=1)  # (n, k)
    # commanded torques of a squeeze, and a small load with a moment about the line
    f0 = 1.0 * np.stack([nrm[0], nrm[1]])
    u = np.einsum("nkc,kc->n", T, f0)
    axis = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
    load = np.r_[rng.normal(size=3) * 1e-3, 2e-5 * axis]
    sv = servo_forces(hand, pl, p, nrm, MU, u, load[None])
    assert sv.torsion is not None and sv.held[0]
    F, M = sv.forces[0], sv.torsion[0]
    assert np.allclose(F.sum(axis=0), -load[:3], atol=1e-9)
    assert np.allclose(np.cross(p, F).sum(axis=0) + M @ nrm, -load[3:], atol=1e-10)
    K = servo_gains(hand)
    dq = (u - sv.torques[0]) / K
    assert np.allclose(np.einsum("nkc,kc->n", T, F) + Tt @ M + K * dq, u, atol=1e-6)
    dp, dth = sv.motion[0, :3], sv.motion[0, 3:]
    v = np.stack([R @ (Jv[j] @ dq) for j in range(2)])
    spin = Tt.T @ dq
    ok = [np.allclose(v, dp + np.cross(sg * dth, p), atol=1e-9)
          and np.allclose(spin, nrm @ (sg * dth), atol=1e-7) for sg in (1.0, -1.0)]
    assert any(ok), ok
    assert np.abs(spin).max() > 1e-6  # the torsion's rows are exercised


def test_the_scene_keeps_the_soft_pads():
    """MuJoCo's own contacts in the jaw's scene (graspopt.sim.hand_scene): condim 4 with
    the torsional coefficient mu * rho (the pad's 0.00225 / 0.5 m), not the object's; the
    other hand geoms stay condim 3."""
    import mujoco

    from graspopt.geometry import Object2D
    from graspopt.sim.hand_scene import build_hand_scene

    jaw = go.load_hand("parallel_jaw")
    q = np.array([0.02, 0.02])
    c = jaw.fingertips(q)
    R = np.array([[0.0, 1, 0], [0, 0, 1], [1, 0, 0]])  # hand y, z, x -> object x, y, z
    pl = Placement(q, R, -R @ c.mean(axis=0), (0, 1), 0.0, (), float("nan"), True, "")
    half = 0.02 + 1e-4  # the pads' inner surfaces at 20 mm, pressed 0.1 mm
    box = Object2D(np.array([[-half, -0.03], [half, -0.03], [half, 0.03], [-half, 0.03]]))
    mu = 0.7
    sc = build_hand_scene(jaw, pl, box, mu=mu)
    d = sc.data()
    mujoco.mj_forward(sc.model, d)
    con = [d.contact[i] for i in range(d.ncon)
           if {int(d.contact[i].geom[0]), int(d.contact[i].geom[1])} & set(sc.tip_geoms)]
    assert len(con) == 2
    for x in con:
        assert x.dim == 4 and np.allclose(x.friction[:3], [mu, mu, mu * 0.00225 / 0.5])
    # the other hand geoms (links, palm) stay the scene's point contacts
    assert len(sc.link_geoms) and np.all(sc.model.geom_condim[sc.link_geoms] == 3)
    assert np.all(sc.model.geom_priority[sc.link_geoms] == 0)
