"""The loop of Fig 4.1: candidates through the stages until one passes, then a path."""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Callable, Iterable, Iterator
from typing import Any

import numpy as np

from .._validate import (
    as_array,
    as_callable,
    as_callables,
    as_choice,
    as_count,
    as_instance,
    as_scalar,
    as_solver,
)
from ..closure import force_closure, select_grasp
from ..errors import InvalidInputError, PhysicsWarning
from ..forces import Limits, load_task
from ..forces.optimal import METHODS
from ..forces.torques import DEFAULT_SAFETY
from ..geometry import as_object
from ..hand import MDH
from ..mic import maximal_inscribed_circle
from .candidates import DEFAULT_GENERATORS, Candidate, Setting
from .frame import FRAMES, selection_frame
from .hand_run import as_hand, run_hand_pipeline
from .report import Attempt, GraspReport, build_report
from .search import (  # noqa: F401  (the constants' earlier home: still importable here)
    CLEAN_SEARCH,
    MAX_ATTEMPTS,
    QUALITY_TIE,
    ROBUST_CANDIDATES,
    SearchPolicy,
    search,
)
from .stages import Context, Stages

__all__ = ["run_pipeline"]

#: The hand's joint angles (rad) before the grasp, when the caller gives none.
DEFAULT_START = 1.2


def _context(obj, task, hand, mu, start, solver) -> tuple[Context, float]:
    """The run's fixed inputs, checked, and the friction coefficient."""
    task_, limits = load_task(task)
    mu_ = as_scalar("mu", limits.get("mu", 0.5) if mu is None else mu, low=0.0)
    th0 = np.full(3, DEFAULT_START) if start is None else as_array("start (rad)", start, (3,))
    o = as_object(obj)
    # the task's mu stays an analysis limit only where it did not set the run's mu
    lim = Limits(limits.get("mu") if mu is not None else None, limits.get("f_min"),
                 limits.get("f_max"), limits.get("tau_max"))
    # com=None (DEFAULT_TASK's): the centroid of this object's section
    return Context(o, hand or MDH.thesis(), task_.at(o), lim, solver, th0), mu_


def _check_components(hand: object, selector: object, force_method: object, stages: object,
                      generators: object, solver: object) -> tuple:
    """The run's components by type, checked before any work (the message naming the
    option): ``generators`` as a tuple or None."""
    as_instance("hand", hand, MDH, what="an MDH (e.g. go.MDH.thesis())")
    as_callable("selector", selector, what="a callable (obj, mu) -> Grasp")
    # checked even when stages is given (then it is not read): a typo is never silent
    as_choice("force_method", force_method, METHODS)
    as_instance("stages", stages, Stages, what="a Stages (e.g. Stages.default(...))")
    as_solver("solver", solver)
    return as_callables("generators", generators,
                        what="a sequence of candidate generators Setting -> Iterator")


# size: the loop of Fig 4.1 in one place (inputs, selection frame, search, path, report)
def run_pipeline(obj: Any, task: Any = None, hand: object = None, mu: float | None = None,
                 start: object = None, selector: Callable | None = None,
                 force_method: str = "qp", planner: str | None = None,
                 path_metric: str = "time", solver: str | None = None,
                 max_attempts: int = MAX_ATTEMPTS, opening: float = 0.005,
                 stages: Stages | None = None,
                 generators: Iterable[Callable[[Setting], Iterator[Candidate]]] | None = None,
                 robust: bool = False, safety: float | None = DEFAULT_SAFETY,
                 robust_candidates: int = ROBUST_CANDIDATES,
                 clean_search: int = CLEAN_SEARCH,
                 search_policy: SearchPolicy | None = None,
                 fingertips: object = None, frame: str = "canonical") -> GraspReport:
    """Select, analyse, modify and reach a grasp (the thesis's Fig 4.1).

    Parameters
    ----------
    obj : anything :func:`graspopt.as_object` takes
    task : Task, dict or path to a task JSON, optional
        Default :data:`graspopt.forces.DEFAULT_TASK`; a task file may carry ``limits``.
    hand : MDH, Hand, str or path, optional
        Default the thesis's MDH. Any other :class:`~graspopt.hand.Hand` (or a bundled
        hand's name, or an MJCF/URDF file: :func:`~graspopt.load_hand`) runs the same
        loop with the stages of :mod:`graspopt.pipeline.hand_stages` (contacts for its
        fingers, its placement, per-joint torques within its limits, the path skipped):
        :func:`~graspopt.pipeline.hand_run.run_hand_pipeline`.
    mu : float, optional
        Friction coefficient (default 0.5, or the task file's ``limits.mu``).
    start : array_like (3,), optional
        The hand's current joint angles (rad); default all fingers at 1.2 rad.
    selector : callable, optional
        ``(obj, mu) -> Grasp``; default :func:`graspopt.select_grasp` on the exact MIC.
    force_method, planner, path_metric, solver : str
        Components by name (the default stages' settings; ``force_method`` one of
        :data:`graspopt.forces.optimal.METHODS`, not None; ``planner=None`` the best
        planner, ``solver=None`` the registry's choice). Unknown names are refused
        before any work, even beside ``stages``.
    max_attempts : int
        Budget of candidate grasps.
    opening : float
        How far (m) the pre-grasp configuration opens each fingertip.
    stages : Stages, optional
        Replaces the closure, analysis and planning stages (see :mod:`.stages`); default
        ``Stages.default(force_method, planner, path_metric, opening, robust, safety)``
        (:meth:`~graspopt.pipeline.stages.Stages.default`: those options belong to the
        stages, and are not read when ``stages`` is given).
    generators : sequence of callables, optional
        Candidate generators ``Setting -> Iterator[Candidate]``; default
        :data:`~graspopt.pipeline.candidates.DEFAULT_GENERATORS`.
    robust : bool
        Rank by robust quality (the smallest capacity under contacts moved 3 mm, mu
        +-20 % and palm pose error, along +-x, +-y, +-m_z; see
        :func:`~graspopt.withstand.robust.robust_capacity`): each candidate's hand
        configurations (:class:`~graspopt.pipeline.stages.RankByForces`), and across
        candidates: the first ``robust_candidates`` candidates that pass every
        analysis stage (closure, IK, forces, task, torques), in the generators' order,
        are compared and the one with the best robust quality is returned (unflagged
        ones first, ties to the earlier); each passing candidate's quality is in its
        attempt (``Attempt.quality``, N per unit direction) and the comparison is an
        attempt of stage ``"rank"``. Off by default: it costs tens of ms per
        configuration and analyses more candidates. The conditioning and the fingertip
        touches are always measured, ranked on and reported (``report.physics``); a
        flagged choice is also a :class:`~graspopt.errors.PhysicsWarning`.
    safety : float or None
        Safety factor (unitless, >= 1) on every task wrench for the joint torques the
        report gives (``report.forces["torques"]``, N m): the minimum-norm fixed torques
        that hold ``safety`` times each task wrench
        (:func:`~graspopt.forces.torques.task_torques`; default
        :data:`~graspopt.forces.torques.DEFAULT_SAFETY` = 2), capped by ``tau_max`` and
        ``f_max``; when not achievable the largest factor that is, with
        ``forces["torque_status"]`` ``"reduced"`` or ``"insufficient"``, a flag and a
        :class:`~graspopt.errors.PhysicsWarning`. ``forces["achieved_safety"]`` is the
        factor achieved, ``forces["baseline"]`` the ``force_method`` distribution that
        just balances the load. ``None``: report the baseline's torques (no margin).
    robust_candidates : int
        With ``robust=True``, how many passing candidates are compared (default
        :data:`ROBUST_CANDIDATES`); >= 1 (checked without ``robust`` too).
    clean_search : int
        When the first candidate to pass is flagged as one the rigid
        one-contact-per-finger model may not predict (ill-conditioned under torque
        control, a second touch; torques short of the safety factor are flagged but
        do not count here: they are the task's weight against the hand's strength),
        how many more candidates are tried for one that passes without such a flag;
        the first such is returned (an attempt of stage ``"rank"`` says so), else the
        first that passed. Default :data:`CLEAN_SEARCH`; 0 returns
        the first that passes, flagged or not.
    search_policy : SearchPolicy, optional
        ``max_attempts``, ``robust``, ``robust_candidates`` and ``clean_search`` as one
        object (:class:`~graspopt.pipeline.search.SearchPolicy`); those keywords build it
        when it is not given, and must keep their defaults when it is (its ``robust``
        then also sets the default stages').
    fingertips : str or sequence of str, optional
        With ``hand`` an MJCF file: the fingertip geoms' names (:func:`~graspopt.load_hand`).
    frame : str
        Where the grasp is selected (:data:`~graspopt.pipeline.frame.FRAMES`):
        ``"canonical"`` (default) in the object's canonical frame, so that turning or moving
        the object turns and moves the grasp with it (:mod:`graspopt.pipeline.frame`; with
        the default ``selector`` and ``generators``: a caller's own are given the object as
        it is); ``"given"`` in the object's own coordinates (the mesh route's sections,
        already canonical).
    """
    as_choice("force_method", force_method, METHODS)  # None too: the default is "qp"
    as_choice("frame", frame, FRAMES)
    hand = as_hand(hand, fingertips)
    if hand is not None and not isinstance(hand, MDH):
        mdh_only = {"start": start is not None, "planner": planner is not None,
                    "path_metric": path_metric != "time", "opening": opening != 0.005,
                    "robust": bool(robust), "force_method": force_method != "qp",
                    "robust_candidates": robust_candidates != ROBUST_CANDIDATES,
                    "clean_search": clean_search != CLEAN_SEARCH,
                    "search_policy": search_policy is not None}
        return run_hand_pipeline(obj, hand, task, mu, selector, solver, max_attempts, safety,
                                 stages, generators, mdh_only, frame)
    generators = _check_components(hand, selector, force_method, stages, generators, solver)
    ctx, mu_ = _context(obj, task, hand, mu, start, solver)
    policy = _policy(search_policy, max_attempts, robust, robust_candidates, clean_search)
    if stages is None:
        stages = Stages.default(force_method, planner, path_metric, opening, policy.robust,
                                safety)
    # the selection in the object's canonical frame (its choices move with the object),
    # its grasps turned back: :mod:`.frame`
    sel = selection_frame(ctx.obj, frame == "canonical" and selector is None
                          and not generators)
    mc = maximal_inscribed_circle(sel.obj)
    g0c = (selector or (lambda ob, mu_v: select_grasp(ob, mu=mu_v, mic=mc, solver=solver)))(
        sel.obj, mu_)
    g0, m = sel.grasp(g0c), sel.circle(mc)
    cl0 = g0.info.get("closure")
    cl0 = cl0 if cl0 is not None else force_closure(g0, solver=solver)
    attempts = [Attempt("select", g0.info.get("construction", "selector"), cl0.closed,
                        "" if cl0.closed else "not force-closed")]
    setting = Setting(sel.obj, ctx.hand, mc, g0c, mu_, solver, motion=sel.motion)
    cands = sel.candidates(itertools.chain.from_iterable(
        gen(setting) for gen in (generators or DEFAULT_GENERATORS)))
    chosen, reason = search(ctx, stages, itertools.islice(cands, policy.max_attempts),
                            attempts, policy)
    if chosen is None:
        stage = "closure" if all(a.stage == "closure" for a in attempts[1:]) else "analysis"
        return build_report(ctx, m, g0, cl0, attempts, None, stage,
                            reason or "no candidate grasp closed")
    for flag in chosen.flags:
        warnings.warn(f"{ctx.obj.name}: {flag}", PhysicsWarning, stacklevel=2)
    chosen, why = stages.plan(ctx, chosen)
    attempts.append(Attempt("plan", "path to the pre-grasp configuration", not why, why))
    return build_report(ctx, m, g0, cl0, attempts, chosen, "planning" if why else "", why)


def _policy(given: SearchPolicy | None, max_attempts: object, robust: object,
            robust_candidates: object, clean_search: object) -> SearchPolicy:
    """The run's :class:`SearchPolicy`: ``given``, or the one its keywords build (checked
    there); beside a given policy the keywords must keep their defaults."""
    keywords = {"max_attempts": max_attempts, "robust": robust,
                "robust_candidates": robust_candidates, "clean_search": clean_search}
    if given is None:
        # >= 1 even without robust (then unread): 0 candidates to compare is no setting
        as_count("robust_candidates", robust_candidates, 1)
        return SearchPolicy(**keywords)
    if not isinstance(given, SearchPolicy):
        raise InvalidInputError(f"search_policy must be a SearchPolicy, got "
                                f"{type(given).__name__}")
    defaults = {"max_attempts": MAX_ATTEMPTS, "robust": False,
                "robust_candidates": ROBUST_CANDIDATES, "clean_search": CLEAN_SEARCH}
    changed = sorted(k for k, v in keywords.items() if v != defaults[k])
    if changed:
        raise InvalidInputError(f"pass {', '.join(changed)} in search_policy, not beside it")
    return given
