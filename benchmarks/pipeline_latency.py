"""Latency budgets of the forces, withstand and pipeline layers (issue 20, item 2), with
where the time goes.

1. A force re-solve: triangle_345's MIC grasp at its best IK configuration, one
   prepared ``ForceProblem`` re-solved with a new wrench: ``rhs`` (write the wrench
   into the equilibrium rows), the solver layer's solve (the bare backend call beside
   it: the rest is the layer's copies, row scaling and residual check) and ``read``
   (the ``ForceDistribution``). Budget 50 us.
2. ``wrench_set`` built once for a 3-contact grasp with the hand, beside the
   enumeration of every active set of the whole force polytope (the method before the
   per-contact product), with its parts. Budget 1 ms.
3. ``run_pipeline`` without the path stage, per bundled object (lift_300g), with the
   time of each stage: each object's median of 9 rounds over all objects. Budget 20 ms
   at the median.

Medians of warm calls (after a warm-up) on a shared 2-core machine: compare numbers
of one run, not across runs.

Run: ``python benchmarks/pipeline_latency.py [--reps 200] [--out FILE]``.
"""

from __future__ import annotations

import importlib
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from common import script_main

import graspopt as go
from graspopt.forces import build_force_problem, force_model
from graspopt.forces.problem import planar_limits
from graspopt.pipeline import Stages
from graspopt.pipeline.stages import CheckClosure, CheckTask, RankByForces, SolveIK

WS = importlib.import_module("graspopt.withstand.wrench_set")
H = go.MDH.thesis()
TASK = "problems/tasks/lift_300g.json"


def _med(ts) -> float:
    return statistics.median(ts) * 1e6


def _configured():
    obj = go.as_object("problems/objects/triangle_345.json")
    g = go.select_grasp(obj)
    return g, go.solve_ik(H, g, obj=obj)[0]


def _bare(prep):
    """The backend's own call on the prepared data (no graspopt checks), or None."""
    import daqp

    if prep.solver == "daqp":
        return lambda: daqp.solve(prep._H, prep.q, prep._A, prep._upper, prep._lower,
                                  prep._sense)
    if prep.solver == "clarabel":
        return prep._solver.solve
    return None


def resolve(reps: int) -> list[str]:
    g, ik = _configured()
    model = force_model(g, H, ik)
    rng = np.random.default_rng(0)
    W = rng.uniform(-1, 1, (reps, 3)) * [3, 3, 0.03] + [0, -2, 0]
    lines = ["## 1. Force re-solve (budget 50 us)", "",
             "| method | backend | rhs us | solve us (bare backend) | read us | total us |",
             "|---|---|---|---|---|---|"]
    for method in ("qp", "lp", "margin"):
        fp = build_force_problem(model, W[0], method)
        for s in ("daqp", "clarabel"):
            p = fp.prepare(s)
            for w in W[:20]:
                fp.read(p.solve(b=fp.rhs(w)))
            tr, ts, td, tb = [], [], [], []
            bare = _bare(p)
            for w in W:
                t0 = time.perf_counter()
                b = fp.rhs(w)
                t1 = time.perf_counter()
                r = p.solve(b=b)
                t2 = time.perf_counter()
                fp.read(r)
                t3 = time.perf_counter()
                bare()
                t4 = time.perf_counter()
                tr.append(t1 - t0)
                ts.append(t2 - t1)
                td.append(t3 - t2)
                tb.append(t4 - t3)
            tot = _med(np.add(np.add(tr, ts), td))
            lines.append(f"| {method} | {s} | {_med(tr):.1f} | {_med(ts):.1f} ({_med(tb):.1f}) |"
                         f" {_med(td):.1f} | {tot:.1f} |")
    default = build_force_problem(model, W[0]).prepare().solver
    lines += ["", f"Default backend of the force QP: {default}."]
    return lines


def wrench_set_build(reps: int) -> list[str]:
    g, ik = _configured()
    n = max(10, reps // 4)

    def timed(f):
        f()
        ts = []
        for _ in range(n):
            t0 = time.perf_counter()
            f()
            ts.append(time.perf_counter() - t0)
        return _med(ts)

    model = force_model(g, H, ik)
    A, b = planar_limits(model)
    parts = WS._split(A, b)
    X = WS._vertices(A, b, parts)
    scale = 1.0 + np.abs(b).max()
    full = WS._enumerate(A[None], b[None], scale)[0]
    same = np.allclose(np.unique(np.round(full, 9), axis=0), np.unique(np.round(X, 9), axis=0))
    from scipy.spatial import ConvexHull

    Ws = -(X @ model.G.T) * [1, 1, 1 / g.torque_scale]
    rows = [("wrench_set(grasp, hand, ik), whole call", lambda: go.wrench_set(g, hand=H, ik=ik)),
            ("  force model", lambda: force_model(g, H, ik)),
            ("  limits as rows", lambda: planar_limits(model)),
            ("  blocks and boundedness", lambda: WS._polygons_bounded(WS._split(A, b))),
            ("  vertices: per-contact product", lambda: WS._vertices(A, b, parts)),
            ("  hull of the wrench images", lambda: ConvexHull(Ws)),
            (f"reference: every active set of the whole polytope (C({len(A)}, {A.shape[1]}))",
             lambda: WS._enumerate(A[None], b[None], scale))]
    lines = ["## 2. wrench_set, built once (budget 1 ms)", "", "| part | median us |", "|---|---|"]
    lines += [f"| {name} | {timed(f):.0f} |" for name, f in rows]
    lines += ["", f"Force vertices {len(X)}; the product's vertex set equals the whole "
              f"enumeration's: {same}."]
    return lines


class _Timed:
    """A stage that adds its wall time to ``self.t``."""

    def __init__(self, name, stage):
        self.name, self.stage, self.t = name, stage, 0.0

    def __call__(self, ctx, state):
        t0 = time.perf_counter()
        out = self.stage(ctx, state)
        self.t += time.perf_counter() - t0
        return out


def _no_path(ctx, state):
    return state, ""


def pipeline(reps: int) -> list[str]:
    """Each object's median over ``n`` rounds; a round runs every object once, so a slow
    spell of the shared machine spreads over the objects instead of hitting one."""
    objs = sorted(Path("problems/objects").glob("*.json"))
    n = 9 if reps >= 100 else 1
    for p in objs:
        go.run_pipeline(p, task=TASK, stages=Stages(plan=_no_path))
    runs: dict = {p: [] for p in objs}
    for _ in range(n):
        for p in objs:
            st = [_Timed("closure", CheckClosure()), _Timed("ik", SolveIK()),
                  _Timed("rank", RankByForces()), _Timed("task", CheckTask())]
            stages = Stages(closure=st[0], analysis=tuple(st[1:]), plan=_no_path)
            t0 = time.perf_counter()
            r = go.run_pipeline(p, task=TASK, stages=stages)
            runs[p].append((time.perf_counter() - t0, [s.t for s in st], len(r.attempts)))
    rows, totals = [], []
    for p in objs:
        rs = sorted(runs[p], key=lambda x: x[0])
        t, parts, att = rs[len(rs) // 2]
        totals.append(t)
        other = t - sum(parts)
        rows.append(f"| {p.stem} | {att} | {t * 1e3:.1f} | " + " | ".join(
            f"{x * 1e3:.1f}" for x in parts) + f" | {other * 1e3:.1f} |")
    lines = ["## 3. run_pipeline without the path stage (budget 20 ms at the median)", "",
             "| object | attempts | total ms | closure | IK | rank by forces | task check | "
             "MIC, selection, candidates, report |", "|---|---|---|---|---|---|---|---|"]
    lines += rows
    lines += ["", f"Median over {len(objs)} objects: {statistics.median(totals) * 1e3:.1f} ms."]
    return lines


def run(reps: int = 200) -> str:
    head = ["# Latency of forces, withstand and the pipeline", "",
            f"python {platform.python_version()}, numpy {np.__version__}; medians of warm "
            "calls; a shared, noisy 2-core machine.", ""]
    return "\n".join(head + resolve(reps) + [""] + wrench_set_build(reps) + [""] +
                     pipeline(reps))


if __name__ == "__main__":
    sys.exit(script_main(__doc__, run, [("--reps", {"type": int, "default": 200})]))
