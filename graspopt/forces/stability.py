"""Is a grasp stable for a task? Every task wrench checked, the limiter named.

Stability as in the thesis: the grasp is stable with respect to a wrench
if contact forces exist within the friction cones and the force and torque
limits (no contact breaks). Each task wrench is solved as a maximum-margin
problem (:mod:`.optimal` in the plane, :mod:`.spatial` otherwise): its
optimal margin ``s*`` (N) is >= 0 exactly when the wrench is held, and the
constraints binding at the optimum name the limiting contact or joint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..contacts import Grasp
from ..hand import MDH, Hand, IKSolution, Placement
from ..solvers import Status
from .model_memo import cached_model
from .optimal import cached_problem, force_problem_for, problem_key
from .problem import MARGIN_TOL, ForceProblem, build
from .spatial import METHODS_3D
from .task import Task, is_spatial, planar, task_wrenches

__all__ = ["TaskCheck", "check_task"]


@dataclass(frozen=True, eq=False)
class TaskCheck:
    """Outcome of :func:`check_task`.

    Attributes
    ----------
    stable : bool
        Every task wrench is held.
    wrenches : ndarray, shape (m, 6)
    held : ndarray of bool, shape (m,)
    margins : ndarray, shape (m,)
        Optimal margins (N); negative for wrenches not held; ``nan`` where the solver's
        answer was inaccurate and decided nothing (not held, ``limiting`` says so).
    limiting : tuple of str
        For each wrench, the binding constraints at its optimum.
    worst : int
        Index of the wrench with the smallest margin.
    spatial : bool
        Whether the 3-D (locally prismatic) analysis was used.
    distributions : tuple of ForceDistribution or None
        The maximum-margin distribution of each wrench (None where the solver
        gave no solution).
    """

    stable: bool
    wrenches: np.ndarray
    held: np.ndarray
    margins: np.ndarray
    limiting: tuple
    worst: int
    spatial: bool
    distributions: tuple = ()

    @property
    def message(self) -> str:
        w = self.worst
        state = "stable" if self.stable else "NOT stable"
        return (f"{state}: worst wrench #{w} margin {self.margins[w]:.3g} N, limited by "
                f"{self.limiting[w] or 'nothing binding'}")


def _margin_problem(grasp: Grasp, hand: object, ik: object, soft_finger: bool,
                    limits: dict) -> ForceProblem:
    """``build_prismatic_problem(grasp, 0, hand, ik, soft_finger, objective="margin",
    **limits)``, the same problem, on the force model :func:`.model_memo.cached_model`
    keeps (the rank stage's, for the configuration it chose); an unknown limit is refused
    by :func:`~graspopt.forces.force_model`, naming the limits."""
    return build(cached_model(grasp, hand, ik, **limits), np.zeros(6), dim=6,
                 contact="soft_finger" if soft_finger else "point_friction",
                 objective="margin", cone="soc", method=METHODS_3D["margin"])


def check_task(grasp: Grasp, task: Task, hand: MDH | Hand | None = None,
               ik: IKSolution | Placement | None = None, solver: str | None = None,
               soft_finger: bool = False, **limits) -> TaskCheck:
    """Check every wrench of ``task`` on ``grasp``; see the module docstring.

    The planar analysis is used when every task wrench lies in the grasp
    plane (no ``f_z``, ``m_x``, ``m_y``), the locally prismatic 3-D one
    otherwise (``solver`` must then take SOCPs).
    """
    W = task_wrenches(task)
    spatial = is_spatial(W) or soft_finger
    margins, limiting, dists = [], [], []
    fp = prep = None
    # a box's corners repeat along its zero-width sides: solve each distinct wrench once
    _, first, back = np.unique(W, axis=0, return_index=True, return_inverse=True)
    order = np.sort(first)  # distinct wrenches in the task's order
    for w in W[order]:
        wv = w if spatial else planar(w)
        if fp is None:  # one problem for the task: built and prepared once, re-solved per wrench
            fp = (cached_problem(grasp, w, problem_key(hand, ik, ("3-D margin", soft_finger),
                                                       limits),
                                 lambda: _margin_problem(grasp, hand, ik, soft_finger, limits))
                  if spatial else force_problem_for(grasp, wv, hand, ik, "margin", limits))
            prep = fp.prepare(solver)
            res = prep.solve()
        else:
            res = prep.solve(b=fp.rhs(wv))
        if spatial and res.status in (Status.INFEASIBLE, Status.NOT_SOLVED):
            margins.append(-np.inf)
            limiting.append(f"no solution ({res.status.value})")
            dists.append(None)
            continue
        d = fp.read(res)
        dists.append(d)
        if d.info.get("undecided"):  # an inaccurate answer: neither held nor refused
            margins.append(np.nan)
            limiting.append(d.message)
            continue
        margins.append(d.objective if d.status is not Status.UNBOUNDED else np.inf)
        limiting.append((d.info["limiter"] if "limiter" in d.info else fp.limiter(res))
                        if res.found else d.message)
    # back to every task wrench: position i of the task is distinct wrench back[i]
    slot = np.empty(len(first), dtype=int)
    slot[np.argsort(first)] = np.arange(len(first))  # unique index -> position in `order`
    pick = slot[np.ravel(back)]
    m = np.array(margins)[pick]
    held = m >= -MARGIN_TOL
    worst = int(np.nanargmin(m)) if not np.isnan(m).any() else int(np.flatnonzero(
        np.isnan(m))[0])  # an undecided wrench is the worst: nothing is known of it
    return TaskCheck(bool(held.all()), W, held, m, tuple(limiting[i] for i in pick),
                     worst, spatial, tuple(dists[i] for i in pick))
