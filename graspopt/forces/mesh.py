"""Forces at mesh contacts: 6-D wrenches, exact Coulomb cones, joint torques from 3-D geometry.

Contacts anywhere in space with any normals (:class:`~graspopt.contacts.contacts3d.Grasp3D`).
Per contact the components ``x_k = (f_n, f_1, f_2[, m_n])`` in the frame
``(n, t1, t2)`` of :func:`~graspopt.contacts.contact_frames`; the exact cone
``|(f_1, f_2[, m_n / rho])| <= mu f_n`` (an SOC); equilibrium ``G x = -w``
with ``w = (f, m)`` the external wrench (N, N m) about the caller's origin, written
about the contacts' centroid (:func:`~graspopt.forces.mesh_axes.local_point`) with the
moment rows over a length (:func:`~graspopt.forces.frames.moment_length`): the same
problem wherever the grasp is and in any unit.

Joint torques (``axes=``, :class:`~graspopt.forces.mesh_axes.HandAxes`) are limited by
``|tau_i| <= tau_max`` (see :mod:`graspopt.forces.mesh_axes`); any other hand's
(``hand=``, ``ik=`` a Placement: :class:`~graspopt.forces.joint_map.HandJoints`) by
``|J(q)^T f|_i <= tau_max_i`` per joint. For contacts in the
grasp plane with in-plane normals this is exactly the locally prismatic model of
:mod:`graspopt.forces.spatial`, which it reproduces.

Problems (:func:`build_mesh_problem`, on the one builder of :mod:`graspopt.forces.frames`,
its blocks named ``"equilibrium"``, ``"fmin"``, ``"fmax"``, ``"torque"``,
``"margin_cap"``, ``"scale"``, ``"friction"``):

- ``"squeeze"``: min sum f_n (a force distribution);
- ``"margin"``: max s with ``|tangential| + s <= mu f_n`` and ``|tau| + s l_f
  <= tau_max`` (the stability margin of :func:`graspopt.forces.check_task`);
- ``"scale"``: max s with ``G x + s d = 0`` (the largest multiple of ``d``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .._validate import as_array, as_choice, as_scalar
from ..contacts import contact_frames
from ..contacts.contacts3d import Grasp3D
from ..contacts.spatial import MODELS_3D
from ..errors import InvalidInputError, SolverError
from ..solvers import Block, Cones, ConicProblem, PreparedProblem, SolverResult, Status, prepare
from ..solvers.certify import decides_feasible
from .frames import ContactFrames, build_conic, moment_length
from .joint_map import HandJoints, check_placement, hand_joints, joint_levers
from .mesh_axes import HandAxes, local_point, torque_rows
from .model import MU_CAP, about_6d

__all__ = ["MeshForceProblem", "MeshForceDistribution", "build_mesh_problem",
           "mesh_contact_frames", "distribute_forces_mesh", "with_hand", "MESH_OBJECTIVES"]

#: The objectives of the mesh-contact problems.
MESH_OBJECTIVES = ("squeeze", "margin", "scale")


def mesh_contact_frames(g: Grasp3D, axes: HandAxes | HandJoints | None = None,
                        f_min: float = 0.0, f_max: float | None = None) -> ContactFrames:
    """The contacts of ``g`` as the force builder takes them: about their centroid,
    friction above :data:`~graspopt.forces.model.MU_CAP` taken as it, the joint torques
    of ``axes`` (the MDH's :class:`HandAxes`, or any hand's
    :class:`~graspopt.forces.joint_map.HandJoints`, its placement checked against the
    contacts); ``f_min``, ``f_max`` (N; ``None``: no upper bound)."""
    if not isinstance(g, Grasp3D):
        raise InvalidInputError(f"grasp must be a Grasp3D, got {type(g).__name__}")
    f_min = as_scalar("f_min", f_min, unit="N")
    fmax = np.inf if f_max is None else as_scalar("f_max", f_max, allow_inf=True, unit="N")
    if not 0 <= f_min < fmax:
        raise InvalidInputError(f"need 0 <= f_min < f_max, got {f_min}, {f_max}")
    c = local_point(g)
    points = g.points - c
    F = contact_frames(g.normals)
    if isinstance(axes, HandJoints):  # any hand: J(q)^T f per joint, one limit each
        check_placement(axes.hand, g.points, F[:, 0], axes.placement)
        T = axes.torque_map(g.points, F, MODELS_3D[g.model])
        lever, tau = joint_levers(axes.hand, g.points, axes.placement), axes.tau_max
    elif axes is not None:
        T, lever, tau = torque_rows(g, axes, F), axes.crank_length, axes.tau_max
    else:
        T, lever, tau = None, 0.0, np.inf
    return ContactFrames(points, F, np.minimum(g.mu, MU_CAP), g.model,
                         c, moment_length(g.points), g.torsion_radius, T, lever,
                         float(f_min), fmax, tau)


@dataclass(frozen=True, eq=False)
class MeshForceProblem:
    """A built mesh-contact problem and how to read it.

    Attributes
    ----------
    problem : ConicProblem
        Named blocks (see the module docstring), for one wrench.
    contacts : ContactFrames
    grasp : Grasp3D
    axes : HandAxes or None
    objective : {"squeeze", "margin", "scale"}
    origin : ndarray, shape (3,)
        The point the caller's wrenches are taken about (m).
    """

    problem: ConicProblem
    contacts: ContactFrames
    grasp: Grasp3D
    axes: HandAxes | None
    objective: str
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def d(self) -> int:
        """Components per contact (1, 3 or 4)."""
        return self.contacts.d

    def local(self, wrenches: np.ndarray) -> np.ndarray:
        """Wrenches (..., 6) about :attr:`origin` (N, N m) as the equilibrium rows hold
        them (about the centroid, moments over the length; N)."""
        return _local(self.contacts, np.asarray(wrenches, dtype=float), self.origin)

    @cached_property
    def _eq_rows(self) -> slice:
        return self.problem.rows("equilibrium")

    def rhs(self, wrench: np.ndarray) -> np.ndarray:
        """The right-hand side ``b`` for another wrench (6,) (N, N m)."""
        b = np.array(self.problem.b, dtype=float)
        b[self._eq_rows] = -self.local(wrench)
        return b

    def prepare(self, solver: str | None = None, **settings) -> PreparedProblem:
        """Hand the problem to a backend for repeated solves."""
        return prepare(self.problem, solver=solver, **settings)

    def torques(self, x: np.ndarray) -> np.ndarray | None:
        """Joint torques (N m) of the solution ``x``: ``(3,)`` (the MDH's axes) or
        ``(n_joints,)`` (any hand's :class:`~graspopt.forces.joint_map.HandJoints`); None
        without a hand."""
        T = self.contacts.torques
        return None if T is None else T @ np.asarray(x)[: T.shape[1]]

    def scale_of(self, res: SolverResult) -> float:
        """The variable ``s`` (margin N, or scale) of a solution."""
        return float(res.x[-1])

    def limits_only(self) -> ConicProblem:
        """The problem without its ``"equilibrium"`` block (the limits alone: cones,
        force bounds, torques), zero objective; its blocks keep their names."""
        p = self.problem
        eq = p.rows("equilibrium")
        n_eq = eq.stop - eq.start
        keep = np.r_[np.arange(0, eq.start), np.arange(eq.stop, p.m)]
        blocks = tuple(Block(b.name, b.kind, b.start - n_eq * (b.start >= eq.stop),
                             b.stop - n_eq * (b.start >= eq.stop), b.soc)
                       for b in p.blocks if b.name != "equilibrium")
        return ConicProblem(np.zeros(p.n), p.A[keep], p.b[keep],
                            Cones(p.cones.zero - n_eq, p.cones.nonneg, p.cones.soc),
                            name=f"{p.name}_limits", blocks=blocks)


def build_mesh_problem(g: Grasp3D, wrench: object, axes: HandAxes | None = None,
                       objective: str = "squeeze", f_min: float = 0.0,
                       f_max: float | None = None, origin: object = (0.0, 0.0, 0.0)
                       ) -> MeshForceProblem:
    """The SOCP of one wrench at mesh contacts; see the module docstring.

    Parameters
    ----------
    g : Grasp3D
        Contact points (m), inward normals, friction and contact model.
    wrench : array_like, shape (6,)
        External wrench ``(f, m)`` (N, N m) about ``origin``; for ``"scale"`` the
        direction whose largest held multiple is sought.
    axes : HandAxes or HandJoints, optional
        The hand configuration whose joint torques are limited (the MDH's joint axes, or
        any hand at a placement: :func:`~graspopt.forces.joint_map.hand_joints`).
    objective : {"squeeze", "margin", "scale"}
    f_min, f_max : float
        Normal-force bounds (N); ``f_max=None``: none.
    origin : array_like, shape (3,)
        The point ``wrench`` is taken about (m).

    Returns
    -------
    MeshForceProblem
        Its blocks named; :meth:`MeshForceProblem.rhs` re-poses it for another wrench.
    """
    objective = as_choice("objective", objective, MESH_OBJECTIVES)
    w = as_array("wrench (fx, fy, fz, mx, my, mz; N, N m)", wrench, (6,))
    o = as_array("origin (m)", origin, (3,))
    c = mesh_contact_frames(g, axes, f_min, f_max)
    prob = build_conic(c, _local(c, w, o), objective, "soc", name=f"stability6d_{objective}")
    return MeshForceProblem(prob, c, g, axes, objective, o)


def with_hand(axes: object, hand: object, ik: object, limits: dict) -> object:
    """``axes``, or any hand's :class:`~graspopt.forces.joint_map.HandJoints` from ``hand``
    and ``ik`` (``tau_max`` popped from ``limits``)."""
    if hand is None and ik is None:
        if "tau_max" in limits:
            raise InvalidInputError("tau_max (N m) needs hand= and ik= (or axes= its own)")
        return axes
    if axes is not None or hand is None or ik is None:
        raise InvalidInputError("pass axes= (the MDH's HandAxes) or hand= and ik= (any Hand "
                                "and a Placement), not both")
    return hand_joints(hand, ik, limits.pop("tau_max", None))


def _local(c: ContactFrames, w: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """``w`` (..., 6) about ``origin`` (m) as the rows of ``c`` hold it."""
    if np.any(origin):
        w = about_6d(w, -origin)  # about the caller's origin, then the centroid
    return c.local(w)


@dataclass(frozen=True, eq=False)
class MeshForceDistribution:
    """A force distribution at mesh contacts (``"squeeze"``).

    ``forces (k, 3)`` Cartesian forces the fingers apply (N); ``torsion (k,)``
    (N m, soft fingers); ``torques (3,)`` joint torques (N m; any hand's
    :class:`~graspopt.forces.joint_map.HandJoints`: ``(n_joints,)``); ``axial (3,)``
    and ``bending (3, 3)``: what each of the MDH's fingers' structure carries (N, N m;
    None for any other hand);
    ``cone_margin (k,)`` (N); ``objective`` total normal force (N).
    """

    feasible: bool
    status: str
    forces: np.ndarray | None = None
    torsion: np.ndarray | None = None
    torques: np.ndarray | None = None
    axial: np.ndarray | None = None
    bending: np.ndarray | None = None
    cone_margin: np.ndarray | None = None
    objective: float = float("nan")
    solver_result: object = None
    info: dict = field(default_factory=dict)


def read_forces(fp: MeshForceProblem, x: np.ndarray) -> tuple:
    """``(forces, torsion, torques, axial, bending, cone_margin)`` of the solution ``x``."""
    g, d, axes, c = fp.grasp, fp.d, fp.axes, fp.contacts
    X = np.asarray(x)[: d * g.k].reshape(g.k, d)
    F = c.frames
    forces = np.einsum("kc,kci->ki", X[:, : min(d, 3)], F[:, : min(d, 3)])
    tors = X[:, 3] if d == 4 else None
    tang = np.zeros(g.k) if d == 1 else np.linalg.norm(
        np.c_[X[:, 1:3], X[:, 3:4] / g.torsion_radius] if d == 4 else X[:, 1:3], axis=1)
    tau = axial = bend = None
    if isinstance(axes, HandJoints):
        tau = fp.torques(x)
    elif axes is not None:
        tau = fp.torques(x)
        axial = np.array([axes.direction @ forces[j] for j in axes.labeling])
        bend = np.array([np.cross(g.points[j] - axes.points[i], forces[j]) -
                         tau[i] * axes.direction for i, j in enumerate(axes.labeling)])
    return forces, tors, tau, axial, bend, c.mu * X[:, 0] - tang


def distribute_forces_mesh(g: Grasp3D, wrench: object, axes: HandAxes | None = None,
                           solver: str | None = None, *, hand: object = None,
                           ik: object = None, **limits) -> MeshForceDistribution:
    """Minimum-squeeze contact forces holding the external ``wrench`` (6,) (N, N m, about
    the origin).

    ``limits``: ``f_min``, ``f_max`` (N), and with ``hand``/``ik`` ``tau_max`` (N m, a
    number or one per joint). ``hand``, ``ik``: any :class:`~graspopt.hand.Hand` and a
    :class:`~graspopt.hand.Placement` in place of ``axes``
    (:func:`~graspopt.forces.joint_map.hand_joints`; ``torques`` then ``(n_joints,)``, no
    ``axial``/``bending``). Infeasible is a result (``feasible=False``).
    """
    axes = with_hand(axes, hand, ik, limits)
    fp = build_mesh_problem(g, wrench, axes, "squeeze", **limits)
    res = fp.prepare(solver).solve()
    if res.status is Status.INFEASIBLE:
        return MeshForceDistribution(False, "infeasible", solver_result=res)
    if res.found and not res.optimal and decides_feasible(res) is not True:
        return MeshForceDistribution(False, "undecided", solver_result=res, info={
            "message": f"{res.solver} returned {res.status.value} and its point violates the "
                       "problem: neither held nor refused; try another solver"})
    if not res.found:
        raise SolverError(f"{res.solver} returned {res.status.value} on the 6-D force SOCP; "
                          "try another solver", problem=fp.problem, result=res)
    f, tors, tau, ax, bend, cm = read_forces(fp, res.x)
    return MeshForceDistribution(True, res.status.value, f, tors, tau, ax, bend, cm,
                                 res.objective, res)
