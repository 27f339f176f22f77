"""Certified finger paths: per-query latency and batched throughput against VAMP's.

Anchor: VAMP (Kavraki lab, 2024) plans in 35 us at the median on a 7-DOF arm on
one CPU core, its motions validated by sampling; the targets here are the
median certified query (default planner) at most 35 us, the queries whose
straight line is blocked at most 100 us at the median, and a batched call of at
least 10^4 certified paths per second. The claims are the ratios to these
anchors, measured in one run.

Query set: the fixed set of ``benchmarks/planning.py`` (the canonical pair and 50
random pairs, seed 0), free and blocked straight lines. Two codes in one process,
side by side query by query (each in its own block of runs, the blocks' order
alternated from query to query): today's code (``graspopt.planning._plan_general``, the
strategies of ``planners.py`` that ``plan_path`` ran before the fast path; the
one code every query not covered by the fast path still takes) and
``plan_path`` (the compiled fast path of ``_fast.py`` / ``_query.py``). For each
query the median of its block of ``REPEATS`` runs; then the median over queries.
Both answer with the same waypoints (checked here: lengths compared, and every
new path passes an independent dense check: fingertip centres from the hand's
parameters, every segment sampled every 0.5 mrad). Where the time goes: the
compiled call alone on the same queries (the rest is Python: argument checks,
building the Path).

Batched: ``go.plan_paths`` on ``BATCH`` random pairs out of collision (seed 1),
best of three calls, against ``plan_path`` one at a time on the same pairs.

Run: ``python benchmarks/path_latency.py [--out FILE] [--batch N]``.
"""

from __future__ import annotations

import os
import platform
import statistics
import sys
import time

import numpy as np
from common import script_main
from planning import queries

import graspopt as go
from graspopt.planning import CSpace, _fast, _plan_general, _query
from graspopt.planning.roadmap import roadmap

H = go.MDH.thesis()
LO, HI = H.joint_limits
REPEATS = 7
BATCH = 10_000
ANCHOR_ALL, ANCHOR_BLOCKED, ANCHOR_RATE = 35e-6, 100e-6, 1e4


def old_plan(metric):
    def plan(a, b):
        return _plan_general(H, a, b, None, metric, (), 1e-3, 2e-3, 1e-4, True, None, None,
                             None)
    return plan


def new_plan(metric):
    def plan(a, b):
        return go.plan_path(H, a, b, metric=metric)
    return plan


def kernel_call(metric):
    """The compiled call of the fast path alone, on prepared arguments."""
    s = _fast.settings_of(metric, 1e-3, 2e-3, 1e-4, True, None, None)
    road, (D, P, have), cst = _fast._prepared(H, None, (), s, None)
    grid = _fast.roadmap_constants(road)[2]
    io = np.empty(((10 + s.neighbours) // 3 + 256, 3))

    def call(a, b):
        return _query.plan_query(a, b, cst, grid, D, P, have, io)
    return call


def tips(theta):
    """Fingertip centres (..., 3, 2) from the hand's published parameters."""
    beta = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    phi = beta + np.asarray(theta)
    bx, by = H.axis_radius * np.cos(beta), H.axis_radius * np.sin(beta)
    return np.stack([bx + H.crank_length * np.cos(phi), by + H.crank_length * np.sin(phi)], -1)


def dense_ok(p, step=5e-4) -> bool:
    """Independent dense check: every segment sampled every ``step`` rad, the pair
    clearances above the certified margin, every raw joint value in range."""
    W = p.waypoints
    for a, b in zip(W[:-1], W[1:], strict=True):
        n = max(2, int(np.ceil(np.abs(b - a).max() / step)) + 1)
        P = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        if np.any((P < LO - 1e-12) | (P > HI + 1e-12)):
            return False
        c = tips(P)
        d = min(np.linalg.norm(c[:, i] - c[:, j], axis=1).min()
                for i, j in ((0, 1), (1, 2), (2, 0)))
        if d - 2 * H.tip_radius <= p.certified_margin:
            return False
    return True


def timed(f, a, b):
    t0 = time.perf_counter()
    out = f(a, b)
    return time.perf_counter() - t0, out


def block(f, a, b):
    """The median of ``REPEATS`` consecutive runs of ``f(a, b)`` (s), and its answer."""
    ts = []
    for _ in range(REPEATS):
        dt, out = timed(f, a, b)
        ts.append(dt)
    return statistics.median(ts), out


def measure(pairs, metric):
    """Per-query medians (s) of the old code, the new one and the compiled call alone,
    each in its own block of runs, the blocks' order alternated from query to query;
    and the two answers."""
    codes = (old_plan(metric), new_plan(metric), kernel_call(metric))
    rows = []
    for q, (a, b) in enumerate(pairs):
        got = {}
        for i in ((0, 1, 2) if q % 2 == 0 else (2, 1, 0)):
            got[i] = block(codes[i], a, b)
        rows.append((got[0][0], got[1][0], got[2][0], got[0][1], got[1][1]))
    return rows


def _us(t):
    return f"{t * 1e6:.1f}"


def latency_table(pairs, blocked, metric) -> list:
    rows = measure(pairs, metric)
    fast = [_uses_fast(metric, a, b) for a, b in pairs]
    lines = []
    for name, sel in (("all", [True] * len(pairs)), ("blocked", blocked),
                      ("free", [not x for x in blocked])):
        R = [r for r, k in zip(rows, sel, strict=True) if k]
        o = statistics.median(r[0] for r in R)
        n = statistics.median(r[1] for r in R)
        k = statistics.median(r[2] for r in R)
        anchor = {"all": ANCHOR_ALL, "blocked": ANCHOR_BLOCKED}.get(name)
        vs = f"{n / anchor:.2f} ({_us(anchor)} us)" if anchor else "-"
        lines.append(f"| {metric} | {name} ({len(R)}) | {_us(o)} | {_us(n)} | {_us(k)} | "
                     f"{o / n:.1f}x | {vs} |")
    rel = max(abs(r[4].length - r[3].length) / r[3].length for r in rows)
    reli = max(abs(r[4].linf_length - r[3].linf_length) / r[3].linf_length for r in rows)
    same = sum(np.array_equal(r[3].waypoints, r[4].waypoints) for r in rows)
    dense = sum(dense_ok(r[4]) for r in rows)
    notes = (f"{metric}: {same}/{len(rows)} new paths with the old waypoints bit for bit; "
             f"largest relative length difference {rel:.1e} (Euclidean), {reli:.1e} "
             f"(L-inf); {dense}/{len(rows)} new paths pass the independent dense check; "
             f"{sum(fast)}/{len(rows)} answered by the fast path.")
    return lines, notes


def _uses_fast(metric, a, b) -> bool:
    s = _fast.settings_of(metric, 1e-3, 2e-3, 1e-4, True, None, None)
    return _fast.plan_fast(H, a, b, None, s, (), None) is not None


def batch_lines(n: int) -> list:
    rng = np.random.default_rng(1)
    X, Y = rng.uniform(LO, HI, (3 * n + 100, 3)), rng.uniform(LO, HI, (3 * n + 100, 3))
    keep = (go.self_collision_clearance(H, X) > 2e-3) & (go.self_collision_clearance(H, Y)
                                                        > 2e-3)
    X, Y = X[keep][:n], Y[keep][:n]
    cs = CSpace(H)
    blocked = sum(not go.planning.certify_path(cs, [a, b], 1e-4)
                  for a, b in zip(X[:500], Y[:500], strict=True))
    go.plan_paths(H, X[:20], Y[:20])
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        P = go.plan_paths(H, X, Y)
        times.append(time.perf_counter() - t0)
    tb = min(times)
    m = min(n, 2000)
    t0 = time.perf_counter()
    one = [go.plan_path(H, a, b) for a, b in zip(X[:m], Y[:m], strict=True)]
    t1 = (time.perf_counter() - t0) / m
    k = min(n, 300)
    t0 = time.perf_counter()
    for a, b in zip(X[:k], Y[:k], strict=True):
        old_plan("euclidean")(a, b)
    t_old = (time.perf_counter() - t0) / k
    same = all(np.array_equal(p.waypoints, q.waypoints) for p, q in zip(P, one, strict=False))
    nd = min(n, 1000)
    dense = sum(dense_ok(p) for p in P[:nd])
    rate = n / tb
    return ["", "## Batched query", "",
            f"{n} random pairs out of collision (seed 1; {blocked} of the first 500 with a "
            "blocked straight line), metric euclidean.", "",
            "| call | paths per second | ratio to 10^4 / s |", "|---|---|---|",
            f"| `go.plan_paths(hand, starts, goals)` (best of 3) | {rate:,.0f} | "
            f"{rate / ANCHOR_RATE:.2f} |",
            f"| `go.plan_path` one at a time (new, first {m}) | {1 / t1:,.0f} | "
            f"{1 / t1 / ANCHOR_RATE:.2f} |",
            f"| today's code one at a time (first {k}) | {1 / t_old:,.0f} | "
            f"{1 / t_old / ANCHOR_RATE:.2f} |", "",
            f"Batched answers equal the one-at-a-time ones on the first {m}: {same}; "
            f"{dense}/{nd} of the first {nd} batched paths pass the independent dense check."]


def run(batch: int) -> str:
    pairs = queries()
    cs = CSpace(H)
    blocked = [not go.planning.certify_path(cs, [a, b], 1e-4) for a, b in pairs]
    for metric in ("euclidean", "time"):
        roadmap(H).precompute(metric)
    roadmap(H).lattice(24)
    for metric in ("euclidean", "time"):  # compile and warm both codes
        for a, b in pairs[:3]:
            old_plan(metric)(a, b)
            new_plan(metric)(a, b)
    load = os.getloadavg()[0]
    lines = ["# Certified finger paths: latency and throughput against VAMP's", "",
             f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} "
             f"cores, load average {load:.1f} at the start; fixed set of "
             f"`benchmarks/planning.py`: {len(pairs)} queries, {sum(blocked)} with a blocked "
             f"straight line; per query the median of a block of {REPEATS} runs of each code (the "
             "blocks' order alternated from query to query), then the median over queries.",
             "",
             "| metric | queries | today's code (us) | new `plan_path` (us) | compiled call "
             "alone (us) | speed-up | new / anchor |", "|---|---|---|---|---|---|---|"]
    notes = []
    for metric in ("euclidean", "time"):
        rows, note = latency_table(pairs, blocked, metric)
        lines += rows
        notes.append(note)
    lines += [""] + [n + "\n" for n in notes]
    lines += ["The time metric's blocked queries whose length is not proven within its "
              "tolerance after the tightening rounds go on to sequential convex programming "
              "(an LP per step, through the solver layer): the fast path hands those to the "
              "general code, so their times are today's. The anchors are for the default "
              "metric (Euclidean)."]
    lines += batch_lines(batch)
    lines += ["", f"Load average {os.getloadavg()[0]:.1f} at the end (2 cores shared with "
              "other work: every absolute time above is inflated by it; the old and new "
              "codes were measured side by side, query by query, so that the ratios are not)."]
    return "\n".join(lines)


def main(argv=None) -> int:
    return script_main(__doc__, run, [("--batch", {"type": int, "default": BATCH,
                                                   "help": "pairs in the batched call"})],
                       argv)


if __name__ == "__main__":
    sys.exit(main())
