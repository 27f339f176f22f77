"""Any hand's joint torques from contact forces, and the check that a placement is a grasp's.

The map ``T`` of contact-force components to joint torques of a
:class:`~graspopt.hand.Hand` at joints ``q`` and palm pose ``(R, t)`` (hand-frame points
``x`` are ``R x + t`` in the object frame; a :class:`~graspopt.hand.Placement` carries all
three and the finger on each contact):

    tau = sum_j J_j(q)^T R^T B_j x_j = T x,

``J_j`` the hand's contact Jacobian ``(3, n_joints)`` at the physical contact point
``R^T (p_j - t)`` (hand frame, on the fingertip's surface: the protocol's convention) and
``B_j`` ``(3, d)`` the force per unit component of contact ``j`` (object frame).
:func:`torque_rows` writes ``+-T x <= tau_max`` with one limit per joint (a joint with no
limit has no rows); :func:`joint_levers` is each joint's largest moment arm over the
contacts (the margin's weight on its torque rows); :func:`check_placement` refuses a
placement that does not put this hand's fingertips on these contacts (another hand's, a
wrong joint count, another grasp's); :func:`torsion_torque_map` is a soft finger's
torsion's share; :class:`HandJoints` (:func:`hand_joints`) is any hand's configuration
for the mesh-contact problems, as the MDH's :class:`~graspopt.forces.mesh_axes.HandAxes`.
These are what :func:`graspopt.forces.force_model` builds the ``torque`` block of any hand
from; :mod:`graspopt.forces.hand_torques` exports them too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array, as_scalar
from ..errors import InvalidInputError
from ..hand import Hand, Placement

__all__ = ["contact_torque_map", "torque_rows", "joint_levers", "check_placement",
           "placement_pose", "torsion_torque_map", "HandJoints", "hand_joints",
           "as_joint_limits", "PLACEMENT_TOL"]

#: Largest distance (m) between a placement's fingertip centres and the contacts' sphere
#: centres ``p_j - r n_j`` for the placement to count as one of this grasp (ten times
#: :data:`graspopt.hand.place.PLACE_TOL`, the residual of a reachable placement).
PLACEMENT_TOL = 1e-5


def placement_pose(placement: Placement | None, q: object, fingers: object, palm: object,
                   k: int) -> tuple:
    """``(q, fingers, R, t)`` from a placement, or from the joints ``q`` (rad; m for
    slides), ``fingers`` (default ``0 .. k - 1``) and ``palm`` ``(R (3, 3), t (3,) m)``
    (default the identity)."""
    if placement is not None:
        if not isinstance(placement, Placement):
            raise InvalidInputError(f"placement must be a graspopt Placement (from "
                                    f"place_contacts), got {type(placement).__name__}")
        return placement.q, list(placement.fingers), placement.rotation, placement.translation
    if q is None:
        raise InvalidInputError("pass placement= or the joints q= (and fingers=, palm=)")
    fi = list(range(k)) if fingers is None else [int(f) for f in fingers]
    if len(fi) != k:
        raise InvalidInputError(f"fingers must name one finger per contact ({k}), got {fingers!r}")
    if palm is None:
        return q, fi, np.eye(3), np.zeros(3)
    try:
        R = as_array("palm rotation", palm[0], (3, 3))
        t = as_array("palm translation (m)", palm[1], (3,))
    except (TypeError, IndexError):
        raise InvalidInputError("palm must be (rotation (3, 3), translation (3,))") from None
    return q, fi, R, t


def _jacobians(hand: Hand, p: np.ndarray, pose: tuple) -> np.ndarray:
    """``(k, 3, n_joints)``: the contact Jacobians at the object-frame points ``p`` (k, 3)."""
    qv, fi, R, t = pose
    return hand.contact_jacobian(qv, (p - t) @ R, fi).reshape(len(p), 3, -1)  # at R^T (p - t)


def contact_torque_map(hand: Hand, points: object, basis: object,
                       placement: Placement | None = None, *, q: object = None,
                       fingers: object = None, palm: object = None) -> np.ndarray:
    """The map ``T`` ``(n_joints, d k)`` of contact-force components to joint torques, for
    contacts anywhere in space (3-D contacts, soft fingers: any force basis).

    Parameters
    ----------
    hand : Hand
    points : array_like (k, 3)
        Contact points (m, object frame), on the fingertips' surfaces.
    basis : array_like (k, 3, d)
        Column ``c`` of ``basis[j]`` is the force (N per unit component, object frame) that
        component ``c`` of contact ``j`` applies to the object: ``f_j = basis[j] x_j``.
    placement : Placement, optional
        Joints, fingers and palm pose (:func:`~graspopt.hand.place_contacts`); else
    q : array_like (n_joints,)
        Joint positions (rad; m for slides),
    fingers : sequence of int, optional
        The finger on each contact (default ``0 .. k - 1``),
    palm : (rotation (3, 3), translation (3,)), optional
        The hand frame in the object frame (m; default the identity).

    Returns
    -------
    ndarray (n_joints, d k)
        ``tau = T x`` (N m per N; N per N for slide joints) with ``x = (x_0, x_1, ...)``.
    """
    if not isinstance(hand, Hand):
        raise InvalidInputError(f"hand must be a graspopt Hand, got {type(hand).__name__}")
    p = as_array("points (m)", points)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InvalidInputError(f"points must have shape (k, 3) (m), got {p.shape}")
    B = as_array("basis (N per component)", basis)
    if B.ndim != 3 or B.shape[:2] != (len(p), 3):
        raise InvalidInputError(f"basis must have shape ({len(p)}, 3, d), got {B.shape}")
    pose = placement_pose(placement, q, fingers, palm, len(p))
    J = _jacobians(hand, p, pose)
    Bh = np.einsum("ji,kjc->kic", pose[2], B)  # R^T B: hand frame
    return np.einsum("kin,kic->nkc", J, Bh).reshape(J.shape[2], -1)


def joint_levers(hand: Hand, points: object, placement: Placement) -> np.ndarray:
    """Each joint's largest moment arm ``(n_joints,)`` over the contacts: ``max_j |J_j e_i|``
    (m; unitless for a slide joint; 1 where no contact moves with the joint), the joint
    torque (N m) a unit force (N) at the worst contact in the worst direction needs. The
    margin objective weighs joint ``i``'s torque rows by it (``|tau_i| + s l_i <=
    tau_max_i``), as the MDH's by its crank length."""
    p = as_array("points (m)", points)
    J = _jacobians(hand, p, placement_pose(placement, None, None, None, len(p)))
    lev = np.linalg.norm(J, axis=1).max(axis=0)
    return np.where(lev > 0, lev, 1.0)


def torque_rows(T: np.ndarray, tau_max: object) -> tuple[np.ndarray, np.ndarray]:
    """The ``torque`` block ``+-T x <= tau_max`` (rows of the joints with a finite limit).

    Parameters
    ----------
    T : ndarray (n_joints, m)
        Components to joint torques (:func:`contact_torque_map`).
    tau_max : float or array_like (n_joints,)
        Torque limit per joint (N m; ``inf``: no rows).

    Returns
    -------
    (M, b) : ndarray (2 n', m), ndarray (2 n',)
        The rows of the ``n'`` joints with a finite limit, ``+T`` first.
    """
    T = np.asarray(T, dtype=float)
    lim = as_joint_limits(tau_max, T.shape[0])
    keep = np.isfinite(lim)
    return np.vstack([T[keep], -T[keep]]), np.r_[lim[keep], lim[keep]]


def check_placement(hand: Hand, points: np.ndarray, normals: np.ndarray,
                    placement: object) -> None:
    """Refuse (InvalidInputError, naming ``ik``) a placement that is not ``hand``'s on
    these contacts: not a :class:`~graspopt.hand.Placement`, another joint count, fingers
    not one distinct finger of the hand per contact, or fingertip centres farther than
    :data:`PLACEMENT_TOL` from ``p_j - r n_j``.

    Parameters
    ----------
    hand : Hand
    points, normals : ndarray (k, 3)
        Contact points (m) and inward unit normals (object frame).
    placement : Placement
    """
    name = getattr(hand, "name", type(hand).__name__)
    if not isinstance(placement, Placement):
        raise InvalidInputError(f"ik must be a Placement (from place_contacts) for the "
                                f"{name} hand, got {type(placement).__name__}")
    q = np.asarray(placement.q)
    if q.shape != (hand.n_joints,):
        raise InvalidInputError(f"ik has {q.size} joints but the {name} hand has "
                                f"{hand.n_joints}: a placement of another hand? Place this "
                                "hand with place_contacts(hand, contacts)")
    fi = list(placement.fingers)
    k = len(points)
    if len(fi) != k or len(set(fi)) != k or not all(0 <= f < hand.n_fingers for f in fi):
        raise InvalidInputError(f"ik.fingers {tuple(fi)} must name {k} distinct fingers of "
                                f"the {name} hand ({hand.n_fingers}), one per contact")
    tips = placement.to_object(hand.fingertips(q))[fi]
    want = points - np.asarray(hand.tip_radii)[fi, None] * normals
    err = float(np.max(np.linalg.norm(tips - want, axis=1)))
    if not err <= PLACEMENT_TOL:
        raise InvalidInputError(
            f"ik does not place the {name} hand on this grasp: its fingertips are "
            f"{err * 1e3:.3g} mm from the contacts' (m); pass a reachable Placement that "
            "place_contacts(hand, grasp) returned")


def torsion_torque_map(hand: Hand, points: object, frames: object,
                       placement: Placement) -> np.ndarray:
    """Joint torques ``(n_joints, k)`` per unit torsional moment ``m_n`` (N m) a soft finger
    applies about each contact's normal: ``tau_i = omega_i . n`` (``omega_i`` the fingertip's
    angular velocity per unit joint velocity, hand frame).

    The protocol's Jacobian is translational; a rigid body's velocity field is affine in
    the point, so ``omega . n = (v(p + t1) - v(p)) . t2`` exactly (``frames`` rows
    ``(n, t1, t2)``, right-handed: ``n = t1 x t2``; any step along ``t1``, here 1 mm).

    Parameters
    ----------
    hand : Hand
    points : array_like (k, 3)
        Contact points (m, object frame).
    frames : array_like (k, 3, 3)
        Rows ``(n, t1, t2)`` per contact (object frame, orthonormal).
    placement : Placement
    """
    p = as_array("points (m)", points)
    F = as_array("frames", frames, (len(p), 3, 3))
    step = 1e-3  # m: exact for any step (the velocity field is affine)
    pose = placement_pose(placement, None, None, None, len(p))
    J0 = _jacobians(hand, p, pose)
    J1 = _jacobians(hand, p + step * F[:, 1], pose)
    t2h = F[:, 2] @ pose[2]  # R^T t2 per contact: hand frame
    return np.einsum("kin,ki->nk", J1 - J0, t2h) / step


@dataclass(frozen=True, eq=False)
class HandJoints:
    """Any hand's configuration for the mesh-contact problems (the any-hand counterpart
    of the MDH's :class:`~graspopt.forces.mesh_axes.HandAxes`).

    Attributes
    ----------
    hand : Hand
    placement : Placement
        Joints, fingers and palm pose (object frame, m).
    tau_max : ndarray (n_joints,)
        Torque limit per joint (N m; N for slides; ``inf``: no rows).
    """

    hand: Hand
    placement: Placement
    tau_max: np.ndarray

    def torque_map(self, points: np.ndarray, frames: np.ndarray, d: int) -> np.ndarray:
        """``T (n_joints, k d)``: components ``(f_n[, f_1, f_2[, m_n]])`` (N; N m) in the
        frames' rows ``(n, t1, t2)`` to joint torques (N m)."""
        k = len(points)
        B = np.transpose(frames[:, : min(d, 3)], (0, 2, 1))  # (k, 3, c): columns n, t1, t2
        T = contact_torque_map(self.hand, points, B, self.placement).reshape(-1, k, min(d, 3))
        if d == 4:
            tors = torsion_torque_map(self.hand, points, frames, self.placement)
            T = np.concatenate([T, tors[:, :, None]], axis=2)
        return T.reshape(len(T), -1)


def hand_joints(hand: Hand, placement: Placement, tau_max: object = None) -> HandJoints:
    """:class:`HandJoints` of ``hand`` at ``placement`` (checked against each grasp's
    contacts when a problem is built); ``tau_max`` (N m) a number for every joint or one
    per joint, default ``hand.torque_limits``."""
    if not isinstance(hand, Hand):
        raise InvalidInputError(f"hand must be a graspopt Hand, got {type(hand).__name__}")
    if not isinstance(placement, Placement):
        raise InvalidInputError(f"ik must be a Placement (from place_contacts), got "
                                f"{type(placement).__name__}")
    lim = as_joint_limits(hand.torque_limits if tau_max is None else tau_max, hand.n_joints)
    return HandJoints(hand, placement, lim)


def as_joint_limits(tau_max: object, n: int) -> np.ndarray:
    """``tau_max`` as one limit per joint ``(n,)`` (N m; N for slides; ``inf``: none): a
    number for every joint or an array of ``n``, each ``>= 0`` (InvalidInputError naming
    ``tau_max`` otherwise)."""
    if np.ndim(tau_max) == 0:
        return np.full(n, as_scalar("tau_max", tau_max, low=0.0, allow_inf=True, unit="N m"))
    v = as_array("tau_max (N m, one per joint)", tau_max, (n,), finite=False)
    return np.array([as_scalar(f"tau_max[{i}]", x, low=0.0, allow_inf=True, unit="N m")
                     for i, x in enumerate(v)])
