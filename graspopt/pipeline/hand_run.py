"""The Fig 4.1 loop for any hand: ``run_pipeline(obj, hand=NAME | FILE | Hand)``.

The same loop as the MDH's (:func:`~graspopt.run_pipeline`): the MIC selector, the
candidate generators, closure, then the stages of :mod:`.hand_stages` (placement, joint
torques, the skipped path), the typed :class:`~graspopt.pipeline.GraspReport`.

**Which contacts a hand gets** (``n`` its fingers):

- ``n = 3``: the candidates of the MDH's run (:data:`~.candidates.DEFAULT_GENERATORS`:
  the MIC selector's three contacts, then the same modifications), each fingertip
  touching once with the hand's largest fingertip radius; after the MIC grasp and its
  fingertip-reachable version, closure by couples at the hand's own finger spacing
  (:func:`hand_couples`: a hand whose two closest fingertips are a fixed distance apart,
  the Barrett's F1 and F2, the Robotiq's B and C, presses them side by side on one side).
- ``n = 2``: an antipodal pair. Two point contacts hold no moment about the line
  through them, so a load whose line misses it (the lift's weight at the centre of mass)
  is not held: first the chord through the task's centre of mass (its projection on the
  plane) along the load's in-plane force (the line then meets the load's force and the
  centre of mass's offset from the plane, so the load has no moment about it: the lift's
  weight on a vertical section, however far the centre of mass is off the plane); then
  the chord through it along the direction of the MIC's two most opposed contacts (the pair whose
  inward normals have the most negative dot product), its two ends on the boundary with
  the boundary's normals there (:func:`chord_pair`); then the MIC's two most opposed
  contacts themselves (a parallel jaw's two contacts close the grasp when the line
  between them lies in both friction cones); then every three-contact candidate reduced
  to its two most opposed contacts (each pair once).
- ``n >= 4``: the three-contact candidates; the fingers beyond the three on contacts
  are kept clear: the placement stage assigns three of the fingers to the contacts
  (:func:`~.hand_stages.finger_assignments`) and a placement whose other fingertips
  meet the object is not usable (:func:`~.hand_stages.object_clearance`).

The options of the MDH's run that have no meaning for another hand (``start``,
``planner``, ``path_metric``, ``opening``, ``robust``, ``force_method``, the search policy's
``robust_candidates`` and ``clean_search``) must keep their defaults: a value given is
refused, naming it.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from .._validate import (
    as_callable,
    as_callables,
    as_choice,
    as_count,
    as_instance,
    as_scalar,
    as_solver,
)
from ..closure import force_closure, select_grasp
from ..closure.select import couple_contacts
from ..contacts import Grasp
from ..errors import GraspOptError, InvalidInputError
from ..forces import Limits, load_task
from ..forces.torques import DEFAULT_SAFETY
from ..geometry import Object2D, as_object
from ..hand import MDH, Hand, load_hand
from ..mic import maximal_inscribed_circle
from .candidates import DEFAULT_GENERATORS, Candidate, Setting
from .frame import FRAMES, selection_frame
from .hand_reach import reach_stages
from .placement import CLEARANCE, END_MARGIN, contact_fault
from .report import Attempt, GraspReport, build_report
from .stages import Context, Stages, State

__all__ = ["run_hand_pipeline", "as_hand", "hand_candidates", "opposed_pair", "chord_pair",
           "hand_couples", "finger_spacing", "TipSize"]


@dataclass(frozen=True)
class TipSize:
    """What the candidate generators read of a hand: its fingertip radius (m; for a hand
    with several, the largest, so every fingertip touches once)."""

    tip_radius: float


def as_hand(hand: object, fingertips: object = None) -> object:
    """A hand from ``run_pipeline(hand=...)``: an MDH or any :class:`~graspopt.hand.Hand`
    itself, or a bundled hand's name or an MJCF/URDF path (:func:`~graspopt.load_hand`,
    with ``fingertips``); None stays None (the thesis's MDH)."""
    if isinstance(hand, str | Path):
        return load_hand(hand, fingertips=fingertips)
    if fingertips is not None:
        raise InvalidInputError("fingertips= applies to a hand given by name or file")
    if hand is None or isinstance(hand, MDH | Hand):
        return hand
    raise InvalidInputError(f"hand must be an MDH, a graspopt Hand, a bundled hand's name or "
                            f"an MJCF file, got {type(hand).__name__}")


def opposed_pair(normals: np.ndarray) -> tuple[int, int]:
    """The two contacts whose inward normals ``(k, 2)`` are most opposed (the most negative
    dot product; ties to the first pair in order)."""
    n = np.asarray(normals, dtype=float)
    pairs = list(itertools.combinations(range(len(n)), 2))
    return min(pairs, key=lambda ij: (round(float(n[ij[0]] @ n[ij[1]]), 12), ij))


def _pair_of(g: Grasp, what: str) -> Grasp:
    i, j = opposed_pair(g.normals)
    mu = np.asarray(g.mu, dtype=float)
    return Grasp(g.points[[i, j]], g.normals[[i, j]], mu=mu if mu.ndim == 0 else mu[[i, j]],
                 model=g.model, origin=g.origin, torque_scale=g.torque_scale,
                 info={**g.info, "construction": what})


def chord_pair(obj: Object2D, through: np.ndarray, direction: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray] | None:
    """The ends of the chord of ``obj`` through the point ``through`` (2,) (m) along
    ``direction`` (2,): points (2, 2) (m) and the boundary's inward normals there, the
    first end the one along ``+direction``; None when the point is outside the object."""
    c = np.asarray(through, dtype=float)
    if not obj.contains(c):
        return None
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    L = 4.0 * obj.size
    hits = shapely.get_coordinates(obj.polygon.boundary.intersection(
        shapely.LineString([c - L * d, c + L * d])))
    if len(hits) < 2:
        return None
    u = (hits - c) @ d
    if not (np.any(u > 0) and np.any(u < 0)):
        return None
    ends = [hits[u > 0][np.argmin(u[u > 0])], hits[u < 0][np.argmax(u[u < 0])]]
    normals = [obj.boundary_point(*obj.locate(p))[1] for p in ends]
    return np.array(ends), np.array(normals)


def _checked(s: Setting, g: Grasp) -> Candidate:
    """``g`` as a candidate, or the reason a fingertip would not touch it once."""
    why = next((f"contact {c}: {w}" for c in range(g.k) if (w := contact_fault(
        s.obj, g.points[c], g.normals[c], s.hand.tip_radius, CLEARANCE, END_MARGIN))), "")
    return Candidate(None if why else g, g.info["construction"], error=why)


# size: the two-finger candidates in their order (module docstring), each pair once
def _pairs(s: Setting, gens: tuple, through: np.ndarray | None,
           along: np.ndarray | None = None) -> Iterator[Candidate]:
    """The two-finger candidates (module docstring), each pair once."""
    seen = set()
    m = s.mic
    if through is not None and along is not None and np.linalg.norm(along) > 1e-9:
        ch = chord_pair(s.obj, through, along)
        if ch is not None:
            g = Grasp(ch[0], ch[1], mu=s.mu, origin=m.center, torque_scale=m.radius,
                      info={"construction": "chord through the centre of mass along the "
                            "load"})
            seen.add(np.round(np.sort(g.points, axis=0), 9).tobytes())
            yield _checked(s, g)
    if len(m.normals) >= 2 and through is not None:
        i, j = opposed_pair(m.normals)
        ch = chord_pair(s.obj, through, m.normals[j] - m.normals[i])
        if ch is not None:
            g = Grasp(ch[0], ch[1], mu=s.mu, origin=m.center, torque_scale=m.radius,
                      info={"construction": "antipodal chord through the centre of mass"})
            key = np.round(np.sort(g.points, axis=0), 9).tobytes()
            if key not in seen:
                seen.add(key)
                yield _checked(s, g)
    if len(m.normals) >= 2:
        i, j = opposed_pair(m.normals)
        g = Grasp(m.points[[i, j]], m.normals[[i, j]], mu=s.mu, origin=m.center,
                  torque_scale=m.radius, info={"construction": "MIC's two most opposed "
                                               "contacts"})
        key = np.round(np.sort(g.points, axis=0), 9).tobytes()
        if key not in seen:
            seen.add(key)
            yield _checked(s, g)
    for c in itertools.chain.from_iterable(gen(s) for gen in gens):
        if c.grasp is None or c.grasp.k < 2:
            yield c
            continue
        desc = f"{c.provenance}, its two most opposed contacts"
        g = _pair_of(c.grasp, desc) if c.grasp.k > 2 else c.grasp
        key = np.round(np.sort(g.points, axis=0), 9).tobytes()
        if key not in seen:
            seen.add(key)
            yield Candidate(g, desc)


def finger_spacing(hand: Hand) -> float:
    """The distance (m) between the hand's two closest fingertip centres with its joints at
    mid-range (the width of a couple its fingers make side by side)."""
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    lo, hi = np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)
    t = hand.fingertips((lo + hi) / 2)
    d = np.linalg.norm(t[:, None] - t[None], axis=2)
    return float(np.min(d[np.triu_indices(len(t), 1)]))


def hand_couples(s: Setting, spacing: float) -> Iterator[Candidate]:
    """Closure by couples at the hand's finger spacing (m): each contact of the MIC's two
    most opposed ones kept in turn, two contacts ``spacing / 2`` either side of the other
    along the boundary (:func:`~graspopt.closure.select.couple_contacts`)."""
    m = s.mic
    if len(m.normals) < 2 or not spacing > 0:
        return
    i, j = opposed_pair(m.normals)
    for a, b in ((i, j), (j, i)):
        desc = f"closure by couples {spacing * 1e3:.1f} mm apart (the hand's finger spacing)"
        try:
            P, N = couple_contacts(s.obj, m, a, b, spacing / 2)
        except GraspOptError as e:
            yield Candidate(None, desc, error=str(e))
            continue
        yield _checked(s, Grasp(P, N, mu=s.mu, origin=m.center, torque_scale=m.radius,
                                info={"construction": desc}))


def hand_candidates(s: Setting, n_fingers: int,
                    generators: Iterable[Callable] | None = None,
                    through: object = None, spacing: float = 0.0,
                    along: object = None) -> Iterator[Candidate]:
    """The candidate grasps for a hand of ``n_fingers`` (module docstring); ``through``
    (2,) (m): the task's centre of mass in the plane, and ``along`` (2,) (N): the in-plane
    force of its load, for two fingers; ``spacing`` (m): the hand's finger spacing
    (:func:`finger_spacing`), for three or more with the default generators."""
    gens = tuple(generators or DEFAULT_GENERATORS)
    if n_fingers == 2:
        return _pairs(s, gens, None if through is None else np.asarray(through, float)[:2],
                      None if along is None else np.asarray(along, float)[:2])
    if generators is None:  # the MIC grasp, its reachable version, then the hand's couples
        gens = (*gens[:2], lambda s_: hand_couples(s_, spacing), *gens[2:])
    return itertools.chain.from_iterable(gen(s) for gen in gens)


def _refuse_mdh_options(given: dict) -> None:
    changed = sorted(k for k, v in given.items() if v)
    if changed:
        raise InvalidInputError(f"{', '.join(changed)} applies to the MDH only; with another "
                                "hand leave it at its default")


def _search(ctx: Context, stages: Stages, cands: Iterable[Candidate],
            attempts: list[Attempt]) -> tuple[State | None, str, State | None]:
    """The first candidate that passes closure and every analysis stage (or None), the
    last reason, and the last candidate analysed."""
    reason, last = "", None
    for cand in cands:
        if cand.grasp is None:
            attempts.append(Attempt("modify", cand.provenance, False, cand.error))
            continue
        st, why = stages.closure(ctx, State(cand.grasp))
        if why:
            attempts.append(Attempt("closure", cand.provenance, False, why))
            continue
        for stage in stages.analysis:
            st, why = stage(ctx, st)
            if why:
                break
        attempts.append(Attempt("analyse", cand.provenance, not why, why))
        if not why:
            return st, "", st
        reason, last = why, st
    return None, reason, last


# size: one run top to bottom (inputs, selection, search, path, report), as run_pipeline's
def run_hand_pipeline(obj: Any, hand: Hand, task: Any = None, mu: float | None = None,
                      selector: Callable | None = None, solver: str | None = None,
                      max_attempts: int = 60, safety: float | None = DEFAULT_SAFETY,
                      stages: Stages | None = None,
                      generators: Iterable[Callable] | None = None,
                      mdh_options: dict | None = None,
                      frame: str = "canonical") -> GraspReport:
    """:func:`~graspopt.run_pipeline` with any hand other than the MDH (module docstring).

    Parameters
    ----------
    obj : anything :func:`graspopt.as_object` takes
    hand : Hand
        The hand (:func:`~graspopt.load_hand`).
    task, mu, selector, solver, max_attempts, safety, generators
        As :func:`~graspopt.run_pipeline` (``safety``: unitless >= 1 on every task wrench,
        None: 1).
    stages : Stages, optional
        Default :func:`~graspopt.pipeline.hand_reach.reach_stages` ``(safety)`` (the
        placement slides the contacts towards the hand's reach where it misses them).
    mdh_options : dict, optional
        The MDH-only options as given, name -> whether it differs from its default
        (each that does is refused).
    frame : str
        As :func:`~graspopt.run_pipeline`: ``"canonical"`` or ``"given"``.
    """
    as_instance("hand", hand, Hand, allow_none=False, what="a graspopt Hand")
    as_choice("frame", frame, FRAMES)
    _refuse_mdh_options(mdh_options or {})
    if hand.n_fingers < 2:
        raise InvalidInputError(f"hand {hand.name!r} has {hand.n_fingers} finger: a grasp "
                                "needs at least two")
    as_callable("selector", selector, what="a callable (obj, mu) -> Grasp")
    as_instance("stages", stages, Stages, what="a Stages (e.g. hand_stages())")
    as_solver("solver", solver)
    gens = as_callables("generators", generators,
                        what="a sequence of candidate generators Setting -> Iterator")
    budget = as_count("max_attempts", max_attempts, 1)
    stages = stages or reach_stages(safety)
    task_, limits = load_task(task)
    mu_ = as_scalar("mu", limits.get("mu", 0.5) if mu is None else mu, low=0.0)
    o = as_object(obj)
    lim = Limits(limits.get("mu") if mu is not None else None, limits.get("f_min"),
                 limits.get("f_max"), limits.get("tau_max"))
    ctx = Context(o, hand, task_.at(o), lim, solver, None)
    # the selection in the object's canonical frame, its grasps turned back (:mod:`.frame`)
    sel = selection_frame(o, frame == "canonical" and selector is None and not gens)
    mc = maximal_inscribed_circle(sel.obj)
    g0c = (selector or (lambda ob, mu_v: select_grasp(ob, mu=mu_v, mic=mc, solver=solver)))(
        sel.obj, mu_)
    g0, m = sel.grasp(g0c), sel.circle(mc)
    cl0 = g0.info.get("closure")
    cl0 = cl0 if cl0 is not None else force_closure(g0, solver=solver)
    attempts = [Attempt("select", g0.info.get("construction", "selector"), cl0.closed,
                        "" if cl0.closed else "not force-closed")]
    setting = Setting(sel.obj, TipSize(float(np.max(hand.tip_radii))), mc, g0c, mu_, solver,
                      motion=sel.motion)
    W0 = np.asarray(ctx.wrenches, dtype=float)[0] if len(ctx.wrenches) else np.zeros(6)
    # the load's in-plane force, when it is not along the plane's normal (N)
    load = W0[:2] if np.linalg.norm(W0[:2]) > 1e-6 * np.linalg.norm(W0[:3]) else None
    com = None if ctx.task.com is None else sel.point_in(np.asarray(ctx.task.com)[:2])
    cands = itertools.islice(sel.candidates(hand_candidates(
        setting, hand.n_fingers, gens, com, finger_spacing(hand),
        None if load is None else sel.vector_in(load))), budget)
    chosen, reason, last = _search(ctx, stages, cands, attempts)
    if chosen is None:
        stage = "closure" if all(a.stage in ("closure", "modify") for a in attempts[1:]) \
            else "analysis"
        return build_report(ctx, m, g0, cl0, attempts, None, stage,
                            reason or "no candidate grasp closed", last)
    chosen, why = stages.plan(ctx, chosen)
    skipped = why.startswith("skipped")
    if skipped:
        chosen = chosen.with_(info={**chosen.info, "path_skipped": why})
    attempts.append(Attempt("plan", "path to the pre-grasp configuration", not why, why))
    failed = "planning" if why and not skipped else ""
    return build_report(ctx, m, g0, cl0, attempts, chosen, failed, "" if skipped else why)
