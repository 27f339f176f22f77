"""The planners as strategies: each turns a query into certified waypoints.

A strategy has a ``name`` (the ``method`` of :func:`graspopt.plan_path`),
says whether the shared straight-line stage runs first
(``tries_straight``), and names the strategy that takes over when it does
not apply or cannot connect (``fallback``; None: it raises
:class:`graspopt.PlanningError` itself). ``plan(cs, S, G, settings,
roadmap)`` returns a :class:`Plan` or None; it reads everything it needs
from the frozen :class:`.settings.PlannerSettings` and the roadmap it is
handed, and keeps no state. Adding a planner: a class with these four
members, registered in :data:`PLANNERS`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import PlanningError
from .certify import certify_path
from .cspace import CSpace
from .optimize import optimize_path
from .path import PATH_COST, SEGMENT_COST
from .roadmap import DEFAULT_ROADMAPS, Roadmap
from .settings import PlannerSettings
from .shorten import bisect, relax, shortcut, tighten, via_point
from .thesis import thesis_plan

__all__ = ["Plan", "PLANNERS", "DefaultPlanner", "RoadmapPlanner", "ShortcutPlanner",
           "ThesisPlanner"]


@dataclass(frozen=True)
class Plan:
    """What a strategy found: waypoints (p, 3) rad, the stages that made them (joined
    with ``" + "`` into ``info["stage"]``), and further diagnostics."""

    waypoints: np.ndarray
    stages: tuple
    info: dict = field(default_factory=dict)
    lengths: bool = False  # also report the Euclidean and L-infinity lengths in info
    certified: bool = False  # every segment already proven (else plan_path proves them)


def _no_path(S: np.ndarray, G: np.ndarray, why: str = "") -> PlanningError:
    return PlanningError(f"no certified path from {np.round(S, 3)} to {np.round(G, 3)}"
                         + (f" ({why})" if why else ""))


def _tighten_rounds(cs: CSpace, W: np.ndarray, s: PlannerSettings, lower: float):
    """Rounds of bisection, coordinate descent and certified shortcuts until the length
    is within ``1 + tol`` of ``lower``, a round gains less than ``polish_min_gain`` or
    ``polish_rounds`` are done; returns (certified waypoints, rounds)."""
    cost = PATH_COST[s.metric]
    rounds, before, c = 0, np.inf, cost(W)
    while rounds < s.polish_rounds and c > (1 + s.tol) * lower \
            and c < (1 - s.polish_min_gain) * before:
        before = c
        W2 = shortcut(cs, tighten(cs, bisect(W), s.metric, s.tau0), s.metric, s.margin, s.tau0)
        rounds += 1
        if W2 is None:
            break
        c2 = cost(W2)
        if c2 >= before:
            break
        W, c = W2, c2
    return W, rounds


def _scp_polish(cs: CSpace, W: np.ndarray, s: PlannerSettings, road: Roadmap):
    """The time metric's last stage: SCP seeded by ``W`` and by the lattice roadmap's
    path; returns (waypoints, whether SCP improved them). Only certified results count."""
    cost = PATH_COST[s.metric]
    S, G = W[0], W[-1]
    sch = s.polish_scp
    used = False
    for seed in (W, road.lattice(s.seed_lattice).query(S, G, s.metric, shorten=False)):
        if seed is None:
            continue
        Wo = np.asarray(optimize_path(cs, seed, s.metric, s.tau0, s.margin, n=sch.n,
                                      iters=sch.iters, rho=sch.rho))
        # the seed itself comes back when no step helps: prove it at this margin
        if cost(Wo) < cost(W) - 1e-12 and certify_path(cs, Wo, s.margin):
            W, used = Wo, True
    return W, used


class DefaultPlanner:
    """``method=None`` / ``"best"``: roadmap route, certified shortcuts, tightening
    rounds proven against the straight-line lower bound, SCP for the time metric when
    still not proven within ``tol``. Without a roadmap connection, or with objects in
    the workspace, the ``"shortcut"`` planner takes over."""

    name = "best"
    tries_straight = True
    fallback = "shortcut"

    def _polish(self, cs, W, s: PlannerSettings, road: Roadmap) -> Plan | None:
        lower = float(SEGMENT_COST[s.metric](W[-1] - W[0]))
        W = shortcut(cs, W, s.metric, s.margin, s.tau0)
        if W is None:
            return None
        W, rounds = _tighten_rounds(cs, W, s, lower)
        stages = ("roadmap", "shortcuts", f"{rounds} tightening round(s)")
        if s.metric == "time" and PATH_COST[s.metric](W) > (1 + s.tol) * lower:
            W, used = _scp_polish(cs, W, s, road)
            stages += ("SCP",) if used else ()
        # the length is at most this times the optimum
        return Plan(W, stages, {"bound": PATH_COST[s.metric](W) / lower}, certified=True)

    def plan(self, cs: CSpace, S, G, s: PlannerSettings, road: Roadmap | None) -> Plan | None:
        if cs.objects:
            return None
        road = DEFAULT_ROADMAPS.get(cs.hand) if road is None else road
        # screened connections first; when one fails its proof, certify them all
        for certify in (False, True):
            W = road.query(S, G, s.metric, k=s.neighbours, shorten=False, certify=certify)
            if W is None:
                continue
            p = self._polish(cs, W, s, road)
            if p is not None:
                return p
        return None


class RoadmapPlanner:
    """``method="roadmap"``: the roadmap query with certified line of sight alone."""

    name = "roadmap"
    tries_straight = True
    fallback = "shortcut"

    def plan(self, cs: CSpace, S, G, s: PlannerSettings, road: Roadmap | None) -> Plan | None:
        if cs.objects:
            return None
        road = DEFAULT_ROADMAPS.get(cs.hand) if road is None else road
        W = road.query(S, G, s.metric, k=s.neighbours)
        if W is None or not certify_path(cs, W, s.margin):
            return None  # the roadmap was certified at its own margin
        return Plan(W, ("roadmap",), certified=True)


class ShortcutPlanner:
    """``method="shortcut"``: the thesis's path or the best one-waypoint detour,
    relaxed (:func:`.shorten.relax`), then optimised by the SCP schedules."""

    name = "shortcut"
    tries_straight = True
    fallback = None

    def plan(self, cs: CSpace, S, G, s: PlannerSettings, road: Roadmap | None) -> Plan:
        cost = PATH_COST[s.metric]
        W, info = thesis_plan(cs, S, G, s.tau0, s.tau1, s.margin)
        V = via_point(cs, S, G, s.metric, s.margin)
        cands = [] if W is None else [("thesis", W)]
        if V is not None:
            cands.append(("via point", [S, V, G]))
        if not cands:
            raise _no_path(S, G)
        best = None
        for name, C in cands:
            R = relax(cs, C, s.metric, s.tau0, s.margin) if len(C) > 2 else C
            c = cost(np.array(R))
            if best is None or c < best[0]:
                best = (c, R, name)
        c_best, R, name = best
        W, used = R, False
        if s.optimize:  # each schedule from the relaxed path; the best certified result
            for sch in s.shortcut_scp:
                Wo = optimize_path(cs, R, s.metric, s.tau0, s.margin, n=sch.n, iters=sch.iters,
                                   rho=sch.rho)
                c = cost(np.asarray(Wo))
                if c < c_best - 1e-12:
                    c_best, W, used = c, list(Wo), True
        info = {k: v for k, v in info.items() if k != "stage"}
        return Plan(np.array(W), (f"relaxed {name}",) + (("SCP",) if used else ()), info,
                    lengths=True)


class ThesisPlanner:
    """``method="thesis"``: the thesis's planner as published (:mod:`.thesis`)."""

    name = "thesis"
    tries_straight = False
    fallback = None

    def plan(self, cs: CSpace, S, G, s: PlannerSettings, road: Roadmap | None) -> Plan:
        W, info = thesis_plan(cs, S, G, s.tau0, s.tau1, s.margin)
        if W is None:
            raise _no_path(S, G, info.get("stage"))
        stage = info["stage"]
        info = {k: v for k, v in info.items() if k != "stage"}
        return Plan(np.array(W), (stage,), info, lengths=True)


#: The strategies by ``method`` name (None is ``"best"``).
PLANNERS = {p.name: p() for p in (DefaultPlanner, RoadmapPlanner, ShortcutPlanner,
                                  ThesisPlanner)}
