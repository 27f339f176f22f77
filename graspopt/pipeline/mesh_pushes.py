"""The shake's pushes predicted: what the commanded torques hold, rigid contacts.

A torque-controlled hand holds its joint torques ``tau`` (N m) fixed. With three point
contacts with friction, the nine contact force components are then fixed by the six
equilibrium equations and the three joint torque equations (:func:`fixed_torque_forces_6d`);
the grasp holds a load when those forces lie inside every Coulomb cone. The loads held
along a direction from a base load are an interval from 0 (each cone's slack
``mu f_n - |f_t|`` is concave in the load's scale), found by bisection
(:func:`fixed_torque_scale_6d`).

:func:`push_prediction` applies this to the field's shake test
(:func:`graspopt.sim.shake.shake_test`, DexGraspBench's protocol): the object's weight on
it, plus a push of ``accel`` (default 1 g) times its mass at its centre of mass along
``+-x, +-y, +-z`` of the mesh frame. Per push it gives the largest multiple of the push
the commanded torques hold on top of the weight (``multiples``; >= 1: predicted to hold)
and the friction use at the full push; the grasp is predicted to pass when every push is
held (:attr:`PushPrediction.passes`). The simulation's soft contacts can catch a grasp
that slips a little, so the prediction is conservative: its agreement with the simulated
shake is measured in ``benchmarks/results/ycb3d_shake.md``.

A stable-pose plane's torques are computed for the object resting in that pose
(:func:`graspopt.closure.plane.task_for_plane`): its shake is predicted (and simulated,
:func:`graspopt.sim.shake.shake_test`) with gravity and the pushes along the resting pose's
axes (:func:`rest_axes`), ``turn`` of :func:`push_prediction`.

Where the rigid model's answer is fragile: it is exact for the grasp as analysed, but a
fingertip that starts to slide moves the contact and turns the finger, and the forces the
fixed torques give change with that geometry, so a slip can catch within the protocol's
5 cm. A push the torques hold to a multiple in ``[LOW_MARGIN, 1)`` of it is
:attr:`PushPrediction.marginal`: predicted to slip by little, and in the simulated shake
most such pushes slid a few mm and held (``benchmarks/results/ycb3d_shake.md``, where
:data:`LOW_MARGIN` was chosen); the report flags them. :func:`tip_gaps`: the clearance
between the fingertip spheres, where a fingertip can touch another (a contact the
three-contact model does not have).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array, as_scalar
from ..contacts import grasp_matrix_3d
from ..forces.mesh_axes import local_point, torque_rows
from .encode import encode

__all__ = ["PushPrediction", "push_prediction", "fixed_torque_forces_6d",
           "fixed_torque_scale_6d", "PUSH_LABELS", "push_directions", "G", "rest_axes",
           "tip_gaps", "LOW_MARGIN"]

#: Standard gravity (m/s^2).
G = 9.81
#: The pushes, in the order of :func:`push_directions`.
PUSH_LABELS = ("+x", "-x", "+y", "-y", "+z", "-z")
#: A push held to a multiple in ``[LOW_MARGIN, 1)`` is marginal (the module docstring):
#: chosen on the first 17 meshes of ``benchmarks/results/ycb3d_shake.md``'s run (every
#: push predicted to slip below 0.6 x but two lost, 21 of 28 from 0.6 x to 1 x held).
LOW_MARGIN = 0.6


def rest_axes(plane) -> np.ndarray | None:
    """The resting pose's axes in the mesh frame, columns the table's ``x, y, z`` (``z``
    up), (3, 3), for a stable-pose plane (its ``info["pose"]``, the rotation taking the
    mesh frame to the table's); None for any other plane (the mesh as placed, ``z`` up)."""
    R = None if plane is None else getattr(plane, "info", {}).get("pose")
    return None if R is None else np.asarray(R, dtype=float).T


def push_directions() -> np.ndarray:
    """The pushes' unit directions, mesh frame, rows ``+x, -x, +y, -y, +z, -z``, (6, 3)."""
    return np.repeat(np.eye(3), 2, axis=0) * np.tile([1.0, -1.0], 3)[:, None]


def fixed_torque_forces_6d(grasp, axes, torques: object, wrench: object,
                           origin: object = (0.0, 0.0, 0.0)) -> np.ndarray | None:
    """Contact force components (N, ``(k, 3)``: normal, two tangential, contact frames of
    :func:`~graspopt.contacts.contact_frames`) of three point contacts with friction when
    the joint torques are fixed at ``torques`` (N m, (3,)) and the object carries the
    external ``wrench`` (6,; N, N m about ``origin``, mesh frame): the nine components
    solve equilibrium and the three torque equations. None where that system is singular
    (the torques do not fix the forces)."""
    if grasp.model != "point_friction" or grasp.k != 3:
        return None
    return _FixedTorque(grasp, axes, torques).forces(as_array("wrench", wrench, (6,)),
                                                     origin)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` of two 3-vectors, the same products and differences (bit for bit),
    without its axis handling (a few microseconds a call, thousands of calls a mesh)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


class _FixedTorque:
    """The fixed-torque system of one grasp, joint axes and torques, built once: the
    equilibrium and torque rows ``A`` (9, 9) about the contacts' centroid, whether they are
    singular, and the right-hand side's torques; :meth:`forces` solves it for a wrench, as
    :func:`fixed_torque_forces_6d` (the same operations, so the same bits)."""

    def __init__(self, grasp, axes, torques: object):
        self.singular = grasp.model != "point_friction" or grasp.k != 3  # not this model
        if self.singular:
            return
        self.c = local_point(grasp)
        self.A = np.r_[grasp_matrix_3d(grasp.points, grasp.normals, "point_friction",
                                       self.c), torque_rows(grasp, axes)]
        self.singular = bool(np.linalg.cond(self.A) > 1e12)
        self.tau = np.asarray(torques, dtype=float)

    def forces(self, w: np.ndarray, origin: object = (0.0, 0.0, 0.0)) -> np.ndarray | None:
        """The force components (3, 3) (N) under the wrench ``w`` (6,) (N, N m about
        ``origin``, m); None where the system is singular."""
        if self.singular:
            return None
        w = np.r_[w[:3], w[3:] + _cross(np.asarray(origin, dtype=float) - self.c, w[:3])]
        return np.linalg.solve(self.A, np.r_[-w, self.tau]).reshape(3, 3)


def fixed_torque_scale_6d(grasp, axes, torques: object, direction: object,
                          base: object = (0.0,) * 6, s_max: float = 1e4,
                          system: _FixedTorque | None = None) -> float:
    """Largest load scale ``s`` (N per unit of ``direction``) that the rigid fixed-torque
    grasp holds: the forces of :func:`fixed_torque_forces_6d` under ``base + s *
    direction`` (6-D wrenches, mesh frame, about its origin) inside every friction cone
    for every load up to ``s``. Each cone's ``mu f_n - |f_t|`` is concave in ``s`` (linear
    less a norm of a linear map), so the loads held are an interval from 0, found by
    bisection to 1e-9 relative. 0 where the base load's forces already leave a cone, nan
    where the torques do not fix the forces, ``inf`` beyond ``s_max``. ``system``: the
    grasp's system built before (:class:`_FixedTorque` of the same grasp, axes and
    torques; :func:`push_prediction` builds it once for its seven scales)."""
    sys_ = _FixedTorque(grasp, axes, torques) if system is None else system
    if sys_.singular:
        return float("nan")
    mu = np.asarray(grasp.mu, dtype=float)
    b, dv = as_array("wrench", base, (6,)), as_array("wrench", direction, (6,))

    def slack(s: float) -> float:
        x = sys_.forces(b + s * dv)
        return float(np.min(mu * x[:, 0] - np.hypot(x[:, 1], x[:, 2])))

    if slack(0.0) < 0:
        return 0.0
    hi = 1.0
    while slack(hi) >= 0:
        hi *= 2.0
        if hi > s_max:
            return float("inf")
    lo = 0.0 if hi == 1.0 else hi / 2.0
    while hi - lo > 1e-9 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if slack(mid) >= 0 else (lo, mid)
    return lo


def friction_use(x: np.ndarray | None, mu: object) -> float:
    """Largest ``|f_t| / (mu f_n)`` over the contacts of force components ``x`` (k, 3)
    (unitless; ``inf`` where a finger would pull, ``nan`` where ``x`` is None)."""
    if x is None:
        return float("nan")
    fn, ft = x[:, 0], np.hypot(x[:, 1], x[:, 2])
    if np.any(fn <= 0):
        return float("inf")
    return float(np.max(ft / (np.asarray(mu, dtype=float) * fn)))


@dataclass(frozen=True)
class PushPrediction:
    """The shake's pushes under the commanded torques (:func:`push_prediction`).

    Attributes
    ----------
    labels : tuple of str
        ``"+x", "-x", ...`` (mesh frame), :data:`PUSH_LABELS`.
    force : float
        The push (N): ``mass * accel``.
    weight : float
        The object's weight (N) on it throughout (0 without gravity).
    multiples : ndarray (6,)
        Largest multiple of each push the torques hold with the weight on (unitless;
        ``nan`` where the torques do not fix the forces, ``inf`` unbounded).
    friction_use : ndarray (6,)
        Largest ``|f_t| / (mu f_n)`` at the full push (unitless).
    weight_multiple : float
        Largest multiple of the weight alone the torques hold (unitless).
    rest : bool
        Gravity and the pushes along a stable-pose plane's resting pose
        (:func:`rest_axes`; the labels name its axes), not the mesh's as placed.
    """

    labels: tuple
    force: float
    weight: float
    multiples: np.ndarray
    friction_use: np.ndarray
    weight_multiple: float
    rest: bool = False

    @property
    def held(self) -> np.ndarray:
        """Each push predicted to hold (``multiples >= 1``), (6,) bool."""
        return np.asarray(self.multiples) >= 1.0

    @property
    def marginal(self) -> np.ndarray:
        """Each push predicted to slip by little: a multiple in ``[LOW_MARGIN, 1)``, (6,)
        bool (the module docstring)."""
        x = np.asarray(self.multiples)
        return (x >= LOW_MARGIN) & (x < 1.0)

    @property
    def passes(self) -> bool:
        """Every push predicted to hold: the shake test predicted to pass."""
        return bool(np.all(self.held))

    def lost(self) -> tuple[str, ...]:
        """The labels of the pushes predicted to slip."""
        return tuple(lab for lab, h in zip(self.labels, self.held, strict=True) if not h)

    def to_dict(self) -> dict:
        """Plain data (SI), with ``held`` and ``passes``."""
        return encode({"labels": list(self.labels), "force": self.force,
                       "weight": self.weight, "multiples": self.multiples,
                       "friction_use": self.friction_use,
                       "weight_multiple": self.weight_multiple,
                       "frame": "rest" if self.rest else "placed",
                       "held": self.held, "marginal": self.marginal, "passes": self.passes})


def push_prediction(grasp, axes, torques: object, mass: float, com: object,
                    gravity: object = (0.0, 0.0, -G), accel: float = G,
                    turn: object = None) -> PushPrediction:
    """The shake's six pushes predicted for fixed ``torques`` (see the module docstring).

    Parameters
    ----------
    grasp : Grasp3D
        The true contacts (m, mesh frame; three point contacts with friction).
    axes : HandAxes
        The executed configuration's joint axes (:func:`~graspopt.forces.mesh_axes.hand_axes`).
    torques : array_like (3,)
        The joint torques held (N m).
    mass : float
        Object mass (kg).
    com : array_like (3,)
        Centre of mass (m, mesh frame): where the weight and the pushes act.
    gravity : array_like (3,)
        Gravity (m/s^2, mesh frame); zeros: no weight.
    accel : float
        The push's acceleration (m/s^2): the push is ``mass * accel`` N.
    turn : array_like (3, 3), optional
        The pushes' axes in the mesh frame (columns; :func:`rest_axes` for a stable-pose
        plane, with ``gravity`` along its ``-z``); default the mesh's own.

    Returns
    -------
    PushPrediction
    """
    m = as_scalar("mass", mass, 0.0, strict_low=True, unit="kg")
    a = as_scalar("accel", accel, 0.0, unit="m/s^2")
    c = as_array("com (m)", com, (3,))
    g = as_array("gravity (m/s^2)", gravity, (3,))

    def at_com(f: np.ndarray) -> np.ndarray:
        return np.r_[f, _cross(c, f)]

    weight = at_com(m * g)
    push = m * a
    mults, use = np.zeros(6), np.zeros(6)
    mu = np.asarray(grasp.mu, dtype=float)
    rot = np.eye(3) if turn is None else as_array("turn (push axes)", turn, (3, 3))
    sys_ = _FixedTorque(grasp, axes, torques)  # one system for the seven scales
    for i, e in enumerate(push_directions() @ rot.T):
        d = at_com(push * e)
        mults[i] = fixed_torque_scale_6d(grasp, axes, torques, d, base=weight,
                                         system=sys_) if push > 0 else float("inf")
        use[i] = friction_use(sys_.forces(weight + d), mu)
    wn = float(np.linalg.norm(m * g))
    wm = fixed_torque_scale_6d(grasp, axes, torques, weight / wn, system=sys_) / wn \
        if wn > 0 else float("inf")
    return PushPrediction(PUSH_LABELS, float(push), wn, mults, use, float(wm),
                          turn is not None)


def tip_gaps(centers: object, radius: float) -> np.ndarray:
    """Clearance (m) between the fingertip spheres of ``radius`` (m) at ``centers`` (m,
    (k, 3)), pairs ``(0, 1), (0, 2), (1, 2), ...`` in order, (k (k - 1) / 2,); negative
    where they overlap."""
    C = as_array("centers (m)", centers, (None, 3))
    r = as_scalar("radius", radius, 0.0, unit="m")
    i, j = np.triu_indices(len(C), 1)
    return np.linalg.norm(C[i] - C[j], axis=1) - 2.0 * r
