"""Joint torques of any hand in the force problem: ``tau = J(q)^T f``, bounded per joint.

A planar grasp's variables are ``x = (f_n0, f_t0, f_n1, f_t1, ...)`` (N,
:mod:`graspopt.forces.model`): contact ``j`` receives ``f_j = f_n n_j + f_t t_j`` from the
finger on it (object frame, the grasp plane ``z = 0``). With a :class:`~graspopt.hand.Hand`
at joints ``q`` and a palm pose ``(R, t)`` (hand-frame points ``x`` are ``R x + t``;
:class:`~graspopt.hand.Placement`), finger ``fingers[j]`` on contact ``j`` needs

    tau = sum_j J_j(q)^T R^T f_j = T x,      T[:, 2 j + c] = J_j^T R^T F[j, :, c],

with ``J_j`` the hand's contact Jacobian ``(3, n_joints)`` at the physical contact point
``R^T (p_j - t)`` (hand frame, on the fingertip's surface: the protocol's convention), so
the force problem's ``torque`` block is ``+-T x <= tau_max`` with one limit per joint
(:func:`torque_rows`; a joint with no limit has no rows). :func:`contact_torque_map` is
the same map for contacts anywhere in space with any force basis per contact (3-D
contacts' ``(f_n, f_t1, f_t2)`` frames, a soft finger's components); both live in
:mod:`graspopt.forces.joint_map` and are exported here too.

:func:`hand_load_factor` is the analysis these rows make for any hand: the largest factor
``s`` such that forces within the friction cones, the normal-force bounds and every joint's
torque limit balance ``s w`` (an LP through the solver layer, the moments about the
contacts' centroid over :attr:`~graspopt.forces.ForceModel.length` as the force problems
write them). The force calls themselves (``distribute_forces(grasp, w, hand, ik)``,
``check_task``, ``withstands``, ...) take any hand with a Placement as ``ik`` and write
the same rows into the force problem's ``torque`` block (:func:`graspopt.forces.force_model`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array, as_scalar
from ..contacts import Grasp
from ..errors import InvalidInputError, SolverError
from ..hand import Hand, Placement
from ..solvers import ConicProblem, Status, prepare
from .joint_map import contact_torque_map, torque_rows
from .model import force_model
from .torques import FACTOR_CAP

__all__ = ["hand_torque_map", "contact_torque_map", "torque_rows", "hand_load_factor", "HandLoad",
           "BINDING_TOL"]

#: A joint whose |torque| is within this fraction of its limit is binding.
BINDING_TOL = 1e-6


def hand_torque_map(hand: Hand, grasp: Grasp, placement: Placement | None = None, *,
                    q: object = None, fingers: object = None, palm: object = None) -> np.ndarray:
    """The map ``T`` ``(n_joints, 2 k)`` of a planar grasp's components to joint torques.

    Parameters
    ----------
    hand : Hand
    grasp : Grasp
        Planar contacts (m, the object frame's ``z = 0``) with inward normals.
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
    ndarray (n_joints, 2 k)
        ``tau = T x`` (N m per N; N per N for slide joints).
    """
    if not isinstance(grasp, Grasp):
        raise InvalidInputError(f"grasp must be a graspopt Grasp, got {type(grasp).__name__}")
    F = np.stack([grasp.normals, grasp.tangents], axis=-1)  # (k, 2, 2): columns n, t
    F3 = np.concatenate([F, np.zeros((grasp.k, 1, 2))], axis=1)  # (k, 3, 2), object frame
    return contact_torque_map(hand, np.c_[grasp.points, np.zeros(grasp.k)], F3, placement,
                              q=q, fingers=fingers, palm=palm)


@dataclass(frozen=True, eq=False)
class HandLoad:
    """The largest multiple of a wrench a hand configuration holds.

    Attributes
    ----------
    factor : float
        ``s*`` (0 when infeasible; :data:`~graspopt.forces.torques.FACTOR_CAP` when nothing
        bounds it below the cap).
    x : ndarray (2 k,) or None
        The components at ``s*`` (N).
    torques : ndarray (n_joints,) or None
        ``T x`` (N m).
    binding : tuple of int
        Joints at their torque limit at ``s*``.
    status : Status
    T : ndarray (n_joints, 2 k)
    result : SolverResult
    """

    factor: float
    x: np.ndarray | None
    torques: np.ndarray | None
    binding: tuple
    status: Status
    T: np.ndarray
    result: object


# One LP written top to bottom: its blocks are the force problem's names.
def hand_load_factor(grasp: Grasp, wrench: object, hand: Hand,
                     placement: Placement | None = None, *, q: object = None,
                     fingers: object = None, palm: object = None, mu: object = None,
                     f_min: float = 0.0, f_max: float = np.inf, tau_max: object = None,
                     solver: str | None = None) -> HandLoad:
    """The largest ``s`` such that the hand's contact forces balance ``s w``.

    Parameters
    ----------
    grasp : Grasp
        Planar contacts with friction.
    wrench : array_like (3,)
        ``(f_x, f_y, m_z)`` on the object about its frame's origin (N, N, N m).
    hand, placement, q, fingers, palm
        The configuration (see :func:`hand_torque_map`).
    mu : float or (k,), optional
        Friction (default the grasp's).
    f_min, f_max : float
        Normal-force bounds (N; ``f_max`` default none).
    tau_max : float or (n_joints,), optional
        Torque limits (N m; default ``hand.torque_limits``).
    solver : str, optional
        LP backend.

    Returns
    -------
    HandLoad
    """
    w = as_array("wrench (N, N m)", wrench, (3,))
    T = hand_torque_map(hand, grasp, placement, q=q, fingers=fingers, palm=palm)
    lim = hand.torque_limits if tau_max is None else tau_max
    fm = as_scalar("f_max", f_max, low=0.0, allow_inf=True, unit="N")
    model = force_model(grasp, mu=mu, f_min=f_min, f_max=fm)
    k, L = grasp.k, model.length
    nx = 2 * k + 1  # components, then s
    G = model.G_local.copy()
    wl = model.to_local(w)
    G[2] /= L
    wl[2] /= L
    ext = lambda M: np.hstack([M, np.zeros((M.shape[0], 1))])  # noqa: E731
    eq = np.hstack([G, wl[:, None]])  # G x + s w = 0
    fn, ft = np.eye(2 * k)[0::2], np.eye(2 * k)[1::2]
    mu_v = model.limits.mu[:, None]
    ineq = {"friction": (ext(np.vstack([ft - mu_v * fn, -ft - mu_v * fn])), np.zeros(2 * k)),
            "fmin": (ext(-fn), np.full(k, -model.limits.f_min))}
    if np.isfinite(model.limits.f_max):
        ineq["fmax"] = (ext(fn), np.full(k, model.limits.f_max))
    M, b = torque_rows(T, lim)
    if len(M):
        ineq["torque"] = (ext(M), b)
    cap = np.zeros((2, nx))
    cap[0, -1], cap[1, -1] = -1.0, 1.0
    ineq["factor_range"] = (cap, np.array([0.0, FACTOR_CAP]))
    cost = np.zeros(nx)
    cost[-1] = -1.0
    prob = ConicProblem.from_blocks(cost, eq={"equilibrium": (eq, np.zeros(3))}, ineq=ineq,
                                    name="hand_load_factor")
    r = prepare(prob, solver=solver).solve()
    if r.status is Status.INFEASIBLE:
        return HandLoad(0.0, None, None, (), r.status, T, r)
    if not r.found:
        raise SolverError(f"{r.solver} returned {r.status.value} ({r.native_status}) on the "
                          "hand load-factor LP; try another solver", problem=prob, result=r)
    x = np.asarray(r.x[:-1], dtype=float)
    tau = T @ x
    limv = np.broadcast_to(np.asarray(lim, dtype=float), tau.shape)
    binding = tuple(int(i) for i in np.flatnonzero(
        np.isfinite(limv) & (np.abs(tau) >= limv * (1 - BINDING_TOL) - 1e-9)))
    return HandLoad(float(r.x[-1]), x, tau, binding, r.status, T, r)
