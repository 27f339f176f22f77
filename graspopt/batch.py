"""Score many candidate grasps of one object in one call: the planner's entry point.

:func:`score_grasps` answers, for each candidate, what the one-at-a-time
calls answer: :func:`graspopt.force_closure` (closed, margin),
:func:`graspopt.solve_ik` (how many hand configurations, the best one by
torque per newton of squeeze), and optionally
:func:`graspopt.max_wrench_scale` along given directions or
:func:`graspopt.forces.check_task` for a task, with the best configuration's
torque limits. The closure LPs of all candidates are solved by one compiled
loop of exact vertex enumerations; the IK of all candidates is one compiled
triangle solve and one compiled placement (clearance against the object
vectorised); the withstand LPs are solved for the candidates that passed
closure and IK only (the others get ``nan``): with the default solver all of
them by one compiled simplex whose every answer is certified (primal, dual and
gap, or a ray; :mod:`graspopt.withstand.scale_kernel`), within
:data:`~graspopt.withstand.scale_kernel.SCALE_RTOL` of the LP's, the few it does
not certify by :func:`graspopt.max_wrench_scale` itself; with a named
``solver``, that solver's LP per candidate and direction.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, replace
from operator import attrgetter
from typing import Any

import numpy as np

from ._validate import as_array, as_choice, as_count, as_scalar
from .closure import force_closure
from .closure.closure import (
    CLOSURE_TOL,
    FAR_FRAME,
    MAX_GENERATORS,
    ClosureResult,
    closure_frame,
    closure_lp_vertices_batch,
    closure_result,
)
from .contacts import Grasp
from .errors import InvalidInputError
from .forces.task import LIMIT_NAMES
from .geometry import as_object
from .hand import MDH, Hand, IKSolution
from .hand.assemble import place_solutions
from .hand.ik import (
    check_ik_inputs,
    labelled_sides,
    local_origin,
    parse_labelings,
    rank_placed,
    solutions_of,
)
from .hand.triangle import solve_triangles

__all__ = ["GraspScores", "score_grasps"]


@dataclass(frozen=True, eq=False)
class GraspScores:
    """Scores of ``N`` candidate grasps (arrays indexed like the candidates).

    Attributes
    ----------
    closed : ndarray of bool, shape (N,)
        :func:`graspopt.force_closure` ``.closed``.
    margin : ndarray, shape (N,)
        Its ``margin`` (``> 0`` iff closed).
    n_ik : ndarray of int, shape (N,)
        Number of IK solutions :func:`graspopt.solve_ik` returns (0 without a
        hand, or for candidates of other than 3 contacts); -1 where not solved
        (``ik_for="closed"`` and the candidate is not closed).
    advantage : ndarray, shape (N,)
        The best solution's largest joint torque per newton of squeeze
        (N m / N; lower is better); ``inf`` without a solution.
    best_ik : tuple of (IKSolution or None)
        The first solution :func:`graspopt.solve_ik` returns, per candidate.
    scale : ndarray, shape (N, m) or None
        :func:`graspopt.max_wrench_scale` along each direction (N, N m per
        unit of direction) with the best solution's torque limits; ``nan``
        where not evaluated (not closed, or no IK solution when a hand is given).
    task_stable : ndarray of bool, shape (N,) or None
        :func:`graspopt.forces.check_task` ``.stable`` (False where not evaluated).
    task_margin : ndarray, shape (N,) or None
        The task's smallest margin (N), ``nan`` where not evaluated.
    closure : tuple of ClosureResult
        The closure results themselves.
    with_hand : bool
        Whether a hand was given (IK was part of the score).
    """

    closed: np.ndarray
    margin: np.ndarray
    n_ik: np.ndarray
    advantage: np.ndarray
    best_ik: tuple
    scale: np.ndarray | None
    task_stable: np.ndarray | None
    task_margin: np.ndarray | None
    closure: tuple
    with_hand: bool

    @property
    def feasible(self) -> np.ndarray:
        """Closed and (when a hand was given) reachable, shape (N,)."""
        return self.closed & (self.n_ik > 0) if self.with_hand else self.closed.copy()

    def ranking(self) -> np.ndarray:
        """Candidate indices, best first: feasible ones by advantage, then by margin."""
        key_adv = np.where(self.n_ik > 0, self.advantage, np.inf)
        return np.lexsort((-self.margin, key_adv, ~self.closed))


def _candidates(candidates: object) -> list[Grasp]:
    if isinstance(candidates, Grasp):
        return [candidates]
    if not isinstance(candidates, Sequence) or isinstance(candidates, str):
        try:
            candidates = list(candidates)  # any iterable of Grasp
        except TypeError:
            raise InvalidInputError("candidates must be a sequence of Grasp objects, got "
                                    f"{type(candidates).__name__}") from None
    out = list(candidates)
    if all(issubclass(t, Grasp) for t in set(map(type, out))):  # the types, not each one
        return out
    bad = [i for i, g in enumerate(out) if not isinstance(g, Grasp)]
    if bad:
        raise InvalidInputError(f"candidates must all be Grasp objects; candidate {bad[0]} is "
                                f"a {type(out[bad[0]]).__name__}")
    return out


#: The limits ``score_grasps`` takes as keywords: the task file's (one table, owned by
#: :data:`graspopt.forces.task.LIMIT_NAMES`).
LIMITS = LIMIT_NAMES


def _check_limits(limits: dict, with_hand: bool) -> None:
    """The withstand and task limits (mu, f_min, f_max, tau_max), each in its range."""
    bad = sorted(set(limits) - set(LIMITS))
    if bad:
        raise InvalidInputError(f"unknown keyword argument(s) {', '.join(bad)} of score_grasps: "
                                f"the limits are {', '.join(LIMITS)}")
    mu = limits.get("mu")
    if mu is not None:
        if np.ndim(mu) == 0:
            as_scalar("mu (friction coefficient)", mu, low=0.0)
        elif np.any(as_array("mu (one friction coefficient per contact)", mu, (None,)) < 0):
            raise InvalidInputError(f"mu must be >= 0, got {mu!r}")
    f_min = as_scalar("f_min", limits.get("f_min", 0.0), low=0.0, unit="N")
    if limits.get("f_max") is not None:
        f_max = as_scalar("f_max", limits["f_max"], low=0.0, allow_inf=True, unit="N")
        if not f_min < f_max:
            raise InvalidInputError(f"need f_min < f_max (N), got f_min={f_min:g}, "
                                    f"f_max={f_max:g}")
    if limits.get("tau_max") is not None:
        from .forces.joint_map import as_joint_limits

        # a number, or (any hand but the MDH) one per joint: force_model checks the count
        as_joint_limits(limits["tau_max"], max(1, np.size(limits["tau_max"])))
        if not with_hand:
            raise InvalidInputError("tau_max (N m) limits joint torques: it needs hand=")


#: What ``score_grasps(ik_for=...)`` solves the IK (or the placement) of: every candidate,
#: or the closed ones only (the others get ``n_ik = -1``).
IK_FOR = ("all", "closed")


def _check_options(directions, task, labelings, object_height, tol, limits, hand=None,
                   solver=None):
    """score_grasps' options checked once, before any candidate is scored:
    the closure ``tol`` as a float and the directions as an (m, 3) array (or None)."""
    from ._validate import as_solver

    _check_limits(limits, hand is not None)
    as_solver("solver", solver)
    tol = as_scalar("tol (the closure margin)", tol, low=0.0)
    parse_labelings(labelings)  # refused with or without a hand
    as_scalar("object_height (m, how far the object extends towards the palm)",
              object_height, low=0.0)
    if task is not None:
        from .forces.task import Task

        if not isinstance(task, Task):
            raise InvalidInputError(f"task must be a graspopt.forces.Task or None, got "
                                    f"{type(task).__name__}")
    D = None
    if directions is not None:
        D = as_array("directions (fx, fy, mz)", directions, (None, 3), allow_vector=True)
    return tol, D


_POINTS, _NORMALS, _MU = attrgetter("points"), attrgetter("normals"), attrgetter("mu")
_ORIGIN, _TORQUE_SCALE = attrgetter("origin"), attrgetter("torque_scale")


def _frames(grasps: list[Grasp], P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`~graspopt.closure.closure.closure_frame` of every three-contact grasp (its
    contacts ``P`` (B, 3, 2), m): points (B, 2) (m) and moment scales (B,) (m). A grasp
    whose contacts are clearly near its origin (within ``FAR_FRAME`` times their spread,
    by a margin far above rounding) keeps its own frame, decided on the stacked arrays;
    any other is ``closure_frame``'s own answer."""
    O = np.array(list(map(_ORIGIN, grasps)), dtype=float).reshape(-1, 2)
    ctr = P.sum(axis=1) / 3
    spread = np.max(np.hypot(P[..., 0] - ctr[:, None, 0], P[..., 1] - ctr[:, None, 1]),
                    axis=1)
    near = np.hypot(*(ctr - O).T) <= FAR_FRAME * spread * (1.0 - 1e-9)
    scale = np.array(list(map(_TORQUE_SCALE, grasps)), dtype=float)
    for i in np.flatnonzero(~near):
        O[i], scale[i] = closure_frame(grasps[i])
    return O, scale


def _primitive_wrenches(grasps: list[Grasp]) -> tuple[list[int], np.ndarray, dict]:
    """``g.primitive_wrenches(scaled=True)`` of every grasp about the frame
    :func:`~graspopt.closure.closure.closure_frame` chooses (as :func:`force_closure`
    decides it: the contacts' centroid for a grasp far from its origin): the frictional
    grasps of 3 contacts (their indices, and their generators (B, 3, 6) by the same
    operations on stacked arrays, bit for bit the same), the others' one by one (a dict
    by index)."""
    three = [i for i, g in enumerate(grasps)  # Grasp.k == 3 and Grasp.d == 2
             if len(g.points) == 3 and g.model != "frictionless"]
    W = np.zeros((0, 3, 6))
    if three:
        sel = grasps if len(three) == len(grasps) else [grasps[i] for i in three]
        n = np.array(list(map(_NORMALS, sel)), dtype=float)
        t = np.stack([-n[..., 1], n[..., 0]], axis=-1)  # Grasp.tangents: rot90(n)
        mu = np.array(list(map(_MU, sel)), dtype=float)[..., None]
        F = np.stack([n + mu * t, n - mu * t], axis=2).reshape(len(sel), -1, 2)
        P = np.array(list(map(_POINTS, sel)), dtype=float)
        c, scale = _frames(sel, P)  # force_closure's point and moment scale
        pts = np.repeat(P - c[:, None], 2, axis=1)
        m = pts[..., 0] * F[..., 1] - pts[..., 1] * F[..., 0]
        m = m / scale[:, None]
        W = np.ascontiguousarray(np.concatenate([np.transpose(F, (0, 2, 1)), m[:, None]],
                                                axis=1))
    rest = {}
    for i in [] if len(three) == len(grasps) else sorted(set(range(len(grasps))) - set(three)):
        c, s = closure_frame(grasps[i])
        rest[i] = grasps[i].with_(origin=c, torque_scale=s).primitive_wrenches(scaled=True)
    return three, W, rest


def _closures(grasps: list[Grasp], tol: float) -> list[ClosureResult]:
    """force_closure of every candidate: one compiled loop where the exact path applies."""
    out: list[Any] = [None] * len(grasps)
    three, W3, rest = _primitive_wrenches(grasps)
    groups = [(three, W3)] if three else []
    by_g: dict[int, list[int]] = {}
    for i, W in rest.items():
        if W.shape[0] == 3 and 2 <= W.shape[1] <= MAX_GENERATORS:
            by_g.setdefault(W.shape[1], []).append(i)
    groups += [(idx, np.array([rest[i] for i in idx], order="C")) for idx in by_g.values()]
    for idx, W in groups:
        status, d, rank = closure_lp_vertices_batch(W)
        dl, rl = d.tolist(), rank.tolist()
        for j in np.flatnonzero(status == 1).tolist():
            out[idx[j]] = closure_result(dl[j], rl[j], 3, tol, None, W[j])
    for i, g in enumerate(grasps):
        if out[i] is None:  # rank-deficient or large: the LP, as force_closure does
            out[i] = force_closure(g, tol=tol)
    return out


def _origins(hand: MDH, pts: np.ndarray) -> np.ndarray:
    """:func:`~graspopt.hand.ik.local_origin` of every grasp's contacts ``pts`` (G, 3, 2)
    (m), shape (G, 2): zero where every coordinate is below ``512 l_f`` (never more than
    half its rounding step), else the function's own answer."""
    o = np.zeros((len(pts), 2))
    far = np.flatnonzero(np.abs(pts).max(axis=(1, 2)) >= 512.0 * hand.crank_length)
    for i in far:
        o[i] = local_origin(hand, pts[i])
    return o


def _ik(hand: MDH, grasps: list[Grasp], labelings, obj, object_height: float):
    """solve_ik of every 3-contact candidate at once: counts and best solutions; the
    grasps grouped by the local origin :func:`~graspopt.hand.solve_ik` solves them about
    (the object moved by it, the palm poses moved back), as the single call does."""
    N = len(grasps)
    n_ik = np.zeros(N, dtype=np.intp)
    adv = np.full(N, np.inf)
    best: list[IKSolution | None] = [None] * N
    three = [i for i, g in enumerate(grasps) if len(g.points) == 3]  # Grasp.k == 3
    if not three:
        return n_ik, adv, best
    check_ik_inputs(hand, grasps[three[0]], object_height)  # the others: Grasps of 3 too
    sel = grasps if len(three) == N else [grasps[i] for i in three]
    pts = np.array(list(map(_POINTS, sel)), dtype=float)  # np.stack's, without its
    nrm = np.array(list(map(_NORMALS, sel)), dtype=float)  # checks per array
    o = _origins(hand, pts)
    keys, group = np.unique(o, axis=0, return_inverse=True)
    for gk, ok in enumerate(keys):
        rows = np.flatnonzero(group.reshape(-1) == gk)
        moved = obj if not ok.any() or obj is None else obj.transformed(translation=-ok)
        counts, first_adv, sols = _ik_about(hand, pts[rows] - ok if ok.any() else pts[rows],
                                            nrm[rows], labelings, moved, object_height, ok)
        at = np.asarray(three)[rows]
        n_ik[at] = counts
        adv[at] = first_adv
        for i, sol in zip(at.tolist(), sols, strict=True):
            best[i] = sol
    return n_ik, adv, best


def _ik_about(hand: MDH, pts: np.ndarray, nrm: np.ndarray, labelings, obj,
              object_height: float, origin: np.ndarray) -> tuple:
    """One origin group's IK (contacts ``pts`` (G, 3, 2) about ``origin`` (m)): counts
    (G,), the best solution's advantage (G,; inf where none), the best solutions."""
    perms, allow_mirror = parse_labelings(labelings)
    P = pts - hand.tip_radius * nrm
    L = labelled_sides(P, perms).reshape(-1, 3) / hand.crank_length
    S = solve_triangles(L, rho=hand.axis_radius / hand.crank_length, compiled=True)
    X = place_solutions(hand, P, nrm, perms, S, allow_mirror, obj, object_height)
    if origin.any():
        X = replace(X, pose=X.pose + np.r_[origin, 0.0])
    X = rank_placed(X, perms)  # solve_ik's canonical order of tied solutions
    counts = np.bincount(X.grasp, minlength=len(pts))
    first = np.r_[0, np.cumsum(counts)[:-1]]
    has = np.flatnonzero(counts)
    adv = np.full(len(pts), np.inf)
    adv[has] = X.advantage[first[has]]
    best: list[IKSolution | None] = [None] * len(pts)
    for j, sol in zip(has.tolist(), solutions_of(X, first[has]), strict=True):
        best[j] = sol
    return counts, adv, best


#: Seeds of :func:`~graspopt.hand.place_contacts` per candidate with any hand but the MDH.
PLACE_SEEDS = 4


def _placed(hand: Hand, grasps: list[Grasp], placements: object):
    """Any hand's placements of every candidate (``place_contacts``, or the caller's
    ``placements``: one Placement, list of them or None per candidate): counts of the
    reachable ones, the best one's joint torque per newton of squeeze (N m / N: the
    largest ``|T x|`` over the joints for 1 N along every normal, over ``k``), the best."""
    from .forces.joint_map import check_placement, contact_torque_map
    from .hand import Placement, place_contacts

    N = len(grasps)
    if placements is not None and (isinstance(placements, (str, Placement))
                                   or len(placements) != N):
        raise InvalidInputError(f"placements must hold one entry per candidate ({N}): a "
                                "Placement, a list of them, or None")
    n_ik, adv, best = np.zeros(N, dtype=np.intp), np.full(N, np.inf), [None] * N
    for i, g in enumerate(grasps):
        p3, n3 = np.c_[g.points, np.zeros(g.k)], np.c_[g.normals, np.zeros(g.k)]
        if placements is not None:
            got = placements[i]
            sols = [] if got is None else [got] if isinstance(got, Placement) else list(got)
            for s in sols:
                check_placement(hand, p3, n3, s)
        elif g.k <= hand.n_fingers:
            sols = place_contacts(hand, g, seeds=PLACE_SEEDS)
        else:
            sols = []
        sols = [s for s in sols if s.reachable]
        if sols:
            n_ik[i], best[i] = len(sols), sols[0]
            tau = contact_torque_map(hand, p3, n3[:, :, None], sols[0]).sum(axis=1)
            adv[i] = float(np.abs(tau).max()) / g.k
    return n_ik, adv, best


def _scales(grasps: list[Grasp], idx: np.ndarray, D: np.ndarray, hand: MDH | None,
            best: list, solver: str | None, limits: dict) -> np.ndarray:
    """max_wrench_scale of the candidates ``idx`` along ``D`` (nan elsewhere): with the
    default solver one compiled, certified simplex for all of them
    (:func:`graspopt.withstand.scale_kernel.scale_lps`), the LP where it certifies
    nothing; with a named solver, that solver's LP per candidate."""
    from .withstand import max_wrench_scale
    from .withstand.batch import scales_of

    scale = np.full((len(grasps), len(D)), np.nan)
    kws = [{"hand": hand, "ik": best[i]} if hand is not None else {} for i in idx]
    if solver is not None:
        for i, kw in zip(idx, kws, strict=True):
            scale[i] = max_wrench_scale(grasps[i], D, solver=solver, **kw, **limits)
        return scale
    if len(idx):
        scale[idx] = scales_of([grasps[i] for i in idx], D, kws, limits)
    return scale


def _reach(hand: MDH | Hand | None, grasps: list[Grasp], sel: np.ndarray, labelings,
           obj, object_height: float, placements: object) -> tuple:
    """IK counts, advantages and best configurations of the candidates ``sel`` (the MDH's
    exact IK, or any hand's placements); -1, inf and None for the others."""
    N = len(grasps)
    n_ik, adv, best = np.full(N, -1, dtype=np.intp), np.full(N, np.inf), [None] * N
    if hand is None:
        n_ik[:] = 0
        return n_ik, adv, best
    sub = [grasps[i] for i in sel]
    if isinstance(hand, MDH):
        got = _ik(hand, sub, labelings, obj, object_height)
    else:
        if placements is not None and (isinstance(placements, str)
                                       or not isinstance(placements, Sequence)
                                       or len(placements) != N):
            _placed(hand, grasps, placements)  # refused there, naming placements
        got = _placed(hand, sub, None if placements is None else
                      [placements[i] for i in sel])
    n_ik[sel], adv[sel] = got[0], got[1]
    for j, i in enumerate(sel.tolist()):
        best[i] = got[2][j]
    return n_ik, adv, best


@dataclass(frozen=True)
class _Options:
    """score_grasps' options, checked (what every chunk of the candidates is scored with)."""

    hand: MDH | Hand | None
    D: np.ndarray | None
    task: Any
    labelings: str | tuple
    object_height: float
    tol: float
    solver: str | None
    ik_for: str
    limits: dict


_CLOSED, _MARGIN = attrgetter("closed"), attrgetter("margin")


def _score(o, grasps: list[Grasp], opts: _Options, placements: object) -> GraspScores:
    """The scores of ``grasps`` on one thread: closure, IK (or placement), scales, task."""
    hand, D, task, solver, limits = opts.hand, opts.D, opts.task, opts.solver, opts.limits
    cl = _closures(grasps, opts.tol)
    closed = np.array(list(map(_CLOSED, cl)), dtype=bool)
    N = len(grasps)
    sel = np.flatnonzero(closed) if opts.ik_for == "closed" else np.arange(N)
    n_ik, adv, best = _reach(hand, grasps, sel, opts.labelings, o, opts.object_height,
                             placements)
    go_on = closed & (n_ik > 0) if hand is not None else closed
    scale = task_stable = task_margin = None
    if D is not None:
        scale = _scales(grasps, np.flatnonzero(go_on), D, hand, best, solver, limits)
    if task is not None:
        from .forces import check_task

        task_stable, task_margin = np.zeros(N, bool), np.full(N, np.nan)
        for i in np.flatnonzero(go_on):
            kw = {"hand": hand, "ik": best[i]} if hand is not None else {}
            chk = check_task(grasps[i], task, solver=solver, **kw, **limits)
            task_stable[i], task_margin[i] = chk.stable, float(np.min(chk.margins))
    return GraspScores(closed, np.array(list(map(_MARGIN, cl)), dtype=float), n_ik, adv,
                       tuple(best), scale, task_stable, task_margin, tuple(cl),
                       hand is not None)


def as_threads(threads: object) -> int:
    """``score_grasps(threads=...)`` as a number of worker threads: ``None`` or 1 the
    serial call (1), ``N >= 2`` that many, 0 one per core (``os.cpu_count()``)."""
    if threads is None:
        return 1
    n = as_count("threads (worker threads: None or 1 serial, 0 one per core)", threads,
                 low=0)
    return max(1, os.cpu_count() or 1) if n == 0 else n


def _joined(parts: list[GraspScores]) -> GraspScores:
    """The chunks' scores in candidate order: every field concatenated as it was."""
    def cat(name: str) -> np.ndarray | None:
        got = [getattr(p, name) for p in parts]
        return None if got[0] is None else np.concatenate(got, axis=0)

    return GraspScores(cat("closed"), cat("margin"), cat("n_ik"), cat("advantage"),
                       sum((p.best_ik for p in parts), ()), cat("scale"),
                       cat("task_stable"), cat("task_margin"),
                       sum((p.closure for p in parts), ()), parts[0].with_hand)


def _threaded(o, grasps: list[Grasp], opts: _Options, n_threads: int) -> GraspScores:
    """The candidates in ``n_threads`` contiguous chunks, each scored by :func:`_score` on
    a worker thread (its compiled kernels release the GIL), joined in candidate order:
    every candidate's answer is the serial call's (the same kernels on the same inputs,
    no candidate's answer depending on another's)."""
    from concurrent.futures import ThreadPoolExecutor

    n = min(n_threads, len(grasps))
    cuts = np.linspace(0, len(grasps), n + 1).round().astype(int).tolist()
    chunks = [grasps[a:b] for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
    with ThreadPoolExecutor(max_workers=n, thread_name_prefix="score_grasps") as pool:
        parts = list(pool.map(lambda c: _score(o, c, opts, None), chunks))
    return _joined(parts)


# size: the options, then closure, IK (or placement), scales and task, each a branch
def score_grasps(obj: object, candidates: object, hand: MDH | Hand | None = None,
                 directions: object = None, task: object = None,
                 labelings: str | tuple = "cyclic", object_height: float = 0.0,
                 tol: float = CLOSURE_TOL, solver: str | None = None,
                 placements: object = None, ik_for: str = "all",
                 threads: int | None = None, **limits: Any) -> GraspScores:
    """Score ``N`` candidate grasps of one object in one call.

    Parameters
    ----------
    obj : anything :func:`graspopt.as_object` takes
        The object (m); the fingers' clearance is checked against it.
    candidates : sequence of Grasp
        The candidates (contacts on ``obj``, inward normals, m).
    hand : MDH or any Hand, optional
        With the MDH, every 3-contact candidate gets its IK solutions
        (``solve_ik(hand, g, labelings, obj=obj, object_height=...)``) and
        the withstand queries use the best one's torque limits. With any other
        :class:`~graspopt.hand.Hand` (``go.load_hand(...)``), every candidate of at most
        ``n_fingers`` contacts is placed by :func:`~graspopt.hand.place_contacts`
        (:data:`PLACE_SEEDS` seeds; the palm against the object is not checked): ``n_ik``
        counts its reachable placements, ``best_ik`` is the first (a Placement),
        ``advantage`` its largest joint torque per newton of squeeze (N m / N), and the
        withstand and task queries use its joints' limits.
    directions : array_like, shape (m, 3), optional
        Wrench directions (fx, fy, mz; N, N, N m) for
        :func:`graspopt.max_wrench_scale`.
    task : graspopt.forces.Task, optional
        A task whose wrenches :func:`graspopt.forces.check_task` checks; a ``com`` of
        ``None`` (:data:`~graspopt.forces.DEFAULT_TASK`'s) is the centroid of ``obj``'s
        section, as in :func:`graspopt.run_pipeline`.
    labelings, object_height
        As in :func:`graspopt.solve_ik`.
    tol : float
        Closure margin tolerance, as in :func:`graspopt.force_closure`.
    solver : str, optional
        LP backend of the withstand and task queries.
    placements : sequence, optional
        Any hand but the MDH: precomputed placements instead of ``place_contacts``, one
        entry per candidate (a Placement, a list of them, or None), each checked against
        its candidate's contacts.
    ik_for : {"all", "closed"}
        Whose IK (or placement) is solved: every candidate's (the default), or only the
        closed candidates' (a planner's call: the IK of a candidate that is not closed
        is never used); the others then get ``n_ik = -1``, ``advantage = inf`` and
        ``best_ik = None``. Every entry that is solved equals the default's.
    threads : int, optional
        Worker threads: ``None`` or 1 (the default) scores on the calling thread;
        ``N >= 2`` splits the candidates into ``N`` contiguous chunks scored on ``N``
        threads of a :class:`concurrent.futures.ThreadPoolExecutor` (the compiled
        kernels release the GIL; numba's parallel layer is not used), the results
        joined in candidate order; 0 is one thread per core (``os.cpu_count()``).
        Every answer is the same, to the bit, for every value (the same kernels on the
        same inputs). With a hand other than the MDH (one MuJoCo hand object is not for
        concurrent threads) the call runs on the calling thread whatever ``threads``
        says.
    **limits
        ``mu``, ``f_min``, ``f_max``, ``tau_max`` of the withstand and task queries
        (with any hand but the MDH ``tau_max`` may be one limit per joint).

    Returns
    -------
    GraspScores
        Each entry equal to the one-at-a-time call's answer.
    """
    o = as_object(obj)
    grasps = _candidates(candidates)
    if hand is not None and not isinstance(hand, Hand):
        raise InvalidInputError(f"hand must be an MDH, any graspopt Hand or None, got "
                                f"{type(hand).__name__}")
    if placements is not None and (hand is None or isinstance(hand, MDH)):
        raise InvalidInputError("placements= are for a hand other than the MDH (whose "
                                "candidates score_grasps solves exactly)")
    tol, D = _check_options(directions, task, labelings, object_height, tol, limits, hand,
                            solver)
    ik_for = as_choice("ik_for", ik_for, IK_FOR)
    n_threads = as_threads(threads)
    if task is not None:
        task = task.at(o)  # com=None (the default task's): the centroid of obj's section
    opts = _Options(hand, D, task, labelings, object_height, tol, solver, ik_for, limits)
    if n_threads > 1 and len(grasps) > 1 and (hand is None or isinstance(hand, MDH)):
        return _threaded(o, grasps, opts, n_threads)
    return _score(o, grasps, opts, placements)
