"""The task's forces and joint torques for any hand placed on a planar grasp.

For a :class:`~graspopt.hand.Hand` placed by :func:`~graspopt.hand.place_contacts` on the
contacts of a planar :class:`~graspopt.contacts.Grasp` (the object frame's ``z = 0``), the
joint torques of contact forces ``x`` are ``tau = T x`` with ``T`` the hand's contact
Jacobians at the physical contact points (:mod:`graspopt.forces.hand_torques`; one limit
per joint, the hand's ``torque_limits`` and the task's ``tau_max`` if lower). Two problems
over the same rows, through the solver layer:

- **capacity** (``max s``): the largest multiple ``s*_j`` of each task wrench ``w_j`` that
  forces in the friction cones, with every normal force in ``[f_min, f_max]`` and every
  joint within its limit, balance. In the plane (a task whose wrenches are all
  ``(f_x, f_y, m_z)``) this is :func:`~graspopt.forces.hand_torques.hand_load_factor`;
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

:func:`hand_forces` is the one entry: the pipeline's stage calls only it (when
``distribute_forces(..., hand=AnyHand, ik=Placement)`` lands in :mod:`graspopt.forces`,
the switch is one line there).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..contacts import Grasp, contact_frames
from ..errors import SolverError
from ..forces.frames import ContactFrames, limit_blocks, moment_length, stack
from ..forces.hand_torques import contact_torque_map, hand_load_factor, torque_rows
from ..forces.task import is_spatial
from ..forces.torques import FACTOR_CAP, FALLBACK_SHRINK
from ..hand import Hand, Placement
from ..solvers import Status, prepare

__all__ = ["HandForces", "hand_forces", "contact_forces", "hand_frames", "HAND_STATUSES"]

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

    @property
    def holds(self) -> bool:
        """Whether every task wrench is held (``achieved >= 1``)."""
        return self.status in ("achieved", "reduced")

    @property
    def peak_torque(self) -> float:
        """The largest |joint torque| over the task's wrenches (N m; nan without torques)."""
        return float(np.max(np.abs(self.torques))) if self.torques is not None else np.nan


def hand_frames(grasp: Grasp, spatial: bool, mu: object = None, f_min: float = 0.0,
                f_max: float = np.inf) -> ContactFrames:
    """The grasp's contacts as the force builder takes them: planar ``(n, t)`` frames, or
    in 3-D ``(n, t, e_z)`` (the plane's normal as the second tangent).

    Parameters
    ----------
    grasp : Grasp
        Planar contacts (m), inward normals.
    spatial : bool
        3-D frames (a wrench leaves the plane).
    mu : float or array_like (k,), optional
        Friction (default the grasp's).
    f_min, f_max : float
        Normal-force bounds (N).
    """
    k = grasp.k
    n, t = grasp.normals, grasp.tangents
    if spatial:
        p = np.c_[grasp.points, np.zeros(k)]
        F = np.stack([np.c_[n, np.zeros(k)], np.c_[t, np.zeros(k)],
                      np.tile([0.0, 0.0, 1.0], (k, 1))], axis=1)
    else:
        p, F = np.asarray(grasp.points, float), np.stack([n, t], axis=1)
    center = p.mean(axis=0)
    mu_v = np.broadcast_to(np.asarray(grasp.mu if mu is None else mu, dtype=float), (k,))
    return ContactFrames(p - center, F, np.array(mu_v), "point_friction", center,
                         moment_length(p), f_min=float(f_min), f_max=float(f_max))


def _torque_map(hand: Hand, pts: np.ndarray, c: ContactFrames, placement: Placement
                ) -> np.ndarray:
    """``T`` (n_joints, d k): the components of ``c`` at the contact points ``pts`` (k, 3)
    (m, object frame) to joint torques (``tau = J^T f``)."""
    basis = np.zeros((c.k, 3, c.d))
    basis[:, : c.frames.shape[2], :] = c.frames.transpose(0, 2, 1)  # columns n, t[, t2]
    return contact_torque_map(hand, pts, basis, placement)


def _problem(c: ContactFrames, T: np.ndarray, lim: np.ndarray, w_local: np.ndarray,
             scale: bool):
    """``max s`` holding ``s w`` (``scale``), or ``min |x|^2`` holding ``w``."""
    d, k = c.d, c.k
    nx = d * k + int(scale)
    G = np.zeros((c.dim, nx))
    G[:, : d * k] = c.grasp_matrix()
    if scale:
        G[:, -1] = w_local
    eq = {"equilibrium": (G, np.zeros(c.dim) if scale else -w_local)}
    cone = "edges" if c.dim == 3 else "none"
    ineq = limit_blocks(c, nx, "scale" if scale else "norm", cone=cone)
    Tx = np.zeros((T.shape[0], nx))
    Tx[:, : d * k] = T
    M, b = torque_rows(Tx, lim)
    if len(M):
        ineq["torque"] = (M, b)
    if scale:
        cap = np.zeros((1, nx))
        cap[0, -1] = 1.0
        ineq["factor_cap"] = (cap, [FACTOR_CAP])
    soc = {}
    if c.dim == 6:  # (mu f_n, f_1, f_2) in the second-order cone, contact by contact
        cones = []
        for j in range(k):
            A = np.zeros((3, nx))
            A[0, 3 * j] = -c.mu[j]
            A[1, 3 * j + 1] = A[2, 3 * j + 2] = -1.0
            cones.append((A, np.zeros(3)))
        soc["friction"] = cones
    q = np.zeros(nx)
    if scale:
        q[-1] = -1.0
    return stack(q, None if scale else 2.0 * np.eye(nx), eq, ineq, soc,
                 "hand_capacity" if scale else "hand_torques")


def _solved(prob, solver: str | None):
    r = prepare(prob, solver=solver).solve()
    if r.status is not Status.INFEASIBLE and not r.found:
        raise SolverError(f"{r.solver} returned {r.status.value} ({r.native_status}) on "
                          f"{prob.name}; try another solver", problem=prob, result=r)
    return r


def _binding(tau: np.ndarray, lim: np.ndarray) -> tuple[int, ...]:
    return tuple(int(i) for i in np.flatnonzero(np.isfinite(lim)
                                                & (np.abs(tau) >= lim * (1 - 1e-6) - 1e-9)))


def _capacity(planar, c, T, lim, w, solver) -> tuple[float, tuple, object]:
    """``s*`` for one wrench: ``planar(w, lim)`` (the hand_load_factor LP), else the 3-D
    SOCP."""
    if planar is not None:
        hl = planar(w[[0, 1, 5]], lim)
        return hl.factor, hl.binding, hl.result
    r = _solved(_problem(c, T, lim, c.local(w), scale=True), solver)  # w (6,)
    if r.status is Status.INFEASIBLE:
        return 0.0, (), r
    x = np.asarray(r.x[:-1], float)
    return float(r.x[-1]), _binding(T @ x, lim), r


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
    c = hand_frames(grasp, spatial, mu, f_min, f_max)
    T = _torque_map(hand, np.c_[grasp.points, np.zeros(grasp.k)], c, placement)

    def planar(w3: np.ndarray, lim: np.ndarray):
        return hand_load_factor(grasp, w3, hand, placement, mu=c.mu, f_min=c.f_min,
                                f_max=c.f_max, tau_max=lim, solver=solver)

    return _analyse(c, T, _limits(hand, tau_max), W, spatial, safety, solver,
                    None if spatial else planar)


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
        Always ``spatial``; ``forces`` ``(m, k, 3)`` in the object frame.
    """
    p = np.asarray(points, dtype=float)
    F = contact_frames(normals)
    center = p.mean(axis=0)
    mu_v = np.broadcast_to(np.asarray(mu, dtype=float), (len(p),))
    c = ContactFrames(p - center, F, np.array(mu_v), "point_friction", center,
                      moment_length(p), f_min=float(f_min), f_max=float(f_max))
    T = _torque_map(hand, p, c, placement)
    W = np.atleast_2d(np.asarray(wrenches, dtype=float))
    return _analyse(c, T, _limits(hand, tau_max), W, True, safety, solver, None)


def _limits(hand: Hand, tau_max: float | None) -> np.ndarray:
    lim = np.asarray(hand.torque_limits, dtype=float)
    return lim if tau_max is None else np.minimum(lim, float(tau_max))


# One analysis read top to bottom: capacity per wrench, status, then the torques per wrench.
def _analyse(c: ContactFrames, T: np.ndarray, lim: np.ndarray, W: np.ndarray,
             spatial: bool, safety: float, solver: str | None, planar) -> HandForces:
    caps, binding, results = [], [], []
    for w in W:
        s, b, r = _capacity(planar, c, T, lim, w, solver)
        caps.append(s)
        binding.append(b)
        results.append(r)
    cap = np.array(caps)
    achieved = float(min(safety, cap.min()))
    status, msg = _status(safety, achieved, cap)
    if status == "infeasible":
        return HandForces(W, spatial, cap, tuple(binding), safety, 0.0, status, msg, None,
                          None, lim, T, tuple(results))
    forces, torques = [], []
    for w in W:
        s = achieved if achieved < cap.min() else achieved * FALLBACK_SHRINK
        wl = c.local(w if spatial else w[[0, 1, 5]])
        r = _solved(_problem(c, T, lim, s * wl, scale=False), solver)
        results.append(r)
        if r.status is Status.INFEASIBLE:  # a hair inside s*: only the solver's rounding
            raise SolverError(f"{r.solver} found the torque problem infeasible at "
                              f"{s:.6g} x the wrench, inside the capacity {cap.min():.6g}",
                              result=r)
        x = np.asarray(r.x, float).reshape(c.k, c.d)
        forces.append(np.einsum("kcp,kc->kp", _cartesian(c), x))
        torques.append(T @ x.ravel())
    return HandForces(W, spatial, cap, tuple(binding), safety, achieved, status, msg,
                      np.array(forces), np.array(torques), lim, T, tuple(results))


def _cartesian(c: ContactFrames) -> np.ndarray:
    """Each contact's frame as 3-D rows ``(k, d, 3)`` (object frame)."""
    F = c.frames
    return F if F.shape[2] == 3 else np.concatenate([F, np.zeros((c.k, c.d, 1))], axis=2)
