"""The hand protocol: what every analysis needs to know of a hand, whatever its kinematics.

A hand is fingers, joints and fingertips in one frame, the **hand frame** (m, rad): for
the :class:`~graspopt.hand.MDH` its palm frame (the grasp plane ``z = 0``, the joint axes
along ``+z``), for a hand loaded from MJCF (:func:`~graspopt.hand.load_hand`) the MJCF's
world frame with the hand's base fixed in it. Everything a hand reports is in this frame;
where the hand stands relative to an object is a palm pose (a rotation and translation of
the hand frame in the object frame), chosen by contact placement
(:func:`~graspopt.hand.place_contacts`), not by the hand.

Members (:class:`Hand`):

- ``name``: a short name (``"mdh"``, ``"barrett"``, an MJCF's model name).
- ``n_fingers``, ``n_joints``; ``finger_joints``: the joint indices of each finger,
  proximal first (a joint belongs to the finger whose chain it drives).
- ``joint_range`` ``(n_joints, 2)``: lower and upper joint limits (rad for hinges, m for
  slides; ``-inf``/``inf`` where a joint is unlimited).
- ``torque_limits`` ``(n_joints,)``: the largest joint torque (N m; N for a slide joint)
  its actuator can apply, ``inf`` where nothing limits it.
- ``tip_radii`` ``(n_fingers,)``: the fingertip sphere's radius (m; a capsule's radius).
- ``fingertips(q)`` ``(n_fingers, 3)``: the fingertip spheres' centres (m) at joint
  positions ``q`` ``(n_joints,)``.
- ``contact_jacobian(q, points, finger_of_point)`` ``(3 k, n_joints)``: the Jacobian of
  the contact points (see the convention below).
- ``self_clearance(q)``: the smallest distance between the geometry of two different
  fingers (m; negative when they overlap), ``nan`` where the model has no such geometry.
- optional, ``contact_model`` and ``torsion_radius``: the fingertips' contact,
  ``"point_friction"`` or ``"soft_finger"`` (a torsional moment about the contact normal
  up to ``mu * torsion_radius * f_n``, ``torsion_radius`` in m); a hand without them (the
  MDH) has point contacts. :func:`contact_model_of` reads them; a hand from MJCF takes
  them from its fingertip geoms' ``condim`` and ``friction``
  (:mod:`graspopt.hand.mjcf`).

**The contact Jacobian's convention.** ``points`` ``(k, 3)`` are physical contact points
(m, hand frame), each on the surface of the fingertip of finger ``finger_of_point[j]``
(not the sphere's centre). Rows ``3 j : 3 j + 3`` are ``d p_j / d q``: the velocity of the
material point of that finger's fingertip link that coincides with ``p_j`` at ``q``, per
unit joint velocity (m/rad; unitless for a slide joint). A force ``f_j`` (N, hand frame)
that the finger applies to the object at ``p_j`` needs the joint torques ``tau = J^T f``
(N m), ``f`` the ``(3 k,)`` stack. The point matters: the Jacobian at the sphere's centre
gives a different torque for any force not through the centre's path (issue 29 measured
4-9 % more predicted capacity and torques 7-37 % off their prediction in MuJoCo).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from .._validate import as_array, as_scalar
from ..errors import InvalidInputError

__all__ = ["Hand", "as_contact_points", "contact_model_of", "CONTACT_MODELS"]

#: The fingertip contact models a hand can report (``contact_model``).
CONTACT_MODELS = ("point_friction", "soft_finger")


@runtime_checkable
class Hand(Protocol):
    """A hand model: fingers, joints, limits, fingertips, kinematics (module docstring)."""

    @property
    def name(self) -> str:
        """A short name of the hand."""
        ...

    @property
    def n_fingers(self) -> int:
        """The number of fingers (each ends in one fingertip)."""
        ...

    @property
    def n_joints(self) -> int:
        """The number of actuated joints (the length of ``q``)."""
        ...

    @property
    def finger_joints(self) -> tuple[tuple[int, ...], ...]:
        """Joint indices of each finger, proximal first."""
        ...

    @property
    def joint_range(self) -> np.ndarray:
        """Joint limits ``(n_joints, 2)`` (rad; m for slide joints)."""
        ...

    @property
    def torque_limits(self) -> np.ndarray:
        """Largest joint torque per joint ``(n_joints,)`` (N m; N for slide joints)."""
        ...

    @property
    def tip_radii(self) -> np.ndarray:
        """Fingertip radius per finger ``(n_fingers,)`` (m)."""
        ...

    def fingertips(self, q: object) -> np.ndarray:
        """Fingertip centres ``(n_fingers, 3)`` (m, hand frame) at joints ``q`` (rad)."""
        ...

    def contact_jacobian(self, q: object, points: object,
                         finger_of_point: object) -> np.ndarray:
        """``d p / d q`` ``(3 k, n_joints)`` of contact points ``(k, 3)`` (m) fixed to the
        fingertips ``finger_of_point`` ``(k,)`` (module docstring: the convention)."""
        ...

    def self_clearance(self, q: object) -> object:
        """Smallest distance between two fingers' geometry (m), ``nan`` if not modelled."""
        ...


def as_contact_points(points: object, finger_of_point: object,
                      n_fingers: int) -> tuple[np.ndarray, np.ndarray]:
    """Checked contact points ``(k, 3)`` (m) and their fingers ``(k,)`` (indices into the
    hand's fingers), for :meth:`Hand.contact_jacobian`.

    Raises
    ------
    InvalidInputError
        Naming ``points`` or ``finger_of_point``: wrong shape, not finite, a finger index
        that is not a whole number in ``[0, n_fingers)``.
    """
    p = as_array("points (m)", points)
    if p.ndim == 1 and p.shape == (3,):
        p = p[None]
    if p.ndim != 2 or p.shape[1] != 3:
        raise InvalidInputError(f"points must have shape (k, 3) (m, hand frame), got {p.shape}")
    raw = np.atleast_1d(np.asarray(finger_of_point))
    if raw.dtype == bool or raw.dtype.kind not in "iuf":
        raise InvalidInputError(f"finger_of_point must be finger indices (k,), got "
                                f"{finger_of_point!r}")
    f = raw.astype(float)
    if f.shape != (len(p),) or not np.all(np.isfinite(f)) or np.any(f != np.round(f)):
        raise InvalidInputError(f"finger_of_point must be {len(p)} whole finger indices "
                                f"(one per point), got {finger_of_point!r}")
    fi = f.astype(int)
    if np.any(fi < 0) or np.any(fi >= n_fingers):
        raise InvalidInputError(f"finger_of_point must be in [0, {n_fingers}) (the hand has "
                                f"{n_fingers} fingers), got {fi.tolist()}")
    return p, fi


def contact_model_of(hand: object) -> tuple[str, float]:
    """A hand's fingertip contact model and torsion length ``(model, rho)`` (``rho`` in m,
    ``nan`` for point contacts): its ``contact_model`` and ``torsion_radius`` where it has
    them, else ``("point_friction", nan)`` (the MDH).

    Raises
    ------
    InvalidInputError
        A model not in :data:`CONTACT_MODELS`, or a soft finger whose ``torsion_radius``
        is not a positive finite length.
    """
    model = getattr(hand, "contact_model", "point_friction")
    if model not in CONTACT_MODELS:
        raise InvalidInputError(f"hand.contact_model must be one of {CONTACT_MODELS}, got "
                                f"{model!r}")
    if model == "point_friction":
        return model, float("nan")
    rho = as_scalar("a soft-finger hand's torsion_radius", getattr(hand, "torsion_radius",
                                                                     float("nan")),
                    0.0, strict_low=True, unit="m")
    return model, rho
