"""The Fig 4.1 loop's stages for any hand (:class:`~graspopt.hand.Hand` other than the MDH).

The same :class:`~graspopt.pipeline.stages.Stage` protocol as the MDH's stages, with the
hand's results in :class:`HandState` (``state.hand``):

- :class:`PlaceHand` (in place of the MDH's exact IK): every placement
  :func:`~graspopt.hand.place_contacts` finds for the candidate's contacts, over the
  finger assignments most likely to fit (:func:`finger_assignments`: the best
  :data:`MAX_ASSIGNMENTS` and every one tied with the last of them), each end state with
  its reason; a placement is *usable* when it is reachable, free of self-collision and
  its unused fingers clear the object (:func:`object_clearance`).
- :class:`HandTorques` (in place of the force ranking, the task check and the torque
  choice): per usable placement the capacity and joint torques of
  :func:`~graspopt.pipeline.hand_forces.hand_forces` (per joint ``tau = J^T f``, the
  hand's limits, the 2-D route's safety factor), the one holding the task the most times
  chosen; a candidate whose best placement does not hold every task wrench fails here.
- :class:`SkipPath`: no path planner exists for these hands; the stage says so (the
  report's ``path`` part is ``{"status": "skipped", "reason": ...}``), never a silent
  success.

:func:`hand_stages` gives the default; pass ``stages=Stages(closure=..., analysis=(...),
plan=...)`` to :func:`~graspopt.run_pipeline` to replace any.
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass

import numpy as np

from .._validate import as_count
from ..contacts import Grasp
from ..forces.torques import DEFAULT_SAFETY, check_safety
from ..geometry import Object2D
from ..hand import Hand, Placement, place_contacts
from ..hand.place import residual_rank
from .hand_forces import HandForces, hand_forces
from .stages import PRESS_MIN, CheckClosure, Context, Stages, State

__all__ = ["HandState", "PlaceHand", "HandTorques", "SkipPath", "hand_stages",
           "finger_assignments", "object_clearance", "PLACE_SEEDS", "MAX_ASSIGNMENTS",
           "MAX_RANKED_PLACEMENTS"]

#: Starts of :func:`~graspopt.hand.place_contacts` per finger assignment.
PLACE_SEEDS = 4
#: How many finger assignments (best fitting first) the placement stage tries, with
#: every one whose fit ties with the last.
MAX_ASSIGNMENTS = 3
#: How many usable placements (best first) the torque stage analyses.
MAX_RANKED_PLACEMENTS = 8
#: Significant digits the placements' torque ranking compares (:class:`HandTorques`):
#: the solvers' tolerances move a capacity by about 1e-7 of itself, so closer values tie.
RANK_DIGITS = 6


@dataclass(frozen=True, eq=False)
class HandState:
    """What the hand stages found for one candidate.

    Attributes
    ----------
    placements : tuple of Placement
        Every end state of every finger assignment tried, usable ones first.
    clearance : tuple of float
        Per placement, the smallest clearance of its unused fingertips from the object
        (m; ``inf`` when every finger is on a contact).
    usable : tuple of bool
        Per placement: reachable, free of self-collision and clear of the object.
    assignments : tuple of tuple of int
        The finger assignments tried (``fingers[j]`` on contact ``j``), in order.
    placement : Placement or None
        The chosen placement (set by :class:`HandTorques`).
    forces : HandForces or None
        Its capacity, forces and joint torques.
    """

    placements: tuple = ()
    clearance: tuple = ()
    usable: tuple = ()
    assignments: tuple = ()
    placement: Placement | None = None
    forces: HandForces | None = None

    def reason(self, i: int) -> str:
        """Why placement ``i`` is not usable (empty when it is)."""
        p = self.placements[i]
        why = [p.reason] if p.reason else []
        if not self.clearance[i] > 0:
            why.append(f"an unused finger meets the object (clearance "
                       f"{self.clearance[i] * 1e3:.3g} mm)")
        return "; ".join(why)


def finger_assignments(hand: Hand, grasp: Grasp) -> list[tuple[float, tuple[int, ...]]]:
    """Every assignment of distinct fingers to the grasp's contacts with its fit, best
    fitting first: the residual (m, RMS, rounded to 1 um) of the palm pose that best maps
    the fingertip centres at the joints' mid-range onto the contacts' fingertip-centre
    targets (Kabsch); ties in lexicographic order. A symmetric hand's mirror assignments
    tie: :class:`PlaceHand` tries every assignment tied with the last it tries, so which
    of them it tries does not hang on the contacts' order."""
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    lo, hi = np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)
    tips = hand.fingertips((lo + hi) / 2)
    r = np.asarray(hand.tip_radii, dtype=float)
    p3 = np.c_[grasp.points, np.zeros(grasp.k)]
    n3 = np.c_[grasp.normals, np.zeros(grasp.k)]

    def fit(f: tuple[int, ...]) -> float:
        src, dst = tips[list(f)], p3 - r[list(f)][:, None] * n3
        a, b = src - src.mean(axis=0), dst - dst.mean(axis=0)
        U, _, Vt = np.linalg.svd(a.T @ b)
        D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0])
        res = np.sqrt(np.mean(np.sum((a @ (Vt.T @ D @ U.T).T - b) ** 2, axis=1)))
        return round(float(res), 6)

    perms = itertools.permutations(range(hand.n_fingers), grasp.k)
    return sorted(((fit(f), f) for f in perms), key=lambda x: (x[0], x[1]))


def object_clearance(hand: Hand, obj: Object2D, p: Placement) -> float:
    """The smallest clearance (m) of the fingertips not on a contact from the object,
    taken as its section (the polygon in the plane ``z = 0``): a fingertip sphere that does
    not reach the plane is clear by its height above it; one that does cuts a disc whose
    distance from the polygon (negative inside or overlapping) is its clearance. ``inf``
    when every finger is on a contact."""
    free = [f for f in range(hand.n_fingers) if f not in p.fingers]
    if not free:
        return float("inf")
    c = p.to_object(hand.fingertips(p.q)[free])
    r = np.asarray(hand.tip_radii, dtype=float)[free]
    out = []
    for ci, ri in zip(c, r, strict=True):
        h = abs(float(ci[2]))
        if h >= ri:
            out.append(h - ri)
        else:
            out.append(-float(obj.clearance(ci[:2])) - float(np.sqrt(ri ** 2 - h ** 2)))
    return float(min(out))


@dataclass(frozen=True)
class PlaceHand:
    """Every placement of the hand on the candidate's contacts (module docstring)."""

    seeds: int = PLACE_SEEDS
    assignments: int = MAX_ASSIGNMENTS

    def __post_init__(self) -> None:
        object.__setattr__(self, "seeds", as_count("seeds", self.seeds, 1))
        object.__setattr__(self, "assignments", as_count("assignments", self.assignments, 1))

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        hand, g = ctx.hand, state.grasp
        if g.k > hand.n_fingers:
            return state, f"{g.k} contacts for a hand of {hand.n_fingers} fingers"
        ranked = finger_assignments(hand, g)
        cut = ranked[min(self.assignments, len(ranked)) - 1][0]  # and every tie with it
        tried = tuple(f for fit, f in ranked if fit <= cut)
        found = [p for f in tried for p in place_contacts(hand, g, fingers=f, seeds=self.seeds)]
        clear = [object_clearance(hand, ctx.obj, p) for p in found]
        ok = [p.reachable and c > 0 for p, c in zip(found, clear, strict=True)]
        # residuals below place_contacts' grid are rounding, not a rank (ties: found order)
        order = sorted(range(len(found)), key=lambda i: (
            not ok[i], residual_rank(found[i].residual)))
        hs = HandState(tuple(found[i] for i in order), tuple(clear[i] for i in order),
                       tuple(ok[i] for i in order), tried)
        state = state.with_(hand=hs)
        if not any(ok):
            return state, (f"no placement of the {hand.name} hand reaches the contacts: "
                           f"{hs.reason(0)} (best of {len(found)}, finger assignments "
                           f"{[list(f) for f in tried]})")
        return state, ""


def _rank(x: float) -> float:
    """``x`` to :data:`RANK_DIGITS` significant digits: values that differ by the solvers'
    rounding (a placement and its turned copy) tie, and the earlier one is kept."""
    return float(f"{x:.{RANK_DIGITS}g}")


@dataclass(frozen=True)
class HandTorques:
    """The usable placement that holds the task the most times, its forces and per-joint
    torques (:func:`~graspopt.pipeline.hand_forces.hand_forces`; ``safety`` unitless >= 1,
    None: 1, the torques that just hold each task wrench). Every fingertip presses at
    least ``f_min`` (N, default :data:`~graspopt.pipeline.stages.PRESS_MIN`) unless the
    task's limits set ``f_min``."""

    safety: float | None = DEFAULT_SAFETY
    f_min: float = PRESS_MIN

    def __post_init__(self) -> None:
        if self.safety is not None:
            object.__setattr__(self, "safety", check_safety(self.safety))

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        hs = state.hand
        lim = {"f_min": self.f_min, **ctx.limits.keywords()}
        lim.pop("mu", None)
        mu = ctx.limits.mu
        best = None
        for i in [i for i in range(len(hs.placements)) if hs.usable[i]][:MAX_RANKED_PLACEMENTS]:
            hf = hand_forces(state.grasp, ctx.wrenches, ctx.hand, hs.placements[i],
                             safety=1.0 if self.safety is None else self.safety, mu=mu,
                             solver=ctx.solver, **lim)
            key = (-_rank(hf.achieved), -_rank(float(np.min(hf.capacity))),
                   _rank(hf.peak_torque))
            if best is None or key < best[0]:
                best = (key, i, hf)
        if best is None:
            return state, "no usable placement to analyse"
        _, i, hf = best
        state = state.with_(hand=dataclasses.replace(hs, placement=hs.placements[i], forces=hf))
        if not hf.holds:
            line = "" if hf.contact == "soft_finger" else _line_moment(state.grasp, hf)
            return state, f"not stable for the task: {hf.message}{line}"
        return state, ""


def _line_moment(g: Grasp, hf: HandForces) -> str:
    """For two point contacts: the load's moment about the line through them (N m), which
    they cannot hold ("" when it is nil or there are more contacts; soft fingers hold it by
    their torsion, so :class:`HandTorques` does not ask)."""
    if g.k != 2:
        return ""
    P = np.c_[np.asarray(g.points, dtype=float), np.zeros(2)]
    u = (P[1] - P[0]) / np.linalg.norm(P[1] - P[0])
    w = np.asarray(hf.wrenches, dtype=float)[0]
    m = float((w[3:] - np.cross(P[0], w[:3])) @ u)
    if abs(m) <= 1e-9 * max(1.0, float(np.linalg.norm(w))):
        return ""
    return (f"; two point contacts hold no moment about the line through them, and the "
            f"load has {abs(m):.3g} N m about it")


@dataclass(frozen=True)
class SkipPath:
    """No path planner for this hand: the path stage is skipped, and says so."""

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        return state, (f"skipped: no path planner for the {ctx.hand.name} hand (the "
                       "certified planners are the MDH's)")


def hand_stages(safety: float | None = DEFAULT_SAFETY, seeds: int = PLACE_SEEDS,
                assignments: int = MAX_ASSIGNMENTS) -> Stages:
    """The stages of a run with any hand without the reach stage (the default is
    :func:`graspopt.pipeline.hand_reach.reach_stages`): closure, :class:`PlaceHand`,
    :class:`HandTorques` (``safety``, unitless >= 1 or None), :class:`SkipPath`."""
    return Stages(closure=CheckClosure(), analysis=(PlaceHand(seeds, assignments),
                                                    HandTorques(safety)), plan=SkipPath())
