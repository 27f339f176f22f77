"""Closure decisions and Ferrari-Canny epsilon: single, batched, against cvxpy and
the "one QP per hull facet" method.

Candidate grasps: three random boundary points (with their inward normals,
mu = 0.5) on the objects of problems/objects. Routes:

- decision: graspopt's LP (clarabel, highs), the same LP solved exactly by
  vertex enumeration (``force_closure``'s default), the same LP written in cvxpy
  and solved anew per grasp (the generic route), and the batched exact test
  (``closure_batch``) on thousands of grasps at once;
- epsilon (L1): one Qhull hull's facet offsets (``ferrari_canny``), the
  batched facet enumeration, and one QP per hull facet (Dex-Net's method,
  each QP the distance from the origin to a facet, through cvxpy).

Run: ``python benchmarks/closure.py [--n 300] [--batch 20000] [--out FILE]``.
"""

from __future__ import annotations

import glob
import platform
import statistics
import sys
import time

import cvxpy as cp
import numpy as np
from common import script_main
from scipy.spatial import ConvexHull

import graspopt as go
from graspopt.closure import closure_batch, ferrari_canny, force_closure


def candidates(n: int, seed: int = 0) -> list[go.Grasp]:
    rng = np.random.default_rng(seed)
    objs = [go.as_object(p) for p in sorted(glob.glob("problems/objects/*.json"))]
    out = []
    samples = [o.sample_boundary(o.size / 200) for o in objs]
    for i in range(n):
        o = objs[i % len(objs)]
        pts, nrm = samples[i % len(objs)]
        idx = rng.choice(len(pts), 3, replace=False)
        out.append(go.Grasp(pts[idx], nrm[idx], mu=0.5, origin=o.centroid))
    return out


def cvxpy_closure(g: go.Grasp) -> bool:
    W = g.primitive_wrenches(scaled=True)
    lam = cp.Variable(W.shape[1])
    d = cp.Variable()
    prob = cp.Problem(cp.Maximize(d), [W @ lam == 0, cp.sum(lam) == 1, lam >= d, d <= 1])
    prob.solve(solver="CLARABEL")
    return bool(d.value is not None and np.linalg.matrix_rank(W) == 3 and d.value > 1e-9)


def qp_per_facet_epsilon(g: go.Grasp) -> float:
    pts = g.primitive_wrenches(scaled=True).T
    hull = ConvexHull(pts)
    best = np.inf
    for simplex in hull.simplices:
        F = pts[simplex].T  # (3, 3)
        lam = cp.Variable(3)
        prob = cp.Problem(cp.Minimize(cp.sum_squares(F @ lam)), [lam >= 0, cp.sum(lam) == 1])
        prob.solve(solver="CLARABEL")
        best = min(best, float(np.sqrt(max(prob.value, 0.0))))
    return best


def timed(fn, items):
    t = []
    out = []
    for x in items:
        t0 = time.perf_counter()
        out.append(fn(x))
        t.append(time.perf_counter() - t0)
    return statistics.median(t), out


def run(n: int, batch: int) -> str:
    gs = candidates(n)
    lines = ["# Force closure and Ferrari-Canny epsilon", "",
             f"python {platform.python_version()}, numpy {np.__version__}, cvxpy {cp.__version__}; "
             f"{n} candidate grasps (3 random boundary contacts, mu = 0.5) on the library "
             "objects; medians per grasp.", ""]
    routes = {
        "graspopt LP (clarabel)": lambda g: force_closure(g, solver="clarabel").closed,
        "force_closure default: the LP by exact vertex enumeration (compiled)":
            lambda g: force_closure(g).closed,
        "graspopt LP (highs)": lambda g: force_closure(g, solver="highs").closed,
        "cvxpy LP, built per grasp": cvxpy_closure,
        "batched exact test, one grasp": lambda g: bool(
            closure_batch(g.primitive_wrenches(scaled=True)[None])[0][0]),
    }
    res = {}
    for name, fn in routes.items():
        res[name] = timed(fn, gs)
    ref = res["graspopt LP (clarabel)"][1]
    lines += ["## Decisions", "", "| route | median us / grasp | decisions / s | agree with LP |",
              "|---|---|---|---|"]
    for name, (t, out) in res.items():
        agree = np.mean(np.array(out) == np.array(ref))
        lines.append(f"| {name} | {t * 1e6:.0f} | {1 / t:,.0f} | {agree:.3f} |")
    big = candidates(batch, seed=1)
    W = np.array([g.primitive_wrenches(scaled=True) for g in big])
    t0 = time.perf_counter()
    closed, eps = closure_batch(W)
    tb = time.perf_counter() - t0
    sub = np.random.default_rng(2).choice(batch, 300, replace=False)
    agree = np.mean([force_closure(big[i]).closed == closed[i] for i in sub])
    lines += [f"| batched exact test, {batch} grasps in one call | {tb / batch * 1e6:.1f} | "
              f"{batch / tb:,.0f} | {agree:.3f} (300 sampled) |", "",
              f"Closed fraction of the candidates: {closed.mean():.2f}. Target: at least 10,000 "
              "closure decisions per second in batch.", ""]
    closed_gs = [g for g in gs if force_closure(g).closed][:40]
    lines += ["## Epsilon (L1) on closed candidates", "",
              "| route | median ms / grasp | ratio to hull | max rel. diff to hull |",
              "|---|---|---|---|"]
    th, eh = timed(ferrari_canny, closed_gs)
    tq, eq = timed(qp_per_facet_epsilon, closed_gs)
    Wc = np.array([g.primitive_wrenches(scaled=True) for g in closed_gs])
    t0 = time.perf_counter()
    _, eb = closure_batch(Wc)
    tbb = (time.perf_counter() - t0) / len(closed_gs)
    eh = np.array(eh)
    lines += [f"| one hull, facet offsets (ferrari_canny) | {th * 1e3:.3f} | 1.0 | 0 |",
              f"| batched facet enumeration | {tbb * 1e3:.4f} | {tbb / th:.2f} | "
              f"{np.max(np.abs(eb - eh) / eh):.1e} |",
              f"| one QP per hull facet (Dex-Net, cvxpy) | {tq * 1e3:.1f} | {tq / th:.0f} | "
              f"{np.max(np.abs(np.array(eq) - eh) / eh):.1e} |", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    options = [("--n", {"type": int, "default": 300}),
               ("--batch", {"type": int, "default": 20000})]
    return script_main(__doc__, run, options, argv)


if __name__ == "__main__":
    sys.exit(main())
