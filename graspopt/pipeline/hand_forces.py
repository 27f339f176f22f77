"""The task's forces and joint torques for any hand placed on a planar grasp.

For a :class:`~graspopt.hand.Hand` placed by :func:`~graspopt.hand.place_contacts` on the
contacts of a planar :class:`~graspopt.contacts.Grasp` (the object frame's ``z = 0``), the
joint torques of contact forces ``x`` are ``tau = T x`` with ``T`` the hand's contact
Jacobians at the physical contact points (:mod:`graspopt.forces.joint_map`; one limit
per joint, the hand's ``torque_limits`` and the task's ``tau_max`` if lower). Two problems
over the same rows, through the solver layer:

- **capacity** (``max s``): the largest multiple ``s*_j`` of each task wrench ``w_j`` that
  forces in the friction cones, with every normal force in ``[f_min, f_max]`` and every
  joint within its limit, balance. In the plane (a task whose wrenches are all
  ``(f_x, f_y, m_z)``) this is :func:`graspopt.max_wrench_scale` with ``hand=``;
  a wrench leaving the plane (the default lift) is the same LP in 3-D, each contact's
  force ``f_n n + f_t t + f_z e_z`` in its Coulomb cone (an SOCP).
- **torques** (``min |x|^2``): the minimum-norm forces holding ``safety`` times each task
  wrench (the 2-D route's safety factor), or, when the hand cannot, the largest multiple
  it can (``s*``, a hair below it), and their joint torques per wrench.

Unlike the MDH's three one-joint fingers (where one set of fixed joint torques fixes the
contact forces for every load, :func:`~graspopt.forces.torques.task_torques`), a hand
with more joints than the contacts' components has forces its torques do not fix, and one
with as many has no torques that hold two different loads: the torques here are per task
wrench, ``torques[j]`` the ones to command for ``w_j`` (row 0: the task's load).

:func:`hand_forces` is the one entry: the pipeline's stage calls only it. Every problem is
the forces layer's: the contacts (and the placement's check) of
:func:`~graspopt.forces.hand_torques.hand_contact_frames` (``force_model(grasp, hand, ik)``,
planar or locally prismatic), the capacity by
:func:`~graspopt.forces.hand_torques.frames_capacity` (in the plane the LP of
``max_wrench_scale(..., hand=, ik=)``) and the torques by
:func:`~graspopt.forces.hand_torques.frames_min_norm` (the ``"qp"`` force problem);
:func:`contact_forces` the same over :func:`~graspopt.forces.mesh.mesh_contact_frames`.

**Soft fingers.** A hand whose fingertips are soft fingers (``hand.contact_model ==
"soft_finger"``, :func:`~graspopt.hand.protocol.contact_model_of`; a hand from MJCF with
fingertip ``condim`` 4 or 6, :mod:`graspopt.hand.mjcf`) has a fourth component per
contact in 3-D, the torsional moment ``m_n`` (N m) about the inward normal, in the cone
``|(f_t, f_z, m_n / rho)| <= mu f_n`` (``rho = hand.torsion_radius``), and loading the joints
by the fingertip's angular velocity about the normal
(:func:`~graspopt.forces.joint_map.torsion_torque_map`: ``tau = J^T f + omega . n m_n``;
nil for a slide joint). In the plane nothing changes (a torsion about an in-plane normal
is an out-of-plane moment). :attr:`HandForces.torsion` holds the moments.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..contacts import Grasp
from ..contacts.contacts3d import Grasp3D
from ..errors import SolverError
from ..forces.frames import ContactFrames
from ..forces.hand_torques import frames_capacity, frames_min_norm
from ..forces.joint_map import hand_joints
from ..forces.mesh import mesh_contact_frames
from ..forces.model import force_model
from ..forces.problem import contact_frames_of
from ..forces.task import is_spatial
from ..forces.torques import FALLBACK_SHRINK
from ..hand import MDH, Hand, Placement
from ..hand.protocol import contact_model_of

__all__ = ["HandForces", "hand_forces", "contact_forces", "HAND_STATUSES"]

#: The statuses of :class:`HandForces` (those of the 2-D route's torques).
HAND_STATUSES = ("achieved", "reduced", "insufficient", "infeasible")


@dataclass(frozen=True, eq=False)
class HandForces:
    """Capacity, forces and joint torques of one hand placement for a task.

    Attributes
    ----------
    wrenches : ndarray (m, 6)
        The task wrenches (N, N m about the object frame's origin).
    spatial : bool
        Whether a wrench leaves the grasp plane (the 3-D cones were used).
    capacity : ndarray (m,)
        ``s*_j``: the largest multiple of ``w_j`` held within every limit (0 when none is;
        :data:`~graspopt.forces.torques.FACTOR_CAP` when nothing bounds it).
    binding : tuple of tuple of int
        Per wrench, the joints at their torque limit at ``s*_j``.
    safety : float
        The factor asked for (unitless).
    achieved : float
        ``min(safety, min_j s*_j)``: every task wrench is held this many times.
    status : str
        ``"achieved"``, ``"reduced"`` (``1 <= achieved < safety``), ``"insufficient"``
        (``achieved < 1``: the task is not held) or ``"infeasible"`` (no forces at all).
    message : str
    forces : ndarray (m, k, 3) or None
        Contact forces on the object (N, object frame) holding ``achieved`` times each
        wrench (the minimum-norm ones).
    torques : ndarray (m, n_joints) or None
        Their joint torques ``T x`` (N m; N for slide joints); row 0 the ones to command.
    torque_limits : ndarray (n_joints,)
        The limits used (N m; N for slides).
    T : ndarray (n_joints, d k)
        Components to joint torques (``d`` = 2 planar, 3 spatial).
    results : tuple
        The solver results (capacity per wrench, then the torques per wrench).
    contact : str
        ``"point_friction"`` or ``"soft_finger"`` (the hand's, in 3-D; module docstring).
    torsion : ndarray (m, k) or None
        Soft fingers in 3-D: the torsional moments on the object about each contact's
        inward normal (N m) with ``forces``; else None.
    """

    wrenches: np.ndarray
    spatial: bool
    capacity: np.ndarray
    binding: tuple
    safety: float
    achieved: float
    status: str
    message: str
    forces: np.ndarray | None
    torques: np.ndarray | None
    torque_limits: np.ndarray
    T: np.ndarray
    results: tuple = field(default=(), repr=False)
    contact: str = "point_friction"
    torsion: np.ndarray | None = None

    @property
    def holds(self) -> bool:
        """Whether every task wrench is held (``achieved >= 1``)."""
        return self.status in ("achieved", "reduced")

    @property
    def peak_torque(self) -> float:
        """The largest |joint torque| over the task's wrenches (N m; nan without torques)."""
        return float(np.max(np.abs(self.torques))) if self.torques is not None else np.nan


def _status(safety: float, achieved: float, cap: np.ndarray) -> tuple[str, str]:
    worst = int(np.argmin(cap))
    if not np.all(cap > 0):
        return "infeasible", (f"no contact forces within the limits hold task wrench {worst} "
                              "at all")
    if achieved >= safety:
        return "achieved", f"every task wrench held {safety:g} times within the joint limits"
    word = "reduced" if achieved >= 1 else "insufficient"
    return word, (f"the joint limits hold task wrench {worst} only {cap[worst]:.3g} times "
                  f"(asked {safety:g})")


def hand_forces(grasp: Grasp, wrenches: object, hand: Hand, placement: Placement,
                safety: float = 2.0, mu: object = None, f_min: float = 0.0,
                f_max: float = np.inf, tau_max: float | None = None,
                solver: str | None = None) -> HandForces:
    """Capacity and joint torques of a placed hand for every task wrench (module docstring).

    Parameters
    ----------
    grasp : Grasp
        Planar contacts (m) with friction.
    wrenches : array_like (m, 6)
        The task wrenches on the object (N, N m about the object frame's origin).
    hand : Hand
    placement : Placement
        The hand on ``grasp``'s contacts (:func:`~graspopt.hand.place_contacts`).
    safety : float
        Factor (>= 1) on every task wrench for the torques.
    mu : float or (k,), optional
        Friction (default the grasp's).
    f_min, f_max : float
        Normal-force bounds (N).
    tau_max : float, optional
        A task's joint-torque limit (N m), applied where lower than the hand's own.
    solver : str, optional

    Returns
    -------
    HandForces
    """
    W = np.atleast_2d(np.asarray(wrenches, dtype=float))
    spatial = bool(any(is_spatial(w) for w in W))
    lim = _limits(hand, tau_max)
    # the MDH's three joints share one limit (the forces layer's MDH model takes a number)
    model = force_model(grasp, hand, placement, mu=mu, f_min=f_min, f_max=f_max,
                        tau_max=float(lim.min()) if isinstance(hand, MDH) else lim)
    contact, rho = contact_model_of(hand)
    if spatial and contact == "soft_finger":
        c = contact_frames_of(model, 6, contact, rho)
    else:
        c = contact_frames_of(model, 6 if spatial else 3)
    return _analyse(c, lim, W if spatial else W[:, [0, 1, 5]], W, spatial, safety, solver)


def contact_forces(points: object, normals: object, mu: object, wrenches: object,
                   hand: Hand, placement: Placement, safety: float = 2.0,
                   f_min: float = 0.0, f_max: float = np.inf, tau_max: float | None = None,
                   solver: str | None = None) -> HandForces:
    """:func:`hand_forces` for contacts anywhere in space (a mesh's true contacts).

    Parameters
    ----------
    points : array_like (k, 3)
        Contact points (m, object frame), on the fingertips' surfaces.
    normals : array_like (k, 3)
        Inward normals (unit).
    mu : float or array_like (k,)
        Friction coefficients.
    wrenches, hand, placement, safety, f_min, f_max, tau_max, solver
        As :func:`hand_forces` (the placement in the same frame as ``points``).

    Returns
    -------
    HandForces
        Always ``spatial``; ``forces`` ``(m, k, 3)`` in the object frame (and ``torsion``
        for soft fingers).
    """
    lim = _limits(hand, tau_max)
    contact, rho = contact_model_of(hand)
    g = Grasp3D(np.asarray(points, dtype=float), np.asarray(normals, dtype=float), mu,
                model=contact, **({"torsion_radius": rho} if contact == "soft_finger" else {}))
    # the seated fingertips touch within the seat's residual, not the forces layer's
    # PLACEMENT_TOL: the hand's rows are added to the contacts' frames unchecked
    c = mesh_contact_frames(g, None, f_min, f_max)
    T = hand_joints(hand, placement, lim).torque_map(g.points, c.frames, c.d)
    c = dataclasses.replace(c, torques=T, tau_max=lim)
    W = np.atleast_2d(np.asarray(wrenches, dtype=float))
    return _analyse(c, lim, W, W, True, safety, solver)


def _limits(hand: Hand, tau_max: float | None) -> np.ndarray:
    lim = np.asarray(hand.torque_limits, dtype=float)
    return lim if tau_max is None else np.minimum(lim, float(tau_max))


# One analysis read top to bottom: capacity per wrench, status, then the torques per wrench,
# every problem the forces layer's (frames_capacity, frames_min_norm over its contacts).
def _analyse(c: ContactFrames, lim: np.ndarray, Wc: np.ndarray, W: np.ndarray,
             spatial: bool, safety: float, solver: str | None) -> HandForces:
    """``Wc`` the wrenches as ``c`` takes them ((m, 3) planar or (m, 6)); ``W`` (m, 6)."""
    caps = [frames_capacity(c, c.local(w), solver) for w in Wc]
    cap = np.array([h.factor for h in caps])
    binding = tuple(h.binding for h in caps)
    results = [h.result for h in caps]
    T = caps[0].T
    achieved = float(min(safety, cap.min()))
    status, msg = _status(safety, achieved, cap)
    soft = c.d == 4
    if status == "infeasible":
        return HandForces(W, spatial, cap, binding, safety, 0.0, status, msg, None,
                          None, lim, T, tuple(results), c.contact)
    forces, torques, torsion = [], [], []
    for w in Wc:
        s = achieved if achieved < cap.min() else achieved * FALLBACK_SHRINK
        x, r = frames_min_norm(c, s * c.local(w), solver)
        results.append(r)
        if x is None:  # a hair inside s*: only the solver's rounding
            raise SolverError(f"{r.solver} found the torque problem infeasible at "
                              f"{s:.6g} x the wrench, inside the capacity {cap.min():.6g}",
                              result=r)
        X = x.reshape(c.k, c.d)
        forces.append(np.einsum("kcp,kc->kp", _cartesian(c), X[:, :c.frames.shape[1]]))
        torsion.append(X[:, 3] if soft else None)
        torques.append(T @ x)
    return HandForces(W, spatial, cap, binding, safety, achieved, status, msg,
                      np.array(forces), np.array(torques), lim, T, tuple(results), c.contact,
                      np.array(torsion) if soft else None)


def _cartesian(c: ContactFrames) -> np.ndarray:
    """Each contact's frame as 3-D rows ``(k, d, 3)`` (object frame)."""
    F = c.frames
    return F if F.shape[2] == 3 else np.concatenate([F, np.zeros((c.k, c.d, 1))], axis=2)
