"""Solvers made for small problems (QOCO, PIQP, ProxSuite, ECOS) against clarabel and daqp.

Every route goes through graspopt's solver layer, residual check included, on
small instances of graspopt's own problem kinds, built here with numpy:

- closure LP: three frictional contacts on a triangle's incircle, the LP of
  ``closure/closure.py`` (generators ``W``, variables ``(lambda, d)``);
- MIC LP: the Chebyshev-centre LP of a regular 20-gon (``mic/chebyshev.py``);
- scale LP: the largest multiple ``s`` of a wrench direction three contacts
  hold under linearised friction, torque and normal-force limits;
- force QP: min ``|f|^2`` under equilibrium, linearised friction and torque
  limits (``benchmarks/solver_overhead.py``'s QP);
- force SOCP: the same with planar friction cones (2-D second-order cones)
  and the quadratic cost (the force problem's exact form);
- force SOCP 3-D: three contacts with 3-D friction cones, six equilibrium rows.

QOCO is a registered backend; ECOS, PIQP and ProxSuite are measured through
the classes of ``benchmarks/extra_backends.py`` (same base class, same check)
and not registered: that module says why.

"cold" times ``solve(problem)`` on a fresh problem each repetition (prepare and
solve: what ``force_closure`` and the MIC pay per call); "warm" re-solves one
prepared problem with a new right-hand side (a new external wrench, a
translated polygon). Routes are interleaved; medians in microseconds, ratios
against clarabel. A route counts only if every solve is checked ``OPTIMAL``
with the objective of clarabel (1e-6). The known-answer battery of
``tests/solvers/battery.py`` is run on every backend: "battery" is how many of
its cases give the documented status and solution.

Run: ``python benchmarks/small_solvers.py [--reps 200] [--out FILE]``.
"""

from __future__ import annotations

import platform
import statistics
import sys
import time
from importlib.metadata import version
from pathlib import Path

import numpy as np
from common import script_main

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from graspopt import solvers  # noqa: E402
from graspopt.solvers import ConicProblem, Status  # noqa: E402
from tests.solvers.battery import CASES  # noqa: E402

try:  # ECOS, PIQP, ProxSuite: measured through benchmark-local classes (not registered)
    import extra_backends
except ImportError:
    extra_backends = None

SOLVERS = ["clarabel", "daqp", "qoco", "piqp", "proxsuite", "ecos"]
EXTRA = ("ecos", "piqp", "proxsuite")


def _solve(p: ConicProblem, name: str):
    return _prepare(p, name).solve()


def _prepare(p: ConicProblem, name: str):
    if name in EXTRA:
        return extra_backends.CLASSES[name](p, name, {})
    return solvers.prepare(p, solver=name)


def _installed(name: str) -> bool:
    if name in EXTRA:
        return extra_backends is not None
    return solvers.backend_info(name).installed


MU, TAU = 0.5, 2.0


def _planar_contacts(r=0.05, angles=(90.0, 210.0, 330.0)):
    ang = np.deg2rad(angles)
    p = r * np.c_[np.cos(ang), np.sin(ang)]
    n = -p / r
    t = np.c_[-n[:, 1], n[:, 0]]
    return p, n, t


def _grasp_matrix(p):
    k = len(p)
    G = np.zeros((3, 2 * k))
    for i in range(k):
        G[:2, 2 * i : 2 * i + 2] = np.eye(2)
        G[2, 2 * i : 2 * i + 2] = [-p[i, 1], p[i, 0]]
    return G


def _friction_rows(n, t):
    rows = []
    for i in range(len(n)):
        for s in (1, -1):
            r = np.zeros(2 * len(n))
            r[2 * i : 2 * i + 2] = s * t[i] - MU * n[i]
            rows.append(r)
    return np.array(rows)


def _torque_rows(p, n):
    J = np.zeros((len(p), 2 * len(p)))
    for i in range(len(p)):
        d = 0.06 * n[i]
        J[i, 2 * i : 2 * i + 2] = [-d[1], d[0]]
    return np.vstack([J, -J]), np.full(2 * len(p), TAU)


def closure_lp(seed: int) -> ConicProblem:
    rng = np.random.default_rng(seed)
    p, n, t = _planar_contacts(angles=np.array([90.0, 210.0, 330.0]) + rng.uniform(-10, 10, 3))
    W = []
    for i in range(3):
        for s in (1, -1):
            f = n[i] + s * MU * t[i]
            f = f / np.linalg.norm(f)
            W.append([f[0], f[1], p[i, 0] * f[1] - p[i, 1] * f[0]])
    W = np.array(W).T
    g = W.shape[1]
    q = np.r_[np.zeros(g), -1.0]
    Aeq = np.zeros((4, g + 1))
    Aeq[:3, :g] = W
    Aeq[3, :g] = 1.0
    G = np.vstack([np.c_[-np.eye(g), np.ones(g)], np.r_[np.zeros(g), 1.0]])
    return ConicProblem.from_blocks(q, eq={"balance": (Aeq, np.r_[np.zeros(3), 1.0])},
                                    ineq={"margin": (G, np.r_[np.zeros(g), 1.0])})


def mic_lp(seed: int, k: int = 20) -> ConicProblem:
    rng = np.random.default_rng(seed)
    ang = np.linspace(0, 2 * np.pi, k, endpoint=False) + rng.uniform(0, 0.1)
    v = 0.05 * np.c_[np.cos(ang), np.sin(ang)] + rng.uniform(-0.01, 0.01, 2)
    e = np.roll(v, -1, axis=0) - v
    a = np.c_[e[:, 1], -e[:, 0]]
    a /= np.linalg.norm(a, axis=1)[:, None]  # outward unit normals
    G = np.c_[a, np.ones(k)]  # a'c + r <= a'v
    G = np.vstack([G, [0.0, 0.0, -1.0]])
    h = np.r_[np.einsum("ij,ij->i", a, v), 0.0]
    return ConicProblem.from_blocks([0.0, 0.0, -1.0], ineq={"edges": (G, h)})


def scale_lp(seed: int) -> ConicProblem:
    rng = np.random.default_rng(seed)
    u = rng.normal(size=3) * np.array([1.0, 1.0, 0.02])
    p, n, t = _planar_contacts()
    G = _grasp_matrix(p)
    Jt, ht = _torque_rows(p, n)
    F = _friction_rows(n, t)
    N = np.zeros((3, 6))  # normal forces at most 20 N
    for i in range(3):
        N[i, 2 * i : 2 * i + 2] = n[i]
    # max s s.t. G f + s u = 0, friction, torque and normal-force limits, s >= 0
    A_eq = np.c_[G, u]
    A_in = np.vstack([np.c_[F, np.zeros(len(F))], np.c_[Jt, np.zeros(len(Jt))],
                      np.c_[N, np.zeros(3)], np.r_[np.zeros(6), -1.0]])
    h = np.r_[np.zeros(len(F)), ht, np.full(3, 20.0), 0.0]
    return ConicProblem.from_blocks(np.r_[np.zeros(6), -1.0], eq={"balance": (A_eq, np.zeros(3))},
                                    ineq={"limits": (A_in, h)})


def force_qp(w) -> ConicProblem:
    p, n, t = _planar_contacts()
    G = _grasp_matrix(p)
    Jt, ht = _torque_rows(p, n)
    F = _friction_rows(n, t)
    return ConicProblem.from_blocks(np.zeros(6), P=np.eye(6), eq={"balance": (G, -w)},
                                    ineq={"friction": (F, np.zeros(6)), "torque": (Jt, ht)})


def force_socp(w) -> ConicProblem:
    p, n, t = _planar_contacts()
    G = _grasp_matrix(p)
    Jt, ht = _torque_rows(p, n)
    cones = {}
    for i in range(3):
        A = np.zeros((2, 6))
        A[0, 2 * i : 2 * i + 2] = -MU * n[i]
        A[1, 2 * i : 2 * i + 2] = -t[i]
        cones[f"cone_{i}"] = (A, np.zeros(2))
    return ConicProblem.from_blocks(np.zeros(6), P=np.eye(6), eq={"balance": (G, -w)},
                                    ineq={"torque": (Jt, ht)}, soc=cones)


def force_socp3(w6) -> ConicProblem:
    ang = np.deg2rad([90.0, 210.0, 330.0])
    p = 0.05 * np.c_[np.cos(ang), np.sin(ang), np.zeros(3)]
    n = -p / 0.05
    G = np.zeros((6, 9))
    cones = {}
    for i in range(3):
        G[:3, 3 * i : 3 * i + 3] = np.eye(3)
        px, py, pz = p[i]
        G[3:, 3 * i : 3 * i + 3] = [[0, -pz, py], [pz, 0, -px], [-py, px, 0]]
        t1 = np.array([-n[i, 1], n[i, 0], 0.0])
        t2 = np.cross(n[i], t1)
        A = np.zeros((3, 9))
        A[0, 3 * i : 3 * i + 3] = -MU * n[i]
        A[1, 3 * i : 3 * i + 3] = -t1
        A[2, 3 * i : 3 * i + 3] = -t2
        cones[f"cone_{i}"] = (A, np.zeros(3))
    fmax = (np.vstack([np.kron(np.eye(3), n[i])[i] for i in range(3)]), np.full(3, 20.0))
    return ConicProblem.from_blocks(np.zeros(9), P=np.eye(9), eq={"balance": (G, -w6)},
                                    ineq={"fmax": fmax}, soc=cones)


def _wrenches(reps, dim=3, seed=0):
    rng = np.random.default_rng(seed)
    scale = np.array([5.0, 5.0, 0.1]) if dim == 3 else np.array([3.0, 3, 3, 0.05, 0.05, 0.05])
    return rng.uniform(-1, 1, size=(reps, dim)) * scale


def kinds(reps: int):
    """name -> (cold problems, warm base problem, warm right-hand sides)."""
    w3, w6 = _wrenches(reps), _wrenches(reps, 6)
    out = {}
    out["closure LP"] = ([closure_lp(s) for s in range(reps)], None, None)
    mic = [mic_lp(s) for s in range(reps)]
    out["MIC LP (20-gon)"] = (mic, mic[0], [mic[0].b + np.r_[mic[0].A.toarray()[:-1, :2]
                                                           @ (0.01 * np.array([np.cos(k),
                                                                               np.sin(k)])),
                                                           0.0] for k in range(reps)])
    out["scale LP"] = ([scale_lp(s) for s in range(reps)], None, None)
    for name, mk, ws in (("force QP", force_qp, w3), ("force SOCP (QP cost)", force_socp, w3),
                         ("force SOCP 3-D", force_socp3, w6)):
        base = mk(ws[0])
        bs = []
        for w in ws:
            b = base.b.copy()
            b[base.rows("balance")] = -w
            bs.append(b)
        out[name] = ([mk(w) for w in ws], base, bs)
    return out


def _checked(res, ref_obj):
    return res.status is Status.OPTIMAL and abs(res.objective - ref_obj) <= 1e-6 * (
        1 + abs(ref_obj))


def _time_cold(problems, names):
    times = {s: [] for s in names}
    bad = dict.fromkeys(names, 0)
    for p in problems:
        ref = solvers.solve(p.with_data(), solver="clarabel").objective
        fresh = {s: p.with_data() for s in names}  # a new problem each: nothing cached
        for s in names:
            t0 = time.perf_counter()
            r = _solve(fresh[s], s)
            times[s].append(time.perf_counter() - t0)
            bad[s] += not _checked(r, ref)
    return times, bad


def _time_warm(base, bs, names):
    preps = {s: _prepare(base, s) for s in names}
    ref = solvers.prepare(base, solver="clarabel")
    times = {s: [] for s in names}
    bad = dict.fromkeys(names, 0)
    for b in bs:
        robj = ref.solve(b=b).objective
        for s in names:
            t0 = time.perf_counter()
            r = preps[s].solve(b=b)
            times[s].append(time.perf_counter() - t0)
            bad[s] += not _checked(r, robj)
    return times, bad


def battery(name: str) -> tuple[int, int]:
    total = passed = 0
    for c in CASES:
        if not _can(name, c.problem):
            continue
        total += 1
        try:
            r = _solve(c.problem, name)
        except Exception:  # noqa: BLE001 - a crash counts as a failed case
            continue
        if c.status is Status.OPTIMAL:
            good = r.status is Status.OPTIMAL and (
                c.x is None or np.allclose(r.x, c.x, atol=1e-6)) and (
                c.objective is None or abs(r.objective - c.objective) <= 1e-6)
        else:
            good = r.status is c.status
        passed += good
    return passed, total


def _can(name: str, p: ConicProblem) -> bool:
    if name == "ecos":
        return _installed(name) and p.P is None
    if name in EXTRA:
        return _installed(name) and not p.cones.soc
    info = solvers.backend_info(name)
    return info.installed and p.kind in info.kinds


def run(reps: int) -> str:
    names = [s for s in SOLVERS if _installed(s)]
    vers = ", ".join(f"{s} {version(s)}" for s in names)
    lines = ["# Small-problem solvers through graspopt's solver layer", "",
             f"python {platform.python_version()}, numpy {np.__version__}, {vers}, "
             f"{platform.machine()}; {reps} solves per route, interleaved; medians in us "
             "(residual check included); x = ratio to clarabel; `-` = cannot take the kind; "
             "`FAIL k/N` = k of the N solves not checked OPTIMAL at clarabel's objective.", ""]
    lines += ["| problem | mode | " + " | ".join(names) + " |",
              "|---|---|" + "---|" * len(names)]
    for kind, (cold, base, bs) in kinds(reps).items():
        can = [s for s in names if _can(s, cold[0])]
        for s in can:  # warm up imports and first-call costs
            _solve(cold[0], s)
        modes = [("cold", _time_cold(cold, can))]
        if base is not None:
            modes.append(("warm", _time_warm(base, bs, can)))
        p = cold[0]
        for mode, (times, bad) in modes:
            med = {s: statistics.median(v) * 1e6 for s, v in times.items()}
            cells = []
            for s in names:
                if s not in med:
                    cells.append("-")
                elif bad[s]:
                    cells.append(f"FAIL {bad[s]}/{len(times[s])} ({med[s]:.0f})")
                else:
                    cells.append(f"{med[s]:.0f} ({med[s] / med['clarabel']:.2f}x)")
            lines.append(f"| {kind} n={p.n} m={p.m} | {mode} | " + " | ".join(cells) + " |")
    lines += ["", "## Known-answer battery (tests/solvers/battery.py)", "",
              "| backend | cases passed |", "|---|---|"]
    for s in names:
        got, tot = battery(s)
        lines.append(f"| {s} | {got} / {tot} |")
    lines.append("")
    return "\n".join(lines)


def main(argv=None) -> int:
    return script_main(__doc__, run, [("--reps", {"type": int, "default": 200})], argv)


if __name__ == "__main__":
    sys.exit(main())
