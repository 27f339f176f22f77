"""IK of the MDH: time per triangle, and the thesis's section 5.1 sweep.

The sweep: every legal triangle (sorted sides a <= b <= c, a + b > c) with
sides k (2 + sqrt 3) / 128, k = 1..128, crank units: each solved for all
joint solutions over the full circle (before the pin removes any). Reports
the wall time, the histogram of solution counts, the largest side-length
residual, the degenerate triangles (double roots, continua) reported apart,
and the agreement of the counts with an independent dense scan on a random
sample.

Run: ``python benchmarks/ik.py [--sample 200] [--out FILE]``.
"""

from __future__ import annotations

import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from common import script_main

import graspopt as go
from graspopt.contacts import Grasp
from graspopt.hand import MDH, solve_ik, solve_triangles

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the tests' reference
from tests.references.ik_count import dense_scan_count  # noqa: E402


def sweep_triangles(steps: int = 128) -> np.ndarray:
    v = (2 + np.sqrt(3)) * np.arange(1, steps + 1) / steps
    a, b, c = np.meshgrid(v, v, v, indexing="ij")
    m = (a <= b) & (b <= c) & (a + b > c)
    return np.stack([a[m], b[m], c[m]], -1)


def run(sample: int, reps: int) -> str:
    out = ["# MDH inverse kinematics", "",
           f"python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}, "
           "2 cores (numpy single-threaded here).", ""]
    # single solves
    hand = MDH.thesis()
    obj = go.as_object("problems/objects/triangle_345.json")
    m = go.maximal_inscribed_circle(obj)
    g = Grasp(m.points, m.normals)
    one = np.array([[1.2, 1.5, 1.9]])
    t_tri, t_tri_np, t_ik, t_ik_all = [], [], [], []
    solve_triangles(one)
    for _ in range(reps):
        t0 = time.perf_counter()
        solve_triangles(one)
        t_tri.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        solve_triangles(one, compiled=False)
        t_tri_np.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        solve_ik(hand, g, obj=obj)
        t_ik.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        solve_ik(hand, g, "all", obj=obj)
        t_ik_all.append(time.perf_counter() - t0)
    out += ["## Single solves (median)", "", "| call | ms |", "|---|---|",
            f"| one triangle, all solutions (compiled kernel, the default for <= 64) | "
            f"{statistics.median(t_tri) * 1e3:.3f} |",
            f"| one triangle, all solutions (the vectorised numpy path of the sweep) | "
            f"{statistics.median(t_tri_np) * 1e3:.2f} |",
            f"| solve_ik, 3 cyclic labellings, clearance | {statistics.median(t_ik) * 1e3:.2f} |",
            f"| solve_ik, 6 labellings + mirrored, clearance | "
            f"{statistics.median(t_ik_all) * 1e3:.2f} |", ""]
    # the sweep
    L = sweep_triangles()
    t0 = time.perf_counter()
    S = solve_triangles(L)
    dt = time.perf_counter() - t0
    counts = S.counts(len(L))
    has_double = np.zeros(len(L), bool)
    has_double[S.triangle[S.double]] = True
    regular = ~has_double & ~S.continuum
    hist = np.bincount(counts[regular], minlength=9)
    out += ["## Sweep of section 5.1", "",
            f"- triangles: {len(L)} (steps of 1/128 of 2 + sqrt 3, crank units)",
            f"- wall time: {dt:.2f} s ({dt / len(L) * 1e6:.1f} us per triangle), target < 10 s",
            f"- solutions: {len(S.theta)}; largest side-length residual "
            f"{S.residual.max():.1e} crank units ({S.residual.max() * hand.crank_length:.1e} m)",
            f"- reported apart: {int(has_double.sum())} triangles with a double root, "
            f"{int(S.continuum.sum())} with a continuum",
            f"- counts outside {{0, 2, 4, 6, 8}} among the regular triangles: "
            f"{int(np.isin(counts[regular], [0, 2, 4, 6, 8], invert=True).sum())}", "",
            "| solutions per triangle | 0 | 1 | 2 | 3 | 4 | 5 | 6 | 7 | 8 |",
            "|---|---|---|---|---|---|---|---|---|---|",
            "| regular triangles | " + " | ".join(str(int(x)) for x in hist[:9]) + " |", ""]
    # dense-scan agreement on a random sample of regular triangles
    rng = np.random.default_rng(0)
    idx = rng.choice(np.flatnonzero(regular), size=sample, replace=False)
    t0 = time.perf_counter()
    agree = sum(int(counts[i] == dense_scan_count(L[i])) for i in idx)
    ds = time.perf_counter() - t0
    out += [f"Dense-scan check (10^5 samples of theta_0 per triangle): {agree} / {sample} "
            f"counts agree ({ds:.1f} s).", ""]
    return "\n".join(out)


def main(argv=None) -> int:
    options = [("--sample", {"type": int, "default": 200}),
               ("--reps", {"type": int, "default": 21})]
    return script_main(__doc__, run, options, argv)


if __name__ == "__main__":
    sys.exit(main())
