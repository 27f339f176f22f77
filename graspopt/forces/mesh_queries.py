"""Questions asked of a grasp at mesh contacts: which wrenches it holds, by how much, and with
which joint torques; every wrench of a task checked.

Each builds the problem of :func:`graspopt.forces.mesh.build_mesh_problem` (one builder
over contact frames, named blocks) and reads its answer by block name and by the scale or
margin variable ``s`` (N, or unitless for a scale). Wrenches are about the caller's origin
(N, N m); an inaccurate answer is never a yes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array
from ..contacts.contacts3d import Grasp3D
from ..errors import InvalidInputError, SolverError
from ..solvers import Status
from ..solvers.certify import decides_feasible
from .mesh import build_mesh_problem, with_hand
from .mesh_axes import HandAxes
from .task import Task, task_wrenches

__all__ = ["withstands_mesh", "max_wrench_scale_mesh", "wrench_scale_optimum_mesh",
           "max_margin_torques_mesh", "check_task_mesh", "MeshTaskCheck", "HELD_TOL"]

#: A margin above ``-HELD_TOL`` (N) means the wrench is held.
HELD_TOL = 1e-9


def _wrench_rows(w: object) -> np.ndarray:
    return as_array("wrenches (m, 6)", w, (None, 6), allow_vector=True)


def withstands_mesh(g: Grasp3D, wrenches: object, axes: HandAxes | None = None,
                    solver: str | None = None, *, hand: object = None, ik: object = None,
                    **limits) -> np.ndarray:
    """Whether contact forces hold each external wrench (m, 6) (N, N m), shape (m,) bool;
    ``limits``: ``f_min``, ``f_max`` (N) (``tau_max`` with ``hand``/``ik``: any Hand and a
    Placement in place of ``axes``). Raises :class:`SolverError` where the backend's
    answer decides nothing."""
    axes = with_hand(axes, hand, ik, limits)
    W = _wrench_rows(wrenches)
    fp = build_mesh_problem(g, W[0], axes, "squeeze", **limits)
    prep = fp.prepare(solver)
    out = np.zeros(len(W), dtype=bool)
    for i, w in enumerate(W):
        res = prep.solve(b=fp.rhs(w))
        yes = decides_feasible(res)  # a yes needs a point satisfying the problem itself
        if yes is None and res.status is not Status.NOT_SOLVED:
            raise SolverError(f"{res.solver} returned {res.status.value} on wrench {i} and "
                              "its answer decides nothing; try another solver",
                              problem=fp.problem, result=res)
        out[i] = bool(yes)
    return out


def max_wrench_scale_mesh(g: Grasp3D, directions: object, axes: HandAxes | None = None,
                          solver: str | None = None, *, hand: object = None,
                          ik: object = None, **limits) -> np.ndarray:
    """Largest ``s >= 0`` with ``s d`` held, per direction (m, 6) (N, N m), shape (m,);
    ``inf`` if unbounded, 0 when not even the zero wrench is held (e.g. ``f_min`` against
    torque limits). ``hand``, ``ik``: any Hand and a Placement in place of ``axes``."""
    axes = with_hand(axes, hand, ik, limits)
    D = _wrench_rows(directions)
    out = np.zeros(len(D))
    for i, dvec in enumerate(D):
        fp = build_mesh_problem(g, dvec, axes, "scale", **limits)
        res = fp.prepare(solver).solve()
        if res.status is Status.UNBOUNDED:
            out[i] = np.inf
        elif res.optimal or (res.found and decides_feasible(res)):
            out[i] = max(0.0, fp.scale_of(res))
        elif res.status is not Status.INFEASIBLE:
            raise SolverError(f"{res.solver} returned {res.status.value} on the 6-D scale "
                              "SOCP; try another solver", problem=fp.problem, result=res)
    return out


def wrench_scale_optimum_mesh(g: Grasp3D, direction: object, axes: HandAxes,
                              solver: str | None = None, **limits
                              ) -> tuple[float, np.ndarray | None]:
    """:func:`max_wrench_scale_mesh` for one direction (6,) with the joint torques (3,)
    (N m) of its optimum: ``(s, tau)``; ``tau`` is None where ``s`` is 0 or unbounded.
    These are the torques towards which a physical test schedules the joints."""
    d = _wrench_rows(direction)[0]
    fp = build_mesh_problem(g, d, axes, "scale", **limits)
    res = fp.prepare(solver).solve()
    if res.status is Status.UNBOUNDED:
        return np.inf, None
    if res.found and not (res.optimal or decides_feasible(res)):
        raise SolverError(f"{res.solver} returned {res.status.value} on the 6-D scale SOCP "
                          "and its point violates the problem; try another solver",
                          problem=fp.problem, result=res)
    if not res.found:
        if res.status is not Status.INFEASIBLE:
            raise SolverError(f"{res.solver} returned {res.status.value} on the 6-D scale "
                              "SOCP; try another solver", problem=fp.problem, result=res)
        return 0.0, None
    return max(0.0, fp.scale_of(res)), fp.torques(res.x)


def max_margin_torques_mesh(g: Grasp3D, axes: HandAxes, solver: str | None = None,
                            **limits) -> np.ndarray:
    """Joint torques (3,) (N m) of the unloaded maximum-margin squeeze (the ``"margin"``
    problem with no external wrench); raises :class:`InvalidInputError` when the grasp
    cannot squeeze within its limits."""
    fp = build_mesh_problem(g, np.zeros(6), axes, "margin", **limits)
    res = fp.prepare(solver).solve()
    if not res.found or fp.scale_of(res) <= 0:
        raise InvalidInputError("no internal force with a positive margin within the "
                                "limits: the grasp cannot squeeze")
    return fp.torques(res.x)


@dataclass(frozen=True, eq=False)
class MeshTaskCheck:
    """Every task wrench checked with the mesh contacts.

    Attributes
    ----------
    stable : bool
        Every wrench held.
    wrenches : ndarray, shape (m, 6)
        The task's wrenches (N, N m).
    held : ndarray of bool, shape (m,)
    margins : ndarray, shape (m,)
        Optimal margins (N); negative or ``-inf`` where not held, ``nan`` where the
        solver's answer was inaccurate and decided nothing.
    worst : int
        Index of the smallest margin.
    """

    stable: bool
    wrenches: np.ndarray
    held: np.ndarray
    margins: np.ndarray
    worst: int

    @property
    def message(self) -> str:
        s = "stable" if self.stable else "NOT stable"
        return f"{s} (3-D contacts): worst wrench #{self.worst} margin " \
               f"{self.margins[self.worst]:.3g} N"


def check_task_mesh(g: Grasp3D, task: Task, axes: HandAxes | None = None,
                    solver: str | None = None, *, hand: object = None, ik: object = None,
                    **limits) -> MeshTaskCheck:
    """The maximum-margin SOCP for each wrench of ``task`` (mesh frame, about the origin;
    N, N m); ``limits``: ``f_min``, ``f_max`` (N), and with ``hand``/``ik`` (any Hand and a
    Placement in place of ``axes``, as in :func:`~graspopt.forces.distribute_forces_mesh`)
    ``tau_max`` (N m, a number or one per joint)."""
    axes = with_hand(axes, hand, ik, limits)
    W = task_wrenches(task)
    # one problem for the task, prepared once and re-posed per distinct wrench (a box's
    # corners repeat along its zero-width sides)
    U, back = np.unique(W, axis=0, return_inverse=True)
    fp = build_mesh_problem(g, U[0], axes, "margin", **limits)
    prep = fp.prepare(solver)
    mu = np.empty(len(U))
    for i, w in enumerate(U):
        res = prep.solve(b=fp.rhs(w))
        mu[i] = fp.scale_of(res) if res.found else -np.inf
        if res.found and not res.optimal and not (decides_feasible(res) and mu[i] >= -HELD_TOL):
            mu[i] = np.nan  # an inaccurate answer: neither held nor refused
    m = mu[np.ravel(back)]
    held = m >= -HELD_TOL
    return MeshTaskCheck(bool(held.all()), W, held, m, int(np.argmin(m)))
