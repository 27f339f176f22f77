"""Grasp forces: time per re-solve for every formulation and backend, the thesis's
solve single and batched, and thesis against optimum on the object library.

Part 1 re-solves one prepared problem (triangle_345's MIC grasp at its best
IK configuration) with a stream of new wrenches, per formulation and
backend, next to cvxpy with Parameters (graspopt's ``cvxpy:CLARABEL``
route) and the thesis's 6x6 solve. Part 2 takes the library objects whose
MIC grasp has collision-free IK and a set of task wrenches (a 0.1 to 3 kg
weight at 12 orientations in the grasp plane, plus a torque), and compares
the thesis's forces with the minimum-squeeze optimum: squeeze, peak torque,
fraction held, and the cases where the thesis fails but forces exist.

Run: ``python benchmarks/forces.py [--reps 200] [--out FILE]``.
"""

from __future__ import annotations

import platform
import statistics
import sys
import time

import numpy as np
from common import script_main

import graspopt as go
from graspopt.forces import build_force_problem, force_model, thesis_matrix, thesis_solve_batch

H = go.MDH.thesis()
OBJECTS = ["triangle_345", "regular_5gon", "regular_6gon", "square", "triangle_equilateral",
           "regular_8gon", "regular_12gon", "ellipse_64", "ellipse_256"]


def configured(name):
    obj = go.as_object(f"problems/objects/{name}.json")
    g = go.select_grasp(obj)
    sols = go.solve_ik(H, g, obj=obj)
    return g, (sols[0] if sols else None)


def part1(reps: int) -> list[str]:
    g, ik = configured("triangle_345")
    model = force_model(g, H, ik)
    rng = np.random.default_rng(0)
    W = rng.uniform(-1, 1, (reps, 3)) * [3, 3, 0.03] + [0, -2, 0]
    lines = ["## Re-solve time per wrench (prepared problem, new wrench each time)", "",
             "| formulation | backend | median us | vs clarabel | cvxpy / route |",
             "|---|---|---|---|---|"]
    for method in ("qp", "lp", "socp", "margin"):
        fp = build_force_problem(model, W[0], method)
        names = [s for s in go.solvers.available_solvers(fp.problem.kind)
                 if not s.startswith("cvxpy:") or s == "cvxpy:CLARABEL"]
        names = [s for s in names if s != "cvxpy"]
        preps = {s: fp.prepare(s) for s in names}
        times = {s: [] for s in names}
        failed = {s: 0 for s in names}
        for w in W:
            b = fp.rhs(w)
            for s, p in preps.items():
                t0 = time.perf_counter()
                r = p.solve(b=b)
                times[s].append(time.perf_counter() - t0)
                failed[s] += not r.found
        med = {s: statistics.median(v) * 1e6 for s, v in times.items()}
        for s in names:
            note = f" ({failed[s]} of {len(W)} not solved)" if failed[s] else ""
            lines.append(f"| {method} | {s}{note} | {med[s]:.0f} | "
                         f"{med[s] / med['clarabel']:.2f} | {med['cvxpy:CLARABEL'] / med[s]:.1f} |")
    A = thesis_matrix(g)
    t_single = []
    for w in W:
        t0 = time.perf_counter()
        go.distribute_forces(g, w, hand=H, ik=ik, method="thesis")
        t_single.append(time.perf_counter() - t0)
    Wb = np.tile(W, (500, 1))
    t0 = time.perf_counter()
    thesis_solve_batch(A, Wb, np.full(len(Wb), 10.0))
    tb = (time.perf_counter() - t0) / len(Wb)
    lines += ["", "| thesis | route | median us | | |", "|---|---|---|---|---|",
              f"| thesis | full M iteration, one wrench | "
              f"{statistics.median(t_single) * 1e6:.0f} | | |",
              f"| thesis | one 6x6 solve, batched ({len(Wb)} wrenches) | {tb * 1e6:.2f} | | |", ""]
    return lines


def part2() -> list[str]:
    lines = ["## Thesis against optimum on the library", "",
             "Wrenches: weights of 0.1, 0.3, 1 and 3 kg at 12 orientations in the grasp plane, "
             "each with an extra torque of 0 or +-0.05 N m (144 per object).", "",
             "| object | held: thesis | held: optimum | thesis fails, optimum holds | "
             "median squeeze thesis / optimum | median peak torque thesis / optimum |",
             "|---|---|---|---|---|---|"]
    tot = np.zeros(3)
    ratios_all = []
    for name in OBJECTS:
        g, ik = configured(name)
        if ik is None:
            lines.append(f"| {name} | no collision-free IK | | | | |")
            continue
        ht = ho = miss = 0
        sq, pk = [], []
        n = 0
        for mass in (0.1, 0.3, 1.0, 3.0):
            for a in np.linspace(0, 2 * np.pi, 12, endpoint=False):
                for tz in (0.0, 0.05, -0.05):
                    w = np.array([mass * 9.81 * np.cos(a), mass * 9.81 * np.sin(a), tz])
                    t = go.distribute_forces(g, w, hand=H, ik=ik, method="thesis")
                    o = go.distribute_forces(g, w, hand=H, ik=ik, method="lp")
                    n += 1
                    ht += t.feasible
                    ho += o.feasible
                    miss += (not t.feasible) and o.feasible
                    if t.feasible and o.feasible:
                        sq.append(t.squeeze / o.squeeze)
                        pk.append(t.peak_torque / o.peak_torque)
        tot += [ht, ho, miss]
        ratios_all += sq
        lines.append(f"| {name} | {ht}/{n} | {ho}/{n} | {miss} | "
                     f"{statistics.median(sq):.2f} | {statistics.median(pk):.2f} |")
    lines += ["", f"Totals: thesis holds {int(tot[0])}, optimum holds {int(tot[1])}; the thesis "
              f"fails on {int(tot[2])} wrenches that the optimum holds. Squeeze ratio thesis / "
              f"optimum over all wrenches both hold: median {statistics.median(ratios_all):.2f}, "
              f"range {min(ratios_all):.2f} to {max(ratios_all):.2f}.", ""]
    return lines


def run(reps: int) -> str:
    head = ["# Grasp forces", "",
            f"python {platform.python_version()}, numpy {np.__version__}; "
            "medians; a shared, noisy 2-core machine.", ""]
    return "\n".join(head + part1(reps) + part2())


def main(argv=None) -> int:
    return script_main(__doc__, run, [("--reps", {"type": int, "default": 200})], argv)


if __name__ == "__main__":
    sys.exit(main())
