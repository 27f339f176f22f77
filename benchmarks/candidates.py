"""Candidates for planners, bulk withstands, one-shot force calls: today's code against main's.

Side by side in one run: every case runs in worker processes of both trees, interleaved
(before, after, before, after, ...), each worker warm (one untimed call) and timing a
few calls; the tables give the medians over all of them and the ratios. "before" is a
clean export of a git revision (default: the merge-base of HEAD and ``main``), "after"
this checkout. Cases:

- ``score_grasps`` on 1,000 random candidates of ``triangle_345`` and of a random
  20-gon: closure and IK; closure, IK and the largest scale along 6 directions; and the
  planner's call ``ik_for="closed"`` (the IK and scales of the closed candidates only)
  after, beside the before tree's full call. The answers of both trees are compared
  (closure, margins, IK counts exactly, where solved; scales within the stated LP
  tolerance);
- the same calls with 6 scales on the after tree with ``threads=2`` (worker threads;
  wall clock, the load average of the run noted), beside the serial calls of both
  trees, their answers compared with the serial call's (identical) and the before
  tree's; and what of the serial call holds the GIL (the compiled kernels that release
  it against the rest), which bounds what threads can gain; and a control, the triangle
  root finder alone serial and on two threads (near 2x only where a core is free);
- ``withstands`` of 10^6 wrenches uniform in a box around the set (as
  ``benchmarks/withstand.py``) and of 10^6 inside it, answers compared;
- one-shot ``distribute_forces`` per method and ``check_task`` (a planar and a 3-D
  task) beside their prepared re-solve (the problem prepared once; per call only the
  wrench's right-hand side, the solve and the read).

Where the 20,000 candidates per second are not reached, the profile of the after tree's
``score_grasps`` says where the time goes (a table in the report; the whole cProfile
listing of both calls with ``--profile-out FILE``).

Run: ``python benchmarks/candidates.py [--rounds 3] [--base-rev REV] [--out FILE]`` from
the repository root.
"""

from __future__ import annotations

import cProfile
import os
import platform
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import export_tree, run_in_tree, script_main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
N_CAND = 1000
DIRS = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 0.02], [0, 0, -0.02]]
CASES = ("score_tri", "score_tri_dirs", "score_tri_closed", "score_20gon", "score_20gon_dirs",
         "score_20gon_closed", "score_tri_dirs_t2", "score_tri_closed_t2",
         "score_20gon_dirs_t2", "score_20gon_closed_t2", "roots_t2", "withstand_box",
         "withstand_inside", "oneshot")
#: the worker threads of the ``_t2`` cases (``score_grasps(threads=2)``, the after tree
#: only: each is compared with the before tree's serial call of the same case)
THREADS = 2


# ------------------------------------------------------------------ the worker side
def _objects(go):
    rng = np.random.default_rng(20)
    a = np.sort(rng.uniform(0, 2 * np.pi, 20)) + np.linspace(0, 1e-3, 20)
    r = 0.05 * (1 + 0.25 * rng.uniform(-1, 1, 20))
    return {"tri": go.as_object(str(ROOT / "problems/objects/triangle_345.json")),
            "20gon": go.as_object(np.c_[r * np.cos(a), 0.8 * r * np.sin(a)])}


def _cands(go, obj, n, seed=0):
    P, N = obj.sample_boundary(obj.size / 200)
    rng = np.random.default_rng(seed)
    return [go.Grasp(P[i], N[i], mu=0.5) for i in (rng.choice(len(P), 3, replace=False)
                                                   for _ in range(n))]


#: the process time (s) of each call :func:`_timed` timed last (the worker's own CPU
#: time: less disturbed than the wall clock by the other jobs sharing the machine)
_CPU: list = []


def _timed(fn, reps):
    fn()
    ts = []
    _CPU.clear()
    for _ in range(reps):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        ts.append(time.perf_counter() - t0)
        _CPU.append(time.process_time() - c0)
    return ts, out


def _score_case(go, name, dirs, reps, closed=False, threads=None):
    import inspect

    obj = _objects(go)[name]
    cands = _cands(go, obj, N_CAND)
    H = go.MDH.thesis()
    D = np.array(DIRS, float) if dirs else None
    # the planner's call where the tree has it (before it, the full call is the one)
    params = inspect.signature(go.score_grasps).parameters
    kw = {"ik_for": "closed"} if closed and "ik_for" in params else {}
    if threads is not None and "threads" in params:
        kw["threads"] = threads
    ts, s = _timed(lambda: go.score_grasps(obj, cands, hand=H, directions=D, **kw), reps)
    solved = s.closed if closed else np.ones(len(cands), bool)  # where both trees solve IK
    ans = {"closed": s.closed.tolist(), "margin": s.margin.tolist(),
           "n_ik": np.where(solved, s.n_ik, -1).tolist(),
           "scale": None if D is None else np.where(np.isnan(s.scale), -1.0, np.where(
               np.isinf(s.scale), -2.0, s.scale)).tolist()}
    return {"times": ts, "cpu": list(_CPU), "answers": ans,
            "feasible": int(s.feasible.sum())}


def _set_scene(go):
    obj = go.as_object(str(ROOT / "problems/objects/triangle_345.json"))
    H = go.MDH.thesis()
    g = go.select_grasp(obj)
    return g, go.solve_ik(H, g, obj=obj)[0], H


def _withstand_case(go, inside, reps):
    g, ik, H = _set_scene(go)
    rng = np.random.default_rng(0)
    if inside:
        S = go.wrench_set(g, hand=H, ik=ik)
        V = S.vertices  # convex combinations, pulled 10 % towards the mean: inside
        W = V[rng.integers(len(V), size=(10**6, 4))].mean(axis=1) * 0.9 + 0.1 * V.mean(0)
    else:
        W = rng.uniform(-1, 1, (10**6, 3)) * [80, 80, 2.0]
    ts, out = _timed(lambda: go.withstands(g, W, hand=H, ik=ik), reps)
    return {"times": ts, "answers": {"held": np.packbits(out).tobytes().hex()},
            "held": int(out.sum())}


def _oneshot_case(go, reps):
    from graspopt.forces import DEFAULT_TASK, Task, build_force_problem, check_task, force_model
    from graspopt.forces.task import planar, task_wrenches

    g, ik, H = _set_scene(go)
    obj = go.as_object(str(ROOT / "problems/objects/triangle_345.json"))
    w = np.array([0.0, -2.0, 0.01])
    out = {}

    def med(fn, n=60):
        ts, _ = _timed(fn, n)
        return statistics.median(ts)

    for m in ("qp", "lp", "socp", "margin"):
        out[f"distribute_forces {m}"] = med(lambda m=m: go.distribute_forces(
            g, w, hand=H, ik=ik, method=m))
        fp = build_force_problem(force_model(g, H, ik), w, m)
        prep = fp.prepare()
        out[f"distribute_forces {m} re-solve"] = med(lambda fp=fp, p=prep: fp.read(
            p.solve(b=fp.rhs(w))))
    for label, task in (("planar", Task(mass=0.2, gravity=(0.0, -1.0, 0.0))),
                        ("3-D", DEFAULT_TASK.at(obj))):
        out[f"check_task {label}"] = med(lambda t=task: check_task(g, t, hand=H, ik=ik), 30)
        out[f"check_task {label} re-solve"] = _task_resolve(go, g, ik, H, task, med, planar,
                                                            task_wrenches)
    return {"times": [0.0], "medians": out, "answers": {}}


def _task_resolve(go, g, ik, H, task, med, planar, task_wrenches):
    """check_task's own work past the build: its distinct wrenches re-solved and read on
    a problem prepared once."""
    from graspopt.forces import build_force_problem, force_model
    from graspopt.forces.spatial import build_spatial_problem
    from graspopt.forces.task import is_spatial

    W = np.unique(task_wrenches(task), axis=0)
    if is_spatial(W):
        fp = build_spatial_problem(g, W[0], H, ik, objective="margin")
        ws = list(W)
    else:
        fp = build_force_problem(force_model(g, H, ik), planar(W[0]), "margin")
        ws = [planar(x) for x in W]
    prep = fp.prepare()
    return med(lambda: [fp.read(prep.solve(b=fp.rhs(x))) for x in ws], 30)


def _roots_case(go, reps):
    """The control of the threads rows: the triangle root finder alone (a compiled kernel
    that releases the GIL, no Python between) on the 3,000 triangles of the triangle
    case, serial and in two halves on two threads; near 2x where a second core is free."""
    from concurrent.futures import ThreadPoolExecutor

    from graspopt.hand import _triangle_jit as tj
    from graspopt.hand.ik import labelled_sides, parse_labelings

    obj = _objects(go)["tri"]
    cands = _cands(go, obj, N_CAND)
    H = go.MDH.thesis()
    P = np.array([g.points for g in cands]) - H.tip_radius * np.array([g.normals
                                                                        for g in cands])
    L = labelled_sides(P, parse_labelings("cyclic")[0]).reshape(-1, 3) / H.crank_length
    rho, half = H.axis_radius / H.crank_length, len(L) // 2
    parts = [np.ascontiguousarray(L[:half]), np.ascontiguousarray(L[half:])]
    serial, two = [], []
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(lambda X: tj.roots_small(X, rho, 32, 64), parts))
        for _ in range(5 * reps):
            t0 = time.perf_counter()
            tj.roots_small(L, rho, 32, 64)
            t1 = time.perf_counter()
            list(pool.map(lambda X: tj.roots_small(X, rho, 32, 64), parts))
            serial.append(t1 - t0)
            two.append(time.perf_counter() - t1)
    return {"times": serial, "two": two, "answers": {}}


def worker(case: str, reps: int) -> dict:
    import graspopt as go

    if case == "roots_t2":
        return _roots_case(go, reps)
    if case.startswith("score_"):
        name = case.split("_")[1]
        closed = "_closed" in case
        threads = THREADS if case.endswith("_t2") else None
        return _score_case(go, name, "_dirs" in case or closed, reps, closed, threads)
    if case.startswith("withstand_"):
        return _withstand_case(go, case.endswith("inside"), reps)
    return _oneshot_case(go, reps)


def _profiled(closed: bool):
    """cProfile stats of the after tree's score_grasps with 6 directions (triangle), the
    full call or ``ik_for="closed"``, and its wall time (s) unprofiled."""
    import graspopt as go

    obj = _objects(go)["tri"]
    cands = _cands(go, obj, N_CAND)
    H, D = go.MDH.thesis(), np.array(DIRS, float)
    kw = {"ik_for": "closed"} if closed else {}
    ts, _ = _timed(lambda: go.score_grasps(obj, cands, hand=H, directions=D, **kw), 3)
    pr = cProfile.Profile()
    pr.enable()
    go.score_grasps(obj, cands, hand=H, directions=D, **kw)
    pr.disable()
    return pstats.Stats(pr), min(ts)


def _where(file: str, line: int, fname: str) -> str:
    where = file.split("/graspopt/")[-1] if "/graspopt/" in file else os.path.basename(file)
    return f"`{where}:{line}({fname})`"


def profile_score(top: int = 12, closed: bool = False) -> list[str]:
    """Own-time shares of the after tree's score_grasps with 6 directions (triangle)."""
    st, _ = _profiled(closed)
    total = sum(v[2] for v in st.stats.values()) or 1.0
    rows = sorted(st.stats.items(), key=lambda kv: -kv[1][2])[:top]
    out = ["| own | own ms | calls | function |", "|---|---|---|---|"]
    for (file, line, fname), (_cc, nc, tt, _ct, _) in rows:
        out.append(f"| {100 * tt / total:.0f}% | {tt * 1e3:.1f} | {nc} | "
                   f"{_where(file, line, fname)} |")
    return out


#: The stages of score_grasps as the profile names them (cumulative time of each).
STAGES = (("closure (all candidates)", "batch.py", "_closures"),
          ("IK: the triangle roots (compiled)", "hand/_triangle_jit.py", "roots_small"),
          ("IK: the roots' polish (compiled)", "hand/_triangle_jit.py", "polish_small"),
          ("IK: placement, clearance, ranking", "hand/assemble.py", "place_solutions"),
          ("IK: the IKSolution objects", "hand/ik.py", "solutions_of"),
          ("scales: the stacked models", "withstand/batch.py", "mdh_inputs"),
          ("scales: the compiled simplex", "withstand/scale_kernel.py", "scale_lps"))


def profile_listing(top: int = 40) -> str:
    """The whole profile of both calls: the stages, then cProfile's listing."""
    import io

    out = ["# Where score_grasps' time goes: cProfile of the after tree", "",
           "triangle_345, 1,000 candidates, closure + IK + scale along 6 directions; one "
           "profiled call each after a warm one (`benchmarks/candidates.py "
           "--profile-out`).", ""]
    for closed in (False, True):
        st, wall = _profiled(closed)
        total = sum(v[2] for v in st.stats.values()) or 1.0
        label = 'ik_for="closed"' if closed else "the full call (IK of every candidate)"
        out += [f"## {label}: {wall:.3f} s unprofiled ({N_CAND / wall:,.0f} candidates "
                f"per second), {total:.3f} s profiled", "", "| stage | cumulative ms | "
                "share |", "|---|---|---|"]
        for name, file, fn in STAGES:
            ct = sum(v[3] for (f, _, n), v in st.stats.items() if f.endswith(file)
                     and n == fn)
            out.append(f"| {name} | {ct * 1e3:.1f} | {100 * ct / total:.0f}% |")
        buf = io.StringIO()
        st.stream = buf
        st.sort_stats("tottime").print_stats(top)
        text = buf.getvalue().replace(str(ROOT) + "/", "")
        out += ["", "```", text[text.index("ncalls"):].rstrip(), "```", ""]
    return "\n".join(out)


# ------------------------------------------------------------------ the driver side
#: the 1-minute load average after each worker of the run (the machine is shared)
LOAD: list = []
#: ``uptime``'s line when the run starts and when it ends
UPTIME: list = []


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        a, b, c = os.getloadavg()
        return f"load average {a:.2f}, {b:.2f}, {c:.2f}"


def _compare(a: dict, b: dict) -> str:
    """How the after tree's answers compare with the before tree's."""
    if not a:
        return "-"
    if "held" in a:
        return "identical" if a["held"] == b["held"] else "DIFFER"
    same = all(a[k] == b[k] for k in ("closed", "margin", "n_ik"))
    txt = "closure, margins, IK counts identical" if same else "closure/IK DIFFER"
    if a["scale"] is not None:
        x, y = np.array(a["scale"]), np.array(b["scale"])
        codes = np.array_equal(x < 0, y < 0) and np.array_equal(x[x < 0], y[y < 0])
        fin = x >= 0
        rel = float(np.max(np.abs(x[fin] - y[fin]) / (1 + np.abs(y[fin])), initial=0.0))
        txt += f"; scales {'' if codes else 'NOT '}same where nan/inf, max rel. diff {rel:.1e}"
    return txt


def run(rounds: int, base_rev: str | None, profile_out: str | None = None) -> str:
    rev = base_rev or subprocess.run(["git", "-C", str(ROOT), "merge-base", "HEAD", "main"],
                                     check=True, capture_output=True,
                                     text=True).stdout.strip()
    res: dict = {c: {"before": [], "after": []} for c in CASES}
    UPTIME.append(_uptime())
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp)
        export_tree(rev, base)
        for _ in range(rounds):  # interleaved: before, after, before, after, ...
            for case in CASES:
                reps = 3
                for side, tree in (("before", base), ("after", ROOT)):
                    if side == "before" and case.endswith("_t2"):
                        continue  # compared with the before tree's serial call
                    call = f"worker({case!r}, {reps})"
                    res[case][side].append(run_in_tree(tree, "candidates", call))
                    LOAD.append(os.getloadavg()[0])
    UPTIME.append(_uptime())
    if profile_out:
        Path(profile_out).write_text(profile_listing() + "\n")
    return _report(res, rev, rounds)


def _report(res: dict, rev: str, rounds: int) -> str:
    import graspopt

    lines = ["# Candidates, bulk withstands, one-shot force calls: before and after", "",
             f"python {platform.python_version()}, numpy {np.__version__}, "
             f"{platform.machine()}, 2 cores shared with other jobs; before = `git archive "
             f"{rev[:12]}`, after = this tree ({Path(graspopt.__file__).parent.parent.name}); "
             f"{rounds} interleaved rounds of worker processes, medians of every timed call.",
             "", "Wall: the wall-clock medians; CPU: the medians of the same calls' process "
             "time (the worker's own CPU time, less disturbed by the other jobs on the "
             "machine).", "", f"The machine's load (`uptime`) when the run started: "
             f"`{UPTIME[0] if UPTIME else '-'}`; when it ended: "
             f"`{UPTIME[-1] if UPTIME else '-'}`.", "",
             "| case | before s | after s | speed-up | per second after | before CPU s | "
             "after CPU s | CPU speed-up | per CPU second after | answers |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    labels = {"score_tri": "score_grasps, 1,000 candidates (triangle_345): closure + IK",
              "score_tri_dirs": "score_grasps, 1,000 candidates (triangle_345): closure + "
                                "IK + scale along 6 directions",
              "score_tri_closed": "score_grasps, 1,000 candidates (triangle_345): closure + "
                                  "6 scales, IK of the closed ones (after: `ik_for="
                                  "\"closed\"`; before: the full call)",
              "score_20gon": "score_grasps, 1,000 candidates (random 20-gon): closure + IK",
              "score_20gon_dirs": "score_grasps, 1,000 candidates (random 20-gon): closure "
                                  "+ IK + scale along 6 directions",
              "score_20gon_closed": "score_grasps, 1,000 candidates (random 20-gon): closure "
                                    "+ 6 scales, IK of the closed ones (after: `ik_for="
                                    "\"closed\"`; before: the full call)",
              "withstand_box": "withstands, 10^6 wrenches uniform in a box around the set",
              "withstand_inside": "withstands, 10^6 wrenches inside the set"}
    for case, label in labels.items():
        b = statistics.median([t for r in res[case]["before"] for t in r["times"]])
        a = statistics.median([t for r in res[case]["after"] for t in r["times"]])
        n = N_CAND if case.startswith("score") else 10**6
        extra = res[case]["after"][0]
        what = (f"{extra['feasible']} closed and reachable" if "feasible" in extra
                else f"{extra['held']} held")
        same = _compare(extra["answers"], res[case]["before"][0]["answers"])
        if case.endswith("_closed"):
            same = same.replace("IK counts", "IK counts (of the closed)")
        cpu = "- | - | - | - | "
        if "cpu" in extra:
            cb = statistics.median([t for r in res[case]["before"] for t in r["cpu"]])
            ca = statistics.median([t for r in res[case]["after"] for t in r["cpu"]])
            cpu = f"{cb:.3f} | {ca:.3f} | {cb / ca:.2f}x | {n / ca:,.0f} | "
        lines.append(f"| {label} ({what}) | {b:.3f} | {a:.3f} | {b / a:.1f}x | {n / a:,.0f} | "
                     f"{cpu}{same} |")
    lines += _threads_table(res, labels)
    lines += _oneshot_table(res["oneshot"])
    lines += ["", "Targets (issue 30): 20,000 candidates per second with closure, IK and 6 "
              "scales; 10^6 wrenches in 0.1 s; one-shot calls within 5x their prepared "
              "re-solve.", ""]
    lines += _verdict(res)
    lines += ["", "## What holds the GIL (after, serial, triangle_345, closure + IK + 6 "
              "directions, one call, own CPU time)", ""]
    lines += gil_table(False)
    lines += ["", '## The same with `ik_for="closed"`', ""]
    lines += gil_table(True)
    lines += ["", "## Where score_grasps' time goes (after, triangle_345, closure + IK + 6 "
              "directions, one call)", ""]
    lines += profile_score()
    lines += ["", '## The same with `ik_for="closed"`', ""]
    lines += profile_score(closed=True)
    return "\n".join(lines)


def _med(res: dict, case: str, side: str, key: str = "times") -> float:
    return statistics.median([t for r in res[case][side] for t in r[key]])


def _threads_table(res: dict, labels: dict) -> list[str]:
    """The ``_t2`` cases beside the serial ones: wall clock (the threads' CPU summed)."""
    out = ["", f"## Worker threads: `threads={THREADS}` against the serial call (wall clock)",
           "", f"Each row: the before tree's serial call, the after tree's serial call and "
           f"its `threads={THREADS}` call of the same case (the CPU column sums both "
           "threads' time). The 1-minute load average during the run: "
           f"{min(LOAD):.1f} to {max(LOAD):.1f} (median {statistics.median(LOAD):.1f}) on "
           f"{os.cpu_count()} cores.", "",
           f"| case | before s | after serial s | after threads={THREADS} s | threads "
           f"speed-up | speed-up over before | per second threads={THREADS} | after serial "
           f"CPU s | threads={THREADS} CPU s | answers (threads={THREADS} against before) |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for case in [c for c in CASES if c.startswith("score_") and c.endswith("_t2")]:
        base = case[:-3]
        b, a, t = (_med(res, base, "before"), _med(res, base, "after"),
                   _med(res, case, "after"))
        ca, ct = _med(res, base, "after", "cpu"), _med(res, case, "after", "cpu")
        same = _compare(res[case]["after"][0]["answers"], res[base]["before"][0]["answers"])
        ident = res[case]["after"][0]["answers"] == res[base]["after"][0]["answers"]
        out.append(f"| {labels[base]} | {b:.3f} | {a:.3f} | {t:.3f} | {a / t:.2f}x | "
                   f"{b / t:.2f}x | {N_CAND / t:,.0f} | {ca:.3f} | {ct:.3f} | {same}; "
                   f"{'identical to' if ident else 'DIFFER from'} the serial call's |")
    rs, rt = _med(res, "roots_t2", "after"), _med(res, "roots_t2", "after", "two")
    out += ["", f"Control (whether a second core was free): the triangle root finder alone "
            f"(`roots_small`, no Python between, the GIL released) on the triangle case's "
            f"3,000 triangles takes {rs * 1e3:.1f} ms serial and {rt * 1e3:.1f} ms in two "
            f"halves on two threads ({rs / rt:.2f}x; 2x where a core is free)."]
    return out


def _verdict(res: dict) -> list[str]:
    """Whether the 20,000 per second are reached by the full call (closure, the IK of
    every candidate, 6 scales: issue 30's target) and by ``ik_for="closed"``, on which
    clock."""
    cases = ("score_tri_dirs", "score_tri_closed")
    wall = {c: N_CAND / _med(res, c, "after") for c in cases}
    cpu = {c: N_CAND / _med(res, c, "after", "cpu") for c in cases}
    thr = {c: N_CAND / _med(res, c + "_t2", "after") for c in cases}

    def said(c: str) -> str:
        return "reached" if max(wall[c], thr[c]) >= 20000 else "not reached"

    return [f"The full call (closure, the IK of every candidate, 6 scales; triangle_345, "
            f"this run), issue 30's target: {said('score_tri_dirs')} on the wall clock: "
            f"{wall['score_tri_dirs']:,.0f} candidates per second serial and "
            f"{thr['score_tri_dirs']:,.0f} with `threads={THREADS}`. The planner's call "
            f"`ik_for=\"closed\"` (the IK of the closed candidates only): "
            f"{said('score_tri_closed')}: {wall['score_tri_closed']:,.0f} serial and "
            f"{thr['score_tri_closed']:,.0f} with `threads={THREADS}`. Per second of the "
            f"worker's CPU time (serial): {cpu['score_tri_dirs']:,.0f} (full call) and "
            f"{cpu['score_tri_closed']:,.0f} (`ik_for=\"closed\"`). Where the serial time "
            f"goes and what of it holds the GIL (which bounds what threads can gain): the "
            f"tables below; the whole profile with the time per stage: "
            f"`candidates_profile.md`."]


def _nogil_kernel(file: str, fname: str) -> bool:
    """Whether ``fname`` of ``file`` is one of graspopt's compiled kernels that release
    the GIL (numba's ``nogil=True``)."""
    import importlib

    from graspopt._jit import KERNEL_MODULES

    for rel in KERNEL_MODULES:
        if file.endswith("graspopt/" + rel):
            mod = importlib.import_module("graspopt." + rel[:-3].replace("/", "."))
            fn = getattr(mod, fname, None)
            return bool(getattr(fn, "targetoptions", {}).get("nogil"))
    return False


def gil_table(closed: bool, top: int = 8) -> list[str]:
    """Own CPU time of one serial call split into the kernels that release the GIL and
    the rest (Python, and numpy calls, counted as holding it), with the best wall time
    ``T`` threads can reach by that split: ``max(held, total / T)``."""
    import graspopt as go

    obj = _objects(go)["tri"]
    cands = _cands(go, obj, N_CAND)
    H, D = go.MDH.thesis(), np.array(DIRS, float)
    kw = {"ik_for": "closed"} if closed else {}
    _timed(lambda: go.score_grasps(obj, cands, hand=H, directions=D, **kw), 5)
    cpu = statistics.median(_CPU)  # unprofiled
    pr = cProfile.Profile(time.process_time)
    pr.enable()
    go.score_grasps(obj, cands, hand=H, directions=D, **kw)
    pr.disable()
    stats = pstats.Stats(pr).stats
    total = sum(v[2] for v in stats.values()) or 1.0
    free = {k: v[2] for k, v in stats.items() if _nogil_kernel(k[0], k[2])}
    held = {k: v[2] for k, v in stats.items() if k not in free}
    npy = sum(t for k, t in held.items() if "numpy" in k[0] or k[0] == "~")
    f = sum(free.values())
    h = max(cpu - f, 0.0)  # the kernels' own time is not inflated by the profiler
    out = [f"CPU time {cpu * 1e3:.1f} ms unprofiled ({total * 1e3:.1f} ms profiled: the "
           f"Python parts inflated by the profiler); compiled kernels that release the GIL "
           f"{f * 1e3:.1f} ms ({100 * f / cpu:.0f}%), the rest (unprofiled: the CPU time less "
           f"the kernels') {h * 1e3:.1f} ms ({100 * h / cpu:.0f}%; numpy's and built-in calls "
           f"{100 * npy / max(total - f, 1e-12):.0f}% of it when profiled). Two threads can at "
           f"best take max(held, total / 2) = {max(h, cpu / 2) * 1e3:.1f} ms "
           f"({cpu / max(h, cpu / 2):.2f}x the serial call).", "",
           "| holds the GIL | own ms | calls | function |", "|---|---|---|---|"]
    for k, t in sorted(held.items(), key=lambda kv: -kv[1])[:top]:
        out.append(f"| yes | {t * 1e3:.1f} | {stats[k][1]} | {_where(k[0], k[1], k[2])} |")
    for k, t in sorted(free.items(), key=lambda kv: -kv[1]):
        out.append(f"| no | {t * 1e3:.1f} | {stats[k][1]} | {_where(k[0], k[1], k[2])} |")
    return out


def _oneshot_table(rows: dict) -> list[str]:
    out = ["", "## One-shot calls against their prepared re-solve (microseconds, medians)", "",
           "| call | before one-shot | after one-shot | speed-up | prepared re-solve | "
           "after / re-solve |", "|---|---|---|---|---|---|"]
    meds = {side: {k: statistics.median([r["medians"][k] for r in rows[side]])
                   for k in rows[side][0]["medians"]} for side in ("before", "after")}
    for k in meds["after"]:
        if k.endswith("re-solve"):
            continue
        b, a, r = meds["before"][k], meds["after"][k], meds["after"][k + " re-solve"]
        out.append(f"| {k} | {b * 1e6:.0f} | {a * 1e6:.0f} | {b / a:.1f}x | {r * 1e6:.0f} | "
                   f"{a / r:.1f}x |")
    return out


def main(argv=None) -> int:
    options = [("--rounds", {"type": int, "default": 3, "help": "interleaved rounds"}),
               ("--base-rev", {"default": None, "help": "the before revision (default: the "
                               "merge-base of HEAD and main)"}),
               ("--profile-out", {"default": None, "help": "write the whole profile of "
                                  "score_grasps (both calls) to this file"})]
    return script_main(__doc__, run, options, argv)


if __name__ == "__main__":
    sys.exit(main())
