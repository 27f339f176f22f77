"""The stages of the Fig 4.1 loop behind one small protocol.

A stage is any callable ``stage(ctx, state) -> (state, reason)``: it reads
what earlier stages put into the frozen :class:`State`, returns a new state
with its own result filled in, and an empty ``reason`` on success or a
sentence saying why the candidate fails here. Not holding a load, not being
stable or finding no path is such a reason, never an exception. The thesis's
support programs map onto them: the IK (:class:`SolveIK`), the analyser
(:class:`RankByForces`, :class:`CheckTask`) and the planner
(:class:`PlanPath`); a simulator is one more stage. :class:`Stages` holds
the four the pipeline runs; replace any with ``dataclasses.replace`` or by
passing your own callables.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Protocol

import numpy as np

from .._validate import as_choice, as_flag, as_scalar
from ..closure import ClosureResult, force_closure
from ..contacts import Grasp
from ..errors import PlanningError
from ..forces import (
    ForceDistribution,
    Task,
    TaskCheck,
    check_task,
    task_wrenches,
)
from ..forces.model import Limits
from ..forces.optimal import METHODS as FORCE_METHODS
from ..forces.torques import DEFAULT_SAFETY, TaskTorques, check_safety, task_torques
from ..geometry import Object2D
from ..hand import MDH, IKSolution, solve_ik
from ..hand.touch import Touch, fingertip_touches
from ..planning import CSpace, Path, plan_path
from ..planning.planners import PLANNERS
from ..planning.settings import METRICS
from ..withstand.conditioning import Conditioning, conditioning
from ..withstand.robust import RobustCapacity, robust_capacity
from .rank_forces import DECIDE_WITHOUT_SOLVE, RankMemo, configuration_forces, settle

if TYPE_CHECKING:  # annotations only: the mesh and hand stages' results
    from .hand_stages import HandState
    from .mesh_stages import MeshState

__all__ = ["Context", "State", "Stage", "Stages", "CheckClosure", "SolveIK", "RankByForces",
           "CheckTask", "ChooseTorques", "PlanPath", "pregrasp", "robust_directions"]

#: How many IK solutions (best first) the force stage ranks.
MAX_RANKED = 8
#: The least normal force (N) every fingertip keeps under the torques the pipeline
#: commands (:class:`ChooseTorques`): about 1 % of the thesis hand's rated fingertip
#: force (45.9 N), enough to keep every contact closed.
PRESS_MIN = 0.5


@dataclass(frozen=True, eq=False)
class Context:
    """What stays fixed during one run (SI units).

    Attributes
    ----------
    obj : Object2D
        The object (m).
    hand : MDH
        The hand.
    task : Task
        The task, its centre of mass resolved for ``obj``.
    limits : Limits
        The force limits of every analysis: ``f_min`` (N), ``f_max`` (N), ``tau_max``
        (N m) as the task file gives them, None where it gives none (each call's
        default; :meth:`~graspopt.forces.Limits.keywords` gives the ones that are set);
        ``mu`` None (the grasps' own friction), except the task file's ``limits.mu``
        when the caller's ``mu`` chose the grasps (the analyses then use the task's, as
        they always have). A dict of those names is still taken, with a
        DeprecationWarning.
    solver : str or None
        The solver of every optimisation (None: each call's default).
    start : ndarray, shape (3,), or None
        The hand's joint angles before the grasp (rad).
    """

    obj: Object2D
    hand: MDH
    task: Task
    limits: Limits
    solver: str | None = None
    start: np.ndarray | None = None

    def __post_init__(self) -> None:
        if isinstance(self.limits, Mapping):  # the plain dict of earlier releases
            warnings.warn("Context.limits takes a graspopt.forces.Limits; a dict is "
                          "deprecated", DeprecationWarning, stacklevel=3)
            d = self.limits
            # a normalisation at construction, before anyone reads the field
            object.__setattr__(self, "limits", Limits(d.get("mu"), d.get("f_min"),
                                                      d.get("f_max"), d.get("tau_max")))

    @cached_property
    def wrenches(self) -> np.ndarray:
        """The task's external wrenches on the object, shape (m, 6) (N, N m about the
        object origin; :func:`~graspopt.forces.task_wrenches`), computed once per run
        and read-only: row 0 is the load the stages rank by."""
        W = task_wrenches(self.task, self.obj)
        W.setflags(write=False)
        return W


@dataclass(frozen=True, eq=False)
class State:
    """What the stages found for one candidate so far."""

    grasp: Grasp
    labelings: str = "cyclic"
    closure: ClosureResult | None = None
    ik_solutions: tuple[IKSolution, ...] = ()
    ik: IKSolution | None = None
    forces: ForceDistribution | None = None
    check: TaskCheck | None = None
    pregrasp: np.ndarray | None = None
    path: Path | None = None
    conditioning: Conditioning | None = None
    touches: tuple[Touch, ...] = ()
    robust: RobustCapacity | None = None
    torques: TaskTorques | None = None
    info: dict = field(default_factory=dict)
    #: What the mesh stages found (:mod:`.mesh_stages`: seated contacts, the 6-D check,
    #: the torques for the true contacts); None on the 2-D route.
    mesh: MeshState | None = None
    #: What the stages of any hand other than the MDH found (:mod:`.hand_stages`: the
    #: placements, the chosen one, its forces and joint torques); None for the MDH.
    hand: HandState | None = None

    @property
    def flags(self) -> tuple[str, ...]:
        """Why physics may not follow the chosen configuration (empty: no reason): the
        :attr:`model_flags`, and joint torques short of the safety factor."""
        out = list(self.model_flags)
        if self.torques is not None and self.torques.status != "achieved":
            out.append(f"joint torques: {self.torques.message}")
        return tuple(out)

    @property
    def model_flags(self) -> tuple[str, ...]:
        """Why the one-contact-per-finger rigid model may not predict the physics:
        ill-conditioned under torque control, or a second touch."""
        out = []
        if self.conditioning is not None and not self.conditioning.well_conditioned:
            out.append(self.conditioning.message)
        second = [t for t in self.touches if not t.intended]
        if second:
            out.append(f"fingertip(s) {sorted({t.finger for t in second})} also touch the "
                       f"object away from their contact ({len(second)} place(s)): the "
                       "one-contact-per-finger model does not hold there")
        return tuple(out)

    @property
    def commanded_forces(self) -> ForceDistribution | None:
        """The contact forces under the joint torques to command: those the torques chosen
        for the safety factor give (:attr:`torques`), else the baseline :attr:`forces`
        (whose torques are then the ones to command)."""
        tt = self.torques
        return tt.forces if tt is not None and tt.forces is not None else self.forces

    def with_(self, **changes) -> State:
        return dataclasses.replace(self, **changes)


class Stage(Protocol):
    """``stage(ctx, state) -> (state, reason)``; ``reason == ""`` means it passed."""

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]: ...


@dataclass(frozen=True)
class CheckClosure:
    """Force closure of the candidate (:func:`graspopt.force_closure`)."""

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        cl = force_closure(state.grasp, solver=ctx.solver)
        return state.with_(closure=cl), "" if cl.closed else "not force-closed"


@dataclass(frozen=True)
class SolveIK:
    """Every collision-free hand configuration for the candidate's labellings."""

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        sols = solve_ik(ctx.hand, state.grasp, labelings=state.labelings, obj=ctx.obj)
        if not sols:
            return state, "no collision-free IK solution"
        return state.with_(ik_solutions=tuple(sols), ik=sols[0]), ""


def robust_directions(grasp: Grasp) -> np.ndarray:
    """The load directions robust quality is measured along: +-x, +-y (N) and +-m_z (N m,
    over the grasp's torque scale), shape (6, 3)."""
    L = grasp.torque_scale
    return np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, L], [0, 0, -L]],
                    dtype=float)


@dataclass(frozen=True)
class RankByForces:
    """The IK solution physics favours, then the one whose forces for the task's load need
    the smallest peak torque.

    The load is the task's first wrench; when it leaves the grasp plane the
    locally prismatic 3-D distribution is used, else the planar ``method``.
    With ``physics`` (default) the configurations holding the load are also
    measured: their :func:`~graspopt.withstand.conditioning.conditioning` and every
    place a fingertip touches the object
    (:func:`~graspopt.hand.touch.fingertip_touches`); a configuration with a flag
    (ill-conditioned, a finger through its axis, a second touch) ranks after the
    others. The measures are taken lazily, in order of peak torque, until the first
    unflagged configuration is found, then among its ties (torques within 1e-6) in the
    order of the tie-break (:func:`_geometry`) until the first unflagged one: the answer
    is the one measuring every configuration would give, at the cost of one or two. With
    ``robust`` (opt-in: it re-solves the
    IK for 14 perturbations of every configuration, tens of ms each) every
    configuration is measured and the robust quality
    (:func:`~graspopt.withstand.robust.robust_capacity` along
    :func:`robust_directions`, largest first) ranks before the torque.
    """

    method: str = "qp"
    physics: bool = True
    robust: bool = False

    def __post_init__(self) -> None:
        # checked at construction, before any work (``run_pipeline(force_method=...)``)
        as_choice("force_method", self.method, FORCE_METHODS)
        object.__setattr__(self, "physics", as_flag("physics", self.physics))
        object.__setattr__(self, "robust", as_flag("robust", self.robust))

    def _measure(self, ctx: Context, g: Grasp, s: IKSolution) -> dict:
        out: dict = {}
        if self.physics:  # (the force model the ranking built is kept: cached_model)
            out["conditioning"] = conditioning(g, ctx.hand, s)
            out["touches"] = tuple(fingertip_touches(ctx.hand, ctx.obj, g, s))
        if self.robust:
            out["robust"] = robust_capacity(ctx.obj, g, ctx.hand, s, robust_directions(g),
                                            f_max=ctx.limits.f_max, solver=ctx.solver)
        return out

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        return self._rank(ctx, state, DECIDE_WITHOUT_SOLVE and not self.robust, RankMemo())

    # size: the ranking's steps in one place (forces, lazy measures, choice, settling)
    def _rank(self, ctx: Context, state: State, shortcut: bool,
              memo: RankMemo) -> tuple[State, str]:
        """The ranking; ``shortcut``: configurations decided without a solve
        (:mod:`.rank_forces`), all solved instead when a deferral may change the choice;
        ``memo``: the measures, problems and forces of this candidate found so far."""
        w = ctx.wrenches[0]
        limits = ctx.limits.keywords()
        # (solution, forces, peak torque) of the configurations holding the load
        items = configuration_forces(ctx, state.grasp, w, state.ik_solutions[:MAX_RANKED],
                                     self.method, limits, shortcut, memo)
        if not items:
            return state, "no IK configuration holds the task's load"
        measures: dict[int, dict] = {}

        def flagged(i: int) -> bool:
            """Configuration ``i`` flagged (its measures taken once)."""
            if i not in measures:
                sid = id(items[i][0])
                if sid not in memo.measures:
                    memo.measures[sid] = self._measure(ctx, state.grasp, items[i][0])
                measures[i] = memo.measures[sid]
            m = measures[i]
            return bool(State(state.grasp, conditioning=m.get("conditioning"),
                              touches=m.get("touches", ())).flags)

        if self.robust:  # the quality orders every configuration: measure them all
            for i in range(len(items)):
                flagged(i)
        else:  # least torque first: the first unflagged one, and its ties, decide
            order = sorted(range(len(items)), key=lambda i: items[i][2])
            first = next((i for i in order if not flagged(i)), None)
            if first is not None:  # its ties within 1e-6, decided by geometry
                low = items[first][2]
                tied = [i for i in range(len(items))
                        if items[i][2] <= low + 1e-6 * max(low, 1e-3)]
                # in _first_best's order (geometry, then index): the first unflagged one
                # is its choice, so the ties after it need no measures
                next((i for i in sorted(tied, key=lambda i: (_geometry(items[i][0]), i))
                      if not flagged(i)), None)

        def key(i: int) -> tuple:
            m = measures.get(i)
            quality = m["robust"].quality if m is not None and "robust" in m else 0.0
            return (True if m is None else flagged(i), -quality, items[i][2])

        ranked = [(key(i), *items[i], measures.get(i, {})) for i in range(len(items))]
        best = _first_best(ranked)
        d = settle(ctx, state.grasp, w, ranked, best, memo, limits) if shortcut else best[2]
        if d is None:  # a deferral may have changed the choice: solve every configuration
            return self._rank(ctx, state, False, memo)
        return state.with_(ik=best[1], forces=d, **best[4]), ""


def _geometry(s: IKSolution) -> tuple:
    """The tie-break of equally good configurations (smallest first): the larger clearance
    (to 1 um), then the joint angles (to 1 urad; frame-free: the hand's own)."""
    return (-round(float(s.clearance), 6), tuple(np.round(np.asarray(s.theta, float), 6)))


def _first_best(ranked: list) -> tuple:
    """The best of ``ranked`` (key, solution, forces, ..., measures) by its key (flagged,
    -quality, largest torque in N m), torques within 1e-6 (relative) of the smallest
    counted as equal: a tie (a symmetric object's equivalent configurations, mirror
    images, equal up to the solver's rounding) goes by the configuration's geometry, not
    by the IK order or rounding noise: the larger clearance (to 1 um), then the joint
    angles (to 1 urad; frame-free: the hand's own)."""
    head = min(r[0][:2] for r in ranked)
    group = [r for r in ranked if r[0][:2] == head]
    low = min(r[0][2] for r in group)
    tied = [r for r in group if r[0][2] <= low + 1e-6 * max(low, 1e-3)]
    return min(tied, key=lambda r: _geometry(r[1]))


@dataclass(frozen=True)
class CheckTask:
    """Every task wrench held at the chosen configuration (:func:`graspopt.check_task`)."""

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        chk = check_task(state.grasp, ctx.task, hand=ctx.hand, ik=state.ik, solver=ctx.solver,
                         **ctx.limits.keywords())
        state = state.with_(check=chk)
        return state, "" if chk.stable else f"not stable for the task: {chk.message}"


@dataclass(frozen=True)
class ChooseTorques:
    """The joint torques to command: the minimum-norm fixed torques that hold ``safety``
    times every task wrench (:func:`~graspopt.forces.torques.task_torques`; unitless
    factor >= 1, capped by ``tau_max`` and ``f_max``: when not achievable, the largest
    factor that is, with the status ``"reduced"`` or ``"insufficient"`` and a flag).

    Every fingertip presses at least ``f_min`` (N, default :data:`PRESS_MIN`) in the
    unloaded squeeze and under every task wrench, unless the task's limits set
    ``f_min`` themselves: the minimum-norm torques otherwise leave a contact the load
    does not need at 0 N, free to leave, and two point contacts let the object turn
    about the line through them (the square's lift in MuJoCo: with the third fingertip
    at 0 N the object pitched out of the hand; at 0.5 N it stays put, tested).

    The chosen configuration's force distribution (the ``method`` of
    :class:`RankByForces`, which just balances the load) stays in ``state.forces``
    as the baseline; the report's ``forces`` are the ones these torques give.
    ``safety=None`` skips the stage (the baseline's torques are reported).
    """

    safety: float | None = DEFAULT_SAFETY
    f_min: float = PRESS_MIN

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        if self.safety is None:
            return state, ""
        limits = {"f_min": self.f_min, **ctx.limits.keywords()}
        tt = task_torques(state.grasp, ctx.wrenches, ctx.hand, state.ik, safety=self.safety,
                          solver=ctx.solver, warn=False, **limits)
        if tt.torques is None:
            return state.with_(torques=tt), f"no joint torques: {tt.message}"
        return state.with_(torques=tt), ""


def pregrasp(hand: MDH, g: Grasp, ik: IKSolution, opening: float) -> np.ndarray:
    """The configuration (rad) with every fingertip ``opening`` (m) back along its normal,
    nearest to ``ik`` in the same labelling (``ik.theta`` when none exists)."""
    back = Grasp(g.points - opening * g.normals, g.normals, mu=g.mu)
    sols = solve_ik(hand, back, labelings=[ik.labeling])
    if not sols:
        return ik.theta
    d = [np.abs(np.mod(s.theta - ik.theta + np.pi, 2 * np.pi) - np.pi).max() for s in sols]
    return sols[int(np.argmin(d))].theta


@dataclass(frozen=True)
class PlanPath:
    """A certified path from ``ctx.start`` to the pre-grasp configuration."""

    method: str | None = None
    metric: str = "time"
    opening: float = 0.005

    def __post_init__(self) -> None:
        # checked at construction, before any work (``run_pipeline(planner=...)``)
        if self.method is not None:
            as_choice("planner", self.method, tuple(PLANNERS))
        as_choice("path_metric", self.metric, METRICS)
        object.__setattr__(self, "opening", as_scalar("opening", self.opening, low=0.0,
                                                      unit="m"))

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        pre = pregrasp(ctx.hand, state.grasp, state.ik, self.opening)
        try:  # the angles the path ends at: modulo 2 pi into the joint range
            pre = CSpace(ctx.hand).wrap(pre, "pre-grasp configuration")
        except PlanningError as e:  # behind the index pin: no path can end there
            return state.with_(pregrasp=pre), str(e)
        state = state.with_(pregrasp=pre)
        try:
            p = plan_path(ctx.hand, ctx.start, pre, method=self.method, metric=self.metric)
        except PlanningError as e:
            return state, str(e)
        # the report's pre-grasp is the path's end, exactly
        return state.with_(path=p, pregrasp=np.array(p.waypoints[-1], dtype=float)), ""


@dataclass(frozen=True)
class Stages:
    """The stages one run uses, each replaceable.

    ``closure`` runs once per candidate grasp, ``analysis`` (in order) once
    per labelling, ``plan`` once for the chosen grasp.
    """

    closure: Stage = CheckClosure()
    analysis: tuple[Stage, ...] = (SolveIK(), RankByForces(), CheckTask(), ChooseTorques())
    plan: Stage = PlanPath()

    @classmethod
    def default(cls, force_method: str = "qp", planner: str | None = None,
                path_metric: str = "time", opening: float = 0.005, robust: bool = False,
                safety: float | None = DEFAULT_SAFETY) -> Stages:
        """The default stages with the options of :func:`~graspopt.run_pipeline` that
        belong to them (checked here).

        Parameters
        ----------
        force_method : str
            The planar force distribution that ranks the configurations
            (:class:`RankByForces`).
        planner, path_metric : str or None, str
            :func:`~graspopt.plan_path`'s ``method`` and ``metric`` (:class:`PlanPath`).
        opening : float
            How far (m) the pre-grasp configuration opens each fingertip.
        robust : bool
            Rank the configurations by robust quality first (:class:`RankByForces`).
        safety : float or None
            Factor (unitless, >= 1) on every task wrench for the commanded torques
            (:class:`ChooseTorques`); None skips that stage.
        """
        safety = None if safety is None else check_safety(safety)
        return cls(analysis=(SolveIK(), RankByForces(force_method, robust=bool(robust)),
                             CheckTask(), ChooseTorques(safety)),
                   plan=PlanPath(planner, path_metric,
                                 as_scalar("opening", opening, low=0.0, unit="m")))
