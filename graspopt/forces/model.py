"""The grasp-force model shared by every formulation: variables, maps, limits.

Variables: per contact ``k`` its contact-frame components ``(f_n, f_t)``
(N), ``x = (f_n0, f_t0, f_n1, f_t1, ...)``; the Cartesian force the finger
applies to the object is ``f_k = f_n n_k + f_t t_k`` (object frame).
Wrenches a caller passes are ``(f_x, f_y, m_z)`` about the object frame's
origin (not the grasp's closure origin). The force problems take moments about
a local point instead, the contacts' centroid ``c`` (:attr:`ForceModel.center`):
``G_c x = -w_c`` with ``w_c = (f, m_z - c x f)`` (:meth:`ForceModel.to_local`),
so an object 10 km from its frame's origin poses the same, well-scaled problem
as one at the origin (the moment arms stay the object's size) and every answer
is the same wherever the object is.

With a hand configuration (an :class:`~graspopt.hand.IKSolution`), finger
``i`` touches contact ``labeling[i]`` and needs the joint torque
``tau_i = J_i . (R^T f_{labeling[i]})`` (palm frame), linear in ``x``:
``tau = T x``. Any other :class:`~graspopt.hand.Hand` takes a
:class:`~graspopt.hand.Placement` as its configuration: ``T`` ``(n_joints, 2 k)`` is
``J(q)^T R^T f`` at the physical contact points (:mod:`graspopt.forces.joint_map`),
limited per joint (``tau_max`` ``(n_joints,)``, default ``hand.torque_limits``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .._validate import as_per_contact, as_scalar
from ..contacts import Grasp
from ..errors import InvalidInputError
from ..hand import MDH, Hand, IKSolution, Placement
from .joint_map import (
    as_joint_limits,
    check_placement,
    contact_torque_map,
    joint_levers,
    torsion_torque_map,
)
from .task import LIMIT_NAMES

__all__ = ["ForceModel", "force_model", "Limits", "check_ik_matches", "default_f_max",
           "mdh_torque_map",
           "IK_MATCH_TOL", "F_MAX_FACTOR", "about", "about_6d", "MU_CAP"]

#: With a hand, the default normal-force limit is this multiple of the fingertip's rated
#: force ``tau_max / l_f`` (45.9 N for the thesis's hand): a force through a joint axis
#: costs no torque, so without it predictions can rest on forces the torque limit never
#: bounds (issue 18: such grasps slipped early in physics). ``f_max=np.inf`` turns it off.
F_MAX_FACTOR = 1.0
#: Largest distance (m) between an IK solution's fingertip contacts and the grasp's points
#: for the solution to count as one of this grasp.
IK_MATCH_TOL = 1e-6


#: Friction coefficients above this are taken as this (unitless): a cone this wide is
#: infinite friction for any grasp (the tangential force may be 1e4 times the normal),
#: and a wider one loses the friction row's ``f_t`` coefficient next to ``mu f_n`` when
#: a solver equilibrates the row (``mu=1e300`` gave OPTIMAL with a contact outside its
#: cone: a tangential force on a normal force of 0) while the residual check, relative to
#: the row, lets ``mu`` times the solver's tolerance through.
MU_CAP = 1e4


def about(wrenches: object, point: object) -> np.ndarray:
    """Planar wrenches (..., 3) about the object origin moved to be about ``point``
    (2,) (m): ``(f_x, f_y, m_z - (p_x f_y - p_y f_x))`` (N, N, N m)."""
    w = np.array(wrenches, dtype=float)
    p = np.asarray(point, dtype=float)
    w[..., 2] -= p[0] * w[..., 1] - p[1] * w[..., 0]
    return w


def about_6d(wrenches: object, point: object) -> np.ndarray:
    """6-D wrenches (..., 6) ``(f, m)`` about the origin, about ``point`` (3,) (m):
    ``(f, m - p x f)``."""
    w = np.array(wrenches, dtype=float)
    w[..., 3:] -= np.cross(np.asarray(point, dtype=float), w[..., :3])
    return w


def check_ik_matches(hand: MDH, grasp: Grasp, ik: IKSolution) -> None:
    """Refuse an IK solution whose contacts are not ``grasp``'s (InvalidInputError)."""
    if not isinstance(ik, IKSolution):
        raise InvalidInputError(f"ik must be an IKSolution (from solve_ik), got "
                                f"{type(ik).__name__}")
    lab = list(ik.labeling)
    if sorted(lab) != list(range(grasp.k)):
        raise InvalidInputError(f"ik.labeling {tuple(lab)} is not a labelling of this "
                                f"{grasp.k}-contact grasp")
    placed = ik.palm_to_object(hand.contact_points(ik.theta, ik.alpha))
    err = float(np.max(np.linalg.norm(placed - grasp.points[lab], axis=1)))
    if not err <= IK_MATCH_TOL:
        raise InvalidInputError(
            f"ik is not a solution of this grasp: its fingertips touch {err * 1e3:.3g} mm away "
            "from the grasp's contacts; pass an IKSolution that solve_ik(hand, grasp) returned")


@dataclass(frozen=True)
class Limits:
    """Force and torque limits (SI).

    A :class:`ForceModel`'s limits are resolved numbers. A run's limits (a task file's
    ``"limits"``, :attr:`graspopt.pipeline.Context.limits`) may leave any of them at
    ``None``: not given, so each force and withstand call applies its own default (the
    grasp's friction; with a hand, ``f_max`` the rated fingertip force and ``tau_max``
    the hand's torque limit); :meth:`keywords` gives the ones that are set.

    Attributes
    ----------
    mu : ndarray, shape (k,), float or None
        Friction coefficients (a run's: one for every contact, or None).
    f_min : float or None
        Smallest normal force at every contact (N), to keep contact.
    f_max : float or None
        Largest normal force (N): fragile objects, or the fingertip (``inf``
        for none).
    tau_max : float, ndarray of shape (n_joints,), or None
        Largest |joint torque| (N m), used when a hand configuration is given: one for
        the MDH's three joints, one per joint for any other hand (N for a slide joint).
    """

    mu: np.ndarray | float | None
    f_min: float | None = 0.0
    f_max: float | None = np.inf
    tau_max: float | None = np.inf

    def keywords(self) -> dict:
        """The limits that are set (not None) as keyword arguments of the force and
        withstand calls: ``mu``, ``f_min`` (N), ``f_max`` (N), ``tau_max`` (N m)."""
        return {k: v for k in LIMIT_NAMES if (v := getattr(self, k)) is not None}

    # Read as the dict a run's limits were before they were typed (``**ctx.limits``,
    # ``ctx.limits.get("f_max")``): the set ones, with a DeprecationWarning.
    def _as_dict(self) -> dict:
        warnings.warn("a run's limits are a graspopt.forces.Limits: read its fields, or "
                      "unpack limits.keywords()", DeprecationWarning, stacklevel=3)
        return self.keywords()

    def keys(self):
        return self._as_dict().keys()

    def __getitem__(self, name: str):
        return self._as_dict()[name]

    def get(self, name: str, default: object = None):
        return self._as_dict().get(name, default)


@dataclass(frozen=True, eq=False)
class ForceModel:
    """Linear maps of one grasp (and hand configuration).

    Attributes
    ----------
    G : ndarray, shape (3, 2k)
        Components to the object wrench about the object origin.
    T : ndarray, shape (n_joints, 2k) or None
        Components to joint torques (the MDH's: finger order, 3 joints), when a hand
        is given.
    F : ndarray, shape (k, 2, 2)
        Components to Cartesian forces per contact (object frame).
    limits : Limits
    grasp : Grasp
    hand, ik : MDH and IKSolution, any Hand and Placement, or None
    center : ndarray, shape (2,)
        The local point moments are taken about in the force problems (m, object
        frame): the contacts' centroid.
    G_local : ndarray, shape (3, 2k)
        Components to the object wrench about :attr:`center` (what the problems use).
    length : float
        The power of two nearest the contacts' mean distance from :attr:`center` (m):
        the force problems write their moment rows over it (``m / length``, N), so
        the same grasp in millimetres or kilometres poses the same problem.
    levers : ndarray, shape (n_joints,), or None
        Any hand but the MDH: each joint's largest moment arm over the contacts (m;
        :func:`~graspopt.forces.joint_map.joint_levers`), the margin's weight on its
        torque rows (the MDH's is its crank length).
    T_spatial : ndarray, shape (n_joints, 4k), or None
        Any hand but the MDH: components ``(f_n, f_t, f_z, m_n)`` per contact (N; N m for
        a soft finger's torsion ``m_n`` about the normal) to joint torques, for the locally
        prismatic 3-D problem (the MDH's ``f_z`` runs along its axes, and its torsion
        loads none of them).
    """

    G: np.ndarray
    T: np.ndarray | None
    F: np.ndarray
    limits: Limits
    grasp: Grasp
    hand: MDH | Hand | None
    ik: IKSolution | Placement | None
    center: np.ndarray = field(default_factory=lambda: np.zeros(2))
    G_local: np.ndarray | None = None
    length: float = 1.0
    levers: np.ndarray | None = None
    T_spatial: np.ndarray | None = None

    def to_local(self, wrenches: object) -> np.ndarray:
        """Wrenches (..., 3) ``(f_x, f_y, m_z)`` about the object origin (N, N m), about
        :attr:`center` instead: ``m_z - (c_x f_y - c_y f_x)``."""
        return about(wrenches, self.center)

    def to_local_6d(self, wrenches: object) -> np.ndarray:
        """6-D wrenches (..., 6) ``(f, m)`` about the object origin, about :attr:`center`
        (in the grasp plane ``z = 0``): ``m - c x f``."""
        return about_6d(wrenches, np.r_[self.center, 0.0])

    @property
    def k(self) -> int:
        return self.grasp.k

    def forces(self, x: np.ndarray) -> np.ndarray:
        """Cartesian contact forces (..., k, 2) from components (..., 2k)."""
        x = np.asarray(x)
        if x.ndim == 1:  # one solution: the short path of a re-solve
            return np.einsum("kij,kj->ki", self.F, x.reshape(-1, 2))
        c = x.reshape(*x.shape[:-1], self.k, 2)
        return np.einsum("kij,...kj->...ki", self.F, c)

    def torques(self, x: np.ndarray) -> np.ndarray | None:
        """Joint torques (..., n_joints) (N m) of components (..., 2k); None without a hand."""
        return None if self.T is None else np.asarray(x) @ self.T.T

    @property
    def any_hand(self) -> bool:
        """Whether the hand is any :class:`~graspopt.hand.Hand` but the MDH (its torque
        limits per joint, ``T`` ``(n_joints, 2k)``)."""
        return self.levers is not None

    @property
    def torque_joints(self) -> tuple[int, ...]:
        """The joints whose torque rows the force problem's ``torque`` block holds, in its
        order (the MDH's three; any other hand's with a finite limit)."""
        if self.T is None:
            return ()
        if np.ndim(self.limits.tau_max) == 0:
            return tuple(range(len(self.T)))
        return tuple(int(i) for i in np.flatnonzero(np.isfinite(self.limits.tau_max)))


def default_f_max(hand: MDH, tau_max: float | None = None) -> float:
    """The default normal-force limit with ``hand`` (N): ``F_MAX_FACTOR tau_max / l_f``,
    the force the joint motor produces at the fingertip with the crank perpendicular to
    it (``tau_max`` defaults to the hand's torque limit). Every force and withstand query
    with a hand configuration uses it unless ``f_max`` is given."""
    t = hand.torque_limit if tau_max is None else float(tau_max)
    return F_MAX_FACTOR * t / hand.crank_length


# size: every contact model and limit normalised in one place, a branch per option
def force_model(grasp: Grasp, hand: MDH | Hand | None = None,
                ik: IKSolution | Placement | None = None, mu: object = None,
                f_min: float = 0.0, f_max: float | None = None,
                tau_max: object = None, **unknown: object) -> ForceModel:
    """Build the :class:`ForceModel` of a planar grasp.

    Parameters
    ----------
    grasp : Grasp
        Contacts with friction (the frictionless model is treated as
        ``mu = 0``).
    hand, ik : MDH and IKSolution, or any Hand and a Placement, optional
        Both or neither: the configuration whose joint torques are limited. Any hand's
        placement (:func:`~graspopt.hand.place_contacts`) must put its fingertips on the
        grasp's contacts (else InvalidInputError naming ``ik``); the MDH takes its
        placements too (their ``info["ik"]``).
    mu : float or (k,), optional
        Overrides the grasp's friction coefficients (unitless; above :data:`MU_CAP`
        taken as :data:`MU_CAP`, infinite friction for any grasp).
    f_min, f_max : float
        Normal force bounds (N). ``f_max=None``: with the MDH, :func:`default_f_max`
        (``F_MAX_FACTOR tau_max / l_f``); with any other hand or none, no bound (the other
        hand's torque rows bound every force its joints feel). ``np.inf``: no bound.
    tau_max : float or array_like (n_joints,), optional
        Joint torque limit (N m); defaults to ``hand.torque_limit`` (the MDH) or
        ``hand.torque_limits`` (any other hand, one per joint; N for a slide joint). For
        any other hand a number is every joint's limit and an array one per joint
        (``inf``: that joint unlimited); the MDH takes a number only.
    **unknown
        Refused (``InvalidInputError`` naming the limits): the force and withstand calls
        pass their ``**limits`` here, so a misspelt limit (``fmax=``) is named, not a raw
        ``TypeError``.
    """
    if unknown:
        raise InvalidInputError(f"unknown limit(s) {sorted(unknown)}: the limits are "
                                f"{', '.join(LIMIT_NAMES)}")
    if not isinstance(grasp, Grasp):
        raise InvalidInputError(f"grasp must be a graspopt Grasp, got {type(grasp).__name__}")
    if (hand is None) != (ik is None):
        raise InvalidInputError("pass both hand= and ik= (an IKSolution) or neither")
    if isinstance(hand, MDH) and isinstance(ik, Placement) and "ik" in ik.info:
        ik = ik.info["ik"]  # the MDH's placements are its exact IK solutions
    k = grasp.k
    mu_v = grasp.mu if mu is None else as_per_contact("mu (friction coefficient)", mu, k, 0.0)
    if grasp.model == "frictionless":
        mu_v = np.zeros(k)
    mu_v = np.minimum(mu_v, MU_CAP)  # wider cones are infinite friction (see MU_CAP)
    f_min = as_scalar("f_min", f_min, low=0.0, unit="N")
    fmax = np.inf if f_max is None else as_scalar("f_max", f_max, low=0.0, allow_inf=True,
                                                  unit="N")
    n, t = grasp.normals, grasp.tangents
    F = np.stack([n, t], axis=-1)  # (k, 2, 2): columns n, t
    G = _grasp_map(grasp.points, F)
    center = grasp.points.mean(axis=0)
    G_local = _grasp_map(grasp.points - center, F)
    r = float(np.mean(np.linalg.norm(grasp.points - center, axis=1)))
    length = float(2.0 ** np.round(np.log2(r))) if r > 0 else 1.0  # exact to divide by
    T = levers = T_spatial = None
    tmax = np.inf
    if hand is not None and not isinstance(hand, MDH):
        T, T_spatial, levers, tmax = _any_hand(grasp, hand, ik, tau_max)
    elif hand is not None:
        if k != 3 or len(ik.labeling) != 3:
            raise InvalidInputError("a hand configuration needs a three-contact grasp")
        check_ik_matches(hand, grasp, ik)
        tmax = hand.torque_limit if tau_max is None else as_scalar(
            "tau_max", tau_max, low=0.0, allow_inf=True, unit="N m")
        T = mdh_torque_map(hand, ik, F)
        if f_max is None:  # the hand's rated fingertip force (see default_f_max)
            fmax = F_MAX_FACTOR * tmax / hand.crank_length
    elif tau_max is not None:
        raise InvalidInputError("tau_max needs a hand configuration (hand= and ik=)")
    if not f_min < fmax:
        raise InvalidInputError(f"need 0 <= f_min < f_max, got f_min={f_min}, f_max={fmax}"
                                + (" (the hand's default f_max; pass f_max=)" if f_max is None
                                   else ""))
    return ForceModel(G, T, F, Limits(mu_v, float(f_min), fmax, tmax), grasp, hand, ik,
                      center, G_local, length, levers, T_spatial)


def mdh_torque_map(hand: MDH, ik: IKSolution, F: np.ndarray) -> np.ndarray:
    """The MDH's torque map at configuration ``ik``: ``T`` (3, 2k), joint torques (N m)
    per contact force component, from the contact frames ``F`` (k, 2, 2) (columns normal,
    tangent), each finger's force turned into the palm frame and mapped by its Jacobian."""
    R = ik.rotation
    J = hand.jacobians(ik.theta, ik.alpha)  # (3, 2) palm frame
    T = np.zeros((3, 2 * F.shape[0]))
    for i, j in enumerate(ik.labeling):
        for c in range(2):
            f_palm = R.T @ F[j, :, c]
            T[i, 2 * j + c] = J[i] @ f_palm
    return T


def _any_hand(grasp: Grasp, hand: object, ik: object, tau_max: object) -> tuple:
    """``(T (n, 2k), T_spatial (n, 4k), levers (n,), tau_max (n,))`` of any hand but the MDH at
    the placement ``ik`` (checked against the grasp's contacts)."""
    if not isinstance(hand, Hand):
        raise InvalidInputError(f"hand must be a graspopt Hand (go.MDH, go.load_hand(...)), "
                                f"got {type(hand).__name__}")
    k = grasp.k
    p = np.c_[grasp.points, np.zeros(k)]
    n3 = np.c_[grasp.normals, np.zeros(k)]
    check_placement(hand, p, n3, ik)
    basis = np.stack([n3, np.c_[grasp.tangents, np.zeros(k)],
                      np.tile([0.0, 0.0, 1.0], (k, 1))], axis=-1)  # (k, 3, 3): n, t, z
    T3 = contact_torque_map(hand, p, basis, ik).reshape(-1, k, 3)
    tors = torsion_torque_map(hand, p, np.transpose(basis, (0, 2, 1)), ik)  # rows n, t, z
    T_spatial = np.concatenate([T3, tors[:, :, None]], axis=2).reshape(len(T3), -1)
    T = T3[:, :, :2].reshape(len(T3), -1)
    lim = as_joint_limits(hand.torque_limits if tau_max is None else tau_max, hand.n_joints)
    return T, T_spatial, joint_levers(hand, p, ik), lim


def _grasp_map(p: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Components (2k) to the wrench (3,) about the point the positions ``p`` (k, 2) are
    taken from (m); ``F`` (k, 2, 2) the Cartesian force of each component."""
    G = np.zeros((3, 2 * len(p)))
    G[:2] = F.transpose(1, 0, 2).reshape(2, -1)
    G[2] = (p[:, :1] * F[:, 1] - p[:, 1:] * F[:, 0]).reshape(-1)
    return G
