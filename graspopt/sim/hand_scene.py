"""Any hand's own MJCF and an object, as one MuJoCo scene (:func:`build_hand_scene`).

The scene is built with ``mujoco.MjSpec``, never by writing the hand again:

- **the world** is the object frame moved to a local origin (the section's centroid, as
  :mod:`graspopt.sim.model`; ``HandScene.info["origin"]``), with graspopt's contact and
  solver settings (:data:`graspopt.sim.model.CONTACT`: elliptic cones, ``impratio`` 100,
  the noslip post-solve, 1 ms steps) but stiffer contacts (:data:`HAND_CONTACT`:
  ``solref`` 0.002 s instead of 0.004 s; the servo below is in parallel with the
  contacts' compliance, so it takes a share of every change of squeeze: the parallel
  jaw's ramp along its jaws read 23 % early with 0.004 s and the servo at 2 mm, 0.8 %
  with 0.002 s and 20 mm);
- **the object**: a 2-D :class:`~graspopt.geometry.Object2D` as a prism of its convex
  pieces (:func:`graspopt.sim.model.object_mjcf`, ``thickness`` about the grasp plane
  ``z = 0``) or any ``(asset, body)`` MJCF pair of the same form (a mesh's pieces,
  :mod:`graspopt.sim.mesh3d`), on a free joint, with an inactive weld ``support``;
- **the hand**: its file read by ``MjSpec.from_file`` and attached (names prefixed
  ``hand/``) at a frame that is the :class:`~graspopt.hand.Placement`'s palm pose
  (hand-frame points ``x`` at ``R x + t``), its base fixed there. The edits: every hand
  geom takes the scene's contact parameters and friction ``mu`` (MuJoCo mixes
  ``solref`` between two geoms, so a soft hand geom would soften every fingertip
  contact); hand geoms collide with the object only (collision bits: the fingers'
  self-clearance is :func:`~graspopt.hand.place_contacts`' check, and a base fixed to
  the world is not filtered against its child links by MuJoCo: ``barrett.xml``'s palm
  overlaps its proximal links by 9 mm); on a fingertip's body only the fingertip geom
  meets the object (the analysis's contact is that sphere; ``barrett.xml``'s distal
  capsule, 11 mm in radius, covers its 10 mm tip sphere); its actuators are replaced
  by the **servo law** below, one per hand joint in the hand's joint order (so
  ``ctrl[j]`` is joint ``j``'s feed-forward); a massless marker body ``finger{i}`` is
  fixed to fingertip ``i``'s body (what :func:`graspopt.sim.run.tip_sliding_speed` asks
  for).

**The servo law** (issue 29: a finger of two or more joints under pure torque control
moves with the object when the load changes, the finger and the object rolling
together, so a commanded torque needs a joint impedance to be executable):

    tau_j = clip(u_j + k_p,j (q_ref,j - q_j) - k_d,j qdot_j, -tau_max,j, tau_max,j)

with ``u`` the commanded torques (``ctrl``, N m; N for slides), ``q_ref`` the settled pose
(:meth:`HandScene.hold`; the placement until then) and ``tau_max`` the hand's torque
limits (``hand.torque_limits``; MuJoCo's ``forcerange`` clips the sum). It is MuJoCo's
``general`` actuator with an affine bias (``biasprm = (k_p q_ref, -k_p, -k_d)``), so
the law runs inside the step. The gains (:data:`SERVO`): ``k_p = tau_max / deflection``
(the joint gives ``deflection`` under its full torque: 0.05 rad for hinges, 20 mm for
slides), ``k_d = 2 zeta sqrt(k_p m)`` with ``m`` the joint's diagonal of the joint-space
inertia at the placement (critical damping, ``zeta = 1``). Where the rigid model holds,
the commanded torques balance the contact forces and the servo adds nothing; it stops
the motions the torques do not determine (a finger's null space, a jaw pair's common
slide).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import as_array, as_scalar
from ..errors import InvalidInputError
from ..geometry import Object2D
from ..hand import Placement
from .model import CONTACT, local_object_mjcf, xml_numbers

__all__ = ["HandScene", "build_hand_scene", "check_placement", "contact_points", "SERVO",
           "HAND_CONTACT", "PLACEMENT_TOL", "limit_stiffness"]

#: The servo's gains (module docstring): full-torque deflection of a hinge (rad) and of
#: a slide (m), and the damping ratio.
SERVO = {"deflection_hinge": 0.05, "deflection_slide": 0.02, "zeta": 1.0}
#: The scene's contact settings: :data:`~graspopt.sim.model.CONTACT` with stiffer contacts
#: (``solref`` 0.002 s, twice the step; module docstring).
HAND_CONTACT = {**CONTACT, "solref": (0.002, 1.0)}
#: Largest distance (m) between a placed fingertip centre and where the grasp's contact
#: puts it, for the placement to be this hand's on this grasp.
PLACEMENT_TOL = 1e-4


@dataclass(frozen=True, eq=False)
class HandScene:
    """A compiled scene of a hand's MJCF and an object (module docstring).

    Attributes
    ----------
    model : mujoco.MjModel
    xml : str
        The scene as MJCF (``MjSpec.to_xml``), for inspection.
    hand : MJCFHand
        The hand (its own model and kinematics, hand frame).
    obj : Object2D or Object3D
        The object (its ``size`` scales rotations into motion).
    placement : Placement
    settings : dict
        The contact and solver settings (:data:`~graspopt.sim.model.CONTACT`).
    mass, thickness : float
        Object mass (kg) and prism height (m; ``nan`` for another object model).
    joint_qpos, joint_dof : ndarray (n_joints,)
        ``qpos`` and ``dof`` addresses of the hand's joints in the scene.
    object_qpos : int
        ``qpos`` address of the object's free joint.
    tip_geoms : ndarray (n_fingers,)
        The fingertip geoms, finger order.
    link_geoms, object_geoms : ndarray
        The hand's other collidable geoms; the object's geoms.
    kp, kd : ndarray (n_joints,)
        The servo's stiffness (N m/rad; N/m) and damping (N m s/rad; N s/m).
    info : dict
        ``origin`` (m, (3,)): the model's local origin in the object frame.
    """

    model: object
    xml: str
    hand: object
    obj: object
    placement: Placement
    settings: dict
    mass: float
    thickness: float
    joint_qpos: np.ndarray
    joint_dof: np.ndarray
    object_qpos: int
    tip_geoms: np.ndarray
    link_geoms: np.ndarray
    object_geoms: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    info: dict = field(default_factory=dict)

    @property
    def torque_limits(self) -> np.ndarray:
        """The hand's torque limits ``(n_joints,)`` (N m; N for slides)."""
        return np.asarray(self.hand.torque_limits, dtype=float)

    def hold(self, q_ref: object) -> None:
        """Set the servo's reference pose ``q_ref`` ``(n_joints,)`` (rad; m for slides).

        The reference lives in the model (``actuator_biasprm``): one run at a time per
        scene."""
        q = np.asarray(q_ref, dtype=float)
        self.model.actuator_biasprm[:, 0] = self.kp * q

    def data(self, q: object | None = None):
        """A fresh ``MjData`` with the hand at ``q`` (default the placement's joints), the
        servo's reference there, and ``mj_forward`` run."""
        import mujoco

        qv = self.placement.q if q is None else np.asarray(q, dtype=float)
        self.hold(qv)
        d = mujoco.MjData(self.model)
        d.qpos[self.joint_qpos] = qv
        mujoco.mj_forward(self.model, d)
        return d

    def hand_q(self, d) -> np.ndarray:
        """The hand's joint positions ``(n_joints,)`` in ``d``."""
        return np.asarray(d.qpos[self.joint_qpos], dtype=float).copy()


def contact_points(grasp) -> tuple[np.ndarray, np.ndarray]:
    """A planar ``Grasp``'s or a ``Grasp3D``'s contact points and inward normals, both
    ``(k, 3)`` (m, object frame; the planar grasp in ``z = 0``)."""
    p = np.asarray(grasp.points, dtype=float)
    n = np.asarray(grasp.normals, dtype=float)
    if p.shape[1] == 2:
        p, n = np.c_[p, np.zeros(len(p))], np.c_[n, np.zeros(len(n))]
    return p, n / np.linalg.norm(n, axis=1, keepdims=True)


def check_placement(hand, placement: object, grasp: object = None) -> Placement:
    """The placement, checked against the hand (and the grasp's contacts, when given).

    Raises
    ------
    InvalidInputError
        Not a Placement; joints or fingers of another hand; fingertips that the palm
        pose does not put on the grasp's contacts (more than :data:`PLACEMENT_TOL`).
    """
    if not isinstance(placement, Placement):
        raise InvalidInputError(f"placement must be a graspopt Placement (place_contacts), "
                                f"got {type(placement).__name__}")
    if np.shape(placement.q) != (hand.n_joints,) or any(
            not 0 <= f < hand.n_fingers for f in placement.fingers):
        raise InvalidInputError(
            f"placement is of another hand: {len(np.atleast_1d(placement.q))} joints, "
            f"fingers {list(placement.fingers)}, where {hand.name} has {hand.n_joints} "
            f"joints and {hand.n_fingers} fingers")
    if grasp is None:
        return placement
    pts, nrm = contact_points(grasp)
    if len(placement.fingers) != grasp.k:
        raise InvalidInputError(f"placement puts {len(placement.fingers)} fingers on "
                                f"contacts, the grasp has {grasp.k}")
    fi = list(placement.fingers)
    want = pts - np.asarray(hand.tip_radii)[fi, None] * nrm
    got = placement.to_object(hand.fingertips(placement.q)[fi])
    off = float(np.max(np.linalg.norm(got - want, axis=1)))
    if not off <= PLACEMENT_TOL:
        raise InvalidInputError(
            f"placement does not put {hand.name}'s fingertips on the grasp's contacts "
            f"({off * 1e3:.3g} mm off; a placement of another hand or other contacts?)")
    return placement


def _root_xml(s: dict, gravity: np.ndarray, asset: str, body: str, name: str) -> str:
    return f"""<mujoco model="{name}">
<compiler angle="radian" autolimits="true"/>
<option timestep="{s['timestep']}" cone="{s['cone']}" impratio="{s['impratio']}"
 noslip_iterations="{s['noslip_iterations']}" integrator="{s['integrator']}"
 iterations="{s['iterations']}" tolerance="{s['tolerance']}" gravity="{xml_numbers(gravity)}"/>
<default><geom contype="1" conaffinity="3" condim="3" solref="{xml_numbers(s['solref'])}"
 solimp="{xml_numbers(s['solimp'])}" margin="{s['margin']}"/></default>
<asset>{asset}</asset>
<worldbody>
<light pos="0 0 1" dir="0 0 -1" directional="true"/>
{body}
</worldbody>
<equality><weld name="support" body1="object" active="false"/></equality>
</mujoco>"""


def _hand_spec(hand, mujoco):
    if getattr(hand, "path", None) is None or not hasattr(hand, "tip_names"):
        raise InvalidInputError(
            f"hand must be a hand loaded from an MJCF file (go.load_hand), got "
            f"{type(hand).__name__}; the MDH is simulated by go.simulate(obj)")
    lim = np.asarray(hand.torque_limits, dtype=float)
    bad = [hand.joint_names[j] for j in np.flatnonzero(~(lim > 0))]
    if bad:
        raise InvalidInputError(
            f"hand {hand.name} has no actuator on joints {bad}: the scene drives every hand "
            "joint by its own force-limited actuator (add a <motor> per joint to the MJCF)")
    unlimited = [hand.joint_names[j] for j in range(len(lim)) if lim[j] == np.inf]
    if unlimited:
        raise InvalidInputError(
            f"hand {hand.name}'s actuators on joints {unlimited} have no force or control "
            "limit: the servo law needs each joint's torque limit")
    return mujoco.MjSpec.from_file(str(hand.path))


def _edit_hand(scene, hand, mujoco, s: dict, mu: float) -> None:
    """The scene's contact parameters on the hand's geoms; its actuators replaced by one
    servo per joint (module docstring); a marker body ``finger{i}`` on each fingertip."""
    tip_bodies = {scene.geom(f"hand/{n}").parent.name for n in hand.tip_names}
    tips = {f"hand/{n}" for n in hand.tip_names}
    for g in scene.geoms:
        if g.name.startswith("hand/") or g.parent.name.startswith("hand/"):
            if g.contype or g.conaffinity:  # the object only (bit 2 against its bit 1)
                on_tip = g.parent.name in tip_bodies and g.name not in tips
                g.contype, g.conaffinity = (0, 0) if on_tip else (2, 0)
            g.solref = list(s["solref"])
            g.solimp = list(s["solimp"]) + [0.5, 2.0]
            g.friction = [mu, 0.005, 0.0001]
            g.condim = 3
            g.margin = s["margin"]
    for name, rho in zip(hand.tip_names, _tip_torsion(hand), strict=True):
        if rho > 0:  # a soft finger: the MJCF's condim, the torsion mu rho (module docstring)
            g = scene.geom(f"hand/{name}")
            g.condim = int(hand.model.geom_condim[hand.tip_geoms[list(hand.tip_names)
                                                                 .index(name)]])
            g.friction = [mu, mu * rho, 0.0001]
            g.priority = 1
    for a in list(scene.actuators):
        scene.delete(a)
    for name, tau in zip(hand.joint_names, hand.torque_limits, strict=True):
        a = scene.add_actuator(name=f"servo/{name}", target=f"hand/{name}")
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        a.gainprm[0] = 1.0
        a.gear[0] = 1.0
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.ctrlrange = [-float(tau), float(tau)]
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.forcerange = [-float(tau), float(tau)]
    for i, gname in enumerate(hand.tip_names):
        geom = scene.geom(f"hand/{gname}")
        geom.parent.add_body(name=f"finger{i}")


def _tip_torsion(hand) -> np.ndarray:
    """Per fingertip, its soft-finger torsion length (m; 0 for a point contact)."""
    t = np.asarray(getattr(hand, "tip_torsion", np.zeros(0)), dtype=float)
    if t.shape != (len(hand.tip_names),):
        return np.zeros(len(hand.tip_names))
    return np.where(t > 0, t, 0.0)


def _gains(m, d, hand, dof: np.ndarray, mujoco) -> tuple[np.ndarray, np.ndarray]:
    """Servo stiffness and damping per joint (:data:`SERVO`)."""
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    slide = hand.joint_slides()
    defl = np.where(slide, SERVO["deflection_slide"], SERVO["deflection_hinge"])
    kp = np.asarray(hand.torque_limits, dtype=float) / defl
    kd = 2 * SERVO["zeta"] * np.sqrt(kp * np.diag(M)[dof])
    return kp, kd


def limit_stiffness(scene) -> np.ndarray:
    """MuJoCo's range-limit stiffness per hand joint ``(n_joints,)`` (N m/rad; N/m for
    slides; 0 for an unlimited joint), from the scene's own values.

    A joint pushed ``r`` into its limit is a soft constraint: at rest (no velocity, no
    acceleration) MuJoCo's constraint force is ``R^-1 a_ref = k d r / ((1 - d) A)``, with
    ``k = d / (d_max^2 t_c^2 zeta^2)`` (``solreflimit = (t_c, zeta)``, the time constant
    at least twice the step unless ``refsafe`` is disabled), the impedance ``d``
    (``solimplimit``) and ``A`` the joint's ``dof_invweight0`` (the constraint's
    approximate inverse inertia). Beyond the impedance's width (``solimplimit[2]``, 1 mm
    or 1 mrad by default) ``d = d_max`` and the limit is the linear spring
    ``1 / (t_c^2 zeta^2 (1 - d_max) A)``, returned here (the width's share of a deflection
    neglected). A negative ``solreflimit`` ``(-k', -b')`` gives ``k = k' / d_max^2``
    (``k' / ((1 - d_max) A)``). Checked against MuJoCo on a single joint pushed into
    its limit in ``tests/test_hand_servo.py``.
    """
    import mujoco

    m = scene.model
    dof = np.asarray(scene.joint_dof, dtype=int)
    jnt = m.dof_jntid[dof]
    tc, zeta = m.jnt_solref[jnt, 0].copy(), m.jnt_solref[jnt, 1]
    dmax = np.clip(m.jnt_solimp[jnt, 1], 1e-4, 1.0 - 1e-4)
    iw = m.dof_invweight0[dof]
    safe = not (m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_REFSAFE)
    pos = tc > 0
    tcs = np.where(pos & safe, np.maximum(tc, 2.0 * m.opt.timestep), tc)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(pos, 1.0 / (dmax ** 2 * tcs ** 2 * zeta ** 2), -tc / dmax ** 2)
        out = k * dmax ** 2 / ((1.0 - dmax) * iw)
    return np.where(m.jnt_limited[jnt].astype(bool), out, 0.0)


# size: one scene assembled step by step (root, object, hand attached, edits, indices)
def build_hand_scene(hand, placement: Placement, obj, mu: float = 0.5, mass: float = 0.2,
                     thickness: float | None = None, gravity: object = (0.0, 0.0, 0.0),
                     settings: dict | None = None, com: object = None,
                     object_xml: tuple | None = None, origin: object = None) -> HandScene:
    """The scene of ``hand``'s own MJCF at ``placement``'s palm pose and the object.

    Parameters
    ----------
    hand : MJCFHand
        A hand loaded from an MJCF file (:func:`graspopt.load_hand`), every joint driven.
    placement : Placement
        Joints ``q`` and the palm pose (:func:`graspopt.hand.place_contacts`).
    obj : Object2D or Object3D
        A section (simulated as a prism) or, with ``object_xml``, the object it names.
    mu : float
        Friction of every contact.
    mass : float
        Object mass (kg).
    thickness : float, optional
        Prism height (m) about ``z = 0``; default the smallest fingertip radius (the
        fingertips meet the prism's sides in the grasp plane, the links above it).
    gravity : array_like (3,)
        Gravity (m/s^2, object frame); default none.
    settings : dict, optional
        Overrides of :data:`HAND_CONTACT`.
    com : array_like (2,) or (3,), optional
        Centre of mass (m, object frame); default the prism's centroid.
    object_xml : (str, str), optional
        MJCF ``(asset, body)`` of another object model about ``obj``'s centroid (a body
        ``object`` with a free joint ``object_free``).
    origin : array_like (3,), optional
        The model's local origin (m, object frame; ``object_xml`` is about it); default
        the section's centroid.

    Returns
    -------
    HandScene

    Raises
    ------
    InvalidInputError
        A hand that is not from a file or has an undriven or unlimited joint; a
        placement of another hand; bad numbers.
    """
    from ..hand.mjcf import require_mujoco

    mujoco = require_mujoco()
    hspec = _hand_spec(hand, mujoco)
    check_placement(hand, placement)
    mu_ = as_scalar("mu", mu, low=0.0)
    mass_ = as_scalar("mass", mass, low=0.0, strict_low=True, unit="kg")
    s = {**HAND_CONTACT, **(settings or {})}
    bad = set(s) - set(CONTACT)
    if bad:
        raise InvalidInputError(f"unknown settings {sorted(bad)}; known: {sorted(CONTACT)}")
    if origin is None:
        origin = np.r_[obj.centroid, 0.0]
    origin = as_array("origin (m)", origin, (3,))
    th = float("nan")
    if object_xml is None:
        if not isinstance(obj, Object2D):
            raise InvalidInputError("obj must be an Object2D (a prism) or come with "
                                    "object_xml (its MJCF pieces)")
        th = (float(np.min(hand.tip_radii)) if thickness is None
              else as_scalar("thickness", thickness, low=0.0, strict_low=True, unit="m"))
        asset, body = local_object_mjcf(obj, origin, mass_, th, mu_, True, com)
    else:
        asset, body = object_xml
    scene = mujoco.MjSpec.from_string(_root_xml(s, np.asarray(gravity, dtype=float), asset,
                                                body, f"{hand.name}_{obj.name or 'object'}"))
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(placement.rotation).as_quat()
    frame = scene.worldbody.add_frame(pos=list(placement.translation - origin),
                                      quat=[w, x, y, z])
    scene.attach(hspec, prefix="hand/", frame=frame)
    _edit_hand(scene, hand, mujoco, s, mu_)
    try:
        m = scene.compile()
    except ValueError as e:
        raise InvalidInputError(f"MuJoCo refused the scene of {hand.name} and "
                                f"{obj.name or 'the object'}: {str(e).splitlines()[0]}") from e
    jid = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"hand/{n}") for n in hand.joint_names]
    gid = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"hand/{n}") for n in hand.tip_names]
    ob = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
    objg = np.flatnonzero(m.geom_bodyid == ob)
    coll = (m.geom_contype != 0) | (m.geom_conaffinity != 0)
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(m.ngeom)]
    links = np.array([g for g in range(m.ngeom) if coll[g] and names[g].startswith("hand/")
                      and g not in gid], dtype=int)
    jq, jd = m.jnt_qposadr[jid].copy(), m.jnt_dofadr[jid].copy()
    d = mujoco.MjData(m)
    d.qpos[jq] = placement.q
    mujoco.mj_forward(m, d)
    kp, kd = _gains(m, d, hand, jd, mujoco)
    m.actuator_biasprm[:, 1] = -kp
    m.actuator_biasprm[:, 2] = -kd
    oq = int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "object_free")])
    sc = HandScene(model=m, xml=scene.to_xml(), hand=hand, obj=obj, placement=placement,
                   settings=s, mass=mass_, thickness=th, joint_qpos=jq, joint_dof=jd,
                   object_qpos=oq, tip_geoms=np.array(gid, dtype=int), link_geoms=links,
                   object_geoms=objg, kp=kp, kd=kd,
                   info={"origin": origin, "n_pieces": len(objg)})
    sc.hold(placement.q)
    return sc
