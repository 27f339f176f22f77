"""Which wrenches are withstood: one LP per wrench against the set built once.

Grasp: triangle_345's MIC grasp at its best IK configuration with the
thesis's torque limits. Routes for m wrenches (uniform in a box around the
set): a bare clarabel re-solve per wrench (update b, solve), graspopt's
prepared re-solve per wrench (``withstands``, the minimum-norm QP), and
``wrench_set`` construction plus one vectorised ``contains`` call. Per-wrench
routes are timed up to 10^4 wrenches and extrapolated linearly beyond
(marked); the set's answers are compared with the LP's on every wrench
solved.

Run: ``python benchmarks/withstand.py [--out FILE]``.
"""

from __future__ import annotations

import platform
import statistics
import sys
import time

import clarabel
import numpy as np
import scipy.sparse as sp
from common import script_main

import graspopt as go
from graspopt.forces import build_force_problem, force_model

H = go.MDH.thesis()


def setup():
    obj = go.as_object("problems/objects/triangle_345.json")
    g = go.select_grasp(obj)
    ik = go.solve_ik(H, g, obj=obj)[0]
    return g, ik


def bare_clarabel(fp):
    p = fp.problem
    P = sp.triu(p.P, format="csc") if p.P is not None else sp.csc_matrix((p.n, p.n))
    c = p.cones
    st = clarabel.DefaultSettings()
    st.verbose = False
    st.presolve_enable = False
    st.input_sparse_dropzeros = False
    s = clarabel.DefaultSolver(P, p.q, p.A, p.b, [clarabel.ZeroConeT(c.zero),
                                                  clarabel.NonnegativeConeT(c.nonneg)], st)

    def run(w):
        s.update(b=fp.rhs(w))
        return str(s.solve().status) == "Solved"

    return run


def run_bench() -> str:
    g, ik = setup()
    rng = np.random.default_rng(0)
    builds = []
    for _ in range(21):
        t0 = time.perf_counter()
        S = go.wrench_set(g, hand=H, ik=ik)
        builds.append(time.perf_counter() - t0)
    t_build = statistics.median(builds)
    fp = build_force_problem(force_model(g, H, ik), np.zeros(3), "qp")
    bare = bare_clarabel(fp)
    lines = ["# Withstandable wrenches: per-wrench LP against the set", "",
             f"python {platform.python_version()}, numpy {np.__version__}, clarabel "
             f"{clarabel.__version__}; set: {len(S.vertices)} vertices, {len(S.normals)} facets, "
             f"built in {t_build * 1e3:.2f} ms (median of 21).", "",
             "| wrenches | bare clarabel per wrench (s) | graspopt per wrench (s) | set build + "
             "query (s) | query only (s) | speed-up vs bare | answers identical | withstands "
             "auto (s) | auto = per-wrench LP |",
             "|---|---|---|---|---|---|---|---|---|"]
    per_bare = per_go = None
    for e in range(2, 7):
        m = 10**e
        W = rng.uniform(-1, 1, (m, 3)) * [80, 80, 2.0]
        t0 = time.perf_counter()
        inside = S.contains(W)
        tq = time.perf_counter() - t0
        if m <= 10**4:
            t0 = time.perf_counter()
            lp_bare = np.array([bare(w) for w in W])
            tb = time.perf_counter() - t0
            t0 = time.perf_counter()
            lp = go.withstands(g, W, hand=H, ik=ik, method="lp")
            tg = time.perf_counter() - t0
            per_bare, per_go = tb / m, tg / m
            away = np.abs(S.margin(W)) > 1e-6
            same = bool(np.all(lp[away] == inside[away]) and np.all(lp_bare[away] == inside[away]))
            tb_s, tg_s, same_s = f"{tb:.3f}", f"{tg:.3f}", f"{same} ({(~away).sum()} in the band)"
        else:
            tb, tg = per_bare * m, per_go * m
            tb_s, tg_s, same_s = f"~{tb:.0f} (extrapolated)", f"~{tg:.0f} (extrapolated)", "-"
        t0 = time.perf_counter()
        auto = go.withstands(g, W, hand=H, ik=ik)
        ta = time.perf_counter() - t0
        auto_same = str(bool(np.all(auto == lp))) if m <= 10**4 else "-"
        lines.append(f"| 10^{e} | {tb_s} | {tg_s} | {t_build + tq:.4f} | {tq:.4f} | "
                     f"{tb / (t_build + tq):,.0f} | {same_s} | {ta:.4f} | {auto_same} |")
    Wc = rng.uniform(-1, 1, (200, 3)) * [80, 80, 2.0]
    t0 = time.perf_counter()
    go.withstands(g, Wc, hand=H, ik=ik, solver="cvxpy:CLARABEL")
    tc = (time.perf_counter() - t0) / len(Wc)
    lines += ["", f"Through cvxpy (Parameters, CLARABEL): {tc * 1e6:.0f} us per wrench, so 10^6 "
              f"wrenches would take ~{tc * 1e6:.0f} s: "
              f"{tc * 1e6 / (t_build + tq):,.0f} times the set's build + query."]
    lines += ["", "Target: 10^6 membership queries in under 1 s after a set construction under "
              "10 ms, answers identical to the per-wrench LP.", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    return script_main(__doc__, run_bench, [], argv)


if __name__ == "__main__":
    sys.exit(main())
