"""The loop of Fig 4.1: candidates through the stages until one passes, then a path."""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Callable, Iterable, Iterator
from typing import Any

import numpy as np

from .._validate import as_array, as_scalar
from ..closure import force_closure, select_grasp
from ..errors import InvalidInputError, PhysicsWarning
from ..forces import load_task
from ..forces.torques import DEFAULT_SAFETY
from ..forces.torques import check_safety as _check_safety
from ..geometry import as_object
from ..hand import MDH
from ..mic import maximal_inscribed_circle
from .candidates import DEFAULT_GENERATORS, Candidate, Setting, labellings
from .report import Attempt, GraspReport, build_report
from .stages import (
    CheckTask,
    ChooseTorques,
    Context,
    PlanPath,
    RankByForces,
    SolveIK,
    Stages,
    State,
)

__all__ = ["run_pipeline"]

#: The hand's joint angles (rad) before the grasp, when the caller gives none.
DEFAULT_START = 1.2
#: With ``robust=True``: how many candidates that pass every analysis stage are compared
#: by robust quality (the first ones the generators yield, in their order).
ROBUST_CANDIDATES = 4
#: Robust qualities within this fraction of the best are tied (the earlier candidate wins).
QUALITY_TIE = 1e-6
#: When the first candidate to pass is flagged (:attr:`State.model_flags`), how many more
#: candidates are tried for one that passes unflagged (``run_pipeline(clean_search=...)``).
CLEAN_SEARCH = 12


def _analyse(ctx: Context, stages: Stages, cand: Candidate, attempts: list[Attempt]
             ) -> tuple[State | None, str]:
    """Closure once, then the analysis stages per labelling; the first state to pass."""
    state, reason = stages.closure(ctx, State(cand.grasp))
    if reason:
        attempts.append(Attempt("closure", cand.provenance, False, reason))
        return None, ""
    for variant in labellings(cand):
        s = state.with_(labelings=variant.labelings)
        for stage in stages.analysis:
            s, reason = stage(ctx, s)
            if reason:
                break
        q = s.robust.quality if not reason and s.robust is not None else None
        attempts.append(Attempt("analyse", variant.provenance, not reason, reason, q))
        if not reason:
            return s, ""
    return None, reason


def _search(ctx: Context, stages: Stages, cands: Iterable[Candidate], attempts: list[Attempt],
            compare: int = 1, clean_search: int = 0) -> tuple[State | None, str]:
    """The first candidate that passes every stage, or None and the last analysis reason.

    With ``compare > 1`` the first ``compare`` candidates that pass are compared by
    their robust quality (``state.robust``): among the unflagged ones
    (:attr:`State.flags`; all when every one is flagged) the largest quality, ties
    (within :data:`QUALITY_TIE`) to the earliest; the comparison is recorded as an
    attempt. With ``compare == 1`` and the first candidate to pass flagged by the model
    checks (:attr:`State.model_flags`), up to
    ``clean_search`` more candidates are tried and the first to pass unflagged is
    taken instead (recorded as an attempt of stage ``"rank"``); when none does, the
    first one stays.
    """
    reason, passed, extra = "", [], None
    for cand in cands:
        if extra is not None:
            if extra >= clean_search:
                break
            extra += 1
        if cand.grasp is None:
            attempts.append(Attempt("modify", cand.provenance, False, cand.error))
            continue
        chosen, why = _analyse(ctx, stages, cand, attempts)
        reason = why or reason
        if chosen is not None:
            passed.append((chosen, attempts[-1].description))
            if len(passed) >= compare and (compare > 1 or not chosen.model_flags):
                break
            if compare == 1 and extra is None:
                extra = 0  # flagged: look further for a clean one
    if not passed:
        return None, reason
    if compare <= 1:
        st, desc = passed[-1] if not passed[-1][0].model_flags else passed[0]
        if len(passed) > 1 or extra:
            which = (f"the first candidate that passed unflagged ({desc}), after "
                     f"{len(passed) - 1} flagged" if st is not passed[0][0] else
                     f"no unflagged candidate in {extra} more: the first that passed ({desc})")
            attempts.append(Attempt("rank", which, True, ""))
        return st, ""

    def quality(i: int) -> float:
        st = passed[i][0]
        return st.robust.quality if st.robust is not None else -np.inf

    group = [i for i in range(len(passed)) if not passed[i][0].flags] or list(range(len(passed)))
    top = max(quality(i) for i in group)
    # qualities within QUALITY_TIE (relative) of the best are ties: the earliest wins
    best = next(i for i in group if quality(i) >= top - QUALITY_TIE * abs(top))
    st, desc = passed[best]
    q = st.robust.quality if st.robust is not None else None
    attempts.append(Attempt("rank", f"robust quality: candidate {best + 1} of {len(passed)} "
                            f"that passed ({desc})", True, "", q))
    return st, ""


def _context(obj, task, hand, mu, start, solver) -> tuple[Context, float]:
    """The run's fixed inputs, checked, and the friction coefficient."""
    task_, limits = load_task(task)
    mu_ = as_scalar("mu", limits.pop("mu", 0.5) if mu is None else mu, low=0.0)
    th0 = np.full(3, DEFAULT_START) if start is None else as_array("start (rad)", start, (3,))
    o = as_object(obj)
    # com=None (DEFAULT_TASK's): the centroid of this object's section
    return Context(o, hand or MDH.thesis(), task_.at(o), limits, solver, th0), mu_


def run_pipeline(obj: Any, task: Any = None, hand: MDH | None = None, mu: float | None = None,
                 start: object = None, selector: Callable | None = None,
                 force_method: str = "qp", planner: str | None = None,
                 path_metric: str = "time", solver: str | None = None,
                 max_attempts: int = 60, opening: float = 0.005, stages: Stages | None = None,
                 generators: Iterable[Callable[[Setting], Iterator[Candidate]]] | None = None,
                 robust: bool = False, safety: float | None = DEFAULT_SAFETY,
                 robust_candidates: int = ROBUST_CANDIDATES,
                 clean_search: int = CLEAN_SEARCH) -> GraspReport:
    """Select, analyse, modify and reach a grasp (the thesis's Fig 4.1).

    Parameters
    ----------
    obj : anything :func:`graspopt.as_object` takes
    task : Task, dict or path to a task JSON, optional
        Default :data:`graspopt.forces.DEFAULT_TASK`; a task file may carry ``limits``.
    hand : MDH, optional
        Default the thesis's hand.
    mu : float, optional
        Friction coefficient (default 0.5, or the task file's ``limits.mu``).
    start : array_like (3,), optional
        The hand's current joint angles (rad); default all fingers at 1.2 rad.
    selector : callable, optional
        ``(obj, mu) -> Grasp``; default :func:`graspopt.select_grasp` on the exact MIC.
    force_method, planner, path_metric, solver : str
        Components by name (the default stages' settings).
    max_attempts : int
        Budget of candidate grasps.
    opening : float
        How far (m) the pre-grasp configuration opens each fingertip.
    stages : Stages, optional
        Replaces the closure, analysis and planning stages (see :mod:`.stages`).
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
        :data:`ROBUST_CANDIDATES`).
    clean_search : int
        When the first candidate to pass is flagged as one the rigid
        one-contact-per-finger model may not predict (ill-conditioned under torque
        control, a second touch; torques short of the safety factor are flagged but
        do not count here: they are the task's weight against the hand's strength),
        how many more candidates are tried for one that passes without such a flag;
        the first such is returned (an attempt of stage ``"rank"`` says so), else the
        first that passed. Default :data:`CLEAN_SEARCH`; 0 returns
        the first that passes, flagged or not.
    """
    ctx, mu_ = _context(obj, task, hand, mu, start, solver)
    if isinstance(max_attempts, bool) or not isinstance(max_attempts, int) or max_attempts < 1:
        raise InvalidInputError(f"max_attempts must be a positive integer, got {max_attempts!r}")
    safety = None if safety is None else _check_safety(safety)
    if stages is None:
        stages = Stages(analysis=(SolveIK(), RankByForces(force_method, robust=bool(robust)),
                                  CheckTask(), ChooseTorques(safety)),
                        plan=PlanPath(planner, path_metric,
                                      as_scalar("opening", opening, low=0.0, unit="m")))
    o, hand = ctx.obj, ctx.hand
    m = maximal_inscribed_circle(o)
    g0 = (selector or (lambda ob, mu_v: select_grasp(ob, mu=mu_v, mic=m, solver=solver)))(o, mu_)
    cl0 = g0.info.get("closure")
    cl0 = cl0 if cl0 is not None else force_closure(g0, solver=solver)
    attempts = [Attempt("select", g0.info.get("construction", "selector"), cl0.closed,
                        "" if cl0.closed else "not force-closed")]
    setting = Setting(o, hand, m, g0, mu_, solver)
    cands = itertools.chain.from_iterable(gen(setting) for gen in
                                          (generators or DEFAULT_GENERATORS))
    compare = 1
    if robust:
        if isinstance(robust_candidates, bool) or not isinstance(robust_candidates, int) \
                or robust_candidates < 1:
            raise InvalidInputError(f"robust_candidates must be a positive integer, got "
                                    f"{robust_candidates!r}")
        compare = robust_candidates
    if isinstance(clean_search, bool) or not isinstance(clean_search, int) or clean_search < 0:
        raise InvalidInputError(f"clean_search must be a non-negative integer, got "
                                f"{clean_search!r}")
    chosen, reason = _search(ctx, stages, itertools.islice(cands, max_attempts), attempts,
                             compare, clean_search)
    if chosen is None:
        stage = "closure" if all(a.stage == "closure" for a in attempts[1:]) else "analysis"
        return build_report(ctx, m, g0, cl0, attempts, None, stage,
                            reason or "no candidate grasp closed")
    for flag in chosen.flags:
        warnings.warn(f"{ctx.obj.name}: {flag}", PhysicsWarning, stacklevel=2)
    chosen, why = stages.plan(ctx, chosen)
    attempts.append(Attempt("plan", "path to the pre-grasp configuration", not why, why))
    return build_report(ctx, m, g0, cl0, attempts, chosen, "planning" if why else "", why)
