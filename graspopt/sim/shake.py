"""The shake test: the field's check of a grasp (DexGraspBench's protocol) in MuJoCo.

DexGraspBench (the simulation benchmark of BODex, ICRA 2025; ``src/task/eval_func``)
checks a grasp by holding it and pushing the object: a force of ``10 m`` N (about 1 g
times the object's mass) at its centre of mass along ``-x, +x, -y, +y, -z, +z`` in turn,
each for 2 s (from a fresh grasp each time), and calls the grasp a success when the
object has moved less than 5 cm and turned less than 15 deg from where it started
(measured during the push, which stops early once a threshold is crossed).

:func:`shake_test` runs that protocol on a successful
:class:`~graspopt.pipeline3d.MeshGraspReport`, in the model of
:func:`graspopt.sim.mesh3d.build_mesh_model` (the mesh's convex pieces, the hand at the
seated IK, the joint motors at the report's commanded torques ``report.forces.torques``):

1. the fingers close with the torques ramped in over ``close`` (0.1 s) while the weld
   ``support`` holds the object where the analysis put it; the weld is released;
2. the grasp settles for ``settle`` (0.3 s) under the torques and, with ``gravity`` (the
   default), the object's weight;
3. for each direction, from that settled state: the push ``mass * accel`` (N; default
   ``accel`` 9.81 m/s^2, 1 g) at the centre of mass along the mesh frame's axis, held
   ``seconds`` (2 s) with the torques fixed;
4. the direction passes when, throughout the push, the centre of mass stays within
   ``max_translation`` (5 cm) of where it started (the analysis's placement, before the
   fingers closed, as DexGraspBench measures from the pre-grasp object pose) and the
   object's rotation from there (the angle of the relative rotation) stays below
   ``max_rotation`` (15 deg). The grasp passes when every direction does.

Gravity is on by default, unlike DexGraspBench (which disables it: its hands are
position-controlled and squeeze towards a target pose, with no task load). graspopt's
commanded torques are the lift task's, computed so that the contact forces carry the
object's weight: with gravity off they would push the object by its weight's opposite.
For a stable-pose plane (``rest``, default: whenever the report's plane is one) the torques
are computed for the object resting in that pose, so the weight and the six pushes are
along the resting pose's axes (:func:`~graspopt.pipeline.mesh_pushes.rest_axes`: the table's
``z`` up, turned into the mesh frame), the load the torques were computed for; the report's
``shake_pushes`` predicts the same.
The weight acts on the object only (a force ``mass g`` along the mesh's ``-z`` at the
centre of mass): the hand's links are weightless, as in the analysis. ``gravity=False``
is DexGraspBench's setting (for torques that squeeze without a load). The mesh's ``z``
is up (the lift task's), and the pushes are along the mesh frame's axes.

The prediction beside it (:func:`fixed_torque_forces_6d`, from
:mod:`graspopt.pipeline.mesh_pushes`, which the report's ``pushes`` also use): with the
torques fixed and rigid point contacts, the three fingers' nine contact force components
are fixed by the six equilibrium equations and the three joint torques; the grasp is
predicted to hold a push when those forces lie inside every friction cone
(``friction_use`` < 1: the largest ``|f_t| / (mu f_n)`` over the contacts). A grasp
outside a cone slips, but may catch again within 5 cm, so the two can disagree
(``benchmarks/results/ycb3d_shake.md`` counts how often and classifies why).
``extra_contacts`` counts, per push, the most contacts the three-contact model does not
have (fingertip on fingertip or link, a link on the object, a fingertip touching the object
in two places) seen during the push: where one appears the model's forces are not the
simulation's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array, as_flag, as_scalar
from ..errors import GraspOptError, InvalidInputError
from ..pipeline.mesh_pushes import (
    PUSH_LABELS,
    G,
    fixed_torque_forces_6d,
    fixed_torque_scale_6d,
    friction_use,
    push_directions,
    rest_axes,
)

__all__ = ["ShakeResult", "shake_test", "shake_directions", "shake_motion", "shake_loads",
           "fixed_torque_forces_6d", "fixed_torque_scale_6d",
           "SHAKE_DEFAULTS", "G"]

#: The protocol's settings (SI: m/s^2, s, m, rad).
SHAKE_DEFAULTS = {"accel": G, "seconds": 2.0, "close": 0.1, "settle": 0.3,
                  "max_translation": 0.05, "max_rotation": float(np.radians(15.0))}
LABELS = PUSH_LABELS


#: The pushes' unit directions, mesh frame, rows ``+x, -x, +y, -y, +z, -z``, (6, 3).
shake_directions = push_directions


@dataclass(frozen=True)
class ShakeResult:
    """One shake test (:func:`shake_test`); rows in the order of ``labels``.

    Attributes
    ----------
    labels : tuple of str
        ``"+x", "-x", ...`` (mesh frame).
    directions : ndarray (m, 3)
        Unit push directions (mesh frame).
    force : float
        The push's magnitude (N), ``mass * accel``.
    translation, rotation : ndarray (m,)
        Largest distance (m) of the centre of mass from its start and largest rotation
        angle (rad) from the start during each push (up to where it stopped).
    duration : ndarray (m,)
        Time (s) each push ran: ``seconds``, or less where a threshold was crossed.
    held : ndarray (m,) of bool
        Within both thresholds throughout.
    settled_translation, settled_rotation : float
        Motion (m, rad) while the grasp closed and settled, before any push.
    predicted : ndarray (m,) of bool
        The rigid fixed-torque prediction (module docstring): the forces in every cone.
    friction_use : ndarray (m,)
        Largest ``|f_t| / (mu f_n)`` of that prediction (``inf`` where a finger would
        pull, ``nan`` where the torques do not fix the forces).
    mass : float
        Object mass (kg).
    gravity : bool
    max_translation, max_rotation : float
        The thresholds (m, rad).
    torques : ndarray (3,)
        The joint torques held (N m).
    rest : bool
        Gravity and the pushes along the plane's resting pose (a stable-pose plane),
        ``directions`` in the mesh frame; False: the mesh's axes as placed.
    extra_contacts : ndarray (m,) of int
        Most contacts during each push that the three-contact model does not have (module
        docstring).
    settled_extra : int
        The same at the end of settling.
    """

    labels: tuple
    directions: np.ndarray
    force: float
    translation: np.ndarray
    rotation: np.ndarray
    duration: np.ndarray
    held: np.ndarray
    settled_translation: float
    settled_rotation: float
    predicted: np.ndarray
    friction_use: np.ndarray
    mass: float
    gravity: bool
    max_translation: float
    max_rotation: float
    torques: np.ndarray
    rest: bool = False
    extra_contacts: np.ndarray | None = None
    settled_extra: int = 0

    @property
    def passed(self) -> bool:
        """Every push held (the protocol's success)."""
        return bool(np.all(self.held))

    @property
    def predicted_pass(self) -> bool:
        """Every push predicted to hold."""
        return bool(np.all(self.predicted))

    def to_dict(self) -> dict:
        """The fields (SI, lists) and ``passed``, for JSON."""
        from ..pipeline import encode

        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        return encode({**d, "passed": self.passed})

    def summary(self) -> str:
        """One line per push and the verdict."""
        lines = [f"shake test ({'gravity on' if self.gravity else 'gravity off'}, "
                 f"{self.force:.3g} N pushes): {'PASSED' if self.passed else 'FAILED'}; "
                 f"settled {self.settled_translation * 1e3:.2f} mm, "
                 f"{np.degrees(self.settled_rotation):.2f} deg"]
        for k, lab in enumerate(self.labels):
            lines.append(f"  {lab}: {'held' if self.held[k] else 'LOST'} "
                         f"(moved {self.translation[k] * 1e3:.2f} mm, turned "
                         f"{np.degrees(self.rotation[k]):.2f} deg over "
                         f"{self.duration[k]:.2f} s; predicted "
                         f"{'to hold' if self.predicted[k] else 'to slip'}, friction use "
                         f"{self.friction_use[k]:.3g})")
        return "\n".join(lines)


def _pose(sm, d, body: int) -> tuple[np.ndarray, np.ndarray]:
    """Centre of mass (m, model world) and rotation matrix of the object."""
    return d.xipos[body].copy(), d.xmat[body].reshape(3, 3).copy()


def shake_motion(p0: object, R0: object, p: object, R: object) -> tuple[float, float]:
    """How far an object moved between two poses, as the protocol measures it: the
    distance (m) between the centres of mass ``p0`` and ``p`` ((3,), m) and the angle (rad)
    of the relative rotation ``R R0^T`` (rotation matrices (3, 3), world axes), from its
    trace (``cos a = (tr - 1) / 2``)."""
    p0, p = as_array("p0", p0, (3,)), as_array("p", p, (3,))
    R0, R = as_array("R0", R0, (3, 3)), as_array("R", R, (3, 3))
    c = 0.5 * (np.trace(R @ R0.T) - 1.0)
    return float(np.linalg.norm(p - p0)), float(np.arccos(np.clip(c, -1.0, 1.0)))


def _extra(sm, d) -> int:
    """Contacts the three-contact model does not have: every active contact but one
    fingertip-object contact per fingertip (a second one of a fingertip counts)."""
    tips = {int(g) for g in sm.tip_geoms}
    obj = {int(g) for g in sm.object_geoms}
    seen, extra = set(), 0
    for c in range(d.ncon):
        g1, g2 = int(d.contact[c].geom1), int(d.contact[c].geom2)
        tip = g1 if g1 in tips else g2 if g2 in tips else -1
        if tip >= 0 and ({g1, g2} - {tip}) <= obj and tip not in seen:
            seen.add(tip)
        else:
            extra += 1
    return extra


def shake_loads(plane, mass: float, gravity: bool = True, rest: bool | None = None
                ) -> tuple[np.ndarray, np.ndarray, bool]:
    """The shake's loads in the mesh frame: the weight (N, (3,); zeros without
    ``gravity``), the pushes' unit directions ((6, 3), rows :data:`LABELS`) and whether
    they are the resting pose's (``rest``: default, whenever ``plane`` is a stable-pose
    plane; the world's ``z`` up is then the table's, :func:`rest_axes`; otherwise the
    mesh's own axes, ``z`` up). ``mass`` in kg. ``rest=True`` for a plane without a
    resting pose is refused."""
    turn = rest_axes(plane)
    use_rest = turn is not None if rest is None else as_flag("rest", rest)
    if use_rest and turn is None:
        raise InvalidInputError("rest=True: the report's plane is not a stable-pose plane "
                                "(it has no resting pose); pass rest=None or False")
    axes3 = turn if use_rest else np.eye(3)  # the world's axes in the mesh frame (columns)
    m = as_scalar("mass", mass, 0.0, unit="kg")
    weight = axes3 @ [0.0, 0.0, -m * G] if gravity else np.zeros(3)
    return weight, shake_directions() @ axes3.T, bool(use_rest)


def _angle(R: np.ndarray, R0: np.ndarray) -> float:
    return shake_motion(np.zeros(3), R0, np.zeros(3), R)[1]


def _options(report, mass, torques, gravity, opts) -> tuple[dict, float, np.ndarray, bool]:
    """shake_test's options checked before any model is built."""
    bad = set(opts) - set(SHAKE_DEFAULTS)
    if bad:
        raise InvalidInputError(f"unknown shake_test options {sorted(bad)}; known: "
                                f"{sorted(SHAKE_DEFAULTS)}")
    o = {**SHAKE_DEFAULTS, **opts}
    for k in ("seconds", "max_translation", "max_rotation"):
        o[k] = as_scalar(k, o[k], 0.0, strict_low=True)
    for k in ("accel", "close", "settle"):
        o[k] = as_scalar(k, o[k], 0.0)
    if not getattr(report, "success", False) or getattr(report, "contacts", None) is None:
        raise InvalidInputError("report must be a successful MeshGraspReport of grasp_mesh "
                                "with its 3-D contacts (verify_3d=True)")
    if mass is None:
        try:
            mass = float(report.report.context.task.mass)
        except (AttributeError, TypeError, GraspOptError):  # no live 2-D report
            mass = 0.0
        mass = mass if mass > 0 else 0.2
    m = as_scalar("mass", mass, 0.0, strict_low=True, unit="kg")
    if torques is None:
        f = getattr(report, "forces", None)
        if f is None or not getattr(f, "feasible", False):
            raise InvalidInputError("torques: the report commands none (its forces are "
                                    "infeasible); pass torques=")
        torques = f.torques
    tau = as_array("torques (N m)", torques, (3,))
    return o, m, tau, as_flag("gravity", gravity)


# size: the protocol's steps in order (close, settle, the pushes with their early stop),
# each a few lines of MuJoCo stepping (about 70 lines).
def shake_test(report, mass: float | None = None, torques: object = None,
               gravity: bool = True, model: dict | None = None,
               check_every: int = 10, rest: bool | None = None, **opts) -> ShakeResult:
    """DexGraspBench's shake protocol on a mesh grasp (see the module docstring).

    Parameters
    ----------
    report : MeshGraspReport
        A successful report of :func:`graspopt.grasp_mesh` (3-D contacts checked).
    mass : float, optional
        Object mass (kg); default the task's (0.2 kg where the task has none).
    torques : array_like (3,), optional
        Joint torques held (N m); default the report's commanded ``forces.torques``.
    gravity : bool
        The object's weight on (default; the module docstring says why).
    model : dict, optional
        Options of :func:`~graspopt.sim.mesh3d.build_mesh_model` (``pieces``,
        ``patches``, ...).
    check_every : int
        Steps between pose checks (1 ms steps).
    rest : bool, optional
        Gravity and the pushes along the plane's resting pose (module docstring); default
        True for a stable-pose plane (``report.plane.info["pose"]``), False otherwise
        (the mesh as placed, ``z`` up); True for another plane is refused.
    **opts
        :data:`SHAKE_DEFAULTS`: ``accel`` (m/s^2), ``seconds``, ``close``, ``settle``
        (s), ``max_translation`` (m), ``max_rotation`` (rad).

    Returns
    -------
    ShakeResult
    """
    import mujoco

    from .mesh3d import build_mesh_model

    o, m, tau, grav = _options(report, mass, torques, gravity, opts)
    every = max(1, int(check_every))
    c3, fr = report.contacts, report.plane.frame
    weight, D, use_rest = shake_loads(report.plane, m, grav, rest)
    sm = build_mesh_model(report, mass=m, **(model or {}))
    b = mujoco.mj_name2id(sm.model, mujoco.mjtObj.mjOBJ_BODY, "object")
    dt = sm.model.opt.timestep
    w_plane = fr.vectors_to_plane(weight)
    d = sm.data(c3.ik.theta)
    p_start, R_start = _pose(sm, d, b)
    d.eq_active[0] = 1
    n_close = int(round(o["close"] / dt))
    for k in range(n_close):
        d.ctrl[:] = tau * min(1.0, (k + 1) / max(n_close, 1))
        mujoco.mj_step(sm.model, d)
    d.ctrl[:] = tau
    d.eq_active[0] = 0
    d.xfrc_applied[b] = np.r_[w_plane, 0.0, 0.0, 0.0]
    for _ in range(int(round(o["settle"] / dt))):
        mujoco.mj_step(sm.model, d)
    p, R = _pose(sm, d, b)
    settled = (float(np.linalg.norm(p - p_start)), _angle(R, R_start))
    settled_extra = _extra(sm, d)
    snap = mujoco.MjData(sm.model)
    mujoco.mj_copyData(snap, sm.model, d)
    com = report.mesh.center_mass(hull=not report.mesh.watertight)  # mesh frame
    n = len(D)
    tr, rot, dur = np.zeros(n), np.zeros(n), np.zeros(n)
    held, pred, use = np.zeros(n, bool), np.zeros(n, bool), np.zeros(n)
    extra = np.zeros(n, int)
    push = m * o["accel"]
    n_push = int(round(o["seconds"] / dt))
    for i, e in enumerate(D):
        f = weight + push * e  # mesh frame, at the centre of mass
        x = fixed_torque_forces_6d(c3.grasp, c3.axes, tau, np.r_[f, np.cross(com, f)])
        use[i] = friction_use(x, np.asarray(c3.grasp.mu, dtype=float))
        pred[i] = bool(use[i] < 1.0)
        mujoco.mj_copyData(d, sm.model, snap)
        d.xfrc_applied[b] = np.r_[fr.vectors_to_plane(f), 0.0, 0.0, 0.0]
        ok, k = True, 0
        while k < n_push and ok:
            for _ in range(min(every, n_push - k)):
                mujoco.mj_step(sm.model, d)
            k = min(n_push, k + every)
            p, R = _pose(sm, d, b)
            t_i, a_i = shake_motion(p_start, R_start, p, R)
            tr[i], rot[i] = max(tr[i], t_i), max(rot[i], a_i)
            extra[i] = max(extra[i], _extra(sm, d))
            ok = tr[i] < o["max_translation"] and rot[i] < o["max_rotation"]
        held[i], dur[i] = ok, k * dt
    return ShakeResult(labels=LABELS, directions=D, force=float(push), translation=tr,
                       rotation=rot, duration=dur, held=held,
                       settled_translation=settled[0], settled_rotation=settled[1],
                       predicted=pred, friction_use=use, mass=m, gravity=grav,
                       max_translation=o["max_translation"],
                       max_rotation=o["max_rotation"], torques=tau, rest=use_rest,
                       extra_contacts=extra, settled_extra=settled_extra)
