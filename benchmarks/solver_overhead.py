"""graspopt's overhead over each solver's bare API, on a small grasp-like problem.

The problem: three contacts on a circle of radius 5 cm, contact forces
``f`` (6 variables), equilibrium with an external wrench (3 equality rows),
torque-like limits (6 inequality rows), and friction either as three
2-D second-order cones (SOCP, min total normal force) or as six linear rows
(QP, min |f|^2). Each repetition re-solves every route with a new wrench
(interleaved, so machine noise hits all routes alike); medians and ratios
are printed.

Run: ``python benchmarks/solver_overhead.py [--reps 300] [--out FILE]``.
"""

from __future__ import annotations

import platform
import statistics
import sys
import time

import clarabel
import cvxpy as cp
import daqp
import highspy
import numpy as np
import osqp
import scipy.sparse as sp
from common import script_main

from graspopt import solvers
from graspopt.solvers import ConicProblem

MU, R, TAU = 0.5, 0.05, 40.0 * 0.05


def grasp_data():
    ang = np.deg2rad([90.0, 210.0, 330.0])
    p = R * np.c_[np.cos(ang), np.sin(ang)]
    n = -p / R  # inward normals
    t = np.c_[-n[:, 1], n[:, 0]]
    G = np.zeros((3, 6))
    for i in range(3):
        G[:2, 2 * i : 2 * i + 2] = np.eye(2)
        G[2, 2 * i : 2 * i + 2] = [-p[i, 1], p[i, 0]]
    # "torque" rows: moment of each force about a joint 6 cm behind its contact
    J = np.zeros((3, 6))
    for i in range(3):
        arm = p[i] - 0.06 * n[i]
        d = p[i] - arm
        J[i, 2 * i : 2 * i + 2] = [-d[1], d[0]]
    return n, t, G, J


def build(kind: str):
    n, t, G, J = grasp_data()
    torque = (np.vstack([J, -J]), np.full(6, TAU))
    if kind == "socp":
        cones = []
        for i in range(3):
            A = np.zeros((2, 6))
            A[0, 2 * i : 2 * i + 2] = -MU * n[i]
            A[1, 2 * i : 2 * i + 2] = -t[i]
            cones.append((A, np.zeros(2)))
        q = np.concatenate([n[i] for i in range(3)])  # total normal force
        return ConicProblem.from_blocks(q, eq=(G, np.zeros(3)), ineq=torque, soc=cones)
    rows = []
    for i in range(3):
        for s in (1, -1):
            r = np.zeros(6)
            r[2 * i : 2 * i + 2] = s * t[i] - MU * n[i]
            rows.append(r)
    Gi = np.vstack([np.array(rows), torque[0]])
    hi = np.concatenate([np.zeros(6), torque[1]])
    return ConicProblem.from_blocks(np.zeros(6), P=np.eye(6), eq=(G, np.zeros(3)), ineq=(Gi, hi))


def wrench_stream(reps, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, size=(reps, 3)) * np.array([5.0, 5.0, 0.1])


# ---------------------------------------------------------------- bare routes
def bare_clarabel(p: ConicProblem):
    P = sp.triu(p.P, format="csc") if p.P is not None else sp.csc_matrix((p.n, p.n))
    c = p.cones
    cones = [clarabel.ZeroConeT(c.zero), clarabel.NonnegativeConeT(c.nonneg)]
    cones += [clarabel.SecondOrderConeT(k) for k in c.soc]
    st = clarabel.DefaultSettings()
    st.verbose = False
    st.presolve_enable = False
    st.input_sparse_dropzeros = False
    s = clarabel.DefaultSolver(P, p.q, p.A, p.b, cones, st)
    b = p.b.copy()

    def run(w):
        b[:3] = -w
        s.update(b=b)
        return np.asarray(s.solve().x)

    return run


def bare_osqp(p: ConicProblem):
    P = sp.triu(p.P, format="csc")
    lo = np.full(p.m, -np.inf)
    u = p.b.copy()
    s = osqp.OSQP()
    s.setup(P, p.q, p.A, lo, u, verbose=False, eps_abs=1e-9, eps_rel=1e-9, polishing=True)

    def run(w):
        u[:3] = -w
        lo[:3] = -w
        s.update(l=lo, u=u)
        return s.solve(raise_error=False).x

    return run


def bare_daqp(p: ConicProblem):
    H = p.P.toarray()
    A = p.dense_A()
    u = p.b.copy()
    lo = np.full(p.m, -1e30)
    sense = np.zeros(p.m, dtype=np.int32)
    sense[:3] = 5

    def run(w):
        u[:3] = -w
        lo[:3] = -w
        return daqp.solve(H, p.q, A, u, lo, sense)[0]

    return run


def bare_highs(p: ConicProblem):
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("presolve", "off")
    inf = highspy.kHighsInf
    h.addVars(p.n, np.full(p.n, -inf), np.full(p.n, inf))
    h.changeColsCost(p.n, np.arange(p.n, dtype=np.int32), p.q)
    R_ = sp.csr_matrix(p.A)
    lo = np.full(p.m, -inf)
    u = p.b.copy()
    lo[:3] = u[:3]
    h.addRows(p.m, lo, u, R_.nnz, R_.indptr.astype(np.int32), R_.indices.astype(np.int32),
              R_.data)
    rows = np.arange(p.m, dtype=np.int32)

    def run(w):
        u[:3] = -w
        lo[:3] = -w
        h.changeRowsBounds(p.m, rows, lo, u)
        h.run()
        return np.asarray(h.getSolution().col_value)

    return run


def via_graspopt(p: ConicProblem, name: str):
    prep = solvers.prepare(p, solver=name)
    b = p.b.copy()

    def run(w):
        b[:3] = -w
        r = prep.solve(b=b)
        assert r.optimal, (name, r.status, r.native_status)
        return r.x

    return run


def via_cvxpy(p: ConicProblem, solver: str):
    return via_graspopt(p, f"cvxpy:{solver}")


def lp_version():
    """The SOCP's LP sibling (friction as 6 linear rows, min total normal force)."""
    q = build("qp")
    s = build("socp")
    return ConicProblem(q=s.q, A=q.A, b=q.b, cones=q.cones)


ROUTES = {
    "socp": [
        ("clarabel (bare)", lambda p: bare_clarabel(p)),
        ("clarabel (graspopt)", lambda p: via_graspopt(p, "clarabel")),
        ("cvxpy:CLARABEL (Parameters)", lambda p: via_cvxpy(p, "CLARABEL")),
    ],
    "qp": [
        ("clarabel (bare)", lambda p: bare_clarabel(p)),
        ("clarabel (graspopt)", lambda p: via_graspopt(p, "clarabel")),
        ("osqp (bare)", lambda p: bare_osqp(p)),
        ("osqp (graspopt)", lambda p: via_graspopt(p, "osqp")),
        ("daqp (bare)", lambda p: bare_daqp(p)),
        ("daqp (graspopt)", lambda p: via_graspopt(p, "daqp")),
        ("qpsolvers:daqp (graspopt)", lambda p: via_graspopt(p, "qpsolvers:daqp")),
        ("cvxpy:CLARABEL (Parameters)", lambda p: via_cvxpy(p, "CLARABEL")),
    ],
    "lp": [
        ("highs (bare)", lambda p: bare_highs(p)),
        ("highs (graspopt)", lambda p: via_graspopt(p, "highs")),
        ("clarabel (bare)", lambda p: bare_clarabel(p)),
        ("clarabel (graspopt)", lambda p: via_graspopt(p, "clarabel")),
        ("daqp (graspopt)", lambda p: via_graspopt(p, "daqp")),
        ("cvxpy:HIGHS (Parameters)", lambda p: via_cvxpy(p, "HIGHS")),
    ],
}


def run(reps: int) -> str:
    lines = [
        "# graspopt solver overhead",
        "",
        f"python {platform.python_version()}, numpy {np.__version__}, clarabel "
        f"{clarabel.__version__}, osqp {osqp.__version__}, cvxpy {cp.__version__}, "
        f"{platform.machine()}; {reps} re-solves per route, interleaved; medians in us.",
        "",
    ]
    for kind, routes in ROUTES.items():
        p = build(kind) if kind != "lp" else lp_version()
        fns = [(name, mk(p)) for name, mk in routes]
        ws = wrench_stream(reps)
        times = {name: [] for name, _ in fns}
        ref = None
        for w in ws[:5]:  # warm up and cross-check answers
            xs = [fn(w) for _, fn in fns]
            ref = xs[0]
            for (name, _), x in zip(fns, xs, strict=True):
                if kind != "lp":  # LPs may have several optima
                    assert np.allclose(x, ref, atol=1e-5), (kind, name, x, ref)
        for w in ws:
            for name, fn in fns:
                t0 = time.perf_counter()
                fn(w)
                times[name].append(time.perf_counter() - t0)
        med = {k: statistics.median(v) * 1e6 for k, v in times.items()}
        lines += [f"## {kind.upper()} (n={p.n}, m={p.m}, cones={p.cones})", "",
                  "| route | median us | vs bare | cvxpy / route |", "|---|---|---|---|"]
        cvx = next(v for k, v in med.items() if k.startswith("cvxpy"))
        for name, v in med.items():
            solver = name.split(" ")[0]
            bare = med.get(f"{solver} (bare)")
            ratio = f"{v / bare:.2f}" if bare and "graspopt" in name else ""
            lines.append(f"| {name} | {v:.1f} | {ratio} | {cvx / v:.1f} |")
        lines.append("")
    return "\n".join(lines)


def main(argv=None) -> int:
    return script_main(__doc__, run, [("--reps", {"type": int, "default": 300})], argv)


if __name__ == "__main__":
    sys.exit(main())
