"""The Modular Dextrous Hand (MDH): parameters, forward kinematics, Jacobians, torques.

Convention (palm frame, metres, radians): the three joint axes stand at
``b_i = R_b (cos beta_i, sin beta_i)`` with ``beta_i = pi/2 + 2 pi i / 3``
(finger 0 on the +y axis, then counter-clockwise). Finger ``i`` is a crank
of length ``l_f``: its fingertip centre is

    c_i = b_i + l_f (cos A_i, sin A_i),     A_i = beta_i + theta_i,

so ``theta_i = 0`` points the finger straight outward and ``theta_i = pi``
at the palm centre; with the thesis's ``R_b = l_f`` all three fingertips
coincide there at ``theta = (pi, pi, pi)``. The index pin sits at
``theta = 0`` and occludes ``gamma``, so the joint range is
``[gamma / 2, 2 pi - gamma / 2]``; the thesis's configuration cube is
``q = theta - gamma / 2`` in ``[0, 2 pi - gamma]``.

The contact on fingertip ``i`` at contact angle ``alpha_i`` (thesis eq. 4.6):

    r_i = c_i + r_t n_i,   n_i = (-sin T_i, cos T_i),   T_i = A_i + alpha_i,

where ``n_i`` is the unit normal along which the finger pushes the object
(the object's inward normal) and ``t_i = (-cos T_i, -sin T_i)`` the tangent.
The joint torque that balances a contact force ``f_i`` applied by the
finger is its moment about the joint axis, ``tau_i = (r_i - b_i) x f_i``
``= J_i . f_i`` with ``J_i = d r_i / d theta_i`` (alpha fixed to the link).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array, as_scalar
from ..errors import InvalidInputError
from .angles import as_angles
from .clearance import self_collision_clearance
from .protocol import as_contact_points

__all__ = ["MDH", "INCH"]

INCH = 0.0254
_BETA = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
_AXIS_DIRECTIONS = np.c_[np.cos(_BETA), np.sin(_BETA)]
_AXIS_DIRECTIONS.setflags(write=False)


def _pair(theta: object, alpha: object) -> tuple[np.ndarray, np.ndarray]:
    """Validated ``theta`` and ``alpha`` whose batch shapes broadcast."""
    t, a = as_angles(theta), as_angles(alpha, "alpha")
    if t.shape != a.shape:
        try:
            np.broadcast_shapes(t.shape, a.shape)
        except ValueError:
            raise InvalidInputError(f"alpha {a.shape} and theta {t.shape} must have the same "
                                    "(or broadcastable) batch shape") from None
    return t, a


def _forces(forces: object, shape: tuple) -> np.ndarray:
    """Validated ``forces (..., 3, 2)`` (N) broadcastable with the contacts' ``shape``."""
    if type(forces) is np.ndarray and forces.dtype == np.float64 and np.isfinite(forces).all():
        f = forces
    else:  # the normaliser's checks (and message) for all else, NaN and inf included
        f = as_array("forces (N)", forces)
    if f.shape[-2:] != (3, 2):
        raise InvalidInputError(f"forces must have shape (..., 3, 2), got {f.shape}")
    if f.shape != shape:
        try:
            np.broadcast_shapes(f.shape, shape)
        except ValueError:
            raise InvalidInputError(f"forces {f.shape} must match the contacts' batch shape "
                                    f"{shape}") from None
    return f


@dataclass(frozen=True)
class MDH:
    """The hand's parameters (SI units).

    Parameters
    ----------
    axis_radius : float
        ``R_b``, distance from the palm centre to each joint axis (m).
    crank_length : float
        ``l_f``, horizontal lever from the axis to the fingertip tube (m).
    tube_height : float
        ``h``, height of the fingertip above the palm base (m).
    tip_radius : float
        ``r_t``, radius of the spherical fingertip (m).
    torque_limit : float
        ``tau_max``, largest joint torque (N m).
    pin_occlusion : float
        ``gamma``, angle occluded by the index pin at ``theta = 0`` (rad).
    tube_radius : float
        Radius of the fingertip tube (m).
    """

    axis_radius: float = 3.0 * INCH
    crank_length: float = 3.0 * INCH
    tube_height: float = 4.25 * INCH
    tip_radius: float = 0.5 * INCH
    torque_limit: float = 3.5
    pin_occlusion: float = 0.797
    tube_radius: float = 0.25 * INCH

    def __post_init__(self) -> None:
        units = {"torque_limit": "N m"}
        for name in ("axis_radius", "crank_length", "tube_height", "tip_radius",
                     "torque_limit", "tube_radius"):
            v = as_scalar(f"MDH.{name}", getattr(self, name), unit=units.get(name, "m"))
            if not v > 0:
                raise InvalidInputError(f"MDH.{name} must be positive and finite, got {v!r}")
            object.__setattr__(self, name, v)
        g = as_scalar("MDH.pin_occlusion", self.pin_occlusion, low=0.0, unit="rad")
        if not g < 2 * np.pi:
            raise InvalidInputError(f"MDH.pin_occlusion must be in [0, 2 pi) rad, got {g!r}")
        object.__setattr__(self, "pin_occlusion", g)

    @classmethod
    def thesis(cls) -> MDH:
        """The thesis's hand: 3 in, 3 in, 4.25 in, 0.5 in, 3.5 N m, 0.797 rad, in SI."""
        return cls()

    # ------------------------------------------------------------- geometry
    @property
    def beta(self) -> np.ndarray:
        """Directions of the joint axes from the palm centre (rad), shape (3,)."""
        return _BETA.copy()

    @property
    def axes(self) -> np.ndarray:
        """Joint axis positions ``b_i`` in the palm frame (m), shape (3, 2)."""
        return self.axis_radius * _AXIS_DIRECTIONS

    @property
    def joint_limits(self) -> tuple[float, float]:
        """``(gamma / 2, 2 pi - gamma / 2)`` (rad)."""
        g = self.pin_occlusion
        return g / 2, 2 * np.pi - g / 2

    @property
    def tip_force_limit(self) -> float:
        """Largest fingertip force with the crank perpendicular to it (N): tau_max / l_f."""
        return self.torque_limit / self.crank_length

    def in_range(self, theta: object) -> np.ndarray:
        """Whether every joint of ``theta (..., 3)`` is inside its range, shape ``(...)``."""
        t = np.mod(as_angles(theta), 2 * np.pi)
        lo, hi = self.joint_limits
        eps = 1e-12
        return np.all((t >= lo - eps) & (t <= hi + eps), axis=-1)

    def to_cube(self, theta: object) -> np.ndarray:
        """Thesis cube coordinates ``q = theta - gamma / 2`` (theta wrapped to [0, 2 pi))."""
        return np.mod(as_angles(theta), 2 * np.pi) - self.pin_occlusion / 2

    def from_cube(self, q: object) -> np.ndarray:
        """Joint angles from cube coordinates."""
        return as_angles(q, "q") + self.pin_occlusion / 2

    # ----------------------------------------------------------- kinematics
    def fingertip_centers(self, theta: object) -> np.ndarray:
        """Fingertip centres ``c_i`` (m), shape ``(..., 3, 2)``."""
        return self._centers(as_angles(theta))

    def self_clearance(self, theta: object) -> np.ndarray:
        """Smallest fingertip-to-fingertip distance minus ``2 r_t`` (m), shape ``(...)``;
        negative when two fingertips overlap."""
        return self_collision_clearance(self, theta)  # the formula's one home

    def contact_normals(self, theta: object, alpha: object) -> np.ndarray:
        """Unit normals ``n_i`` along which the fingers push, shape ``(..., 3, 2)``."""
        return self._normals(*_pair(theta, alpha))

    def contact_tangents(self, theta: object, alpha: object) -> np.ndarray:
        """Unit tangents ``t_i = (-cos T_i, -sin T_i)``, shape ``(..., 3, 2)``."""
        t, a = _pair(theta, alpha)
        T = _BETA + t + a
        return np.stack([-np.cos(T), -np.sin(T)], axis=-1)

    def contact_points(self, theta: object, alpha: object) -> np.ndarray:
        """Contact points ``r_i = c_i + r_t n_i`` (m), shape ``(..., 3, 2)``."""
        return self._points(*_pair(theta, alpha))

    def jacobians(self, theta: object, alpha: object) -> np.ndarray:
        """``J_i = d r_i / d theta_i`` (m/rad), shape ``(..., 3, 2)``.

        The contact point moves rigidly with its finger (alpha fixed to the
        link), so ``J_i = rot90(r_i - b_i)``.
        """
        return self._jacobians(*_pair(theta, alpha))

    def joint_torques(self, theta: object, alpha: object, forces: object) -> np.ndarray:
        """Joint torques balancing contact forces (N m), shape ``(..., 3)``.

        Parameters
        ----------
        theta, alpha : array_like, shape (..., 3)
            Joint and contact angles (rad).
        forces : array_like, shape (..., 3, 2)
            Force each finger applies to the object at its contact (N), in
            the palm frame.
        """
        t, a = _pair(theta, alpha)
        batch = t.shape if t.shape == a.shape else np.broadcast_shapes(t.shape, a.shape)
        f = _forces(forces, batch[:-1] + (3, 2))
        return (self._jacobians(t, a) * f).sum(axis=-1)

    def torque_per_newton(self, theta: object, alpha: object) -> np.ndarray:
        """Torque each joint needs per newton of pure squeeze ``n_i`` (N m / N), ``(..., 3)``."""
        t, a = _pair(theta, alpha)
        return (self._jacobians(t, a) * self._normals(t, a)).sum(axis=-1)

    # ------------------------------------- the hand protocol (graspopt.hand.Hand)
    @property
    def name(self) -> str:
        """``"mdh"``."""
        return "mdh"

    @property
    def n_fingers(self) -> int:
        """Three fingers."""
        return 3

    @property
    def n_joints(self) -> int:
        """Three joints, one per finger."""
        return 3

    @property
    def finger_joints(self) -> tuple[tuple[int, ...], ...]:
        """Finger ``i`` has joint ``i``."""
        return ((0,), (1,), (2,))

    @property
    def joint_range(self) -> np.ndarray:
        """:attr:`joint_limits` for each joint (rad), shape (3, 2)."""
        return np.tile(np.array(self.joint_limits, dtype=float), (3, 1))

    @property
    def torque_limits(self) -> np.ndarray:
        """:attr:`torque_limit` for each joint (N m), shape (3,)."""
        return np.full(3, self.torque_limit)

    @property
    def tip_radii(self) -> np.ndarray:
        """:attr:`tip_radius` for each finger (m), shape (3,)."""
        return np.full(3, self.tip_radius)

    def fingertips(self, q: object) -> np.ndarray:
        """Fingertip centres in the palm frame (m), shape ``(..., 3, 3)``: the planar
        :meth:`fingertip_centers` in the grasp plane ``z = 0``."""
        c = self.fingertip_centers(q)
        return np.concatenate([c, np.zeros(c.shape[:-1] + (1,))], axis=-1)

    def contact_jacobian(self, q: object, points: object,
                         finger_of_point: object) -> np.ndarray:
        """``d p / d theta`` (m/rad), shape ``(3 k, 3)``, of contact points ``(k, 3)`` (m,
        palm frame) fixed to fingers ``finger_of_point`` ``(k,)``: finger ``i`` turns
        about the vertical axis through ``b_i``, so the block of point ``j`` on finger
        ``i`` is ``e_z x (p_j - b_i)`` in column ``i`` (independent of ``theta``: the
        point is where it is now). At :meth:`contact_points` it is :meth:`jacobians`.
        """
        as_angles(q, "q")
        p, fi = as_contact_points(points, finger_of_point, 3)
        d = p[:, :2] - self.axes[fi]
        J = np.zeros((3 * len(p), 3))
        rows = 3 * np.arange(len(p))
        J[rows, fi] = -d[:, 1]
        J[rows + 1, fi] = d[:, 0]
        return J

    # ------------------------------------------- unchecked forms (validated inputs)
    def _centers(self, t: np.ndarray) -> np.ndarray:
        A = _BETA + t
        return self.axes + self.crank_length * np.stack([np.cos(A), np.sin(A)], axis=-1)

    def _normals(self, t: np.ndarray, a: np.ndarray) -> np.ndarray:
        T = _BETA + t + a
        return np.stack([-np.sin(T), np.cos(T)], axis=-1)

    def _points(self, t: np.ndarray, a: np.ndarray) -> np.ndarray:
        return self._centers(t) + self.tip_radius * self._normals(t, a)

    def _jacobians(self, t: np.ndarray, a: np.ndarray) -> np.ndarray:
        d = self._points(t, a) - self.axes
        return np.stack([-d[..., 1], d[..., 0]], axis=-1)
