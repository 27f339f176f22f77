"""The servo law's rigid-contact prediction: contact forces of a hand under commanded
torques plus a joint impedance (:func:`servo_forces`), the pushes it holds
(:func:`servo_pushes`), and commanded torques that hold them (:func:`shake_torques`).

The scene's law (:mod:`graspopt.sim.hand_scene`) is ``tau = u + K_p (q_ref - q)`` about the
settled pose. A hand with more joints than its contacts' force components leave free
(every multi-joint hand here) has no rigid prediction under fixed torques: the twelve
equations of a three-finger, six-joint hand (six of equilibrium, six of torque) overdetermine
its nine force components, so the servo's deflection decides them. The torque-limited
capacity (:func:`graspopt.pipeline.hand_forces.contact_forces`) answers another question,
whether *some* torques within the limits hold a load; the executed torques are ``u`` plus
what the servo adds when the object moves, and a load along the contacts' tangents (a
push that the squeeze's friction must carry) moves nothing the servo answers.

The model (quasi-static, small motions about the placement, rigid sticking point contacts,
the servo a joint spring ``K_p``; the unknowns the object's small motion ``dx = (dp, dth)``
(m, rad, about the object frame's origin), the joints' ``dq`` and the contact forces on
the object ``f`` (N, object frame)):

    T^T dq = dp + dth x p_j          (each contact point moves with the object)
    T f + K_p dq = u                 (each joint balances its command and the servo)
    sum f_j = -F,  sum p_j x f_j = -M (the object balances the load (F, M))

with ``T`` the contact torque map at the physical contact points
(:func:`graspopt.forces.joint_map.contact_torque_map`, ``tau = T f``): a square linear
system, solved once per load. A load is predicted held when every contact presses
(``f_n > 0``), its force is inside its friction cone (``|f_t| <= mu f_n``) and every joint's
``u - K_p dq`` is within its limit; ``friction_use`` is the largest ``|f_t| / (mu f_n)``.
MuJoCo's contacts are soft (``solref`` 0.002 s: stiffer than the servo at the fingertip by
about ten times), so the model is the stiff-contact limit.

**Soft fingers** (a hand whose ``contact_model`` is ``"soft_finger"``,
:func:`graspopt.hand.protocol.contact_model_of`; the scene keeps their MJCF ``condim``):
each contact also carries a torsional moment ``m_j`` about its normal ``n_j``, sticking
like the force: ``Tt_j . dq = dth . n_j`` (the fingertip turns about the normal with the
object; ``Tt`` the torsion's joint map, :func:`graspopt.forces.joint_map.torsion_torque_map`),
``m_j`` in each joint's balance (``T f + Tt m + K_p dq = u``) and ``m_j n_j`` in the
object's moment balance; the cone is ``|(f_t, m_j / rho)| <= mu f_n`` and a sliding
contact carries no torsion (its friction spent on ``f_t``). Without the torsion two
point contacts leave the object free to turn about the line through them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..forces.joint_map import contact_torque_map, torsion_torque_map
from ..hand.protocol import contact_model_of
from .hand_scene import SERVO

__all__ = ["ServoForces", "servo_gains", "servo_forces", "servo_pushes", "shake_torques",
           "ShakeTorques", "LimitSprings", "limit_springs",
           "push_flags", "SQUEEZES", "SHAKE_MARGIN", "SINGULAR"]


def servo_gains(hand) -> np.ndarray:
    """The servo's stiffness ``K_p`` ``(n_joints,)`` (N m/rad; N/m for slides): the hand's
    torque limit over :data:`~graspopt.sim.hand_scene.SERVO`'s full-torque deflection (the
    scene's ``kp``)."""
    defl = np.where(hand.joint_slides(), SERVO["deflection_slide"], SERVO["deflection_hinge"])
    return np.asarray(hand.torque_limits, dtype=float) / defl


@dataclass(frozen=True, eq=False)
class ServoForces:
    """The servo model's answer per load (:func:`servo_forces`); rows are loads.

    Attributes
    ----------
    forces : ndarray (m, k, 3)
        Contact forces on the object (N, object frame).
    normal : ndarray (m, k)
        Their normal components (N; > 0 presses).
    friction_use : ndarray (m,)
        Largest ``|f_t| / (mu f_n)`` over the contacts (``inf`` where one pulls).
    torques : ndarray (m, n_joints)
        The joints' torques ``u - K_p dq`` (N m; N for slides).
    torque_use : ndarray (m,)
        Largest ``|tau_i| / tau_max,i``.
    motion : ndarray (m, 6)
        The object's small motion ``(dp, dth)`` (m, rad).
    held : ndarray (m,) of bool
        An equilibrium found (the system solved), every contact pressing, at least one
        sticking and inside its cone (the sliding ones on theirs), every joint within its
        limit.
    condition : float
        The equilibrated system's condition number (large: a motion no contact and no
        joint resists).
    sliding : tuple of tuple of int
        Per load, the contacts that slide (their sticking force outside the cone).
    torsion : ndarray (m, k) or None
        Soft fingers: the torsional moments on the object about each inward normal (N m).
    limit_torque : ndarray (m, n_joints) or None
        The torque the range limit carries on each ``locked`` joint (N m; 0 elsewhere).
    """

    forces: np.ndarray
    normal: np.ndarray
    friction_use: np.ndarray
    torques: np.ndarray
    torque_use: np.ndarray
    motion: np.ndarray
    held: np.ndarray
    condition: float
    sliding: tuple = ()
    torsion: np.ndarray | None = None
    limit_torque: np.ndarray | None = None


def _system(T: np.ndarray, P: np.ndarray, kp: np.ndarray, Tt: np.ndarray | None = None,
            Nn: np.ndarray | None = None, locked: np.ndarray | None = None) -> np.ndarray:
    """The model's matrix over ``z = (dx (6), dq (n), f (3k)[, m (k)])`` (module docstring;
    ``Tt`` ``(n, k)`` the torsion's joint map and ``Nn`` the normals, soft fingers); a
    ``locked`` joint's torque row is ``dq_i = 0`` instead (its range limit holds it)."""
    n, k = T.shape[0], len(P)
    N = 6 + n + (3 if Tt is None else 4) * k
    A = np.zeros((N, N))
    for j, p in enumerate(P):
        r = slice(3 * j, 3 * j + 3)
        A[r, 0:3] = -np.eye(3)
        A[r, 3:6] = np.array([[0, p[2], -p[1]], [-p[2], 0, p[0]], [p[1], -p[0], 0]])
        A[r, 6:6 + n] = T[:, r].T
        c = 6 + n + 3 * j
        A[3 * k + n:3 * k + n + 3, c:c + 3] = np.eye(3)
        A[3 * k + n + 3:3 * k + n + 6, c:c + 3] = -A[r, 3:6]  # [p]_x f
    A[3 * k:3 * k + n, 6:6 + n] = np.diag(kp)
    A[3 * k:3 * k + n, 6 + n:6 + n + 3 * k] = T
    if Tt is not None:  # the torsions: sticking rows, the joints' and the moments' shares
        m0, r0 = 6 + n + 3 * k, 3 * k + n + 6
        A[3 * k:3 * k + n, m0:] = Tt
        A[3 * k + n + 3:3 * k + n + 6, m0:] = Nn.T
        A[r0:, 6:6 + n] = Tt.T
        A[r0:, 3:6] = Nn  # the sign of the rows above: their dth is minus the object's turn
    for i in np.flatnonzero(np.zeros(n, bool) if locked is None else locked):
        A[3 * k + i] = 0.0
        A[3 * k + i, 6 + i] = 1.0
    return A


def _tangents(n: np.ndarray) -> np.ndarray:
    """Two unit tangents ``(2, 3)`` orthogonal to the unit normal ``n``."""
    a = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    return np.array([t1, np.cross(n, t1)])


def _solve(A: np.ndarray, rhs: np.ndarray, k: int, n: int, Nn: np.ndarray, mu: np.ndarray,
           sliding: dict, rho: float = 1.0) -> np.ndarray:
    """One load's solution with the contacts of ``sliding`` (``{j: unit tangent}``) sliding:
    their two tangential compatibility rows replaced by ``f_t = mu f_n t``; the internal
    forces the rigid model leaves undetermined the least (:func:`_least_internal`)."""
    A = A.copy()
    _solve_rows(A, k, n, Nn, mu, sliding)
    r, c = _scales(A)
    As = A * r[:, None] * c
    z = c * np.linalg.lstsq(As, r * rhs, rcond=None)[0]
    return _least_internal(As, c, z, k, n, rho)


def _least_internal(As: np.ndarray, c: np.ndarray, z: np.ndarray, k: int, n: int,
                    rho: float) -> np.ndarray:
    """``z`` with its undetermined internal forces the least.

    Where the equilibrated matrix ``As`` (columns scaled by ``c``) is singular beyond
    :data:`SINGULAR`, its null vectors that carry contact forces are internal forces
    that no equation of the rigid model decides: a self-balanced pair of torsions about
    two nearly collinear normals with the shear couple their misalignment needs (a jaw of
    two slides with soft pads, which no joint twists), or forces no joint's deflection
    sees. Along the null vectors that move nothing (no object motion, no joint
    deflection) the component is chosen to make ``sum |f_j|^2 + (m_j / rho)^2`` (N^2)
    least, the limit of a regularised (compliant) contact solve such as MuJoCo's; a null
    vector that moves something (a mechanism, e.g. after contacts slide) is left as the
    least-squares solve gives it. A regular matrix's solution is returned unchanged.
    """
    _, S, Vt = np.linalg.svd(As)
    if S[-1] > S[0] / SINGULAR:
        return z
    V = Vt[S <= S[0] / SINGULAR].T  # null vectors (scaled)
    _, Sm, Qt = np.linalg.svd(V[:6 + n], full_matrices=True)  # those moving nothing
    rank = int(np.sum(Sm > 1e-8))
    if rank == V.shape[1]:
        return z
    N = c[:, None] * (V @ Qt[rank:].T)  # pure internal forces, in the model's units
    w = np.zeros(len(z))
    w[6 + n:6 + n + 3 * k] = 1.0
    w[6 + n + 3 * k:] = 1.0 / rho ** 2
    Nw = N * w[:, None]
    a = np.linalg.lstsq(N.T @ Nw, -(Nw.T @ z), rcond=None)[0]
    return z + N @ a


def _scales(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Row and column scales equilibrating ``A`` (metres, radians and newtons mixed)."""
    r = 1.0 / np.maximum(np.max(np.abs(A), axis=1), 1e-300)
    c = 1.0 / np.maximum(np.max(np.abs(A * r[:, None]), axis=0), 1e-300)
    return r, c


def _solve_rows(A: np.ndarray, k: int, n: int, Nn: np.ndarray, mu: np.ndarray,
                sliding: dict) -> None:
    """Write the sliding contacts' rows into ``A`` in place (:func:`_solve`); a soft
    finger's sliding contact carries no torsion (``m_j = 0``)."""
    soft = A.shape[0] == 6 + n + 4 * k
    for j, t in sliding.items():
        if soft:
            A[3 * k + n + 6 + j] = 0.0
            A[3 * k + n + 6 + j, 6 + n + 3 * k + j] = 1.0
        c = 6 + n + 3 * j
        tb = _tangents(Nn[j])
        rows = A[3 * j:3 * j + 3].copy()
        A[3 * j] = Nn[j] @ rows
        for a in (1, 2):
            A[3 * j + a] = 0.0
            A[3 * j + a, c:c + 3] = tb[a - 1] - mu[j] * (tb[a - 1] @ t) * Nn[j]


def _residual(A, z, rhs, k, n, Nn, mu, sliding) -> float:
    """How far ``z`` is from solving the system with ``sliding`` (a singular one: no
    equilibrium, the object moves freely)."""
    B = A.copy()
    _solve_rows(B, k, n, Nn, mu, sliding)
    r, _ = _scales(B)
    return float(np.max(np.abs(r * (B @ z - rhs))) / (1.0 + np.max(np.abs(r * rhs))))


def _use(f: np.ndarray, Nn: np.ndarray, mu: np.ndarray, m: np.ndarray | None = None,
         rho: float = 1.0) -> tuple:
    """Normal forces, tangential forces and friction use ``|(f_t[, m / rho])| / (mu f_n)``."""
    fn = np.einsum("kc,kc->k", f, Nn)
    ftv = f - fn[:, None] * Nn
    ft = np.linalg.norm(ftv, axis=1)
    if m is not None:
        ft = np.hypot(ft, m / rho)
    with np.errstate(divide="ignore", invalid="ignore"):
        use = np.where(fn > 0, ft / (mu * fn), np.inf)
    return fn, ftv, use


@dataclass(frozen=True, eq=False)
class LimitSprings:
    """Joints resting on a range limit, each a one-sided spring (:func:`servo_forces`).

    Attributes
    ----------
    side : ndarray (n_joints,) of int
        ``+1`` at the upper end of its range, ``-1`` at the lower, ``0`` not at a limit.
    stiffness : ndarray (n_joints,)
        The limit's stiffness once pushed into it (N m/rad; N/m for slides; MuJoCo's,
        :func:`graspopt.sim.hand_scene.limit_stiffness`).
    """

    side: np.ndarray
    stiffness: np.ndarray


def limit_springs(hand, placement, stiffness: object, tol: float = 1e-4) -> LimitSprings:
    """The joints of ``placement`` within ``tol`` (rad; m for slides) of an end of their
    range, as one-sided springs of ``stiffness`` ``(n_joints,)`` (N m/rad; N/m)."""
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    q = np.asarray(placement.q, dtype=float)
    side = np.where(q >= hi - tol, 1, np.where(q <= lo + tol, -1, 0))
    kl = np.broadcast_to(np.asarray(stiffness, dtype=float), q.shape).copy()
    return LimitSprings(side=np.where(kl > 0, side, 0).astype(int), stiffness=kl)


def _sliding_solve(A: np.ndarray, rhs: np.ndarray, k: int, n: int, Nn: np.ndarray,
                   muv: np.ndarray, use_of, rho: float = 1.0) -> tuple:
    """One load's sticking solve, then the contact farthest outside its cone released to
    slide, one a round (at most ``k``): ``(z, sliding, sticking friction use)``."""
    sliding: dict = {}
    z = _solve(A, rhs, k, n, Nn, muv, sliding, rho)
    fu = float(np.max(use_of(z)[2]))
    for _ in range(k):
        fn, ftv, use = use_of(z)
        over = np.where([j not in sliding and fn[j] > 0 for j in range(k)], use, 0.0)
        if not np.max(over) > 1.0:
            break
        j = int(np.argmax(over))  # the most loaded contact slides first
        sliding[j] = ftv[j] / max(np.linalg.norm(ftv[j]), 1e-300)
        z = _solve(A, rhs, k, n, Nn, muv, sliding, rho)
    return z, sliding, fu


# size: the limit springs' active set around the sliding solve, per load
def servo_forces(hand, placement, points: object, normals: object, mu: object,
                 torques: object, loads: object, kp: object = None,
                 locked: object = None, limits: LimitSprings | None = None) -> ServoForces:
    """The servo model's contact forces for each load (module docstring).

    The contact whose sticking force is farthest outside its cone slides (its tangential
    force ``mu f_n`` along its sticking direction, its tangential motion free) and the load
    is solved again, one contact a round, until none is outside (at most ``k`` rounds).

    Parameters
    ----------
    hand : Hand
    placement : Placement
        The hand on the contacts (object frame).
    points, normals : array_like (k, 3)
        Contact points (m) and inward unit normals, object frame.
    mu : float or array_like (k,)
        Friction coefficients.
    torques : array_like (n_joints,)
        The commanded torques ``u`` (N m; N for slides).
    loads : array_like (m, 6)
        External wrenches on the object (N, N m about the object frame's origin).
    kp : array_like (n_joints,), optional
        Servo stiffness (default :func:`servo_gains`).
    locked : array_like (n_joints,) of bool, optional
        Joints held at their range limit (``dq_i = 0``: the limit's constraint carries
        ``(T f)_i - u_i``, ``limit_torque``; the servo gives ``u_i``). Default none.
    limits : LimitSprings, optional
        Joints resting on a range limit as one-sided springs (:func:`limit_springs`): a
        joint whose deflection goes into its limit (``side * dq > 0``) is resisted by the
        servo and the limit's stiffness in parallel (``T f + (K_p + K_l) dq = u``), one
        going out of it by the servo alone; the active set is found per load on the
        sticking solve (a complementarity: at most ``n_joints + 1`` rounds), then kept
        through the sliding rounds above. ``limit_torque`` is then ``-K_l dq`` on the
        active joints. Default none.

    Returns
    -------
    ServoForces
        ``friction_use`` of the sticking solution; ``held`` of the final one (every
        contact pressing, the sticking ones inside their cones, at least one sticking,
        every joint within its limit); ``sliding`` the contacts that slide.
    """
    P = np.asarray(points, dtype=float)
    Nn = np.asarray(normals, dtype=float)
    Nn = Nn / np.linalg.norm(Nn, axis=1, keepdims=True)
    k = len(P)
    muv = np.broadcast_to(np.asarray(mu, dtype=float), (k,)).copy()
    u = np.asarray(torques, dtype=float)
    W = np.atleast_2d(np.asarray(loads, dtype=float))
    K = servo_gains(hand) if kp is None else np.asarray(kp, dtype=float)
    T = contact_torque_map(hand, P, np.repeat(np.eye(3)[None], k, axis=0), placement)
    n = T.shape[0]
    model, rho = contact_model_of(hand)
    soft = model == "soft_finger"
    Tt = (torsion_torque_map(hand, P, np.stack([np.vstack([Nn[j], _tangents(Nn[j])])
                                                for j in range(k)]), placement)
          if soft else None)
    lock = np.zeros(n, bool) if locked is None else np.asarray(locked, dtype=bool)
    side = np.zeros(n, int) if limits is None else np.asarray(limits.side, dtype=int)
    kl = np.zeros(n) if limits is None else np.asarray(limits.stiffness, dtype=float)
    cache: dict = {}

    def system(active: np.ndarray) -> np.ndarray:
        key = tuple(np.flatnonzero(active))
        if key not in cache:
            cache[key] = _system(T, P, K + np.where(active, kl, 0.0), Tt, Nn, lock)
        return cache[key]

    none = np.zeros(n, bool)
    A = system(none)
    fs = slice(6 + n, 6 + n + 3 * k)

    def use_of(z: np.ndarray) -> tuple:
        return _use(z[fs].reshape(k, 3), Nn, muv, z[6 + n + 3 * k:] if soft else None, rho)

    m = len(W)
    F, Z = np.zeros((m, k, 3)), np.zeros((m, A.shape[0]))
    fu, held, slide = np.zeros(m), np.zeros(m, bool), []
    act_all = np.zeros((m, n), bool)
    lim = np.asarray(hand.torque_limits, dtype=float)
    for i in range(m):
        rhs = np.zeros(A.shape[0])
        rhs[3 * k:3 * k + n] = np.where(lock, 0.0, u)
        rhs[3 * k + n:3 * k + n + 6] = -W[i]
        active = none
        for _ in range(n + 1 if side.any() else 0):  # the limits the sticking solve
            # pushes into, to a fixed set
            z = _solve(system(active), rhs, k, n, Nn, muv, {}, rho if soft else 1.0)
            new = (side != 0) & (side * z[6:6 + n] > 0) & ~lock
            if np.array_equal(new, active):
                break
            active = new
        z, sliding, fu[i] = _sliding_solve(system(active), rhs, k, n, Nn, muv, use_of,
                                           rho if soft else 1.0)
        fn, _, use = use_of(z)
        tau_i = u - z[6:6 + n] * K
        solved = _residual(system(active), z, rhs, k, n, Nn, muv, sliding) <= 1e-8
        stick = [j for j in range(k) if j not in sliding]
        # every contact sliding: nothing holds the object's slide through the grasp
        held[i] = bool(solved and stick and np.all(fn > 0) and np.all(use[stick] <= 1.0 + 1e-9)
                       and np.all(np.abs(tau_i) <= lim))
        F[i], Z[i], act_all[i] = z[fs].reshape(k, 3), z, active
        slide.append(tuple(sorted(sliding)))
    fn = np.einsum("mkc,kc->mk", F, Nn)
    tau = u - Z[:, 6:6 + n] * K
    joint = F.reshape(m, -1) @ T.T + (Z[:, 6 + n + 3 * k:] @ Tt.T if soft else 0.0)
    limit_tau = np.where(lock, joint - u, 0.0) - np.where(act_all, kl * Z[:, 6:6 + n], 0.0)
    return ServoForces(forces=F, normal=fn, friction_use=fu, torques=tau,
                       torque_use=np.max(np.abs(tau) / lim, axis=1), motion=Z[:, :6],
                       held=held, condition=float(np.linalg.cond(A * _scales(A)[0][:, None]
                                                                 * _scales(A)[1])),
                       sliding=tuple(slide), torsion=Z[:, 6 + n + 3 * k:] if soft else None,
                       limit_torque=limit_tau)


def servo_pushes(hand, placement, grasp, torques: object, mass: float, com: object,
                 accel: float, weight: float, kp: object = None) -> ServoForces:
    """:func:`servo_forces` for the shake's loads: row 0 the weight alone, rows 1..6 the
    weight plus ``mass * accel`` (N) along ``+x, -x, +y, -y, +z, -z`` (object frame), all
    at the centre of mass ``com`` (m, (3,), object frame); ``weight`` (N) along ``-z``."""
    from .shake import shake_directions

    F = np.array([0.0, 0.0, -weight])
    F = np.r_[[F], F + mass * accel * shake_directions()]
    W = np.c_[F, np.cross(np.asarray(com, dtype=float), F)]
    return servo_forces(hand, placement, grasp.points, grasp.normals, grasp.mu, torques, W,
                        kp)


#: The squeezes :func:`shake_torques` tries: each fingertip's largest normal force, as
#: multiples of the weight (unitless), in turn.
SQUEEZES = tuple(float(x) for x in 0.25 * np.sqrt(2.0) ** np.arange(15))
#: The friction use (unitless) the servo model must stay within on every shake load for
#: :func:`shake_torques` to stop at a squeeze (MuJoCo's soft contacts creep near 1).
SHAKE_MARGIN = 0.8


@dataclass(frozen=True, eq=False)
class ShakeTorques:
    """Commanded torques for the shake (:func:`shake_torques`).

    Attributes
    ----------
    feasible : bool
        A squeeze within the joint limits under which the model holds the weight.
    torques : ndarray (n_joints,) or None
        The torques (N m; N for slides).
    squeeze : float
        Its largest normal force per fingertip (N).
    model : ServoForces or None
        The servo model's answer for them (row 0 the weight, rows 1..6 the pushes).
    reason : str
        Why not feasible.
    """

    feasible: bool
    torques: np.ndarray | None
    squeeze: float
    model: ServoForces | None
    reason: str = ""


# size: the squeezes in turn, each solved, mapped, predicted and compared with the best
def shake_torques(hand, placement, grasp, mass: float, com: object, accel: float,
                  weight: float, margin: float = SHAKE_MARGIN,
                  solver: str | None = None) -> ShakeTorques:
    """Commanded torques for the shake: the least squeeze under which the servo model
    holds the weight and every push.

    For each largest normal force ``s`` of :data:`SQUEEZES` (times the weight), the forces
    ``f_s`` holding the weight with the largest margin inside every friction cone, no
    fingertip pressing more than ``s`` (the ``"margin"`` problem of
    :func:`graspopt.forces.mesh.build_mesh_problem`), give ``u = T f_s``; the servo model
    then gives exactly ``f_s`` under the weight and, for each push, ``f_s`` plus the
    push's share (:func:`servo_pushes`). The first ``s`` under which the model holds all
    seven loads with every sticking friction use within ``margin`` is taken; else the one
    holding the most loads (then the least friction use) within every joint's limit.
    Every squeeze is tried in increasing order, those whose commanded torques ``u``
    exceed a joint's limit skipped (the torques do not grow monotonically with the
    squeeze); a push under which the servo's torques pass a limit is a push not held,
    not a squeeze refused.
    Infeasible (a result) when none holds the weight within the limits.
    """
    import dataclasses

    from ..forces.mesh import build_mesh_problem, read_forces

    k = len(grasp.points)
    T = contact_torque_map(hand, grasp.points, np.repeat(np.eye(3)[None], k, axis=0),
                           placement)
    model, rho = contact_model_of(hand)
    if model == "soft_finger":  # the margin problem with the torsions, u = T f + Tt m
        grasp = dataclasses.replace(grasp, model=model, torsion_radius=rho)
        nrm = np.asarray(grasp.normals, dtype=float)
        Tt = torsion_torque_map(hand, grasp.points, np.stack(
            [np.vstack([nrm[j], _tangents(nrm[j])]) for j in range(k)]), placement)
    w0 = np.r_[0.0, 0.0, -weight, np.cross(np.asarray(com, dtype=float),
                                           [0.0, 0.0, -weight])]
    lim = np.asarray(hand.torque_limits, dtype=float) * (1.0 + 1e-9)
    best, key_best = None, None
    for share in SQUEEZES:
        fp = build_mesh_problem(grasp, w0, objective="margin", f_max=share * weight)
        res = fp.prepare(solver).solve()
        if not res.optimal:
            continue
        fx, tors = read_forces(fp, res.x)[:2]
        u = T @ np.asarray(fx, dtype=float).ravel() + (0.0 if tors is None else Tt @ tors)
        if np.any(np.abs(u) > lim):
            continue  # commanded torques beyond a limit (a larger squeeze may need less)
        sv = servo_pushes(hand, placement, grasp, u, mass, com, accel, weight)
        key = (-int(np.sum(sv.held)), float(np.max(sv.friction_use)))
        if sv.held[0] and (key_best is None or key < key_best):
            best, key_best = ShakeTorques(True, u, share * weight, sv), key
        if np.all(sv.held) and key[1] <= margin:
            break
    if best is None:
        return ShakeTorques(False, None, float("nan"), None,
                            "no squeeze within the joint limits under which the servo model "
                            "holds the weight")
    return best


#: The servo model's condition number beyond which its forces are not trusted (a motion of
#: the object that no contact and no joint resists, e.g. two point contacts' common axis).
SINGULAR = 1e10


def push_flags(sv: ServoForces, shake) -> tuple:
    """Why the servo model's prediction of a push is wrong (one line per such push) or
    untrusted: ``sv`` :func:`servo_pushes`' (row 0 the weight), ``shake`` the
    :class:`~graspopt.sim.shake.ShakeResult` it predicts."""
    out = []
    if sv.condition > SINGULAR:
        out.append(f"servo model near-singular (condition {sv.condition:.2g}): a motion no "
                   "contact and no joint resists; its predictions are not trusted")
    for i, lab in enumerate(shake.labels):
        pred, held, r = bool(sv.held[i + 1]), bool(shake.held[i]), i + 1
        if pred == held:
            continue
        moved = f"moved {shake.translation[i] * 1e3:.3g} mm, turned " \
                f"{np.degrees(shake.rotation[i]):.3g} deg"
        why = (f"sticking friction use {sv.friction_use[r]:.3g}, contacts "
               f"{list(sv.sliding[r])} sliding" if sv.sliding[r] else
               f"friction use {sv.friction_use[r]:.3g}")
        if np.any(sv.normal[r] <= 0):
            why += f", contacts {np.flatnonzero(sv.normal[r] <= 0).tolist()} lifting off"
        if sv.torque_use[r] > 1:
            why += f", a servo saturated ({sv.torque_use[r]:.3g} of its limit)"
        out.append(f"{lab}: predicted {'held' if pred else 'lost'} ({why}) but "
                   f"{'held' if held else 'lost'} ({moved})")
    return tuple(out)
