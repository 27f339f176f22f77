"""The servo law's rigid-contact model (graspopt.sim.hand_servo) against references written
here: the object's equilibrium summed by hand, the sticking forces' minimum of the joint
springs' complementary energy over every other equilibrium (Menabrea's principle, by
random internal forces from this test's own null space of the grasp map), a sliding
contact on its cone and the others inside, and the same answer under random rigid motions
of the whole grasp. The barrett hand placed at a closing pose, no MuJoCo run."""

import numpy as np
import pytest

import graspopt as go
from graspopt.forces.joint_map import contact_torque_map
from graspopt.hand import Placement
from graspopt.sim.hand_servo import push_flags, servo_forces, servo_gains

from .hand_refs import barrett_closing_grasp

MU = 0.5


def _rot(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _grasp(hand, R, t):
    return barrett_closing_grasp(hand, R, t)


@pytest.fixture(scope="module")
def barrett():
    return go.load_hand("barrett")


def _G(P):
    """Forces on the object (k, 3) -> their wrench (6,), as a (6, 3k) matrix."""
    cols = []
    for p in P:
        S = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
        cols.append(np.r_[np.eye(3), S])
    return np.hstack(cols)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sticking_forces_balance_and_minimise_the_springs_energy(barrett, seed):
    rng = np.random.default_rng(seed)
    R, t = _rot(rng), rng.uniform(-0.3, 0.3, 3)
    p, P, N = _grasp(barrett, R, t)
    u = rng.uniform(-0.3, 0.3, 6)
    W = rng.normal(scale=[1, 1, 1, 0.05, 0.05, 0.05], size=(4, 6))
    sv = servo_forces(barrett, p, P, N, 1e6, u, W)  # friction too high to slide
    G = _G(P)
    T = contact_torque_map(barrett, P, np.repeat(np.eye(3)[None], 3, axis=0), p)
    Kinv = 1.0 / servo_gains(barrett)
    null = np.linalg.svd(G)[2][6:].T  # internal forces: G x = 0
    E = lambda f: 0.5 * np.sum(Kinv * (T @ f - u) ** 2)  # noqa: E731
    for i, w in enumerate(W):
        f = sv.forces[i].ravel()
        assert np.allclose(G @ f, -w, atol=1e-8)
        assert np.allclose(sv.torques[i], T @ f, atol=1e-8)
        for d in rng.normal(size=(20, null.shape[1])):
            assert E(f + 1e-3 * null @ d) >= E(f) - 1e-12


def test_a_rigid_motion_moves_the_answer_with_it(barrett):
    rng = np.random.default_rng(5)
    p, P, N = _grasp(barrett, np.eye(3), np.zeros(3))
    u = np.array([0.8, 0.3, 0.8, 0.3, 0.8, 0.3])
    W = np.array([[0.0, 0.0, -2.0, 0.0, 0.0, 0.0], [2.0, 0.0, -2.0, 0.0, 0.0, 0.0]])
    a = servo_forces(barrett, p, P, N, 1e6, u, W)  # sticking: a determinate answer
    for _ in range(3):
        R, t = _rot(rng), rng.uniform(-0.3, 0.3, 3)
        pm = Placement(q=p.q, rotation=R, translation=t, fingers=p.fingers, residual=0.0,
                       at_limit=(), self_clearance=np.nan, reachable=True, reason="")
        F = W[:, :3] @ R.T
        Wm = np.c_[F, W[:, 3:] @ R.T + np.cross(t, F)]
        b = servo_forces(barrett, pm, P @ R.T + t, N @ R.T, 1e6, u, Wm)
        assert np.allclose(b.forces, a.forces @ R.T, atol=1e-6)
        assert np.allclose(b.torques, a.torques, atol=1e-8)
        assert np.allclose(b.friction_use, a.friction_use, rtol=1e-6)
        c = servo_forces(barrett, pm, P @ R.T + t, N @ R.T, MU, u, Wm)
        assert c.sliding[0][:1] == servo_forces(barrett, p, P, N, MU, u, W).sliding[0][:1]


def test_a_sliding_contact_ends_on_its_cone(barrett):
    """Less friction: the contacts whose sticking force leaves the cone slide, their force
    on the cone's surface, the others inside; the object still balances."""
    p, P, N = _grasp(barrett, np.eye(3), np.zeros(3))
    u = np.array([0.8, 0.3, 0.8, 0.3, 0.8, 0.3])
    w = np.array([0.0, 0.0, -6.0, 0.0, 0.0, 0.0])
    stick = servo_forces(barrett, p, P, N, 1e6, u, w[None])
    f = stick.forces[0]
    fn = np.einsum("kc,kc->k", f, N)
    ratio = np.linalg.norm(f - fn[:, None] * N, axis=1) / fn
    mu = 0.5 * (np.min(ratio) + np.max(ratio))  # between the contacts' own ratios
    sv = servo_forces(barrett, p, P, N, mu, u, w[None])
    assert sv.condition < 1e10
    sl = set(sv.sliding[0])
    assert sl and sl <= set(np.flatnonzero(ratio > mu).tolist()) and sv.held[0]
    g = sv.forces[0]
    gn = np.einsum("kc,kc->k", g, N)
    gt = np.linalg.norm(g - gn[:, None] * N, axis=1)
    for j in range(3):
        if j in sl:
            assert gt[j] == pytest.approx(mu * gn[j], rel=1e-6)
    assert np.allclose(_G(P) @ g.ravel(), -w, atol=1e-8)


def test_flags_name_only_the_wrong_pushes(barrett):
    from types import SimpleNamespace

    p, P, N = _grasp(barrett, np.eye(3), np.zeros(3))
    W = np.zeros((7, 6))
    W[:, 2] = -2.0
    sv = servo_forces(barrett, p, P, N, MU, np.full(6, 0.5), W)
    held = sv.held[1:].copy()
    held[2] = not held[2]
    sh = SimpleNamespace(labels=("+x", "-x", "+y", "-y", "+z", "-z"), held=held,
                         translation=np.full(6, 0.01), rotation=np.zeros(6))
    flags = [f for f in push_flags(sv, sh) if not f.startswith("servo model")]
    assert len(flags) == 1 and flags[0].startswith("+y: predicted")


def _locked_reference(T, P, K, u, w, lock):
    """The model with joints ``lock`` held at their range limit, written here with the
    unknowns in another order, ``(f (3k), dq (n), dp, dth)``: each contact point moves with
    the object, each free joint balances ``T f + K dq = u``, a locked one ``dq = 0``, the
    object balances ``w``."""
    k, n = len(P), T.shape[0]
    N = 3 * k + n + 6
    A, b = np.zeros((N, N)), np.zeros(N)
    fo, qo, xo = 0, 3 * k, 3 * k + n
    for j, p in enumerate(P):
        S = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
        r = slice(3 * j, 3 * j + 3)
        A[r, qo:qo + n] = T[:, r].T  # the fingertip's motion
        A[r, xo:xo + 3] = -np.eye(3)
        A[r, xo + 3:] = S  # -(dth x p) = p x dth
    for i in range(n):
        row = 3 * k + i
        if lock[i]:
            A[row, qo + i] = 1.0
        else:
            A[row, fo:fo + 3 * k] = T[i]
            A[row, qo + i] = K[i]
            b[row] = u[i]
    A[3 * k + n:, fo:fo + 3 * k] = _G(P)
    b[3 * k + n:] = -w
    z = np.linalg.solve(A, b)
    return z[:3 * k].reshape(k, 3), z[qo:qo + n]


@pytest.mark.parametrize("seed", [0, 1])
def test_a_locked_joint_holds_still_and_its_limit_carries_the_rest(barrett, seed):
    """Joints held at their range limit (``locked``): against the system written here, and
    as the limit of an ever stiffer servo on them; under random rigid motions."""
    rng = np.random.default_rng(10 + seed)
    R, t = _rot(rng), rng.uniform(-0.3, 0.3, 3)
    p, P, N = _grasp(barrett, R, t)
    u = rng.uniform(0.2, 0.6, 6)
    lock = np.zeros(6, bool)
    lock[rng.choice(6, 2, replace=False)] = True
    K = servo_gains(barrett)
    T = contact_torque_map(barrett, P, np.repeat(np.eye(3)[None], 3, axis=0), p)
    W = rng.normal(scale=[1, 1, 1, 0.05, 0.05, 0.05], size=(3, 6))
    sv = servo_forces(barrett, p, P, N, 1e6, u, W, locked=lock)
    stiff = servo_forces(barrett, p, P, N, 1e6, u, W, kp=np.where(lock, K * 1e7, K))
    for i, w in enumerate(W):
        f, dq = _locked_reference(T, P, K, u, w, lock)
        assert np.allclose(sv.forces[i], f, atol=1e-7)
        assert np.allclose(sv.torques[i][lock], u[lock])  # the servo adds nothing there
        assert np.allclose(sv.limit_torque[i][lock], (T @ f.ravel() - u)[lock], atol=1e-7)
        assert np.allclose(sv.limit_torque[i][~lock], 0.0)
        assert np.allclose(stiff.forces[i], f, atol=1e-4 * np.abs(f).max())
    free = servo_forces(barrett, p, P, N, 1e6, u, W)
    assert not np.allclose(free.forces, sv.forces, atol=1e-3)  # locking changes the answer


def test_limit_joints_are_those_at_a_range_end_the_load_pushes_into(barrett):
    """Joint 1 at its upper end, joint 4 at its lower: each read as at its limit exactly
    when the free model's deflection (from the system written here) pushes past that end."""
    from types import SimpleNamespace

    from graspopt.sim.hand_mesh_ramp import limit_joints

    lo, hi = np.asarray(barrett.joint_range, dtype=float).T
    q = np.array([1.0, hi[1], 0.8, 0.3, lo[4], 0.6])
    p = Placement(q=q, rotation=np.eye(3), translation=np.zeros(3), fingers=(0, 1, 2),
                  residual=0.0, at_limit=(), self_clearance=np.nan, reachable=True, reason="")
    tips = barrett.fingertips(q)
    n = tips.mean(axis=0) + [0.0, 0.0, 0.03] - tips
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    P = tips + barrett.tip_radii[:, None] * n
    g = SimpleNamespace(points=P, normals=n, mu=1e6)
    T = contact_torque_map(barrett, P, np.repeat(np.eye(3)[None], 3, axis=0), p)
    K = servo_gains(barrett)
    rng = np.random.default_rng(3)
    seen = set()
    for _ in range(12):
        u = rng.uniform(-0.5, 0.5, 6)
        w = rng.normal(scale=[2, 2, 2, 0.1, 0.1, 0.1])
        _, dq = _locked_reference(T, P, K, u, w, np.zeros(6, bool))
        want = np.zeros(6, bool)
        want[1], want[4] = dq[1] > 0, dq[4] < 0
        got = limit_joints(barrett, p, g, u, w)
        assert np.array_equal(got, want)
        seen.add((bool(want[1]), bool(want[4])))
    assert len(seen) >= 3  # both ends read both ways


# --- range limits as MuJoCo's soft constraint (hand_scene.limit_stiffness, LimitSprings) --


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_limit_stiffness_is_mujocos_at_rest(seed):
    """A single finger joint (hinge, or slide) pushed into its range limit by a motor
    torque, its solreflimit, solimplimit and link drawn at random: the stiffness read from
    the scene's values equals torque over penetration at rest in MuJoCo (beyond the
    impedance's width)."""
    from types import SimpleNamespace

    mujoco = pytest.importorskip("mujoco")
    from graspopt.sim.hand_scene import limit_stiffness

    rng = np.random.default_rng(seed)
    tc, zeta = rng.uniform(0.005, 0.05), rng.uniform(0.5, 2.0)
    d0, dmax = rng.uniform(0.5, 0.9), rng.uniform(0.9, 0.99)
    mass, length = rng.uniform(0.01, 0.2), rng.uniform(0.02, 0.1)
    kind = ("hinge", "slide")[seed % 2]
    xml = f"""<mujoco><compiler angle="radian"/>
    <option timestep="0.001" gravity="0 0 0" integrator="implicitfast"/>
    <worldbody><body><joint name="j" type="{kind}" axis="0 0 1" range="-0.5 0.3"
     solreflimit="{tc} {zeta}" solimplimit="{d0} {dmax} 0.001 0.5 2" damping="0.01"/>
    <geom type="capsule" fromto="0 0 0 {length} 0 0" size="0.008" mass="{mass}"/></body>
    </worldbody><actuator><motor joint="j"/></actuator></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    k = limit_stiffness(SimpleNamespace(model=m, joint_dof=np.array([0])))[0]
    d = mujoco.MjData(m)
    d.qpos[0] = 0.3
    tau = 0.01 * k  # 10 mrad (10 mm) in: beyond the width
    d.ctrl[0] = tau
    for _ in range(4000):
        mujoco.mj_step(m, d)
    assert abs(d.qvel[0]) < 1e-6
    assert tau / (d.qpos[0] - 0.3) == pytest.approx(k, rel=1e-3)


def _spring_energy(t, K, side, kl):
    """Complementary energy (J) of each joint's servo spring ``K`` with a one-sided limit
    spring ``kl`` in parallel on the ``side`` of its deflection ``t / K_eff`` (t: N m)."""
    into = side * t > 0
    return 0.5 * np.sum(t ** 2 / np.where(into, K + kl, K))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_limit_springs_minimise_the_piecewise_springs_energy(barrett, seed):
    """Joints at an upper and a lower limit as one-sided springs: the sticking forces
    balance the load and minimise the servo and limit springs' complementary energy (a
    convex piecewise quadratic, written here) over every other equilibrium; a joint is
    pushed into its limit exactly where the limit carries torque; under random rigid
    motions of the whole grasp."""
    from graspopt.sim.hand_servo import LimitSprings

    rng = np.random.default_rng(20 + seed)
    R, t = _rot(rng), rng.uniform(-0.3, 0.3, 3)
    p, P, N = _grasp(barrett, R, t)
    side = np.array([1, 0, -1, 0, 1, 0])
    kl = rng.uniform(5.0, 100.0, 6)
    lim = LimitSprings(side=side, stiffness=kl)
    u = rng.uniform(-0.3, 0.3, 6)
    W = rng.normal(scale=[2, 2, 2, 0.1, 0.1, 0.1], size=(6, 6))
    sv = servo_forces(barrett, p, P, N, 1e6, u, W, limits=lim)
    free = servo_forces(barrett, p, P, N, 1e6, u, W)
    G = _G(P)
    T = contact_torque_map(barrett, P, np.repeat(np.eye(3)[None], 3, axis=0), p)
    K = servo_gains(barrett)
    null = np.linalg.svd(G)[2][6:].T
    pushed = 0
    for i, w in enumerate(W):
        f = sv.forces[i].ravel()
        assert np.allclose(G @ f, -w, atol=1e-8)
        tj = u - T @ f  # each joint's spring torque, servo and limit together
        E = lambda x: _spring_energy(u - T @ x, K, side, kl)  # noqa: E731
        for d in rng.normal(size=(20, null.shape[1])):
            assert E(f + 1e-3 * null @ d) >= E(f) - 1e-12
        into = side * tj > 0
        pushed += int(np.sum(into))
        dq = tj / np.where(into, K + kl, K)
        assert np.allclose(sv.torques[i], u - K * dq, atol=1e-8)  # the servo's share
        assert np.allclose(sv.limit_torque[i], np.where(into, -kl * dq, 0.0), atol=1e-8)
    assert pushed > 0 and not np.allclose(free.forces, sv.forces, atol=1e-4)


def test_a_jaws_undetermined_twist_is_the_least():
    """The parallel jaw's two soft pads on nearly collinear normals: the rigid model
    leaves a self-balanced pair of torsions (and the shear couple of their misalignment)
    undetermined, since no slide twists. The answer is the limit of a compliant contact
    (each contact's motion relative to the object ``eps`` times its force and torsion,
    a regular system written here): its torsions and forces to 1e-6 of the load."""
    from graspopt.forces.joint_map import torsion_torque_map
    from graspopt.hand.protocol import contact_model_of
    from graspopt.sim.hand_servo import _tangents

    hand = go.load_hand("parallel_jaw")
    rho = contact_model_of(hand)[1]
    rng = np.random.default_rng(7)
    for _ in range(3):
        R, t = _rot(rng), rng.uniform(-0.2, 0.2, 3)
        q = np.array([0.015, 0.015])
        pl = Placement(q=q, rotation=R, translation=t, fingers=(0, 1), residual=0.0,
                       at_limit=(), self_clearance=np.nan, reachable=True, reason="")
        tips = hand.fingertips(q) @ R.T + t
        a = tips[1] - tips[0]
        a /= np.linalg.norm(a)
        tilt = R @ rng.normal(scale=0.02, size=3)  # pads a little out of line
        N = np.array([a + tilt, -a + tilt])
        N /= np.linalg.norm(N, axis=1, keepdims=True)
        P = tips + hand.tip_radii[:, None] * N
        u = np.array([15.0, 15.0]) * rng.uniform(0.8, 1.2, 2)
        w = np.r_[rng.normal(size=3), rng.normal(scale=0.02, size=3)]
        sv = servo_forces(hand, pl, P, N, 1e6, u, w[None])
        assert sv.condition > 1e10  # the rigid model is singular here
        T = contact_torque_map(hand, P, np.repeat(np.eye(3)[None], 2, axis=0), pl)
        Tt = torsion_torque_map(hand, P, np.stack([np.vstack([N[j], _tangents(N[j])])
                                                   for j in range(2)]), pl)
        f, m = _compliant_reference(T, Tt, P, N, servo_gains(hand), u, w, rho, 1e-11)
        scale = np.abs(w[:3]).max() + np.abs(u).max()
        assert np.allclose(sv.forces[0], f, atol=1e-6 * scale)
        assert np.allclose(sv.torsion[0] / rho, m / rho, atol=1e-6 * scale)


def _compliant_reference(T, Tt, P, N, K, u, w, rho, eps):
    """Sticking soft contacts with compliance ``eps`` (m/N; rad per N m times rho^2): each
    fingertip's point moves with the object plus ``eps f``, its turn about the normal
    with the object's plus ``eps m / rho^2``; joints ``T f + Tt m + K dq = u``; the object
    balances ``w``. Unknowns ``(f (3k), m (k), dq (n), dp, dth)``, solved directly."""
    k, n = len(P), T.shape[0]
    Nz = 4 * k + n + 6
    A, b = np.zeros((Nz, Nz)), np.zeros(Nz)
    mo, qo, xo = 3 * k, 4 * k, 4 * k + n
    for j, p in enumerate(P):
        S = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
        r = slice(3 * j, 3 * j + 3)
        A[r, qo:qo + n] = T[:, r].T
        A[r, xo:xo + 3] = -np.eye(3)
        A[r, xo + 3:] = S
        A[r, r] = -eps * np.eye(3)
        A[mo + j, qo:qo + n] = Tt[:, j]
        A[mo + j, xo + 3:] = -N[j]
        A[mo + j, mo + j] = -eps / rho ** 2
    for i in range(n):
        A[4 * k + i, :3 * k] = T[i]
        A[4 * k + i, mo:mo + k] = Tt[i]
        A[4 * k + i, qo + i] = K[i]
        b[4 * k + i] = u[i]
    A[xo:, :3 * k] = _G(P)
    A[xo + 3:, mo:mo + k] = N.T
    b[xo:] = -w
    z = np.linalg.solve(A, b)
    return z[:3 * k].reshape(k, 3), z[mo:mo + k]
