"""Self-collision-free finger paths in the joint cube, certified.

``plan_path(hand, start, goal, method=None, metric="euclidean")``:

- ``method=None`` (default, ``"best"``): the straight line when it is
  certified free; otherwise a roadmap precomputed once per hand
  (:mod:`.roadmap`: Halton nodes, all-pairs rows per metric), its path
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

Each is a strategy of :mod:`.planners` run with one frozen
:class:`.settings.PlannerSettings`; the roadmap is an object the caller may
own (``roadmap=``), else the one of :data:`.roadmap.DEFAULT_ROADMAPS`.

Joint angles are taken modulo ``2 pi`` into the joint range
``[gamma / 2, 2 pi - gamma / 2]``: ``start`` and ``goal`` are wrapped there,
every returned waypoint lies there, and no segment crosses the index pin
(certification refuses such segments). Every returned path is certified
collision-free (:mod:`.certify`); where none is found,
:class:`graspopt.PlanningError`.
"""

from __future__ import annotations

import time

import numpy as np

from .._validate import as_array
from ..errors import InvalidInputError, PlanningError
from ..hand import MDH
from . import _fast
from .certify import certify_path, certify_segments
from .cspace import CSpace, self_collision_clearance
from .path import Path, euclidean_length, linf_length
from .planners import PLANNERS, Plan
from .roadmap import Roadmap, RoadmapCache
from .settings import METRICS, PlannerSettings, Schedule  # noqa: F401 (METRICS: kept here)
from .thesis import OCTANT_DIRECTIONS

__all__ = ["CSpace", "OCTANT_DIRECTIONS", "Path", "PlannerSettings", "Roadmap", "RoadmapCache",
           "Schedule", "certify_path", "plan_path", "plan_paths", "self_collision_clearance"]

METHODS = tuple(PLANNERS)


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


def _ends(cs: CSpace, start: object, goal: object, margin: float):
    """Start and goal wrapped into the joint range and checked out of collision."""
    S, G = cs.wrap(start, "start"), cs.wrap(goal, "goal")
    for name, p in (("start", S), ("goal", G)):
        c = float(cs.clearance(p))
        if c <= margin:
            raise PlanningError(f"{name} {np.round(p, 4)} is in collision (clearance "
                                f"{c * 1e3:.2f} mm <= margin {margin * 1e3:.2f} mm)")
    why = _blocked_by_objects(cs, S, G)
    if why:
        raise PlanningError(why)
    return S, G


def _roadmap_for(hand: MDH, road: object) -> Roadmap | None:
    if road is None:
        return None  # the planners that need one take the hand's from DEFAULT_ROADMAPS
    if not isinstance(road, Roadmap):
        raise InvalidInputError(f"roadmap must be a graspopt.planning.Roadmap or None, got "
                                f"{type(road).__name__}")
    if road.hand != hand:
        raise InvalidInputError("roadmap was built for another hand: build Roadmap(hand)")
    return road


def _run(cs: CSpace, S, G, method: str, s: PlannerSettings, road) -> tuple[str, Plan]:
    """The strategy ``method``, then its fallbacks, until one returns a plan."""
    name = method
    first = PLANNERS[name]
    if first.tries_straight and certify_segments(cs, S[None], G[None], s.margin)[0]:
        return name, Plan(np.array([S, G]), ("straight",), certified=True)
    while True:
        planner = PLANNERS[name]
        plan = planner.plan(cs, S, G, s, road)
        if plan is not None:
            return name, plan
        if planner.fallback is None:
            raise PlanningError(f"no certified path from {np.round(S, 3)} to {np.round(G, 3)}")
        name = planner.fallback


def plan_path(hand: MDH, start: object, goal: object, method: str | None = None,
              metric: str = "euclidean", objects=(), tau0: float = 1e-3, tau1: float = 2e-3,
              margin: float = 1e-4, optimize: bool = True, tol: float | None = None,
              roadmap: Roadmap | None = None, settings: PlannerSettings | None = None) -> Path:
    """A certified collision-free path of the joints from ``start`` to ``goal``.

    Parameters
    ----------
    hand : MDH
    start, goal : array_like, shape (3,)
        Joint angles (rad), out of collision; taken modulo ``2 pi`` into the joint
        range ``[gamma / 2, 2 pi - gamma / 2]`` (the path starts and ends at the
        wrapped angles).
    method : {None, "best", "roadmap", "shortcut", "thesis"}
        See the module docstring; ``None`` is the best planner (``"best"``).
    metric : {"euclidean", "time"}
        What the planner shortens (the thesis's planner ignores it).
    objects : sequence of polygons
        Obstacles fixed in the palm frame (m) for the fingertip discs; ``()`` for none.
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
        0.05 for the Euclidean metric, 0.02 for time; 0 runs every round of the
        schedule (no early stop). ``info["bound"]`` reports the proven ratio.
    roadmap : Roadmap, optional
        The roadmap to query (built for ``hand``); default: the hand's roadmap in
        :data:`graspopt.planning.roadmap.DEFAULT_ROADMAPS`. Answers do not depend on
        which roadmap object is used or what it answered before.
    settings : PlannerSettings, optional
        All of ``metric, tau0, tau1, margin, optimize, tol`` and the planners'
        schedules at once; when given, those keyword arguments are ignored.

    Raises
    ------
    InvalidInputError
        Malformed arguments (shapes, NaN, unknown names, negative tolerances).
    PlanningError
        Start or goal behind the index pin or in collision, or no certified path.
    """
    if method is None and roadmap is None and settings is None and type(objects) is tuple \
            and not objects:  # the plain call: the leanest fast path
        p = _fast.plan_plain(hand, start, goal, metric, tau0, tau1, margin, optimize, tol)
    else:
        s = _fast.settings_of(metric, tau0, tau1, margin, optimize, tol, settings)
        p = _fast.plan_fast(hand, start, goal, method, s, objects, roadmap)
    if p is not None:
        return p
    return _plan_general(hand, start, goal, method, metric, objects, tau0, tau1, margin,
                         optimize, tol, roadmap, settings)


def _pairs(x: object, name: str) -> np.ndarray:
    """``x`` as contiguous finite float joint angles (n, 3) (rad), or InvalidInputError."""
    return np.ascontiguousarray(as_array(f"{name} (joint angles, rad)", x, (None, 3)))


def plan_paths(hand: MDH, starts: object, goals: object, method: str | None = None,
               metric: str = "euclidean", objects=(), tau0: float = 1e-3, tau1: float = 2e-3,
               margin: float = 1e-4, optimize: bool = True, tol: float | None = None,
               roadmap: Roadmap | None = None, settings: PlannerSettings | None = None,
               errors: str = "raise") -> list:
    """Certified paths for many start/goal pairs in one call: ``plan_path`` of each.

    Each path equals ``plan_path(hand, starts[i], goals[i], ...)`` with the same
    arguments (the same waypoints, lengths, method and stage; ``info["time"]`` is the
    query's share of the call). Plain default-planner queries are answered together
    by one compiled call; the others (objects, another method, the time metric's SCP
    polish, ...) one at a time by the general code.

    Parameters
    ----------
    hand : MDH
    starts, goals : array_like, shape (n, 3)
        Joint angles (rad), finite; each row as ``start`` and ``goal`` of
        :func:`plan_path`.
    method, metric, objects, tau0, tau1, margin, optimize, tol, roadmap, settings
        As :func:`plan_path`, for every query.
    errors : {"raise", "none"}
        A query without a certified path (or with a start or goal in collision or
        behind the index pin): raise its ``PlanningError`` (naming the query), or put
        None in its place.

    Returns
    -------
    list of Path (or None with ``errors="none"``), length n

    Raises
    ------
    InvalidInputError
        Malformed arguments (as :func:`plan_path`; ``starts``, ``goals`` not finite
        (n, 3) arrays of the same n; ``errors`` not one of the two).
    PlanningError
        With ``errors="raise"``: the first query without a certified path.
    """
    if not isinstance(errors, str) or errors not in ("raise", "none"):
        raise InvalidInputError(f"errors must be 'raise' or 'none', got {errors!r:.60}")
    A, B = _pairs(starts, "starts"), _pairs(goals, "goals")
    if A.shape != B.shape:
        raise InvalidInputError(f"starts and goals must have the same shape, got {A.shape} "
                                f"and {B.shape}")
    s = _fast.settings_of(metric, tau0, tau1, margin, optimize, tol, settings)
    paths = _fast.plan_batch(hand, A, B, method, s, objects, roadmap) or [None] * len(A)
    for q, p in enumerate(paths):
        if p is not None:
            continue
        try:
            paths[q] = _plan_general(hand, A[q], B[q], method, metric, objects, tau0, tau1,
                                     margin, optimize, tol, roadmap, settings)
        except PlanningError as e:
            if errors == "raise":
                raise PlanningError(f"query {q}: {e}") from e
    return paths


def _plan_general(hand, start, goal, method, metric, objects, tau0, tau1, margin, optimize,
                  tol, roadmap, settings) -> Path:
    """:func:`plan_path` by the strategies of :mod:`.planners` (any query; validates
    every argument)."""
    if method is not None and (not isinstance(method, str) or method not in METHODS):
        raise InvalidInputError(f"unknown planner {method!r:.60}; choose None or one of "
                                f"{METHODS}")
    if settings is None:
        settings = PlannerSettings(metric=metric, tau0=tau0, tau1=tau1, margin=margin,
                                   tol=tol, optimize=optimize)
    elif not isinstance(settings, PlannerSettings):
        raise InvalidInputError(f"settings must be a PlannerSettings, got "
                                f"{type(settings).__name__}")
    cs = CSpace(hand, objects)
    S, G = _ends(cs, start, goal, settings.margin)
    road = _roadmap_for(hand, roadmap)
    t0 = time.perf_counter()
    name, plan = _run(cs, S, G, method or "best", settings, road)
    W = plan.waypoints
    if not plan.certified and not certify_path(cs, W, settings.margin):
        raise PlanningError("the planner's path could not be certified collision-free")
    info = {"stage": " + ".join(plan.stages), **plan.info, "time": time.perf_counter() - t0}
    if plan.lengths:
        info["euclidean"] = euclidean_length(W)
        info["linf"] = linf_length(W)
    return Path.of(W, name, settings.metric, settings.margin, info)
