"""Hands from MJCF files (and URDF through MuJoCo's compiler): :func:`load_hand`.

A hand file is read by MuJoCo (``mujoco.MjModel.from_xml_path``; a ``.urdf`` is converted
by MuJoCo's own compiler where it can) and becomes an :class:`MJCFHand`, one
:class:`~graspopt.hand.Hand`:

- **joints**: every hinge and slide joint on the chain from the world to a fingertip
  (free and ball joints, and joints of bodies that carry no fingertip, such as an object
  in the same file, are not the hand's); ``joint_range`` is MuJoCo's ``jnt_range``
  (``-inf``/``inf`` where a joint is unlimited).
- **fingers**: one per fingertip geom: the geoms named by ``fingertips=``, or else, for
  each leaf body of the kinematic tree below a hand joint, the last sphere or capsule
  geom of the deepest body of its chain that has one (collidable geoms first). A finger's
  joints are the hand joints on its chain (a joint shared by two chains, a wrist, is in
  both).
- **torque limits**: per joint, the sum over the actuators that drive it directly
  (``trntype`` joint) of ``|gear| * max |actuator_forcerange|`` (a force-limited
  actuator), ``|gear| * |gain| * max |ctrlrange|`` (a control-limited motor without
  force limits) or ``inf`` (nothing limits it), capped by the joint's own
  ``actuatorfrcrange``; a joint no actuator drives directly (tendon or coupled
  transmissions are not read) holds no torque: ``0``.
- **kinematics**: ``mj_kinematics`` (and ``mj_comPos``) at ``q`` with every other joint at
  ``qpos0``; fingertip centres are the tip geoms' ``geom_xpos``, the contact Jacobian is
  ``mj_jac`` at each physical contact point on the fingertip's body (the convention of
  :mod:`graspopt.hand.protocol`).
- **contact model** (per fingertip, from its geom's ``condim`` and ``friction``; the
  convention of :func:`tip_contact`): ``condim`` 3 is a point contact with friction
  (``"point_friction"``); ``condim`` 4 or 6 a **soft finger** (``"soft_finger"``: the
  torsional moment about the contact normal bounded by ``|m_n| <= mu rho f_n``), its
  torsion length ``rho = friction[1] / friction[0]`` (m): MuJoCo's elliptic cone of a
  ``condim`` 4 contact is ``f_n^2 >= (f_1^2 + f_2^2) / mu_s^2 + m_n^2 / mu_t^2`` with
  ``mu_s = friction[0]`` and ``mu_t = friction[1]`` (the torsional coefficient, a length;
  MuJoCo's documentation, Computation, "condim" and "Friction cones"), which is
  graspopt's soft-finger cone ``|(f_1, f_2, m_n / rho)| <= mu f_n`` with ``mu = mu_s``;
  ``condim`` 6's rolling friction is not modelled (a soft finger, conservatively). A soft
  fingertip with no torsional friction (``friction[1] = 0``) is a point contact; a
  ``condim`` 1 fingertip (frictionless) or a soft one without sliding friction is refused.
  The hand's :attr:`MJCFHand.contact_model` is ``"soft_finger"`` when every fingertip is
  one (its :attr:`~MJCFHand.torsion_radius` the smallest of theirs), else
  ``"point_friction"`` (a soft fingertip among point ones is taken as a point contact).
- **self-collision**: the smallest distance between collidable geoms of the bodies that
  belong to one finger only, over pairs of different fingers (spheres and capsules as
  segments with a radius, so an overlap has its depth; other geoms by
  ``mj_geomDistance``).

The hand frame is the file's world frame with the hand's base where the file puts it.
MuJoCo is the ``sim`` extra: it is imported inside these functions, never by ``import
graspopt``. The bundled hands are files of the package (``graspopt/data/hands/*.xml``,
:func:`bundled_hands`); ``load_hand("mdh")`` is the :class:`~graspopt.hand.MDH` itself (its
MJCF is what :func:`graspopt.sim.model.hand_mjcf` writes).
"""

from __future__ import annotations

import functools
import reprlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validate import as_array
from ..errors import InvalidInputError, SolverNotFoundError
from .mdh import MDH
from .protocol import as_contact_points

__all__ = ["MJCFHand", "load_hand", "hand_from_model", "bundled_hands", "hand_path",
           "tip_contact", "HANDS_DIR", "BUNDLED", "SOFT_CONDIM"]

#: The folder of the bundled hand files (package data).
HANDS_DIR = Path(__file__).resolve().parent.parent / "data" / "hands"
#: The bundled MJCF hands, by name (``load_hand(name)``); ``"mdh"`` is the MDH itself.
BUNDLED = ("parallel_jaw", "barrett", "robotiq3f", "allegro")
#: Largest distance (m) ``self_clearance`` looks for; pairs farther apart report it.
CLEARANCE_DISTMAX = 1.0
#: The fingertip ``condim`` values that make a soft-finger contact (torsional friction).
SOFT_CONDIM = (4, 6)


def require_mujoco():
    """Import MuJoCo or raise :class:`~graspopt.errors.SolverNotFoundError` saying how."""
    try:
        import mujoco
    except ImportError as e:
        raise SolverNotFoundError("loading a hand from MJCF needs MuJoCo: pip install "
                                  "'graspopt[sim]' (or pip install 'mujoco>=4.0,<5')") from e
    return mujoco


def bundled_hands() -> list[str]:
    """Names :func:`load_hand` knows: ``"mdh"`` and the bundled MJCF hands."""
    return ["mdh", *BUNDLED]


def hand_path(name: str) -> Path:
    """The MJCF file of a bundled hand (``graspopt/data/hands/<name>.xml``)."""
    if name not in BUNDLED:
        raise InvalidInputError(f"unknown bundled hand {name!r}; choose one of "
                                f"{bundled_hands()} or pass a path to an MJCF/URDF file")
    return HANDS_DIR / f"{name}.xml"


@dataclass(frozen=True, eq=False)
class MJCFHand:
    """A hand compiled by MuJoCo from MJCF (see the module docstring for what is read).

    Its kinematics run on one scratch ``MjData`` of its own: one hand object is not for
    concurrent use from several threads (load one per thread; loading takes milliseconds).

    Attributes
    ----------
    name : str
        The model's name (the file's ``<mujoco model=...>``, else its stem).
    path : str or None
        The file it was loaded from.
    model : mujoco.MjModel
        The compiled model (the fingertips' and joints' ids below index it).
    joint_ids, qpos_adr, dof_adr : ndarray (n_joints,)
        MuJoCo's joint ids of the hand's joints, and their ``qpos`` and ``dof`` addresses.
    joint_names : tuple of str
    finger_joints : tuple of tuple of int
        Hand-joint indices per finger, proximal first.
    joint_range : ndarray (n_joints, 2)
        Joint limits (rad; m for slide joints).
    torque_limits : ndarray (n_joints,)
        Largest joint torque (N m; N for slide joints).
    tip_geoms, tip_bodies : ndarray (n_fingers,)
        The fingertip geoms and the bodies they are fixed to.
    tip_names : tuple of str
    tip_radii : ndarray (n_fingers,)
        Fingertip radius (m): the sphere's or capsule's.
    finger_geoms : tuple of ndarray
        Per finger, the collidable geoms of the bodies that belong to it alone.
    tip_condim : ndarray (n_fingers,)
        The fingertip geoms' MuJoCo ``condim`` (3: point contact; 4 or 6: soft finger).
    tip_torsion : ndarray (n_fingers,)
        Per fingertip, its soft-finger torsion length ``rho`` (m; ``nan`` for a point
        contact): ``friction[1] / friction[0]`` (:func:`tip_contact`).
    """

    name: str
    path: str | None
    model: object
    joint_ids: np.ndarray
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    joint_names: tuple
    finger_joints: tuple
    joint_range: np.ndarray
    torque_limits: np.ndarray
    tip_geoms: np.ndarray
    tip_bodies: np.ndarray
    tip_names: tuple
    tip_radii: np.ndarray
    finger_geoms: tuple
    tip_condim: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    tip_torsion: np.ndarray = field(default_factory=lambda: np.zeros(0))
    _data: object = field(default=None, repr=False)

    @property
    def contact_model(self) -> str:
        """``"soft_finger"`` when every fingertip is a soft finger, else
        ``"point_friction"`` (the module docstring's convention)."""
        t = np.asarray(self.tip_torsion, dtype=float)
        return "soft_finger" if len(t) and bool(np.all(t > 0)) else "point_friction"

    @property
    def torsion_radius(self) -> float:
        """The soft fingers' torsion length ``rho`` (m): the smallest over the fingertips;
        ``nan`` for point contacts."""
        return (float(np.min(self.tip_torsion)) if self.contact_model == "soft_finger"
                else float("nan"))

    @property
    def n_fingers(self) -> int:
        """The number of fingertips."""
        return len(self.tip_geoms)

    @property
    def n_joints(self) -> int:
        """The number of hand joints (the length of ``q``)."""
        return len(self.joint_ids)

    def joint_slides(self) -> np.ndarray:
        """Whether each hand joint is a slide joint (its unit is m, its torque N), (n,)."""
        mujoco = require_mujoco()
        return self.model.jnt_type[self.joint_ids] == int(mujoco.mjtJoint.mjJNT_SLIDE)

    # ----------------------------------------------------------------- kinematics
    def _q(self, q: object) -> np.ndarray:
        v = as_array("q (rad; m for slide joints)", q)
        if v.shape != (self.n_joints,):
            raise InvalidInputError(f"q must have shape ({self.n_joints},) (one value per joint "
                                    f"of {self.name}: {list(self.joint_names)}), got {v.shape}")
        return v

    def _at(self, q: np.ndarray):
        """The scratch ``MjData`` with the hand at ``q`` (kinematics and com positions)."""
        mujoco = require_mujoco()
        d = self._data
        d.qpos[:] = self.model.qpos0
        d.qpos[self.qpos_adr] = q
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        return d

    def fingertips(self, q: object) -> np.ndarray:
        """Fingertip centres (m, hand frame), shape ``(n_fingers, 3)``, at joints ``q``."""
        return self._at(self._q(q)).geom_xpos[self.tip_geoms].copy()

    def tip_frames(self, q: object) -> np.ndarray:
        """Rotation of each fingertip geom's frame in the hand frame, ``(n_fingers, 3, 3)``."""
        return self._at(self._q(q)).geom_xmat[self.tip_geoms].reshape(-1, 3, 3).copy()

    def contact_jacobian(self, q: object, points: object,
                         finger_of_point: object) -> np.ndarray:
        """``d p / d q`` ``(3 k, n_joints)`` (m/rad; unitless for slides) of contact points
        ``(k, 3)`` (m, hand frame) fixed to the fingertip bodies of ``finger_of_point``:
        ``mj_jac`` at each point (the protocol's convention)."""
        mujoco = require_mujoco()
        qv = self._q(q)
        p, fi = as_contact_points(points, finger_of_point, self.n_fingers)
        d = self._at(qv)
        jacp = np.zeros((3, self.model.nv))
        J = np.zeros((3 * len(p), self.n_joints))
        for j, (pt, f) in enumerate(zip(p, fi, strict=True)):
            mujoco.mj_jac(self.model, d, jacp, None, pt, int(self.tip_bodies[f]))
            J[3 * j:3 * j + 3] = jacp[:, self.dof_adr]
        return J

    def self_clearance(self, q: object) -> float:
        """Smallest distance between collidable geoms of two different fingers (m),
        negative when they overlap: spheres and capsules as their segments (the exact
        distance, the overlap's depth when negative), other geoms by MuJoCo's
        ``mj_geomDistance`` (up to :data:`CLEARANCE_DISTMAX`); ``nan`` when fewer than two
        fingers have geoms."""
        d = self._at(self._q(q))
        pairs = self._pairs
        if not len(pairs[0]) and not len(pairs[1]):
            return float("nan")
        best = np.inf
        if len(pairs[0]):
            segs = _segments(self.model, d)
            i, j = pairs[0].T
            dist = _segment_distances(segs[0][i], segs[1][i], segs[0][j], segs[1][j])
            best = float(np.min(dist - segs[2][i] - segs[2][j]))
        if len(pairs[1]):
            mujoco = require_mujoco()
            for g1, g2 in pairs[1]:
                best = min(best, mujoco.mj_geomDistance(self.model, d, int(g1), int(g2),
                                                        CLEARANCE_DISTMAX, None))
        return float(best)

    @functools.cached_property
    def _pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """Geom pairs of different fingers: ``(round pairs (p, 2), other pairs (r, 2))``."""
        round_, other = [], []
        groups = self.finger_geoms
        rnd = _round_geoms(self.model)
        for a in range(len(groups)):
            for b in range(a + 1, len(groups)):
                for g1 in groups[a]:
                    for g2 in groups[b]:
                        (round_ if rnd[g1] and rnd[g2] else other).append((int(g1), int(g2)))
        return (np.array(round_, dtype=int).reshape(-1, 2),
                np.array(other, dtype=int).reshape(-1, 2))

    def in_range(self, q: object, tol: float = 1e-9) -> bool:
        """Whether every joint of ``q`` is within its range (``tol`` rad or m)."""
        v = self._q(q)
        lo, hi = self.joint_range.T
        return bool(np.all((v >= lo - tol) & (v <= hi + tol)))


def _round_geoms(m) -> np.ndarray:
    """Whether each geom is a sphere or a capsule, (ngeom,)."""
    import mujoco

    t = m.geom_type
    return (t == int(mujoco.mjtGeom.mjGEOM_SPHERE)) | (t == int(mujoco.mjtGeom.mjGEOM_CAPSULE))


def _segments(m, d) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every geom as a segment: ends ``(ngeom, 3)`` twice (m, hand frame) and its radius;
    a sphere's ends coincide (meaningful for spheres and capsules only)."""
    import mujoco

    half = np.where(m.geom_type == int(mujoco.mjtGeom.mjGEOM_CAPSULE), m.geom_size[:, 1], 0.0)
    axis = d.geom_xmat.reshape(-1, 3, 3)[:, :, 2] * half[:, None]
    return d.geom_xpos - axis, d.geom_xpos + axis, m.geom_size[:, 0]


def _segment_distances(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray,
                       q2: np.ndarray) -> np.ndarray:
    """Distances between segments ``p1 q1`` and ``p2 q2`` (rows, m): the closest points'
    parameters clamped to the segments (Ericson, Real-Time Collision Detection, 5.1.9)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e = np.einsum("ij,ij->i", d1, d1), np.einsum("ij,ij->i", d2, d2)
    b, c = np.einsum("ij,ij->i", d1, d2), np.einsum("ij,ij->i", d1, r)
    f = np.einsum("ij,ij->i", d2, r)
    tiny = 1e-18
    sa, se = np.where(a > tiny, a, 1.0), np.where(e > tiny, e, 1.0)
    den = a * e - b * b
    s = np.where(den > tiny, np.clip((b * f - c * e) / np.where(den > tiny, den, 1.0), 0, 1), 0.0)
    t = (b * s + f) / se
    s = np.where(t < 0, np.clip(-c / sa, 0, 1), np.where(t > 1, np.clip((b - c) / sa, 0, 1), s))
    t = np.clip(t, 0, 1)
    # degenerate segments (points): the other's parameter from the projection alone
    s = np.where(a <= tiny, 0.0, np.where(e <= tiny, np.clip(-c / sa, 0, 1), s))
    t = np.where(e <= tiny, 0.0, np.where(a <= tiny, np.clip(f / se, 0, 1), t))
    return np.linalg.norm(p1 + d1 * s[:, None] - (p2 + d2 * t[:, None]), axis=1)


def _chain(m, body: int) -> list[int]:
    """Bodies from ``body`` up to the world (excluded), deepest first."""
    out = []
    while body > 0:
        out.append(body)
        body = int(m.body_parentid[body])
    return out


def _tip_geom_of(m, chain: list[int], round_types: tuple) -> int | None:
    """The last sphere/capsule geom of the deepest body of ``chain`` that has one
    (collidable geoms preferred)."""
    for b in chain:
        g = [i for i in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b])
             if m.geom_type[i] in round_types]
        if g:
            coll = [i for i in g if m.geom_contype[i] or m.geom_conaffinity[i]]
            return (coll or g)[-1]
    return None


def _tip_names(fingertips: object) -> list[str]:
    """``fingertips=`` as a non-empty list of geom names, or InvalidInputError naming it."""
    if isinstance(fingertips, str):
        return [fingertips]
    names = list(fingertips) if isinstance(fingertips, (list, tuple, np.ndarray)) else None
    if not names or not all(isinstance(n, str) for n in names):
        got = f"{type(fingertips).__name__} {reprlib.repr(fingertips)}"
        raise InvalidInputError("fingertips must be a geom name or a non-empty sequence of "
                                f"geom names, got {got}")
    return names


def _find_tips(m, mujoco, fingertips: object, hand_joint_bodies: set) -> list[int]:
    round_types = (int(mujoco.mjtGeom.mjGEOM_SPHERE), int(mujoco.mjtGeom.mjGEOM_CAPSULE))
    if fingertips is not None:
        names = _tip_names(fingertips)
        out = []
        for n in names:
            g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, str(n))
            if g < 0:
                raise InvalidInputError(f"fingertips: the model has no geom named {n!r}")
            if m.geom_type[g] not in round_types:
                raise InvalidInputError(f"fingertips: geom {n!r} is not a sphere or capsule "
                                        "(the fingertip model needs its radius)")
            out.append(g)
        return out
    parents = set(int(p) for p in m.body_parentid[1:])
    out = []
    for b in range(1, m.nbody):
        chain = _chain(m, b)
        if b in parents or not hand_joint_bodies.intersection(chain):
            continue  # not a leaf, or no hand joint moves it
        g = _tip_geom_of(m, chain, round_types)
        if g is not None and g not in out:
            out.append(g)
    return out


def tip_contact(condim: int, friction: object, name: str = "fingertip") -> float:
    """A fingertip's soft-finger torsion length ``rho`` (m) from its geom's ``condim`` and
    ``friction`` ``(slide, spin, roll)``: ``friction[1] / friction[0]`` for ``condim`` 4 or
    6 (:data:`SOFT_CONDIM`), ``nan`` (a point contact) for ``condim`` 3 or a soft one whose
    torsional friction is 0 (the module docstring's convention).

    Raises
    ------
    InvalidInputError
        Naming the geom: ``condim`` 1 (a frictionless fingertip: graspopt's grasps hold by
        friction), a soft fingertip with no sliding friction (``rho`` undefined), a
        negative friction or another ``condim``.
    """
    fr = as_array(f"fingertip {name!r}'s friction", friction, (3,))
    c = int(condim)
    if c == 1:
        raise InvalidInputError(f"fingertip {name!r} has condim 1 (frictionless): graspopt's "
                                "grasps hold by friction; give it condim 3 (a point contact) "
                                "or 4 (a soft finger)")
    if c not in (3, *SOFT_CONDIM) or np.any(fr < 0):
        raise InvalidInputError(f"fingertip {name!r}: condim must be 3, 4 or 6 and friction "
                                f">= 0, got condim {c}, friction {fr.tolist()}")
    if c == 3 or fr[1] == 0:
        return float("nan")
    if not fr[0] > 0:
        raise InvalidInputError(f"fingertip {name!r} has condim {c} but no sliding friction "
                                f"(friction {fr.tolist()}): its torsion length friction[1] / "
                                "friction[0] is undefined")
    return float(fr[1] / fr[0])


def _torque_limit(m, mujoco, j: int) -> float:
    """Per-joint torque limit (N m; N for slides): see the module docstring."""
    total, driven = 0.0, False
    for a in range(m.nu):
        if m.actuator_trntype[a] != int(mujoco.mjtTrn.mjTRN_JOINT) or m.actuator_trnid[a, 0] != j:
            continue
        driven = True
        gear = abs(float(m.actuator_gear[a, 0]))
        if m.actuator_forcelimited[a]:
            f = float(np.max(np.abs(m.actuator_forcerange[a])))
        elif (m.actuator_ctrllimited[a]
              and m.actuator_biastype[a] == int(mujoco.mjtBias.mjBIAS_NONE)
              and m.actuator_gaintype[a] == int(mujoco.mjtGain.mjGAIN_FIXED)):
            gain = abs(float(m.actuator_gainprm[a, 0]))
            f = gain * float(np.max(np.abs(m.actuator_ctrlrange[a])))
        else:
            f = np.inf
        total += gear * f
    if not driven:
        return 0.0
    if m.jnt_actfrclimited[j]:
        total = min(total, float(np.max(np.abs(m.jnt_actfrcrange[j]))))
    return total


# size: one pass over the model's joints, actuators and geoms, a branch per MJCF kind
def hand_from_model(model: object, fingertips: object = None, name: str | None = None,
                    path: str | None = None) -> MJCFHand:
    """An :class:`MJCFHand` from a compiled ``mujoco.MjModel`` (see :func:`load_hand`)."""
    mujoco = require_mujoco()
    m = model
    moving = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    cand = [j for j in range(m.njnt) if m.jnt_type[j] in moving]
    tips = _find_tips(m, mujoco, fingertips, {int(m.jnt_bodyid[j]) for j in cand})
    if not tips:
        raise InvalidInputError("the model has no fingertip: no sphere or capsule geom on a "
                                "chain moved by a hinge or slide joint; name them with "
                                "fingertips=")
    chains = [set(_chain(m, int(m.geom_bodyid[g]))) for g in tips]
    joints = [j for j in cand if any(int(m.jnt_bodyid[j]) in c for c in chains)]
    index = {j: i for i, j in enumerate(joints)}
    finger_joints = tuple(tuple(index[j] for j in joints if int(m.jnt_bodyid[j]) in c)
                          for c in chains)
    owner = {}
    for f, c in enumerate(chains):
        for b in c:
            owner[b] = f if b not in owner else -1  # -1: shared by two fingers
    finger_geoms = tuple(
        np.array([g for g in range(m.ngeom) if owner.get(int(m.geom_bodyid[g])) == f
                  and (m.geom_contype[g] or m.geom_conaffinity[g])], dtype=int)
        for f in range(len(tips)))
    jid = np.array(joints, dtype=int)
    rng = np.where(m.jnt_limited[jid][:, None].astype(bool), m.jnt_range[jid],
                   np.array([-np.inf, np.inf]))
    nm = lambda kind, i: mujoco.mj_id2name(m, kind, int(i)) or f"#{int(i)}"  # noqa: E731
    torsion = np.array([tip_contact(m.geom_condim[g], m.geom_friction[g],
                                    nm(mujoco.mjtObj.mjOBJ_GEOM, g)) for g in tips])
    return MJCFHand(
        name=name or "mjcf_hand",
        path=path, model=m, joint_ids=jid, qpos_adr=m.jnt_qposadr[jid].copy(),
        dof_adr=m.jnt_dofadr[jid].copy(),
        joint_names=tuple(nm(mujoco.mjtObj.mjOBJ_JOINT, j) for j in jid),
        finger_joints=finger_joints, joint_range=np.asarray(rng, dtype=float),
        torque_limits=np.array([_torque_limit(m, mujoco, int(j)) for j in jid]),
        tip_geoms=np.array(tips, dtype=int),
        tip_bodies=np.array([m.geom_bodyid[g] for g in tips], dtype=int),
        tip_names=tuple(nm(mujoco.mjtObj.mjOBJ_GEOM, g) for g in tips),
        tip_radii=np.array([m.geom_size[g, 0] for g in tips], dtype=float),
        finger_geoms=finger_geoms,
        tip_condim=np.array([int(m.geom_condim[g]) for g in tips], dtype=int),
        tip_torsion=torsion, _data=mujoco.MjData(m))


def load_hand(path_or_name: str | Path, fingertips: object = None):
    """A hand by bundled name or from an MJCF (or URDF) file.

    Parameters
    ----------
    path_or_name : str or Path
        ``"mdh"`` (the :class:`~graspopt.hand.MDH` itself), a bundled hand
        (:data:`BUNDLED`: ``"parallel_jaw"``, ``"barrett"``, ``"robotiq3f"``,
        ``"allegro"``), or the path of an MJCF ``.xml`` or a ``.urdf`` file.
    fingertips : str or sequence of str, optional
        Names of the fingertip geoms (spheres or capsules), in finger order; default
        the last sphere or capsule of each kinematic chain (module docstring).

    Returns
    -------
    Hand
        :class:`~graspopt.hand.MDH` for ``"mdh"``, else an :class:`MJCFHand`.

    Raises
    ------
    InvalidInputError
        An unknown name, a missing file, a file MuJoCo refuses (its first line), no
        fingertip found or a bad ``fingertips=`` name.
    SolverNotFoundError
        MuJoCo is not installed (the ``sim`` extra).
    """
    if isinstance(path_or_name, str) and path_or_name.lower() == "mdh":
        if fingertips is not None:
            raise InvalidInputError("fingertips= does not apply to the MDH")
        return MDH()
    if not isinstance(path_or_name, str | Path):
        raise InvalidInputError(f"path_or_name must be a hand name or a file path, got "
                                f"{type(path_or_name).__name__}")
    p = Path(path_or_name)
    if isinstance(path_or_name, str) and path_or_name in BUNDLED:
        p = hand_path(path_or_name)
    elif not p.is_file():
        raise InvalidInputError(f"no hand {str(path_or_name)!r}: not a bundled hand "
                                f"({bundled_hands()}) and not a file")
    mujoco = require_mujoco()
    try:
        m = mujoco.MjModel.from_xml_path(str(p))
    except ValueError as e:
        raise InvalidInputError(f"MuJoCo refused the hand file {p}: "
                                f"{str(e).splitlines()[0] if str(e) else e!r}") from e
    name = p.stem if str(path_or_name) not in BUNDLED else str(path_or_name)
    return hand_from_model(m, fingertips, name=name, path=str(p))
