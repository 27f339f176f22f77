"""Any hand on a mesh in MuJoCo: a load ramped along the weight (or any 3-D force direction)
under fixed commanded torques and the servo, until slip, against the servo model.

:func:`hand_mesh_ramp` runs :func:`graspopt.sim.slip.slip_test` (by default with the
MDH's cone protocol below; ``protocol="motion"``: the simulation layer's default criterion,
1 mm of motion or a fingertip or the object sliding per unit of load) on a
hand scene of a mesh (:func:`graspopt.sim.hand_mesh.simulate_hand_mesh`'s): the grasp
settled as there (the object welded while the commanded torques ramp in over 0.1 s, then
free under its weight to 0.3 s, the servo's reference set to the settled pose;
``reference="placement"``: put back at the placement), settled again for 0.3 s (the slip
test's own settling, the torques held; the reference set again, or kept), and from there,
where motion is measured, the load
``W_0 + s d``
applied at the centre of mass (``W_0`` the weight along the mesh frame's ``-z``, ``d`` a
unit force), ``s`` ramped fast to 60 % of the prediction and slowly beyond, the torques
held. Slip is detected by the MDH's protocol (:data:`RAMP_OPTS`, the simulation layer's
:data:`~graspopt.sim.slip.CONE_RAMP`): where a fingertip's MuJoCo force reaches 99 % of
its friction cone, the motion checks loosened to catch a fall (5 mm; 30 mm per predicted
load), since a motion threshold reads creep under a large squeeze as slip
(``benchmarks/results/ycb3d_ramp_limits.md``). The answer is the load along ``d`` at
slip in weights, ``(W_0 . d + s) / (m g)``: for the weight ramp (``d = -z``) the
multiple of the weight the grasp lets go at, as the MDH's mesh route reports it
(``benchmarks/ycb3d_shake.py:weight_ramp``).

The prediction (:func:`servo_ramp_scale`) is the servo model's
(:func:`graspopt.sim.hand_servo.servo_forces`: rigid sticking contacts, a contact sliding
where its force leaves its cone, the joints springs about the placement, a joint
resting on a range limit a one-sided spring of MuJoCo's limit stiffness computed from
the scene's ``solreflimit``, ``solimplimit`` and the joint's ``dof_invweight0``,
:func:`graspopt.sim.hand_scene.limit_stiffness`), at the same commanded torques: the load
``W_0 + s d`` doubled from ``s = m g / 8`` until the model loses it, then bisected to a
relative 1e-4 between the last held and the first lost.
Lost (``criterion="cone"``, the default, the event the detector reads) where a contact's
sticking force first reaches its cone; ``criterion="held"`` continues past it with that
contact sliding (:func:`~graspopt.sim.hand_servo.servo_forces`' ``held``), which the
small-motion model answers with motions of centimetres and tens of degrees
(``benchmarks/results/hand_ramp_diag.md``): outside its range, so not the prediction. Not
the torque-limited fixed-torque LP (:func:`graspopt.sim.predict.fixed_torque_scale_6d`,
the MDH's): a hand with more joints than its contacts' force components leave free has
no rigid prediction under fixed torques (its torque equations overdetermine the forces,
:mod:`graspopt.sim.hand_servo`), and the servo's deflection, which the model carries,
decides them. A model loss at ``s`` is any of: a contact lifting off, a sticking force
outside its cone with every contact sliding, a joint beyond its limit, no equilibrium;
the first loss found along the doubling is the prediction (the held set need not be an
interval in ``s``).

A simulated multiple more than :data:`RAMP_AGREE` from the predicted one carries flags
naming its causes (:func:`ramp_flags`, in ``HandRamp.flags`` and the report's line):
creep under the weight before the ramp (the second settling moved the object more than
:data:`CREEP`), extra contacts (links or the palm on the object during the ramp), tips
starting inside the mesh's pieces (deeper than :data:`TIP_DEPTH`), joints at a range
limit that the load pushes into (MuJoCo's soft limit carries torque the model gives the
servo; the prediction models it as MuJoCo's soft limit, the model without the limit and
with the joints locked, ``servo_forces(locked=)``, are given beside, and the flag is
raised only where the simulated multiple lies within their span and that span exceeds
:data:`RAMP_AGREE`), a
fingertip at its cone in MuJoCo under the weight alone as the ramp starts (the model's
below it: the cone detector reads slip at once), MuJoCo's fingertip contacts as the ramp
starts not the model's (the same model on MuJoCo's contact points and normals then,
force-weighted per fingertip, lands within :data:`RAMP_AGREE` of the simulated multiple
where the model on the route's contacts does not: CoACD's pieces are not the mesh, and
their faces turn the normals by a few degrees), and the model outside its small-motion
range (its predicted motion of the centre of mass at the
limit, the translation plus the arc at the half-size, beyond :data:`MODEL_MOTION`); none
of them: ``unexplained``. The thresholds were chosen on the four grasps of
``hand_ramp_diag.md`` and checked on the rest of ``hands_ycb_ramp.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array, as_choice, as_scalar
from ..errors import InvalidInputError
from .shake import G
from .slip import CONE_RAMP, SlipResult, slip_test, tip_cone_use

__all__ = ["HandRamp", "servo_ramp_scale", "hand_mesh_ramp", "ramp_flags", "limit_joints",
           "WEIGHT_DOWN", "RAMP_TOL", "RAMP_OPTS", "RAMP_AGREE", "CREEP", "TIP_DEPTH",
           "MODEL_MOTION", "LIMIT_TOL", "START_USE"]

#: The weight ramp's direction: a unit force along the mesh frame's ``-z``.
WEIGHT_DOWN = np.array([0.0, 0.0, -1.0])
#: Relative tolerance of :func:`servo_ramp_scale`'s bisection (unitless).
RAMP_TOL = 1e-4
#: The slip detector's options (:func:`~graspopt.sim.slip.slip_test`): the MDH's.
RAMP_OPTS = dict(CONE_RAMP)
#: The ramp's smallest scale, in weights (unitless): the load it ramps is paced and
#: ended (``stop`` times the scale) by the predicted added load or this, the larger.
RAMP_FLOOR = 1.0
#: The agreement a ramp is held to: ``|simulated / predicted - 1|`` (unitless), the MDH's.
RAMP_AGREE = 0.10
#: Creep flagged: the object's motion in the second settling under its weight (m).
CREEP = 0.5e-3
#: Tips flagged as starting inside the mesh's pieces beyond this depth (m).
TIP_DEPTH = 2e-3
#: The model's small-motion range: its centre of mass motion at the limit (m).
MODEL_MOTION = 5e-3
#: A joint within this of its range's end is at its limit (rad; m for slides).
LIMIT_TOL = 1e-4
#: A fingertip at its cone as the ramp starts: MuJoCo's cone use at least this (the
#: detector's, :data:`RAMP_OPTS`), the model's below it.
START_USE = CONE_RAMP["cone_use"]


@dataclass(frozen=True, eq=False)
class HandRamp:
    """One ramp of a hand on a mesh (:func:`hand_mesh_ramp`).

    Attributes
    ----------
    direction : ndarray (3,)
        The ramped unit force ``d`` (mesh frame), at the centre of mass.
    weight : float
        The object's weight ``m g`` (N), on throughout along ``-z``.
    slip : SlipResult or None
        The simulated ramp (``predicted`` and ``simulated`` the added load ``s``, N);
        ``None`` when not run (``reason``).
    predicted_s : float
        The servo model's added load at its first loss (N; 0: it loses the weight alone,
        ``inf``: held up to ``2**20`` weights).
    reason : str
        Why the ramp was not simulated.
    flags : tuple of str
        Why the simulated multiple is more than :data:`RAMP_AGREE` from the predicted
        (:func:`ramp_flags`); empty when it is within.
    diagnosis : dict or None
        What the flags read: ``settled_motion``, ``tip_depth``, ``model_motion`` (m),
        ``extra`` (geom names), ``limit_joints`` (names), ``locked``, ``predicted`` and
        ``held`` (the model's multiples with those joints locked, as predicted and with
        sliding contacts, in weights), ``free`` (without the range limits),
        ``start_cone_use``, ``model_start_use`` and ``model_start_motion`` (m, the
        model's motion of the centre of mass under the weight alone), ``simulated``
        (weights, ``inf`` when censored), ``contacts_model`` (weights: the model on
        MuJoCo's fingertip contacts as the ramp starts; nan where a fingertip touches
        nothing), ``contact_offset`` (m) and ``normal_offset`` (rad), the largest
        distance and angle between those contacts and the model's (:func:`ramp_flags`).
    protocol : str
        ``"cone"`` or ``"motion"`` (:func:`hand_mesh_ramp`).
    """

    direction: np.ndarray
    weight: float
    slip: SlipResult | None
    predicted_s: float
    reason: str = ""
    flags: tuple = ()
    diagnosis: dict | None = None
    protocol: str = "cone"

    @property
    def base(self) -> float:
        """The weight's share along ``d``, in weights (1 for the weight ramp)."""
        return float(WEIGHT_DOWN @ self.direction)

    @property
    def predicted(self) -> float:
        """The predicted load along ``d`` at slip, in weights (unitless)."""
        return self.base + self.predicted_s / self.weight

    @property
    def simulated(self) -> float:
        """The simulated load along ``d`` at slip, in weights (``inf``: held to the end of
        the ramp, :attr:`censored`; nan: not run)."""
        if self.slip is None:
            return float("nan")
        return self.base + self.slip.simulated / self.weight

    @property
    def censored(self) -> bool:
        """The ramp reached its upper end (``stop`` times the ramp's scale: the predicted
        added load or :data:`RAMP_FLOOR` weights, whichever is larger; where the model
        loses the weight alone, that floor or the model's load with sliding contacts;
        :data:`~graspopt.sim.slip.SLIP_DEFAULTS`) with no slip: the simulated multiple
        is only known to be at least :attr:`held_to`."""
        return self.slip is not None and self.slip.trigger == "none"

    @property
    def held_to(self) -> float:
        """The load along ``d`` at the ramp's last step, in weights (nan: not run): the
        simulated multiple's lower bound where the ramp is :attr:`censored`."""
        if self.slip is None:
            return float("nan")
        return self.base + self.slip.max_load / self.weight

    @property
    def error(self) -> float:
        """``simulated / predicted - 1`` of the multiples (nan: not run or no prediction);
        for a :attr:`censored` ramp the lower bound ``held_to / predicted - 1`` (the miss
        is at least that)."""
        p = self.predicted
        if self.slip is None or not (np.isfinite(p) and p > 0):
            return float("nan")
        return (self.held_to if self.censored else self.simulated) / p - 1.0

    @property
    def trigger(self) -> str:
        """The slip detector's trigger (``"not run"`` when not simulated)."""
        return "not run" if self.slip is None else self.slip.trigger

    def describe(self) -> str:
        """The ramp in words: the simulated and predicted multiples, the error and the
        trigger; a :attr:`censored` one as held to the ramp's end, the error its bound."""
        if self.slip is None:
            return f"not simulated ({self.reason}; predicted {self.predicted:.4g} weights)"
        if self.censored:
            return (f"held to the ramp's end {self.held_to:.4g} / predicted "
                    f"{self.predicted:.4g} weights (at least {self.error:+.1%}, no slip)")
        return (f"simulated {self.simulated:.4g} / predicted {self.predicted:.4g} weights "
                f"({self.error:+.1%}, {self.trigger})")

    def to_dict(self) -> dict:
        """Plain numbers (the shared encoder's input)."""
        return {"direction": self.direction, "weight": self.weight,
                "predicted": self.predicted, "simulated": self.simulated,
                "error": self.error, "trigger": self.trigger, "reason": self.reason,
                "censored": self.censored, "held_to": self.held_to,
                "flags": list(self.flags), "diagnosis": self.diagnosis,
                "protocol": self.protocol}


def _unit(direction: object) -> np.ndarray:
    """``direction`` (3,) normalised; ``InvalidInputError`` naming it when it is zero."""
    d = as_array("direction", direction, (3,))
    n = float(np.linalg.norm(d))
    if not n > 0:
        raise InvalidInputError("direction: the ramped force's direction must be non-zero")
    return d / n


def _loads(weight: float, d: np.ndarray, com: np.ndarray, s: np.ndarray) -> np.ndarray:
    """The wrenches ``W_0 + s d`` (m, 6) at ``com`` about the mesh frame's origin."""
    F = weight * WEIGHT_DOWN + np.asarray(s, dtype=float)[:, None] * d
    return np.c_[F, np.cross(com, F)]


def servo_ramp_scale(hand, placement, grasp, torques: object, direction: object,
                     mass: float, com: object, kp: object = None,
                     tol: float = RAMP_TOL, criterion: str = "cone",
                     locked: object = None, limits: object = None) -> float:
    """The servo model's added load ``s`` (N) along ``direction`` on top of the weight at
    which it first loses the grasp (module docstring).

    Parameters
    ----------
    hand : Hand
    placement : Placement
        The hand on ``grasp``'s contacts (mesh frame).
    grasp : Grasp3D
        The contacts (m), inward normals and friction.
    torques : array_like (n_joints,)
        Commanded torques (N m; N for slides).
    direction : array_like (3,)
        The ramped force's direction (normalised here), at ``com``.
    mass : float
        Object mass (kg); the weight ``m g`` along ``-z``.
    com : array_like (3,)
        Centre of mass (m, mesh frame).
    kp : array_like (n_joints,), optional
        Servo stiffness (default the scene's, :func:`~graspopt.sim.hand_servo.servo_gains`).
    tol : float
        Relative tolerance of the bisection.
    criterion : {"cone", "held"}
        Lost where a sticking force first reaches its cone, or where the model with
        sliding contacts loses it (module docstring).
    locked : array_like (n_joints,) of bool, optional
        Joints held at their range limit (:func:`~graspopt.sim.hand_servo.servo_forces`).
    limits : LimitSprings, optional
        Joints resting on a range limit as one-sided springs
        (:func:`~graspopt.sim.hand_servo.limit_springs`; MuJoCo's limit stiffness,
        :func:`~graspopt.sim.hand_scene.limit_stiffness`).

    Returns
    -------
    float
        0 when the model loses the weight alone; ``inf`` when it holds up to ``2**20``
        weights.
    """
    from .hand_servo import servo_forces

    d = _unit(direction)
    w = as_scalar("mass", mass, 0.0, strict_low=True, unit="kg") * G
    c = as_array("com (m)", com, (3,))
    u = as_array("torques (N m)", torques, (hand.n_joints,))
    crit = as_choice("criterion", criterion, ("cone", "held"))

    def held(s: float) -> bool:
        sv = servo_forces(hand, placement, grasp.points, grasp.normals, grasp.mu, u,
                          _loads(w, d, c, np.array([s])), kp, locked, limits)
        return bool(sv.held[0]) and (crit == "held" or not sv.sliding[0])

    if not held(0.0):
        return 0.0
    lo, hi = 0.0, w / 8.0
    while held(hi):
        lo, hi = hi, 2.0 * hi
        if hi > w * 2.0 ** 20:
            return float("inf")
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if held(mid) else (lo, mid)
    return lo


def limit_joints(hand, placement, grasp, torques: object, load: object,
                 kp: object = None, tol: float = LIMIT_TOL) -> np.ndarray:
    """Joints at a range limit at the placement (within ``tol``) that the servo model's
    deflection under ``load`` (a wrench (6,), N, N m about the mesh frame's origin)
    pushes into it: ``(n_joints,)`` of bool (what MuJoCo's limit constraint holds)."""
    from .hand_servo import servo_forces, servo_gains

    K = servo_gains(hand) if kp is None else np.asarray(kp, dtype=float)
    u = np.asarray(torques, dtype=float)
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    q = np.asarray(placement.q, dtype=float)
    sv = servo_forces(hand, placement, grasp.points, grasp.normals, grasp.mu, u,
                      np.asarray(load, dtype=float)[None], K)
    dq = (u - sv.torques[0]) / K  # tau = u - K dq
    return ((q >= hi - tol) & (dq > 0)) | ((q <= lo + tol) & (dq < 0))


def _diagnose(hand, placement, grasp, u: np.ndarray, d: np.ndarray, mass: float,
              com: np.ndarray, s_p: float, half: float, kp: object,
              limits: object = None) -> dict:
    """The model's side of the flags (:func:`ramp_flags`) at the predicted load ``s_p``:
    its motion of the centre of mass (m), the joints the load pushes into their limits,
    the multiples (weights) with them locked, with no limit (``free``) and with sliding
    contacts; its largest friction use under the weight alone."""
    from .hand_servo import servo_forces

    w = mass * G
    W = _loads(w, d, com, np.array([s_p]))
    sv = servo_forces(hand, placement, grasp.points, grasp.normals, grasp.mu, u,
                      np.r_[_loads(w, d, com, np.zeros(1)), W], kp, limits=limits)
    dp, dth = sv.motion[1, :3], sv.motion[1, 3:]
    d0, t0 = sv.motion[0, :3], sv.motion[0, 3:]
    base = float(WEIGHT_DOWN @ d)
    lock = limit_joints(hand, placement, grasp, u, W[0], kp)
    if limits is not None:
        lock |= np.abs(sv.limit_torque[1]) > 0
    s_l = (servo_ramp_scale(hand, placement, grasp, u, d, mass, com, kp, locked=lock)
           if lock.any() else float("nan"))
    s_f = (servo_ramp_scale(hand, placement, grasp, u, d, mass, com, kp)
           if limits is not None and np.any(limits.side) else s_p)
    s_h = servo_ramp_scale(hand, placement, grasp, u, d, mass, com, kp, criterion="held",
                           limits=limits)
    return {"model_motion": float(np.linalg.norm(dp + np.cross(dth, com))
                                  + half * np.linalg.norm(dth)),
            "limit_joints": [hand.joint_names[j] for j in np.flatnonzero(lock)],
            "locked": base + s_l / w, "predicted": base + s_p / w, "held": base + s_h / w,
            "free": base + s_f / w, "model_start_use": float(sv.friction_use[0]),
            "model_start_motion": float(np.linalg.norm(d0 + np.cross(t0, com))
                                        + half * np.linalg.norm(t0))}


def ramp_flags(error: float, diagnosis: dict) -> tuple:
    """Why a ramp's simulated multiple is more than :data:`RAMP_AGREE` from the predicted
    (module docstring): one line per cause found, ``unexplained`` when none is; empty
    when within.

    Parameters
    ----------
    error : float
        ``simulated / predicted - 1`` (nan or inf: no agreement).
    diagnosis : dict
        ``settled_motion`` (m, the second settling), ``extra`` (geom names of contacts
        other than the fingertips' seen during the ramp), ``tip_depth`` (m, the deepest
        fingertip's start in the pieces), ``model_motion`` (m), ``limit_joints``
        (names), ``locked``, ``free`` and ``predicted`` (weights: the model with them
        locked, without the limits and with MuJoCo's soft limits; flagged where the
        simulated multiple lies within their span and it exceeds :data:`RAMP_AGREE`,
        :func:`_limit_bound`),
        ``start_cone_use`` (MuJoCo's largest fingertip cone use as the ramp starts) and
        ``model_start_use`` (the model's under the weight alone); ``simulated``,
        ``contacts_model``, ``contact_offset`` and ``normal_offset`` (MuJoCo's contacts
        named where the model on them agrees with the simulated multiple within
        :data:`RAMP_AGREE`; a censored ramp, ``simulated`` inf, agrees with none).
    """
    if np.isfinite(error) and abs(error) <= RAMP_AGREE:
        return ()
    g = diagnosis.get
    out = []
    if g("settled_motion", 0.0) > CREEP:
        own = g("model_start_motion", 0.0)
        out.append(f"creep under the weight before the ramp: the object moved "
                   f"{g('settled_motion') * 1e3:.2g} mm in the second settling (over "
                   f"{CREEP * 1e3:g} mm)" + (
                       f"; the model's own motion under the weight alone is {own * 1e3:.3g} "
                       "mm: the torques do not balance the weight at the placement, and "
                       "each reset of the servo's reference to a settled pose re-applies "
                       "that" if own > CREEP else ""))
    if g("extra"):
        out.append(f"extra contacts during the ramp: {', '.join(g('extra'))} on the object "
                   "(the model has the fingertips only)")
    if g("tip_depth", 0.0) > TIP_DEPTH:
        out.append(f"tips start up to {g('tip_depth') * 1e3:.2g} mm inside the mesh's pieces "
                   f"(over {TIP_DEPTH * 1e3:g} mm): MuJoCo's contacts are not the model's")
    if g("limit_joints") and _limit_bound(error, g):
        out.append(f"joints {', '.join(g('limit_joints'))} at their range limit, pushed into "
                   "it by the load: the simulated multiple lies between the model without "
                   f"the limit ({g('free', g('predicted')):.4g} weights), with MuJoCo's soft "
                   f"limit (the prediction, {g('predicted'):.4g}) and with them locked "
                   f"({g('locked'):.4g}): the limit's stiffness decides it")
    if g("start_cone_use", 0.0) >= START_USE > g("model_start_use", 0.0):
        out.append(f"a fingertip at its cone in MuJoCo under the weight alone (cone use "
                   f"{g('start_cone_use'):.3g} as the ramp starts; the model's largest "
                   f"{g('model_start_use'):.3g}): MuJoCo's sticking forces are not the "
                   "model's from the start, and the cone detector reads slip at once")
    sim, cm = g("simulated", np.nan), g("contacts_model", np.nan)
    if np.isfinite(sim) and np.isfinite(cm) and cm > 0 and abs(sim / cm - 1) <= RAMP_AGREE:
        out.append(f"MuJoCo's fingertip contacts as the ramp starts are not the model's (up "
                   f"to {g('contact_offset', 0.0) * 1e3:.2g} mm and "
                   f"{np.degrees(g('normal_offset', 0.0)):.2g} deg off: the simulated pieces "
                   f"are not the mesh): the model on them says {cm:.4g} weights, the simulated "
                   f"{sim:.4g} within {RAMP_AGREE:.0%} of it")
    if g("model_motion", 0.0) > MODEL_MOTION:
        out.append(f"model outside its small-motion range: its centre of mass moves "
                   f"{g('model_motion') * 1e3:.2g} mm at the limit (over "
                   f"{MODEL_MOTION * 1e3:g} mm)")
    return tuple(out) or ("unexplained: no creep, extra contact, tip inside the pieces, "
                          "joint at its limit, MuJoCo contacts the model agrees on or "
                          "large model motion found",)


def _limit_bound(error: float, g) -> bool:
    """The range limit as a cause (:func:`ramp_flags`): the model's multiples without the
    limit, with its soft limit and with the joints locked differ by more than
    :data:`RAMP_AGREE` and the simulated one (``(1 + error)`` times the predicted) lies
    within their span; without a model free of the limit (``free``), the locked one's
    departure from the prediction alone."""
    pred = g("predicted", np.nan)
    ends = [x for x in (g("free", np.nan), pred, g("locked", np.nan)) if np.isfinite(x)]
    if not np.isfinite(g("free", np.nan)):
        return not abs(g("locked", np.nan) / pred - 1) <= RAMP_AGREE
    lo, hi = min(ends), max(ends)
    sim = (1.0 + error) * pred if np.isfinite(error) else np.inf
    return hi / lo - 1 > RAMP_AGREE and lo <= sim <= hi


def _tip_frames(sm, data, grasp) -> dict:
    """MuJoCo's fingertip contacts on the object, per placed contact ``j`` (the finger
    ``placement.fingers[j]``): the force-weighted mean point (m, mesh frame) and inward
    unit normal, ``ok`` where it touches; the largest offsets from the model's."""
    from .run import contacts

    k = len(grasp.points)
    fi = list(sm.placement.fingers)
    P, N, F = np.zeros((k, 3)), np.zeros((k, 3)), np.zeros(k)
    for c in contacts(sm, data):
        if c["kind"] == "tip-object" and c["finger"] in fi and c["force"] > 0:
            j = fi.index(c["finger"])  # MuJoCo's normal points from geom1 to geom2
            sign = 1.0 if c["geoms"][0] == int(sm.tip_geoms[c["finger"]]) else -1.0
            P[j] += c["force"] * c["pos"]
            N[j] += c["force"] * sign * c["normal"]
            F[j] += c["force"]
    ok = F > 0
    P[ok] /= F[ok, None]
    N[ok] /= np.linalg.norm(N[ok], axis=1)[:, None]
    cos = np.clip(np.sum(N * np.asarray(grasp.normals, dtype=float), axis=1), -1.0, 1.0)
    return {"points": P, "normals": N, "ok": ok,
            "contact_offset": float(np.max(np.linalg.norm(P - grasp.points, axis=1)[ok],
                                           initial=0.0)),
            "normal_offset": float(np.max(np.arccos(cos[ok]), initial=0.0))}


def _contacts_model(hand, placement, grasp, u, d, mass, com, kp, crit, limits,
                    tips: dict) -> float:
    """The servo model's multiple (weights) on MuJoCo's fingertip contacts ``tips``
    (:func:`_tip_frames`), the rest as predicted; nan where a fingertip touches nothing."""
    import dataclasses

    if not tips or not np.all(tips["ok"]):
        return float("nan")
    g = dataclasses.replace(grasp, points=tips["points"], normals=tips["normals"])
    s = servo_ramp_scale(hand, placement, g, u, d, mass, com, kp, criterion=crit,
                         limits=limits)
    return float(WEIGHT_DOWN @ d) + s / (mass * G)


def _own_deflection(scene, grasp, u: np.ndarray, com: np.ndarray, kp: object,
                    limits: object) -> np.ndarray:
    """The servo model's joint deflection ``dq`` under the weight alone (rad; m for
    slides): ``(u - tau) / K_p`` of :func:`~graspopt.sim.hand_servo.servo_forces`' answer;
    0 where the model does not hold the weight (no deflection of its to take off)."""
    from .hand_servo import servo_forces, servo_gains

    K = servo_gains(scene.hand) if kp is None else np.asarray(kp, dtype=float)
    sv = servo_forces(scene.hand, scene.placement, grasp.points, grasp.normals, grasp.mu,
                      u, _loads(scene.mass * G, WEIGHT_DOWN, com, np.zeros(1)), K,
                      limits=limits)
    dq = (u - sv.torques[0]) / K
    return np.where(np.isfinite(dq), dq, 0.0) if sv.held[0] else np.zeros_like(u)


class _Settled:
    """The hand scene whose every fresh ``MjData`` is the grasp settled under the weight
    (:func:`graspopt.sim.hand_run.settle_grasp` with the weld while the torques ramp in,
    as :func:`graspopt.sim.hand_mesh.simulate_hand_mesh` settles it), the weight left on,
    the servo's reference then at the settled pose (``reference="settled"``), at the
    placement (``"placement"``) or at the settled pose less ``shift``, the model's own
    joint deflection under the weight (``"model"``; kept in ``q_ref``); everything else
    the scene's."""

    def __init__(self, scene, grasp, torques: np.ndarray, weight: np.ndarray,
                 reference: str = "settled", shift: object = None) -> None:
        self._scene, self._grasp, self._tau, self._weight = scene, grasp, torques, weight
        self._ref, self._shift = reference, shift
        self.q_ref = None

    def __getattr__(self, key: str):
        return getattr(self._scene, key)

    def data(self, q: object | None = None):
        from .hand_run import settle_grasp

        d, _ = settle_grasp(self._scene, self._grasp, self._tau, weld=True,
                            weight=self._weight)
        if self._ref == "placement":
            self._scene.hold(self._scene.placement.q)
        elif self._ref == "model":
            self.q_ref = self._scene.hand_q(d) - self._shift
            self._scene.hold(self.q_ref)
        return d


# size: the prediction, the ramp with its contact record, then the flags
def hand_mesh_ramp(scene, grasp, torques: object, direction: object = WEIGHT_DOWN,
                   kp: object = None, tip_depth: object = None, protocol: str = "cone",
                   reference: str = "settled", **opts) -> HandRamp:
    """The load along ``direction`` ramped on top of the weight under the commanded
    ``torques`` held by the servo, until slip, against :func:`servo_ramp_scale` (module
    docstring).

    Parameters
    ----------
    scene : HandScene
        A hand scene of a mesh (:func:`graspopt.sim.hand_mesh.simulate_hand_mesh`'s,
        ``report.objects["scene"]``), mesh frame about ``scene.info["origin"]``.
    grasp : Grasp3D
        The contacts the scene's placement is on (mesh frame).
    torques : array_like (n_joints,)
        Commanded torques (N m; N for slides).
    direction : array_like (3,)
        The ramped force's direction (default the weight's, ``-z``).
    kp : array_like (n_joints,), optional
        The model's servo stiffness (default the scene's).
    tip_depth : array_like, optional
        Each fingertip's start inside the mesh's pieces (m; ``placement_contacts``'),
        for the flags.
    protocol : {"cone", "motion"}
        ``"cone"`` (default): the detector :data:`RAMP_OPTS` (a fingertip at 99 % of its
        cone, the MDH's) against the model's first contact at its cone; ``"motion"``: the
        simulation layer's default detector (1 mm of motion, or sliding per unit of load)
        against the model with sliding contacts (``criterion="held"``), the pair used
        before (``benchmarks/results/hands_ycb.md``'s run at 2263dcc).
    reference : {"settled", "placement", "model"}
        The servo's reference through the ramp: ``"settled"`` (default) the pose settled,
        after the settle and again after the slip test's settling; ``"placement"`` the
        placement's joints after each settling, the model's reference; ``"model"`` the
        pose settled less the model's own joint deflection under the weight alone, set
        once after the settle and kept (the servo's torques at the settled pose then the
        model's under the weight: neither the imbalance re-applied nor the tips' depth in
        the squeeze; the settled pose where the model loses the weight alone). Where the
        commanded torques do not balance the weight at the placement, each reset to a
        settled pose re-applies that imbalance and the object moves again by the model's
        own motion under the weight (the creep flag says so); where the tips start
        inside the mesh's pieces, the placement's reference adds the servo's gain times
        that depth to the squeeze (``benchmarks/results/hand_ramp_checks.md``: each
        moves some ramps beyond 10 %).
    **opts
        :data:`~graspopt.sim.slip.SLIP_DEFAULTS`, over the protocol's.

    Returns
    -------
    HandRamp
        Not simulated (``slip`` None) when the model holds the ramp without bound. Where
        the model loses the weight alone (a predicted multiple of the weight's share
        alone) the ramp is simulated all the same, its pace and end set by one weight or
        the model's multiple with sliding contacts, whichever is larger (MuJoCo slipping
        at once agrees with it). Where the model's added load is below
        :data:`RAMP_FLOOR` weights, the ramp's pace and end are set by that floor (a
        grasp predicted to hold 0.1 % over its weight would otherwise be ramped to
        0.25 % over it and reported censored there).
    """
    from .hand_scene import limit_stiffness
    from .hand_servo import limit_springs
    from .mesh3d import apply_wrench_6d, pose_6d

    d = _unit(direction)
    u = as_array("torques (N m)", torques, (scene.hand.n_joints,))
    w = scene.mass * G
    msh = scene.obj
    com = msh.center_mass(hull=not msh.watertight)
    pr = as_choice("protocol", protocol, ("cone", "motion"))
    ref = as_choice("reference", reference, ("placement", "settled", "model"))
    lims = limit_springs(scene.hand, scene.placement, limit_stiffness(scene), LIMIT_TOL)
    s_p = servo_ramp_scale(scene.hand, scene.placement, grasp, u, d, scene.mass, com, kp,
                           criterion="cone" if pr == "cone" else "held", limits=lims)
    if not np.isfinite(s_p):
        return HandRamp(d, w, None, s_p, "the servo model holds the ramp without bound",
                        protocol=pr)
    hint = RAMP_FLOOR * w  # the ramp's scale (N): the predicted load, at least this
    if s_p == 0:  # the model loses the weight alone: MuJoCo's ramp still says where
        s_h = servo_ramp_scale(scene.hand, scene.placement, grasp, u, d, scene.mass, com,
                               kp, criterion="held", limits=lims)
        hint = max(RAMP_FLOOR * w, s_h if np.isfinite(s_h) else 0.0)
    w0 = w * WEIGHT_DOWN
    dvec = np.r_[d, np.cross(com, d)]
    base = np.r_[w0, np.cross(com, w0)]

    from .run import contacts

    extra: set = set()
    step = [0, 0.0]
    tips: dict = {}

    def load(sm, data, wrench):  # the weight stays on; wrench is s * dvec
        apply_wrench_6d(sm, data, base + wrench)
        step[0] += 1
        if step[0] == 1:  # the weight alone, as the ramp starts
            step[1] = tip_cone_use(sm, data)
            tips.update(_tip_frames(sm, data, grasp))
        if step[0] % 10 == 0:  # contacts other than the fingertips', every 10 ms
            extra.update(_names(sm, c["geoms"]) for c in contacts(sm, data)
                         if c["kind"] != "tip-object" and c["force"] > 0)

    def settled(sm, data):  # the servo about the placement, its first reference, or the
        # pose settled again
        sm.hold(sm.placement.q if ref == "placement" else
                sm.q_ref if ref == "model" else sm.hand_q(data))

    # slip_test's own settling (close 0: the torques on at once, already ramped in) runs
    # free under the weight from the settled grasp; its motion is measured from there
    res = slip_test(_Settled(scene, grasp, u, w0, ref, _own_deflection(
                        scene, grasp, u, com, kp, lims) if ref == "model" else None),
                    scene.placement.q, dvec, s_p, u,
                    law="fixed", pose=pose_6d, load=load, settled=settled, scale_hint=hint,
                    **{**(RAMP_OPTS if pr == "cone" else {}), "close": 0.0, **opts})
    out = HandRamp(d, w, res, s_p)
    crit = "cone" if pr == "cone" else "held"
    diag = {"settled_motion": res.settled_motion, "extra": sorted(extra),
            "start_cone_use": float(step[1]), "simulated": out.simulated,
            "contacts_model": _contacts_model(scene.hand, scene.placement, grasp, u, d,
                                              scene.mass, com, kp, crit, lims, tips),
            "contact_offset": tips.get("contact_offset", np.nan),
            "normal_offset": tips.get("normal_offset", np.nan),
            "tip_depth": float(np.max(tip_depth)) if tip_depth is not None else 0.0,
            **_diagnose(scene.hand, scene.placement, grasp, u, d, scene.mass, com, s_p,
                        0.5 * msh.size, kp, lims)}
    return HandRamp(d, w, res, s_p, flags=ramp_flags(out.error, diag), diagnosis=diag,
                    protocol=pr)


def _names(sm, geoms: tuple) -> str:
    """A contact's two geoms by name (``a/b``)."""
    import mujoco

    return "/".join(mujoco.mj_id2name(sm.model, mujoco.mjtObj.mjOBJ_GEOM, int(g)) or str(g)
                    for g in geoms)
