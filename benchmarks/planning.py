"""Finger paths: planning time and path lengths against grid-search optima.

Query sets: the fixed set, the canonical pair (0, 0, 0) -> far corner of the
cube (its straight line passes through the triple-collision point) and 50
random start/goal pairs out of collision (seed 0); and a fresh set drawn
anew on every run, 41 random pairs from a seed taken from the clock (printed;
``--seed N`` redraws a run's set), so that the planner is not tuned to the
fixed one. The fresh set's reference optima are computed in the run. For each method (graspopt's
default, shortening the Euclidean or the time length, and the thesis's
planner), the planning time (certification included), the Euclidean and the
L-infinity length, as ratios to reference optima: a Dijkstra search on a
48^3 grid of the cube (26-neighbour moves, nodes in collision removed), its
path then shortened by certified line of sight in the same metric. The
references are computed once and stored in
``benchmarks/results/planning_reference.json``; ``--recompute`` redoes them.
OMPL (``pip install ompl``, an optional benchmark dependency) runs
RRT-Connect and RRT* (0.5 s budget) with its path simplifier on the same
queries when installed; its paths are then checked with graspopt's
certifier (OMPL itself only samples motions).

Run: ``python benchmarks/planning.py [--out FILE] [--recompute] [--seed N]``.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path as FsPath

import numpy as np
from common import script_main
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

import graspopt as go
from graspopt.planning import CSpace
from graspopt.planning.path import euclidean_length, linf_length
from graspopt.planning.roadmap import TABLE_AFTER, Roadmap, lattice_roadmap, roadmap
from graspopt.planning.shorten import line_of_sight

H = go.MDH.thesis()
LO, HI = H.joint_limits
REF = FsPath(__file__).parent / "results" / "planning_reference.json"
REPEATS = 3  # runs per query; the per-query median is what is reported


def queries(k=50, seed=0, canonical=True):
    rng = np.random.default_rng(seed)
    out = [(np.full(3, LO), np.full(3, HI))] if canonical else []
    while len(out) < k + canonical:
        a, b = rng.uniform(LO, HI, (2, 3))
        if min(go.self_collision_clearance(H, a), go.self_collision_clearance(H, b)) > 2e-3:
            out.append((a, b))
    return out


def grid_reference(pairs, n=48):
    cs = CSpace(H)
    g = np.linspace(LO, HI, n)
    P = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    free = cs.clearance(P) > 0
    idx = np.arange(n**3).reshape(n, n, n)
    rows, cols, we, wl = [], [], [], []
    for d in [(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)
              if (i, j, k) > (0, 0, 0)]:
        sl_a = tuple(slice(max(0, -x), n - max(0, x)) for x in d)
        sl_b = tuple(slice(max(0, x), n - max(0, -x)) for x in d)
        a, b = idx[sl_a].ravel(), idx[sl_b].ravel()
        ok = free[a] & free[b]
        # the segment's midpoint must be free too
        ok &= cs.clearance(0.5 * (P[a] + P[b])) > 0
        a, b = a[ok], b[ok]
        step = np.abs(np.array(d)) * (g[1] - g[0])
        rows += [a, b]
        cols += [b, a]
        we += [np.full(2 * len(a), np.linalg.norm(step))]
        wl += [np.full(2 * len(a), step.max())]
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    out = []
    for metric, w in (("euclidean", np.concatenate(we)), ("time", np.concatenate(wl))):
        Gm = coo_matrix((w, (rows, cols)), shape=(n**3, n**3)).tocsr()
        cost = euclidean_length if metric == "euclidean" else linf_length
        for qi, (S, Gq) in enumerate(pairs):
            near = lambda x: int(np.argmin(np.where(free, np.abs(P - x).max(1), np.inf)))  # noqa
            s, t = near(S), near(Gq)
            dist, pred = dijkstra(Gm, indices=s, return_predecessors=True)
            path = [t]
            while path[-1] != s and path[-1] >= 0:
                path.append(pred[path[-1]])
            W = [S] + [P[i] for i in path[::-1]] + [Gq]
            W = line_of_sight(cs, W, 0.0)
            if len(out) <= qi:
                out.append({})
            out[qi][metric] = cost(np.array(W))
    return out


def ompl_planner(name: str, budget: float = 0.5):
    """A function (S, G) -> waypoints or None, using OMPL's planner ``name``."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    try:
        ou.setLogLevel(ou.LogLevel.LOG_NONE)
    except AttributeError:
        pass
    cs = CSpace(H)

    def plan(S, G):
        space = ob.RealVectorStateSpace(3)
        b = ob.RealVectorBounds(3)
        b.setLow(LO)
        b.setHigh(HI)
        space.setBounds(b)
        ss = og.SimpleSetup(space)

        def valid(st):
            return bool(cs.clearance(np.array([st[0], st[1], st[2]])) > 1e-4)

        try:
            ss.setStateValidityChecker(ob.StateValidityCheckerFn(valid))
        except AttributeError:
            ss.setStateValidityChecker(valid)
        a, g = space.allocState(), space.allocState()
        for k in range(3):
            a[k], g[k] = float(S[k]), float(G[k])
        ss.setStartAndGoalStates(a, g)
        si = ss.getSpaceInformation()
        ss.setPlanner(og.RRTConnect(si) if name == "RRTConnect" else og.RRTstar(si))
        if not ss.solve(budget):
            return None
        ss.simplifySolution()
        p = ss.getSolutionPath()
        return np.array([[p.getState(i)[k] for k in range(3)] for i in range(p.getStateCount())])

    return plan


ROWS = {"default, metric=euclidean": dict(method=None, metric="euclidean"),
        "default, metric=time": dict(method=None, metric="time"),
        "roadmap only, metric=euclidean": dict(method="roadmap", metric="euclidean"),
        "shortcut (thesis + relax + SCP), euclidean": dict(method="shortcut",
                                                           metric="euclidean"),
        "shortcut (thesis + relax + SCP), time": dict(method="shortcut", metric="time"),
        "thesis": dict(method="thesis", metric="euclidean")}
FRESH_ROWS = ("default, metric=euclidean", "default, metric=time",
              "roadmap only, metric=euclidean")
HEADER = ["| method | success | median ms (all) | median ms (blocked) | median ms (free) | "
          "Euclidean / optimum (median, max, blocked) | L-inf / time optimum (median, max, "
          "blocked) | canonical: Euclidean, L-inf (rad) |", "|---|---|---|---|---|---|---|---|"]


def _median_ms(t):
    return f"{statistics.median(t) * 1e3:.2f}" if t else "-"


def measure(pairs, ref, blocked, plan, repeats=REPEATS):
    """Per-query median times of ``plan(S, G) -> (waypoints, info) or None`` and length
    ratios to the reference optima on the blocked queries."""
    m = {"all": [], "blocked": [], "free": [], "re": [], "rl": [], "ok": 0, "scp": [],
         "canon": ("-", "-"), "cert": 0}
    for qi, ((a, b), r) in enumerate(zip(pairs, ref, strict=True)):
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            out = plan(a, b)
            times.append(time.perf_counter() - t0)
        if out is None:
            continue
        W, info = out
        dt = statistics.median(times)
        m["ok"] += 1
        m["cert"] += go.planning.certify_path(CSpace(H), W, 0.0)
        m["all"].append(dt)
        m["blocked" if blocked[qi] else "free"].append(dt)
        if blocked[qi]:
            m["scp"].append(("SCP" in info.get("stage", ""), dt))
            m["re"].append(euclidean_length(W) / r["euclidean"])
            m["rl"].append(linf_length(W) / r["time"])
        if qi == 0:
            m["canon"] = (f"{euclidean_length(W):.3f}", f"{linf_length(W):.3f}")
    return m


def row(name, m, n, canonical=True):
    re, rl = m["re"] or [np.nan], m["rl"] or [np.nan]
    canon = f"{m['canon'][0]}, {m['canon'][1]}" if canonical else "-"
    return (f"| {name} | {m['ok']}/{n} | {_median_ms(m['all'])} | {_median_ms(m['blocked'])} | "
            f"{_median_ms(m['free'])} | {statistics.median(re):.3f}, {max(re):.3f} | "
            f"{statistics.median(rl):.3f}, {max(rl):.3f} | {canon} |")


def graspopt_plan(kw):
    def plan(a, b):
        try:
            p = go.plan_path(H, a, b, **kw)
        except go.PlanningError:
            return None
        return p.waypoints, p.info
    return plan


def scp_lines(results):
    lines = []
    for name in ("default, metric=euclidean", "default, metric=time"):
        fast = [t for used, t in results[name]["scp"] if not used]
        slow = [t for used, t in results[name]["scp"] if used]
        part = f"{len(fast)} of {len(fast) + len(slow)} blocked queries without SCP"
        if fast:
            part += f" (median {statistics.median(fast) * 1e3:.2f} ms)"
        if slow:
            part += f", {len(slow)} with it (median {statistics.median(slow) * 1e3:.1f} ms)"
        lines += ["", f"{name}: {part}."]
    return lines


def fixed_set(recompute: bool):
    pairs = queries()
    if recompute or not REF.exists():
        t0 = time.perf_counter()
        ref = grid_reference(pairs)
        REF.write_text(json.dumps({"grid": 48, "seconds": time.perf_counter() - t0,
                                   "queries": [{"start": a.tolist(), "goal": b.tolist(), **r}
                                               for (a, b), r in zip(pairs, ref, strict=True)]},
                                  indent=1))
    return pairs, json.loads(REF.read_text())["queries"]


def build_times():
    """Build times of the roadmaps (once per hand, not per query); then the cached
    roadmaps are made ready, tables and lattice, before any query is timed."""
    t0 = time.perf_counter()
    fresh = Roadmap(H)
    t_road = time.perf_counter() - t0
    t0 = time.perf_counter()
    fresh.precompute("euclidean")
    fresh.precompute("time")
    t_apsp = time.perf_counter() - t0
    t0 = time.perf_counter()
    Roadmap(H, lattice=24)
    t_lat = time.perf_counter() - t0
    del fresh
    for metric in ("euclidean", "time"):
        roadmap(H).precompute(metric)
    lattice_roadmap(H, 24)
    return t_road, t_apsp, t_lat


def run(recompute: bool, seed: int | None) -> str:
    pairs, ref = fixed_set(recompute)
    cs = CSpace(H)
    blocked = [not go.planning.certify_path(cs, [a, b], 1e-4) for a, b in pairs]
    t_road, t_apsp, t_lat = build_times()
    load = os.getloadavg()[0]
    lines = ["# Finger paths: planning time and lengths against grid optima", "",
             f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} "
             f"cores, load average {load:.1f} at the start; fixed set: "
             f"{len(pairs)} queries (canonical + 50 random), {sum(blocked)} with a blocked "
             "straight line; reference optima: 48^3 grid Dijkstra + certified line of sight, "
             "stored in planning_reference.json.", "", *HEADER]
    results = {}
    for name, kw in ROWS.items():
        results[name] = measure(pairs, ref, blocked, graspopt_plan(kw))
        lines.append(row(name, results[name], len(pairs)))
    try:
        import ompl  # noqa: F401
    except ImportError:
        lines.append("| OMPL | not installed | | | | | | |")
    else:
        for oname in ("RRTConnect", "RRTstar"):
            plan = ompl_planner(oname)
            m = measure(pairs, ref, blocked, lambda a, b, p=plan: (None if (W := p(a, b)) is None
                                                                   else (W, {})),
                        REPEATS if oname == "RRTConnect" else 1)
            lines.append(row(f"OMPL {oname} + simplifier ({m['cert']} certified)", m,
                             len(pairs)))
    lines += scp_lines(results)
    lines += fresh_set(seed)
    lines += ["", f"Load average {os.getloadavg()[0]:.1f} at the end: on a busy machine every time "
              "above grows, the solver-bound rows (SCP) most."]
    c = ref[0]
    lines += ["", f"Times are per-query medians of {REPEATS} runs (RRT* once: it spends its "
              "0.5 s budget), then the median over queries. The default's roadmaps are built "
              f"once per hand and cached: 3,000 Halton nodes with 16 neighbours in "
              f"{t_road * 1e3:.0f} ms, its all-pairs tables (both metrics) in {t_apsp:.1f} s "
              "(rows computed as queries need them, all at once by `precompute` or at the "
              f"{TABLE_AFTER}th query needing rows: here before timing except on the new "
              "roadmap's row; answers do not depend on it), and the 24^3 lattice with 26 "
              f"neighbours (seeds for the time metric's SCP) in {t_lat * 1e3:.0f} ms; every "
              "edge certified."]
    lines += ["", f"Canonical pair references: Euclidean {c['euclidean']:.3f} rad, time "
              f"{c['time']:.3f} rad (straight line: {np.linalg.norm(pairs[0][1] - pairs[0][0]):.3f}"
              f", {np.abs(pairs[0][1] - pairs[0][0]).max():.3f}, through the obstacle).",
              "Targets for the default method: 100% success, median planning time under 1 ms "
              "on any mix of queries (so on the blocked and on the free ones), Euclidean within "
              "5% and L-inf within 2% of the optima.", ""]
    return "\n".join(lines)


def fresh_set(seed: int | None) -> list:
    """The fresh random set: drawn from ``seed`` (default: the clock), optima computed."""
    if seed is None:
        seed = time.time_ns() % 2**32
    pairs = queries(41, seed, canonical=False)
    cs = CSpace(H)
    blocked = [not go.planning.certify_path(cs, [a, b], 1e-4) for a, b in pairs]
    t0 = time.perf_counter()
    ref = grid_reference(pairs)
    t_ref = time.perf_counter() - t0
    lines = ["", f"## Fresh set: 41 random pairs, seed {seed} (`--seed {seed}` redraws it)", "",
             f"{sum(blocked)} with a blocked straight line; reference optima computed in this "
             f"run ({t_ref:.1f} s).", "", *HEADER]
    results = {}
    for name in FRESH_ROWS:
        results[name] = measure(pairs, ref, blocked, graspopt_plan(ROWS[name]))
        lines.append(row(name, results[name], len(pairs), canonical=False))
    # a caller without precompute: a new roadmap, each query timed on its first run
    cold = Roadmap(H)
    m = measure(pairs, ref, blocked, graspopt_plan(dict(metric="euclidean", roadmap=cold)), 1)
    lines.append(row("default, metric=euclidean, new roadmap, first run of each query", m,
                     len(pairs), canonical=False))
    slow = sorted(m["all"])[-3:]
    return lines + scp_lines(results) + [
        "", "New roadmap: its rows are computed as queries need them and the "
        f"{TABLE_AFTER}th query needing rows fills the table; the three slowest first runs "
        f"took {', '.join(f'{t * 1e3:.0f}' for t in slow)} ms."]


def main(argv=None) -> int:
    return script_main(__doc__, run, [("--recompute", {"action": "store_true"}),
                                      ("--seed", {"type": int, "default": None,
                                                  "help": "seed of the fresh query set"})],
                       argv)


if __name__ == "__main__":
    sys.exit(main())
