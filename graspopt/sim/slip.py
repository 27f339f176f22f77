"""Slip tests: a ramped load along a wrench direction until the grasp lets go.

Two torque laws, each against its own prediction:

- ``"fixed"``: the joints hold fixed torques (default the max-margin
  squeeze); prediction :func:`~graspopt.sim.predict.fixed_torque_scale`.
- ``"scheduled"``: the torques follow the straight line from the squeeze
  to the torques of :func:`graspopt.max_wrench_scale`'s optimum for that
  direction, in step with the load (``tau(s) = tau_sq + (s / s*) (tau* -
  tau_sq)``, clipped at ``tau_max``). Every point of that line up to ``s*``
  is feasible (the withstandable set is convex), none beyond it is, so the
  simulated slip load is ``max_wrench_scale``'s answer if the model is right.

Slip is recorded when the object has moved ``slip_distance`` (default 1 mm,
a rotation counts as the arc at the object's half-size) from where it
settled, or when it slides: for ``slip_steps`` (20) consecutive steps a
fingertip slides on the object, or the object moves over the last
``slip_steps``, by more than ``slip_slide`` (3 mm) per predicted load added
(at the slow ramp's default 25 % of the prediction per second: 0.75 mm/s);
the object's motion must also exceed ``slip_elastic`` (5) times its motion
per load so far, since a compliant grasp under a large load moves in step
with it without sliding (a wood block's 3-D grasp predicted to hold 528 N:
5.7 mm per predicted load, no fingertip sliding).
The load at the first sample of that episode is the simulated threshold.
The slide is measured per unit of load, not per second: past its limit a
grasp often slides in step with the load (a stable slide: 065-a_cups'
fixed-torque ramp along +x moves the object 5.5 mm per predicted load, 0.14
mm before), at a speed proportional to the ramp rate, so a fixed speed
threshold found it at fast ramps and only at 1 mm of motion (18 % late
there) at slow ones; per unit of load the answer does not depend on the
ramp rate (``tests/sim/test_contact_settings.py``, triangle_345: 0.4, 0.1
and 0.025 predicted loads per second agree within 0.4 %). Before the load, the squeeze
torques are ramped in over ``close`` (0.1 s) and held until ``settle``
(0.3 s): a squeeze switched on at once strikes the object, which settles
displaced and slips early. The ramp is fast to 60 % of the
predicted load and slow (``slow_rate`` of it per second) beyond, up to
``stop`` (2.5) times the prediction (the "predicted load" throughout is the ramp's
scale: :func:`slip_test`'s ``predicted``, or its ``scale_hint`` where that is larger).

``cone_use`` (default 0: off) adds the model's own slip criterion read from MuJoCo:
slip is also recorded when a fingertip contact's force reaches that share of its
friction cone (``|f_t| / (mu f_n)`` of :func:`tip_cone_use`, e.g. 0.99) for
``slip_steps`` consecutive steps. It is for grasps whose object creeps under a large
squeeze before any contact reaches its cone: the torque-limited YCB grasps of issue #27
(3.5 N m at a joint, 50 N at a fingertip) turn at 0.3 to 1.5 mm/s held at 0.6 of the
predicted load, counted as slip by the motion checks at 0.60 to 0.65 of the prediction,
while their contact forces matched the model's within 1 % and reached the cone at the
predicted load (``benchmarks/results/ycb3d_ramp_limits.md``); such a ramp pairs it with
looser motion checks (``slip_distance``, ``slip_slide``) that still catch a fall.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_scalar
from ..errors import InvalidInputError
from .run import apply_wrench, contacts, object_pose, settle, tip_sliding_speed

__all__ = ["SlipResult", "slip_test", "tip_cone_use", "SLIP_DEFAULTS", "CONE_RAMP"]

SLIP_DEFAULTS = {"slip_distance": 1e-3, "slip_slide": 3e-3, "slip_elastic": 5.0,
                 "slip_steps": 20,
                 "settle": 0.3, "close": 0.1, "fast": 0.3, "slow_rate": 0.25, "stop": 2.5,
                 "cone_use": 0.0}
#: A ramp whose slip is MuJoCo's contact force at the friction cone (99 %), the motion
#: checks loosened to catch a fall only (5 mm; 30 mm per predicted load): for grasps
#: whose object creeps under a large squeeze (the module docstring, ``cone_use``).
CONE_RAMP = {"cone_use": 0.99, "slip_distance": 5e-3, "slip_slide": 30e-3}


@dataclass(frozen=True)
class SlipResult:
    """One ramp: the load scale at which the grasp let go (``inf``: held to the end)."""

    direction: np.ndarray
    law: str
    predicted: float
    simulated: float
    trigger: str  # "object motion", "fingertip sliding", "object sliding", "friction cone",
    # "none" (held), "at rest"
    settled_motion: float  # object motion (m) while the squeeze settled, before the load
    max_load: float

    @property
    def error(self) -> float:
        """``simulated / predicted - 1``; ``inf`` when it held to the end of the ramp
        (``stop`` times the prediction), nan where the prediction is 0 or unbounded."""
        if not (np.isfinite(self.predicted) and self.predicted > 0):
            return float("nan")
        return self.simulated / self.predicted - 1.0


def _torques(law, s, s_pred, tau_sq, tau_star, tau_max):
    if law == "fixed" or tau_star is None or not np.isfinite(s_pred) or s_pred <= 0:
        return tau_sq
    return np.clip(tau_sq + (s / s_pred) * (tau_star - tau_sq), -tau_max, tau_max)


def tip_cone_use(sm, d) -> float:
    """Largest ``|f_t| / (mu f_n)`` (unitless) over the fingertip-object contacts of
    MuJoCo's state ``d`` (its contact forces and each contact's friction ``mu``); 0
    without such a contact. 1 is the friction cone's boundary, where a contact slides."""
    return max((c["tangential"] / (c["mu"] * c["force"]) for c in contacts(sm, d)
                if c["kind"] == "tip-object" and c["force"] > 0), default=0.0)


def _moved(p: np.ndarray, p0: np.ndarray, half: float) -> float:
    """Motion (m) between two poses: planar ``(x, y, yaw)`` or spatial ``(position,
    rotation vector)``; a rotation counts as the arc at ``half``."""
    if len(p) == 3:
        return float(np.hypot(*(p[:2] - p0[:2])) + half * abs(p[2] - p0[2]))
    from scipy.spatial.transform import Rotation

    rel = Rotation.from_rotvec(p[3:]) * Rotation.from_rotvec(p0[3:]).inv()
    return float(np.linalg.norm(p[:3] - p0[:3]) + half * rel.magnitude())


def _close(sm, d, tau_sq: np.ndarray, seconds: float, ramp: float) -> None:
    """Settle for ``seconds`` with the squeeze torques ramped from 0 over ``ramp`` (s).

    Switched on at once (``ramp = 0``), the torques make the fingertips strike the
    free object: they slide, and it settles displaced (a Lego Duplo section 1.2
    degrees turned, 1.9 mm off), and the ramp then measures the grasp at that pose
    (10 % early there). Ramped over 0.1 s it settles within 0.1 degrees.
    """
    import mujoco

    dt = sm.model.opt.timestep
    for k in range(int(round(seconds / dt))):
        d.ctrl[:] = tau_sq * (1.0 if ramp <= 0 else min(1.0, (k + 1) * dt / ramp))
        mujoco.mj_step(sm.model, d)
    d.ctrl[:] = tau_sq


# size: the slip test's phases and outcomes in one loop
def slip_test(sm, theta: np.ndarray, direction: object, predicted: float,
              tau_sq: np.ndarray, tau_star: np.ndarray | None = None, law: str = "fixed",
              scale_hint: float | None = None, pose=None, load=None, settled=None,
              **opts) -> SlipResult:
    """Ramp the load ``s * direction`` (planar wrench about the object origin, world axes).

    ``pose(sm, d)`` and ``load(sm, d, wrench)`` replace the planar
    :func:`~graspopt.sim.run.object_pose` (the centre of mass and a rotation vector) and
    :func:`~graspopt.sim.run.apply_wrench`: a pose ``(position (3,), rotation
    vector (3,))`` (6,) is measured as the translation plus the arc at the half-size
    (:mod:`graspopt.sim.mesh3d`'s 6-D loads). ``settled(sm, d)`` is called once the
    squeeze has settled, before the load (:mod:`graspopt.sim.hand_run`: the servo takes
    the settled pose as its reference). The ramp's scale is ``predicted`` (N), or
    ``scale_hint`` (N) where that is not positive, and at least ``scale_hint`` where one
    is given: the load runs to 0.6 scales in ``fast`` s, then at ``slow_rate`` scales
    per second, up to ``stop`` scales.
    """
    bad = set(opts) - set(SLIP_DEFAULTS)
    if bad:
        raise InvalidInputError(f"unknown slip_test options {sorted(bad)}; known: "
                                f"{sorted(SLIP_DEFAULTS)}")
    o = {**SLIP_DEFAULTS, **opts}
    for key in ("slip_distance", "slip_slide", "slip_elastic", "slow_rate", "stop"):
        o[key] = as_scalar(key, o[key], low=0.0, strict_low=True)
    o["cone_use"] = as_scalar("cone_use", o["cone_use"], low=0.0, high=1.0)
    object_pose_ = object_pose if pose is None else pose
    apply_wrench_ = apply_wrench if load is None else load
    d = sm.data(theta)
    dvec = np.asarray(direction, dtype=float)
    # the MDH's one limit, or a hand scene's per joint (graspopt.sim.hand_scene)
    tmax = getattr(sm, "torque_limits", None)
    tmax = sm.hand.torque_limit if tmax is None else tmax
    start = object_pose_(sm, d)
    _close(sm, d, tau_sq, o["settle"], o["close"])
    if settled is not None:
        settled(sm, d)
    p0 = object_pose_(sm, d)
    half = 0.5 * sm.obj.size
    drift = _moved(p0, start, half)
    ref = predicted if np.isfinite(predicted) and predicted > 0 else (scale_hint or 10.0)
    if scale_hint is not None:  # the ramp's scale at least the hint
        ref = max(ref, float(scale_hint))
    s_fast = 0.6 * ref
    dt = sm.model.opt.timestep
    n_fast = int(round(o["fast"] / dt))
    fast_rate = s_fast / (n_fast * dt) / ref  # predicted loads per second
    s, k, run, first = 0.0, 0, 0, None
    window: list = []  # (load, pose) at the last checks, slip_steps apart at most
    trigger = "none"
    s_stop = o["stop"] * ref
    while s <= s_stop:
        s = s_fast * min(1.0, k / n_fast) if k <= n_fast else \
            s_fast + (k - n_fast) * dt * o["slow_rate"] * ref
        d.ctrl[:] = _torques(law, s, predicted, tau_sq, tau_star, tmax)
        apply_wrench_(sm, d, s * dvec)
        settle(sm, d, dt)
        k += 1
        moved = _moved(object_pose_(sm, d), p0, half)
        if moved > o["slip_distance"]:
            trigger = "object motion"
            break
        if k % 5 == 0:
            v = tip_sliding_speed(sm, d, contacts(sm, d))
            rate = fast_rate if k <= n_fast else o["slow_rate"]
            p = object_pose_(sm, d)
            window = (window + [(s, p)])[-(o["slip_steps"] // 5 + 1):]
            s_a, p_a = window[0]
            cone = o["cone_use"] > 0 and tip_cone_use(sm, d) >= o["cone_use"]
            tip = v > o["slip_slide"] * rate
            # the object's motion per load over the window, against the floor and
            # slip_elastic times its motion per load so far (a compliant grasp under a
            # large load moves in step with it without sliding)
            elastic = o["slip_elastic"] * moved / (s / ref) if s > 0 else 0.0
            obj = s > s_a and (_moved(p, p_a, half)
                               > max(o["slip_slide"], elastic) * (s - s_a) / ref)
            if tip or obj or cone:
                run += 5
                first = s if first is None else first
                if run >= o["slip_steps"]:
                    trigger = ("fingertip sliding" if tip else "object sliding" if obj
                               else "friction cone")
                    break
            else:
                run, first = 0, None
    sim = np.inf if trigger == "none" else (first if first is not None else s)
    return SlipResult(direction=dvec, law=law, predicted=float(predicted), simulated=float(sim),
                      trigger=trigger, settled_motion=drift, max_load=float(s))
