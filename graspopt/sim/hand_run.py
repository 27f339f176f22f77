"""Any hand's grasp executed in MuJoCo from its own MJCF: settle, slip ramps, shake.

:func:`simulate_hand` takes a hand (:func:`graspopt.load_hand`), a
:class:`~graspopt.hand.Placement` of it on a planar :class:`~graspopt.contacts.Grasp`
of an :class:`~graspopt.geometry.Object2D`, and the commanded joint torques, builds the
scene of :mod:`graspopt.sim.hand_scene` (the hand's file, the object as a prism, the
servo law about the settled pose) and runs, each from a fresh start:

1. **settle** (:func:`settle_grasp`): the torques ramped in over 0.1 s, held to 0.3 s; the
   fingertips' centres and contact points against where the placement put them (object
   frame), which fingers touch the object, which links do, the object's motion;
2. **slip ramps** (:func:`hand_slip_tests`), the simulation layer's
   :func:`~graspopt.sim.slip.slip_test` with its detector, law ``"scheduled"``: the
   commanded torques move with the load from the squeeze ``u_0`` to the torques
   ``T x*`` of :func:`~graspopt.forces.hand_torques.hand_load_factor`'s optimum for that
   direction (``u(s) = u_0 + (s / s*) (T x* - u_0)``), and ``s*`` is the prediction:
   every point of that line up to ``s*`` is forces in the cones within every joint's
   limit, none beyond. The servo takes the settled pose as its reference once the
   squeeze has settled. (A "fixed" law, the squeeze held while the load grows, has no
   rigid prediction for a hand whose torques overdetermine its contact forces: with the
   servo the forces depend on its stiffness. It is not offered.)
3. **shake** (:func:`hand_shake`): DexGraspBench's protocol as
   :mod:`graspopt.sim.shake` runs it (a push of 1 g times the mass at the centre of mass
   along ``+-x, +-y, +-z`` for 2 s from the settled grasp; passed when the centre of mass
   stays within 5 cm and the rotation under 15 deg), with the commanded torques held
   under the servo. Each in-plane push is predicted to hold when ``hand_load_factor`` of
   its wrench is at least 1 (``friction_use`` is its reciprocal); pushes along the prism's
   axis ``+-z`` are outside the planar model (``friction_use`` nan, not predicted).

Motion is measured at the object's centre of mass and by its rotation
(:func:`graspopt.sim.run.object_pose`, :func:`graspopt.sim.shake.shake_motion`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import as_array, as_flag, as_scalar
from ..contacts import Grasp
from ..errors import InvalidInputError
from ..forces.hand_torques import hand_load_factor
from ..geometry import Object2D
from .hand_scene import build_hand_scene, check_placement, contact_points
from .shake import LABELS, SHAKE_DEFAULTS, G, ShakeResult, shake_directions, shake_motion
from .slip import SLIP_DEFAULTS, SlipResult, slip_test

__all__ = ["HandSimReport", "simulate_hand", "settle_grasp", "hand_slip_tests", "hand_shake",
           "squeeze_torques", "SETTLE", "SQUEEZE_SHARE", "TORQUES", "torques_choice"]

#: The settling phase: the torques ramped in over ``close`` (s), held to ``settle`` (s).
SETTLE = {"close": SLIP_DEFAULTS["close"], "settle": SLIP_DEFAULTS["settle"]}
#: The default squeeze's largest joint torque, as a share of that joint's limit.
SQUEEZE_SHARE = 0.5

#: ``go.simulate``'s ``torques`` for another hand than the MDH, one vocabulary on both
#: routes: ``"report"``, the report's own (the task load's), or ``"squeeze"``, the route's
#: own squeeze (a polygon's :func:`squeeze_torques`, the start its scheduled ramps'
#: prediction holds from; a mesh's :func:`graspopt.sim.hand_servo.shake_torques`, the least
#: squeeze under which the servo model holds the weight and every push). The mesh route
#: also takes ``"shake"``, the name its squeeze had (docs/sim.md, ``--torques shake``).
TORQUES = ("report", "squeeze")


def torques_choice(torques: object, mesh: bool) -> str:
    """``torques`` as ``"report"`` or ``"squeeze"`` (:data:`TORQUES`; ``"shake"`` read as
    ``"squeeze"`` on the mesh route, ``mesh=True``); anything else an InvalidInputError
    naming the values the route accepts."""
    from .._validate import as_choice

    names = TORQUES + (("shake",) if mesh else ())
    route = "a mesh report's" if mesh else "a polygon's"
    kind = as_choice(f"torques (the commanded torques of {route} simulation)", torques, names)
    return "squeeze" if kind == "shake" else kind


def squeeze_torques(hand, placement, grasp: Grasp, share: float = SQUEEZE_SHARE,
                    solver: str | None = None) -> np.ndarray:
    """A squeeze (contact forces in every cone with zero net wrench) as joint torques.

    For the six wrenches ``+-f_x, +-f_y, +-m_z`` (1 N; 1 N times the contacts' mean
    distance from their centroid) the optimum ``x_d`` of
    :func:`~graspopt.forces.hand_torques.hand_load_factor` divided by its factor balances
    the unit wrench inside the cones; the sum over the six balances none. Scaled so its
    largest joint torque is ``share`` of that joint's limit, ``T x`` is returned.

    Returns
    -------
    ndarray (n_joints,)
        Joint torques (N m; N for slides).

    Raises
    ------
    InvalidInputError
        The grasp holds none of the six (no squeeze from them), or some contact would
        press with no force.
    """
    sh = as_scalar("share", share, 0.0, 1.0, strict_low=True)
    L = float(np.mean(np.linalg.norm(grasp.points - grasp.points.mean(axis=0), axis=1)))
    x, T = 0.0, None
    for w in np.r_[np.eye(3), -np.eye(3)] * np.array([1.0, 1.0, L]):
        r = hand_load_factor(grasp, w, hand, placement, solver=solver)
        T = r.T
        if r.x is None or not r.factor > 0:
            raise InvalidInputError(f"squeeze: the grasp holds no multiple of {w.round(4)} "
                                    "with this placement; pass torques=")
        x = x + r.x / r.factor
    fn = np.asarray(x)[0::2]
    if not np.all(fn > 1e-9 * np.max(np.abs(x))):
        raise InvalidInputError("squeeze: a contact would press with no force; pass torques=")
    tau = T @ x
    lim = np.asarray(hand.torque_limits, dtype=float)
    return tau * (sh / float(np.max(np.abs(tau) / lim)))


def _close(scene, d, tau: np.ndarray, close: float, settle: float, weld: bool) -> None:
    """Ramp the torques in over ``close`` (s) and hold them until ``settle`` (s)."""
    import mujoco

    dt = scene.model.opt.timestep
    n_close = int(round(close / dt))
    d.eq_active[0] = 1 if weld else 0
    for k in range(int(round(settle / dt))):
        d.ctrl[:] = tau * min(1.0, (k + 1) / max(n_close, 1))
        if weld and k == n_close:
            d.eq_active[0] = 0
        mujoco.mj_step(scene.model, d)
    d.ctrl[:] = tau


def settle_grasp(scene, grasp, torques: object, weld: bool = False, weight: object = None,
                 **opts) -> tuple:
    """Close with ``torques`` and settle (:data:`SETTLE`); the servo then holds the settled
    pose. ``weld``: the weld ``support`` holds the object while the torques ramp in;
    ``weight`` (N, (3,), object frame): a force on the object at its centre of mass.

    Returns
    -------
    (MjData, dict)
        The settled state and ``tip_error`` (k,) (m: each placed fingertip centre's
        distance from ``p_j - r n_j``, object frame), ``contact_error`` (k,) (m: MuJoCo's
        nearest fingertip-object contact point from ``p_j``; ``inf`` when that finger does
        not touch), ``touching`` (k,), ``link_contacts`` (geom names of hand links on the
        object), ``motion`` (m, the object's centre of mass) and ``rotation`` (rad).
    """
    import mujoco

    from .run import contacts, object_pose

    o = {**SETTLE, **opts}
    tau = as_array("torques (N m)", torques, (scene.hand.n_joints,))
    d = scene.data()
    p0 = object_pose(scene, d)
    if weight is not None:
        b = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_BODY, "object")
        d.xfrc_applied[b] = np.r_[as_array("weight (N)", weight, (3,)), 0.0, 0.0, 0.0]
    _close(scene, d, tau, o["close"], o["settle"], weld)
    scene.hold(scene.hand_q(d))
    p1 = object_pose(scene, d)
    origin = scene.info["origin"]
    fi = list(scene.placement.fingers)
    pts, nrm = contact_points(grasp)
    centres = d.geom_xpos[scene.tip_geoms[fi]] + origin
    tip_err = np.linalg.norm(centres - (pts - scene.hand.tip_radii[fi, None] * nrm), axis=1)
    cons = contacts(scene, d)
    cerr = np.full(grasp.k, np.inf)
    for c in cons:
        if c["kind"] == "tip-object" and c["finger"] in fi:
            j = fi.index(c["finger"])
            cerr[j] = min(cerr[j], float(np.linalg.norm(c["pos"] - pts[j])))
    nm = lambda g: mujoco.mj_id2name(scene.model, mujoco.mjtObj.mjOBJ_GEOM, int(g))  # noqa: E731
    # a hand scene's link geoms are sim.run.contacts' "link-object" (any other hand geom
    # "other"): both are links on the object
    links = sorted({nm(g) for c in cons if c["kind"] in ("link-object", "other")
                    for g in c["geoms"] if g in set(scene.link_geoms.tolist())})
    _, rot = shake_motion(np.zeros(3), _rot(p0), np.zeros(3), _rot(p1))
    return d, {"tip_error": tip_err, "contact_error": cerr, "touching": np.isfinite(cerr),
               "link_contacts": links, "motion": float(np.linalg.norm(p1[:3] - p0[:3])),
               "rotation": rot}


def _rot(pose: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(pose[3:]).as_matrix()


def hand_slip_tests(scene, grasp: Grasp, torques: object, directions: object,
                    solver: str | None = None, **opts) -> list[SlipResult]:
    """Scheduled slip ramps along planar wrench directions ``(m, 3)`` (N, N, N m about the
    object origin) against :func:`~graspopt.forces.hand_torques.hand_load_factor` (module
    docstring); ``opts`` are :data:`~graspopt.sim.slip.SLIP_DEFAULTS`."""
    D = as_array("directions (fx, fy, mz)", directions, (None, 3), allow_vector=True)
    tau = as_array("torques (N m)", torques, (scene.hand.n_joints,))
    hold = lambda sc, d: sc.hold(sc.hand_q(d))  # noqa: E731 - the servo about the settled pose
    out = []
    for w in D:
        r = hand_load_factor(grasp, w, scene.hand, scene.placement, solver=solver)
        s_pred = r.factor if r.x is not None else 0.0
        out.append(slip_test(scene, scene.placement.q, w, s_pred, tau, r.torques,
                             law="scheduled", settled=hold, **opts))
    return out


# size: the protocol's steps in order (close, settle, the pushes with their early stop)
def hand_shake(scene, grasp, torques: object, gravity: bool = False,
               check_every: int = 10, solver: str | None = None, **opts) -> ShakeResult:
    """DexGraspBench's shake on a hand scene (module docstring); ``opts`` are
    :data:`~graspopt.sim.shake.SHAKE_DEFAULTS`. ``gravity`` adds the weight along the
    object frame's ``-z`` (the prism's axis; off by default: a planar grasp's torques
    carry no weight along it). ``grasp``: a planar ``Grasp`` (its in-plane pushes are
    predicted) or a ``Grasp3D`` (none is predicted)."""
    import mujoco

    bad = set(opts) - set(SHAKE_DEFAULTS)
    if bad:
        raise InvalidInputError(f"unknown shake options {sorted(bad)}; known: "
                                f"{sorted(SHAKE_DEFAULTS)}")
    o = {**SHAKE_DEFAULTS, **opts}
    tau = as_array("torques (N m)", torques, (scene.hand.n_joints,))
    m, b = scene.mass, mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_BODY, "object")
    dt = scene.model.opt.timestep
    weight = np.array([0.0, 0.0, -m * G]) if gravity else np.zeros(3)
    d = scene.data()
    p_start, R_start = d.xipos[b].copy(), d.xmat[b].reshape(3, 3).copy()
    d.xfrc_applied[b] = np.r_[weight, 0.0, 0.0, 0.0]
    _close(scene, d, tau, o["close"], o["close"] + o["settle"], True)
    scene.hold(scene.hand_q(d))
    st = shake_motion(p_start, R_start, d.xipos[b], d.xmat[b].reshape(3, 3))
    snap = mujoco.MjData(scene.model)
    mujoco.mj_copyData(snap, scene.model, d)
    com = d.xipos[b] + scene.info["origin"]  # object frame
    D = shake_directions()
    n, push, n_push = len(D), m * o["accel"], int(round(o["seconds"] / dt))
    tr, rot, dur = np.zeros(n), np.zeros(n), np.zeros(n)
    held, pred, use = np.zeros(n, bool), np.zeros(n, bool), np.full(n, np.nan)
    for i, e in enumerate(D):
        f = weight + push * e
        if isinstance(grasp, Grasp) and abs(e[2]) < 0.5:  # in the plane: its capacity
            w = np.array([f[0], f[1], com[0] * f[1] - com[1] * f[0]])
            s = hand_load_factor(grasp, w, scene.hand, scene.placement, solver=solver).factor
            use[i] = 1.0 / s if s > 0 else np.inf
            pred[i] = bool(use[i] <= 1.0)
        mujoco.mj_copyData(d, scene.model, snap)
        d.xfrc_applied[b] = np.r_[f, 0.0, 0.0, 0.0]
        ok, k = True, 0
        while k < n_push and ok:
            for _ in range(min(check_every, n_push - k)):
                mujoco.mj_step(scene.model, d)
            k = min(n_push, k + check_every)
            t_i, a_i = shake_motion(p_start, R_start, d.xipos[b], d.xmat[b].reshape(3, 3))
            tr[i], rot[i] = max(tr[i], t_i), max(rot[i], a_i)
            ok = tr[i] < o["max_translation"] and rot[i] < o["max_rotation"]
        held[i], dur[i] = ok, k * dt
    return ShakeResult(labels=LABELS, directions=D, force=float(push), translation=tr,
                       rotation=rot, duration=dur, held=held, settled_translation=st[0],
                       settled_rotation=st[1], predicted=pred, friction_use=use, mass=m,
                       gravity=bool(gravity), max_translation=o["max_translation"],
                       max_rotation=o["max_rotation"], torques=tau)


@dataclass(frozen=True, eq=False)
class HandSimReport:
    """What physics says about any hand's grasp (:func:`simulate_hand`).

    Attributes
    ----------
    hand_name, object_name : str
    success : bool
        Simulated (False: ``message`` says why not, e.g. a link inside the object).
    message : str
    geometry : dict
        :func:`settle_grasp`'s answer (``tip_error``, ``contact_error`` (k,) m, ...).
    slip : list of SlipResult
        One scheduled ramp per direction (simulated and predicted load factors).
    shake : ShakeResult or None
    torques : ndarray (n_joints,)
        The commanded torques (N m; N for slides).
    objects : dict
        ``scene``: the :class:`~graspopt.sim.hand_scene.HandScene`.
    flags : tuple of str
        Why a push's prediction is wrong or untrusted (one line each; empty: every
        prediction right, or none made).
    ramp : tuple of HandRamp
        A hand on a mesh: the load ramps along the weight or other force directions
        (:func:`graspopt.sim.hand_mesh_ramp.hand_mesh_ramp`; simulated and predicted
        multiples of the weight); empty unless asked for.
    """

    hand_name: str
    object_name: str
    success: bool
    message: str
    geometry: dict
    slip: list
    shake: ShakeResult | None
    torques: np.ndarray
    objects: dict = field(default_factory=dict, repr=False)
    flags: tuple = ()
    ramp: tuple = ()

    def to_dict(self) -> dict:
        """JSON-ready (the shared encoder)."""
        from ..pipeline import encode

        slip = [{"direction": r.direction, "law": r.law, "predicted": r.predicted,
                 "simulated": r.simulated, "error": r.error, "trigger": r.trigger}
                for r in self.slip]
        return encode({"hand": self.hand_name, "object_name": self.object_name,
                       "success": self.success, "message": self.message,
                       "geometry": self.geometry, "slip": slip, "torques": self.torques,
                       "shake": None if self.shake is None else self.shake.to_dict(),
                       "flags": list(self.flags),
                       "ramp": [r.to_dict() for r in self.ramp]})

    def summary(self) -> str:
        """A few lines: settling, each ramp, the shake."""
        head = f"{self.hand_name} on {self.object_name}"
        if not self.success:
            return f"{head}: not simulated: {self.message}"
        g = self.geometry
        lines = [f"{head}: fingertips within {np.max(g['tip_error']) * 1e3:.3g} mm of the "
                 f"placement after settling, touching {int(np.sum(g['touching']))} of "
                 f"{len(g['touching'])}, links on the object: {g['link_contacts'] or 'none'}"]
        for r in self.slip:
            lines.append(f"  slip along {np.round(r.direction, 3).tolist()}: simulated "
                         f"{r.simulated:.4g} / predicted {r.predicted:.4g} x "
                         f"({r.error:+.2%}, {r.trigger})")
        for r in self.ramp:
            lines.append(f"  ramp along {np.round(r.direction, 3).tolist()} "
                         f"({getattr(r, 'protocol', 'cone')}): {r.describe()}")
            lines += [f"    ramp flag: {f}" for f in getattr(r, "flags", ())]
        if self.shake is not None:
            lines.append(f"  shake: {'PASSED' if self.shake.passed else 'failed'} "
                         f"({int(np.sum(self.shake.held))} / 6 pushes held)")
        lines += [f"  flag: {f}" for f in self.flags]
        return "\n".join(lines)


# size: the checks, then the three phases, each a call
def simulate_hand(hand, placement, obj, grasp: Grasp, torques: object = None,
                  directions: object = 6, shake: bool = True, mu: float | None = None,
                  mass: float = 0.2, solver: str | None = None, slip_opts: dict | None = None,
                  **scene_kw) -> HandSimReport:
    """Execute any hand's grasp in MuJoCo from its own MJCF (module docstring).

    Parameters
    ----------
    hand : MJCFHand
        A hand from :func:`graspopt.load_hand` (the MDH: :func:`graspopt.simulate`).
    placement : Placement
        This hand on ``grasp``'s contacts (:func:`graspopt.hand.place_contacts`).
    obj : Object2D
        The section, simulated as a prism (:func:`~graspopt.sim.hand_scene.build_hand_scene`).
    grasp : Grasp
        The planar contacts with friction.
    torques : array_like (n_joints,), optional
        Commanded joint torques (N m; N for slides); default :func:`squeeze_torques`.
    directions : int or array_like (m, 3)
        Slip-ramp wrench directions (N, N, N m about the object origin); an int: that
        many unit forces around the plane at the centroid (0: none).
    shake : bool
        Run the shake (:func:`hand_shake`).
    mu : float, optional
        Friction (default the grasp's first contact's).
    mass : float
        Object mass (kg).
    solver : str, optional
        LP backend of the predictions.
    slip_opts : dict, optional
        Options of the ramps (:data:`~graspopt.sim.slip.SLIP_DEFAULTS`).
    **scene_kw
        :func:`~graspopt.sim.hand_scene.build_hand_scene`'s ``thickness``, ``settings``,
        ``com``.

    Returns
    -------
    HandSimReport

    Raises
    ------
    InvalidInputError
        A hand without actuators, a placement of another hand or of other contacts,
        bad options (before anything is simulated).
    """
    from .experiments import planar_directions

    if not isinstance(grasp, Grasp):
        raise InvalidInputError(f"grasp must be a graspopt Grasp, got {type(grasp).__name__}")
    if not isinstance(obj, Object2D):
        raise InvalidInputError(f"obj must be an Object2D (simulated as a prism), got "
                                f"{type(obj).__name__}")
    if not hasattr(hand, "tip_names"):
        raise InvalidInputError(f"hand must be a hand loaded from an MJCF file "
                                f"(go.load_hand), got {type(hand).__name__}; the MDH is "
                                "simulated by go.simulate(obj)")
    check_placement(hand, placement, grasp)
    if isinstance(directions, (int, np.integer)) and not isinstance(directions, bool):
        D = planar_directions(int(directions), obj.centroid) if directions > 0 else np.zeros((0, 3))
    else:
        D = as_array("directions (fx, fy, mz)", directions, (None, 3), allow_vector=True)
    mu_ = float(grasp.mu[0]) if mu is None else as_scalar("mu", mu, 0.0)
    run_shake = as_flag("shake", shake)
    scene = build_hand_scene(hand, placement, obj, mu=mu_, mass=mass, **scene_kw)
    tau = (squeeze_torques(hand, placement, grasp, solver=solver) if torques is None
           else as_array("torques (N m)", torques, (hand.n_joints,)))
    _, geom = settle_grasp(scene, grasp, tau)
    name = obj.name or "object"
    if geom["link_contacts"] or not np.all(geom["touching"]):
        why = (f"links on the object: {geom['link_contacts']}" if geom["link_contacts"]
               else f"fingers {np.flatnonzero(~geom['touching']).tolist()} off the object")
        return HandSimReport(hand.name, name, False, f"the settled grasp is not the "
                             f"analysed one ({why})", geom, [], None, tau, {"scene": scene})
    slip = (hand_slip_tests(scene, grasp, tau, D, solver=solver, **(slip_opts or {}))
            if len(D) else [])
    sh = hand_shake(scene, grasp, tau, solver=solver) if run_shake else None
    return HandSimReport(hand.name, name, True, "", geom, slip, sh, tau, {"scene": scene})
