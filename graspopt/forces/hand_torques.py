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

:func:`hand_capacity` is the analysis these rows make for any hand at a placement: the
largest factor ``s`` such that forces within the friction cones, the normal-force bounds
and every joint's torque limit balance ``s w``, for a planar wrench (the LP of
:func:`graspopt.max_wrench_scale` with ``hand=``) or one leaving the plane (the locally
prismatic contacts, Coulomb cones: an SOCP), with the forces at ``s*`` and the joints at
their limit. It and :func:`frames_min_norm` (the minimum-norm forces holding a wrench)
pose the force builder's problems (:func:`~graspopt.forces.frames.build_conic`) over any
:class:`~graspopt.forces.frames.ContactFrames` (:func:`frames_capacity`): the hand
pipeline's capacity and torques, planar and at mesh contacts, are these.
:func:`hand_load_factor` is the older planar name, a thin wrapper of
:func:`frames_capacity` that also takes a configuration by ``q``/``palm`` unchecked. The
force calls themselves (``distribute_forces(grasp, w, hand, ik)``, ``check_task``,
``withstands``, ...) take any hand with a Placement as ``ik`` and write the same rows into
the force problem's ``torque`` block (:func:`graspopt.forces.force_model`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .._validate import as_array, as_scalar
from ..contacts import Grasp
from ..errors import InvalidInputError, SolverError
from ..hand import Hand, Placement
from ..solvers import ConicProblem, Status, prepare
from .frames import ContactFrames, build_conic, stack
from .joint_map import as_joint_limits, contact_torque_map, torque_rows
from .model import force_model
from .problem import contact_frames_of
from .torques import FACTOR_CAP

__all__ = ["hand_torque_map", "contact_torque_map", "torque_rows", "hand_load_factor", "HandLoad",
           "BINDING_TOL", "hand_capacity", "hand_contact_frames", "frames_capacity",
           "frames_min_norm", "binding_joints", "capped"]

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


def hand_load_factor(grasp: Grasp, wrench: object, hand: Hand,
                     placement: Placement | None = None, *, q: object = None,
                     fingers: object = None, palm: object = None, mu: object = None,
                     f_min: float = 0.0, f_max: float = np.inf, tau_max: object = None,
                     solver: str | None = None) -> HandLoad:
    """The largest ``s`` such that the hand's contact forces balance ``s w``: a thin
    wrapper of :func:`frames_capacity` over the planar contacts with this configuration's
    torque rows (the LP of :func:`graspopt.max_wrench_scale` with ``hand=``, capped at
    :data:`~graspopt.forces.torques.FACTOR_CAP`). Unlike the force calls it also takes a
    configuration by ``q``/``fingers``/``palm`` and does not check that the fingertips
    touch the contacts (what it was built for: any configuration's load factor).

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
    lim = as_joint_limits(hand.torque_limits if tau_max is None else tau_max, len(T))
    fm = as_scalar("f_max", f_max, low=0.0, allow_inf=True, unit="N")
    model = force_model(grasp, mu=mu, f_min=f_min, f_max=fm)
    c = dataclasses.replace(contact_frames_of(model), torques=T, tau_max=lim)
    return frames_capacity(c, c.local(w), solver)


def _solved(prob: ConicProblem, solver: str | None):
    r = prepare(prob, solver=solver).solve()
    if r.status not in (Status.INFEASIBLE, Status.UNBOUNDED) and not r.found:
        raise SolverError(f"{r.solver} returned {r.status.value} ({r.native_status}) on "
                          f"{prob.name}; try another solver", problem=prob, result=r)
    return r


def binding_joints(tau: np.ndarray, tau_max: np.ndarray) -> tuple[int, ...]:
    """The joints whose ``|tau|`` (N m) is within :data:`BINDING_TOL` of a finite limit."""
    lim = np.broadcast_to(np.asarray(tau_max, dtype=float), np.shape(tau))
    return tuple(int(i) for i in np.flatnonzero(
        np.isfinite(lim) & (np.abs(tau) >= lim * (1 - BINDING_TOL) - 1e-9)))


def frames_capacity(c: ContactFrames, wrench_local: np.ndarray, solver: str | None = None
                    ) -> HandLoad:
    """``max s`` with ``s w`` held at the contacts ``c`` within their limits and any hand's
    torque rows (:func:`~graspopt.forces.frames.build_conic`, ``objective="scale"``;
    planar: exact friction edges, an LP; 3-D: Coulomb cones, an SOCP), ``s`` capped at
    :data:`~graspopt.forces.torques.FACTOR_CAP` (the block ``"factor_cap"``, :func:`capped`).

    Parameters
    ----------
    c : ContactFrames
        Planar (``dim`` 3) or 3-D (``dim`` 6) contacts with ``torques`` ``(n, d k)`` and
        ``tau_max`` ``(n,)`` (N m) of any hand, or none.
    wrench_local : ndarray (dim,)
        The wrench as ``c``'s rows hold it (:meth:`ContactFrames.local`; N).
    solver : str, optional

    Returns
    -------
    HandLoad
        ``x`` the components ``(d k,)`` at ``s*`` (N), ``binding`` the joints at their limit.
    """
    T = c.torques if c.torques is not None else np.zeros((0, c.d * c.k))
    prob = capped(build_conic(c, wrench_local, "scale", "edges" if c.dim == 3 else "soc",
                              name="hand_capacity"))
    r = _solved(prob, solver)
    if r.status is Status.INFEASIBLE:
        return HandLoad(0.0, None, None, (), r.status, T, r)
    if r.status is Status.UNBOUNDED:
        return HandLoad(FACTOR_CAP, None, None, (), r.status, T, r)
    x = np.asarray(r.x[:-1], dtype=float)
    tau = T @ x
    return HandLoad(min(max(0.0, float(r.x[-1])), FACTOR_CAP), x, tau,
                    binding_joints(tau, c.tau_max), r.status, T, r)


def capped(prob: ConicProblem, cap: float = FACTOR_CAP) -> ConicProblem:
    """A scale problem (its last variable ``s``) with the block ``"factor_cap"``
    (``s <= cap``) after its linear blocks: bounded wherever nothing else bounds ``s``
    (the answer ``cap``, with forces), and the form the interior point solves to its
    full accuracy here (without it clarabel stops a few 1e-9 short on the 3-D lift)."""
    A, b = prob.A.toarray(), prob.b
    groups: dict = {"eq": {}, "ineq": {}, "soc": {}}
    for blk in prob.blocks:
        if blk.kind == "soc":
            starts = blk.start + np.r_[0, np.cumsum(blk.soc)[:-1]].astype(int)
            groups["soc"][blk.name] = [(A[r:r + d], b[r:r + d]) for r, d in
                                       zip(starts, blk.soc, strict=True)]
        else:
            groups[blk.kind][blk.name] = (A[blk.start:blk.stop], b[blk.start:blk.stop])
    row = np.zeros((1, prob.n))
    row[0, -1] = 1.0
    groups["ineq"]["factor_cap"] = (row, [cap])
    return stack(prob.q, prob.P, groups["eq"], groups["ineq"], groups["soc"], prob.name)


def frames_min_norm(c: ContactFrames, wrench_local: np.ndarray, solver: str | None = None
                    ) -> tuple[np.ndarray | None, object]:
    """The minimum-norm components ``x`` (``min |x|^2``, N) holding ``w`` at the contacts
    ``c`` within their limits and torque rows (the ``"qp"`` force problem; 3-D: Coulomb
    cones), and the solver's result; ``x`` None when infeasible.

    Parameters
    ----------
    c : ContactFrames
    wrench_local : ndarray (dim,)
        As :func:`frames_capacity`.
    solver : str, optional
    """
    prob = build_conic(c, wrench_local, "norm", "edges" if c.dim == 3 else "soc",
                       name="hand_torques")
    r = _solved(prob, solver)
    return (None if r.status is Status.INFEASIBLE else np.asarray(r.x, dtype=float)), r


def hand_capacity(grasp: Grasp, wrench: object, hand: Hand, ik: Placement,
                  solver: str | None = None, **limits) -> HandLoad:
    """:func:`frames_capacity` of a planar grasp held by any hand at a placement, for a
    planar ``(f_x, f_y, m_z)`` or, leaving the plane, a 6-D ``(f, m)`` wrench (N, N m,
    about the object origin; the locally prismatic contacts of
    :func:`~graspopt.forces.distribute_forces_prismatic`, every component loading the
    joints): what :func:`graspopt.max_wrench_scale` answers in the plane, with the forces
    and the binding joints.

    Parameters
    ----------
    grasp : Grasp
    wrench : array_like (3,) or (6,)
    hand : Hand
    ik : Placement
        Checked against the contacts (:func:`~graspopt.forces.force_model`).
    solver : str, optional
    **limits
        ``mu``, ``f_min``, ``f_max`` (N), ``tau_max`` (N m, a number or one per joint).
    """
    w = as_array("wrench (N, N m)", wrench)
    if w.shape not in ((3,), (6,)):
        raise InvalidInputError(f"wrench must be (f_x, f_y, m_z) or 6-D (f, m) (N, N m), got "
                                f"shape {w.shape}")
    c = hand_contact_frames(grasp, hand, ik, len(w) == 6, **limits)
    return frames_capacity(c, c.local(w), solver)


def hand_contact_frames(grasp: Grasp, hand: Hand, ik: Placement, spatial: bool = False,
                        **limits) -> ContactFrames:
    """The contacts of :func:`force_model` ``(grasp, hand, ik, **limits)`` as the builder
    takes them, with the hand's torque rows: planar, or (``spatial``) locally prismatic
    3-D, ``(f_n, f_t, f_z)`` per contact, every component loading the joints."""
    return contact_frames_of(force_model(grasp, hand, ik, **limits), 6 if spatial else 3)
