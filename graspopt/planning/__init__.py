"""Self-collision-free finger paths in the joint cube, certified.

``plan_path(hand, start, goal, method=None, metric="euclidean")``:

- ``method=None`` (default, ``"best"``): the straight line when it is
  certified free; otherwise a query of a roadmap precomputed once per hand
  (:mod:`.roadmap`), then polished: the Halton roadmap and a rubber-band
  relaxation for ``metric="euclidean"``; the 26-neighbour lattice (24^3)
  and sequential convex programming (an LP) for ``metric="time"``. With objects in the workspace the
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
from .path import Path, euclidean_length, linf_length
from .roadmap import lattice_roadmap, roadmap
from .shorten import relax, via_point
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


def plan_path(hand: MDH, start: object, goal: object, method: str | None = None,
              metric: str = "euclidean", objects=(), tau0: float = 1e-3, tau1: float = 2e-3,
              margin: float = 1e-4, optimize: bool = True) -> Path:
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
        Polish blocked-line paths by sequential convex programming (LP for
        the time metric, SOCP for the Euclidean one; :mod:`.optimize`).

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
        if m == "best" and metric == "time":
            # the 26-neighbour lattice is the L-infinity metric's natural graph: its paths
            # seed the LP in the right homotopy (the Halton roadmap's do not, always)
            W = lattice_roadmap(hand, 24).query(S, G, metric, shorten=False)
        else:
            W = roadmap(hand).query(S, G, metric)
        if W is not None:
            info = {"stage": "roadmap"}
            if m == "best" and len(W) > 2:
                cost = euclidean_length if metric == "euclidean" else linf_length
                if metric == "euclidean":
                    W2 = relax(cs, W, metric, tau0, margin, iters=20)
                else:
                    W2 = optimize_path(cs, W, metric, tau0, margin, n=64, iters=40, rho=0.3)
                if cost(np.asarray(W2)) < cost(np.asarray(W)) or \
                        not certify_path(cs, np.asarray(W), margin):
                    W = W2
                    info["stage"] += " + " + ("relaxation" if metric == "euclidean" else "SCP")
            W = np.asarray(W)
            if certify_path(cs, W, margin):
                info["time"] = time.perf_counter() - t0
                return Path.of(W, m, metric, margin, info)
    if m in ("best", "roadmap"):
        m = "shortcut"  # objects in the workspace, or the roadmap could not connect
    W, info = thesis_plan(cs, S, G, tau0, tau1, margin)
    if m == "shortcut":
        cost = euclidean_length if metric == "euclidean" else linf_length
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
