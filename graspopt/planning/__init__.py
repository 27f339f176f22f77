"""Self-collision-free finger paths in the joint cube, certified.

``plan_path(hand, start, goal, method=None, metric="euclidean")``:

- ``method=None`` (default, ``"best"``): the straight line when it is
  certified free; otherwise a roadmap precomputed once per hand
  (:mod:`.roadmap`: Halton nodes, an all-pairs table per metric), its path
  shortened by certified shortcuts and rounds of bisection and coordinate
  descent (:func:`.shorten.tighten`) until the length is proven within
  ``tol`` of the optimum by the straight-line lower bound (three rounds at
  most); for ``metric="time"`` paths still not proven within ``tol``,
  sequential convex programming (an LP, :mod:`.optimize`) seeded by that
  path and by a 26-neighbour lattice's. With objects in the workspace the
  roadmap does not apply and ``"shortcut"`` is used;
- ``method="roadmap"``: the roadmap query alone (fastest);
- ``method="shortcut"``: the thesis's path (or a one-waypoint detour)
  relaxed and optimised (:mod:`.shorten`, :mod:`.optimize`);
- ``method="thesis"``: the thesis's planner as published (:mod:`.thesis`).

Every returned path is certified collision-free (:mod:`.certify`); where
none is found, :class:`graspopt.PlanningError`.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import InvalidInputError, PlanningError
from ..hand import MDH
from .certify import certify_path, certify_segments
from .cspace import CSpace, self_collision_clearance
from .optimize import optimize_path
from .path import PATH_COST, SEGMENT_COST, Path, euclidean_length, linf_length
from .roadmap import lattice_roadmap, roadmap
from .shorten import bisect, relax, shortcut, tighten, via_point
from .thesis import OCTANT_DIRECTIONS, thesis_plan

__all__ = ["CSpace", "OCTANT_DIRECTIONS", "Path", "certify_path", "plan_path",
           "self_collision_clearance"]

METHODS = ("best", "roadmap", "shortcut", "thesis")
METRICS = ("euclidean", "time")


def _blocked_by_objects(cs: CSpace, S: np.ndarray, G: np.ndarray) -> str | None:
    """An object blocks a finger's own sweep between start and goal (no way round)."""
    if not cs.objects:
        return None
    for k in range(3):
        a, b = sorted((S[k], G[k]))
        t = np.linspace(a, b, 721)
        th = np.tile(S, (len(t), 1))
        th[:, k] = t
        d = cs.object_clearance(th)[:, k]
        if np.any(d <= 0):
            return f"finger {k} would have to pass through the object between its start and goal"
    return None


def _polish(cs: CSpace, W: np.ndarray, metric: str, margin: float, tau0: float, tol: float,
            info: dict):
    """Shorten a certified roadmap path; returns a certified path and ``info``.

    Shortcuts (:func:`.shorten.shortcut`), then rounds of bisection, coordinate
    descent (:func:`.shorten.tighten`) and shortcuts until the length is proven within
    ``tol`` of the optimum (against the straight-line lower bound), a round gains less
    than 1% or three rounds are done; for the time metric, sequential convex
    programming (seeded by this path and by the lattice's) when still not proven
    within ``tol``. Screens keep ``tau0`` of clearance, so that nothing grazes the
    obstacle and the proofs stay shallow.
    """
    S, G = W[0], W[-1]
    cost = PATH_COST[metric]
    lower = float(SEGMENT_COST[metric](G - S))
    W = shortcut(cs, W, metric, margin, tau0)
    if W is None:
        return None, info
    rounds, before = 0, np.inf
    while rounds < 3 and cost(W) > (1 + tol) * lower and cost(W) < (1 - 0.01) * before:
        before = cost(W)
        W2 = shortcut(cs, tighten(cs, bisect(W), metric, tau0), metric, margin, tau0)
        rounds += 1
        if W2 is None or cost(W2) >= before:
            break
        W = W2
    info["stage"] += f" + shortcuts + {rounds} tightening round(s)"
    if metric == "time" and cost(W) > (1 + tol) * lower:
        seeds = [W, lattice_roadmap(cs.hand, 24).query(S, G, metric, shorten=False)]
        for seed in seeds:
            if seed is None:
                continue
            Wo = np.asarray(optimize_path(cs, seed, metric, tau0, margin, n=64, iters=40,
                                          rho=0.3))
            # the seed itself comes back when no step helps: prove it at this margin
            if cost(Wo) < cost(W) - 1e-12 and certify_path(cs, Wo, margin):
                W = Wo
                info["stage"] = info["stage"].split(" + SCP")[0] + " + SCP"
    info["bound"] = cost(W) / lower  # the length is at most this times the optimum
    return W, info


def plan_path(hand: MDH, start: object, goal: object, method: str | None = None,
              metric: str = "euclidean", objects=(), tau0: float = 1e-3, tau1: float = 2e-3,
              margin: float = 1e-4, optimize: bool = True, tol: float | None = None) -> Path:
    """A certified collision-free path of the joints from ``start`` to ``goal``.

    Parameters
    ----------
    hand : MDH
    start, goal : array_like, shape (3,)
        Joint angles (rad) inside the joint range and out of collision.
    method : {None, "best", "roadmap", "shortcut", "thesis"}
        See the module docstring; ``None`` is the best planner (``"best"``).
    metric : {"euclidean", "time"}
        What the planner shortens (the thesis's planner ignores it).
    objects : sequence of polygons
        Obstacles fixed in the palm frame (m) for the fingertip discs.
    tau0, tau1 : float
        Paddings of the obstacles ``O'`` and ``O''`` (m).
    margin : float
        Clearance (m) every returned segment is proven to keep.
    optimize : bool
        ``method="shortcut"``: polish by sequential convex programming (LP for
        the time metric, SOCP for the Euclidean one; :mod:`.optimize`).
    tol : float, optional
        The default planner stops shortening once the length is proven within
        ``1 + tol`` of the optimum (by the straight-line lower bound); default
        0.05 for the Euclidean metric, 0.02 for time. ``info["bound"]`` reports
        the proven ratio.

    Raises
    ------
    PlanningError
        Start or goal out of range or in collision, or no certified path.
    """
    m = "best" if method is None else method
    if m not in METHODS:
        raise InvalidInputError(f"unknown planner {method!r}; choose None or one of {METHODS}")
    if metric not in METRICS:
        raise InvalidInputError(f"metric must be one of {METRICS}, got {metric!r}")
    if tol is None:
        tol = 0.05 if metric == "euclidean" else 0.02
    if not tol >= 0:
        raise InvalidInputError(f"tol must be >= 0, got {tol!r}")
    if not (0 <= margin < tau0 < tau1):
        raise InvalidInputError("need 0 <= margin < tau0 < tau1 (m)")
    cs = CSpace(hand, tuple(objects))
    S, G = cs.check(start, "start"), cs.check(goal, "goal")
    for name, p in (("start", S), ("goal", G)):
        if not hand.in_range(p):
            lo, hi = hand.joint_limits
            raise PlanningError(f"{name} {np.round(p, 4)} is outside the joint range "
                                f"[{lo:.4f}, {hi:.4f}] rad (behind the index pin)")
        c = float(cs.clearance(p))
        if c <= margin:
            raise PlanningError(f"{name} {np.round(p, 4)} is in collision (clearance "
                                f"{c * 1e3:.2f} mm <= margin {margin * 1e3:.2f} mm)")
    why = _blocked_by_objects(cs, S, G)
    if why:
        raise PlanningError(why)
    t0 = time.perf_counter()
    if m != "thesis" and certify_segments(cs, S[None], G[None], margin)[0]:
        return Path.of([S, G], m, metric, margin, {"stage": "straight",
                                                   "time": time.perf_counter() - t0})
    if m in ("best", "roadmap") and not cs.objects:
        road = roadmap(hand)
        if m == "best":  # the polish certifies the path it returns (or gives None)
            info = {"stage": "roadmap"}
            W = road.query(S, G, metric, shorten=False, certify=False)
            if W is not None:
                W, info = _polish(cs, W, metric, margin, tau0, tol, info)
            if W is None:  # a screened connection failed its proof: certify them all
                W = road.query(S, G, metric, shorten=False)
                if W is not None:
                    W, info = _polish(cs, W, metric, margin, tau0, tol, info)
        else:
            W = road.query(S, G, metric)
            if W is not None and not certify_path(cs, W, margin):
                W = None  # the roadmap was certified at its own margin
            info = {"stage": "roadmap"}
        if W is not None:
            info["time"] = time.perf_counter() - t0
            return Path.of(W, m, metric, margin, info)
    if m in ("best", "roadmap"):
        m = "shortcut"  # objects in the workspace, or the roadmap could not connect
    W, info = thesis_plan(cs, S, G, tau0, tau1, margin)
    if m == "shortcut":
        cost = PATH_COST[metric]
        V = via_point(cs, S, G, metric, margin)
        cands = [] if W is None else [("thesis", W)]
        if V is not None:
            cands.append(("via point", [S, V, G]))
        if not cands:
            raise PlanningError(f"no certified path from {np.round(S, 3)} to {np.round(G, 3)}")
        best = None
        for name, C in cands:
            R = relax(cs, C, metric, tau0, margin) if len(C) > 2 else C
            c = cost(np.array(R))
            if best is None or c < best[0]:
                best = (c, R, name)
        W = best[1]
        info["stage"] = f"relaxed {best[2]}"
        if optimize:
            # two resolutions of the waypoint chain; keep the better certified result
            for n, iters, rho in ((64, 60, 0.3), (96, 40, 0.5)):
                Wo = optimize_path(cs, W, metric, tau0, margin, n=n, iters=iters, rho=rho)
                c = cost(np.asarray(Wo))
                if c < best[0] - 1e-12:
                    best = (c, list(Wo), best[2])
                    info["stage"] = f"relaxed {best[2]} + SCP"
            W = best[1]
    elif W is None:
        raise PlanningError(f"no certified path from {np.round(S, 3)} to {np.round(G, 3)} "
                            f"({info.get('stage')})")
    W = np.array(W)
    if not certify_path(cs, W, margin):
        raise PlanningError("the planner's path could not be certified collision-free")
    info["time"] = time.perf_counter() - t0
    info["euclidean"] = euclidean_length(W)
    info["linf"] = linf_length(W)
    return Path.of(W, m, metric, margin, info)
