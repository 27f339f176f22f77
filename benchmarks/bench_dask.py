"""The YCB library benchmark (``graspopt bench ycb``: every stage, every installed
solver, 1214 sections) on a subset, serial and on Dask, with where its time goes
(issue 30, item 5).

One run, side by side on the same problems (every ``--every``-th section of the
``ycb`` set, ``--limit`` of them):

1. serial, in this process (``run_benchmark(workers=1)``): the wall time and the time
   inside the timed calls (the rows' ``seconds``), per stage and formulation, and the
   whole set's time extrapolated from the subset's per-problem time;
2. a Dask ``LocalCluster`` of 1 worker and one of 2 (one thread each, worker processes,
   :data:`graspopt.bench.runner.DASK_CONFIG`: the workers' profiler off),
   one problem per task and then chunked (:func:`graspopt.bench.runner.chunk_size`):
   the wall times, the efficiency from 1 to 2 workers ``T1 / (2 T2)``, and the per-task
   overhead: Dask's own cost of a task on that cluster (the wall time of 400 empty
   tasks over 400) as a share of a task's time (its problems at the serial rate); the
   Dask run's wall time beyond the serial run's is given beside it (it holds the
   workers' first calls too).

3. serial again with the solvers a fresh install has (:data:`CI_SOLVERS`: what
   ``pip install -e '.[test]'`` brings, which the README's set-up and ``.ci/run`` use;
   here qoco, piqp, ProxQP and ECOS are installed as well): the issue's 120 s asks for
   the benchmark on this machine, and the two configurations differ in solvers run.

4. with ``--base REF``: serial in a copy of the repository at ``REF`` (``git archive``, in
   a subprocess, after its own warm-up), for the speed-up of this tree over it on the
   same problems: its rows must be this tree's rows (the same hash).

5. with ``--whole default|ci|both``: the whole set once, on two local worker processes,
   in that configuration (or each in turn), after the rounds, the clusters closed.

The runs take turns, round by round (the machine's speed drifts). Every row's
answer (status, objective, agreement) is compared with the first run of its
configuration: the runs must give the same rows, whatever runs them.

6. with ``--profile-out FILE``: a cProfile of the serial subset on this process's CPU
   clock (where the time goes, whatever else the machine runs).

7. with ``--what withstand``: only the withstand stage's per-wrench ``withstands`` calls
   (daqp and clarabel), this tree and ``--base`` each in a subprocess, interleaved, on the
   CPU clock, every answer hashed (``bench_dask_withstand.md``).

Every run's wall time is given beside its CPU time (this process's and, on Dask, its
workers') and the machine's load at its start: on a machine shared with other jobs the
wall time stretches with the load, the CPU time is the work done.

Run: ``python benchmarks/bench_dask.py [--limit 12] [--every 100] [--rounds 3]
[--base REF] [--whole none|default|ci|both] [--profile-out FILE] [--out FILE]``.
"""

from __future__ import annotations

import collections
import math
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import export_tree, script_main

from graspopt.bench import load_set, read_rows, run_benchmark
from graspopt.bench.runner import DASK_CONFIG, chunk_size
from graspopt.bench.stages import row_key

#: The backends a fresh install brings (the project's dependencies: clarabel, osqp, highspy,
#: daqp, qpsolvers, cvxpy with its clarabel, osqp, scs and highspy), less what
#: ``graspopt bench`` leaves out by default (cvxpy's sub-solvers, qpsolvers' SCS).
CI_SOLVERS = ["clarabel", "osqp", "highs", "daqp", "cvxpy", "qpsolvers:clarabel",
              "qpsolvers:daqp", "qpsolvers:highs", "qpsolvers:osqp"]


def _answers(rows: list[dict]) -> dict:
    def val(x):
        return "nan" if isinstance(x, float) and math.isnan(x) else repr(x)
    return {row_key(r): (r["status"], val(r["objective"]), r["agree"], bool(r["error"]))
            for r in rows}


#: The serial run in the base tree: its warm-up, then the timed run (seconds on stdout).
_BASE_RUN = """
import sys, time, warnings
warnings.simplefilter("ignore")
from graspopt.bench import load_set, run_benchmark
every, limit, out = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
probs = load_set("ycb")[::every][:limit]
run_benchmark(probs[:1], out + ".warm.csv", workers=1)
t0, c0 = time.perf_counter(), time.process_time()
run_benchmark(probs, out, workers=1)
print(time.perf_counter() - t0, time.process_time() - c0)
"""


def _base_tree(ref: str, folder: Path) -> Path:
    """The repository at ``ref`` extracted into ``folder / "base"`` (git archive)."""
    dest = folder / "base"
    dest.mkdir()
    return export_tree(ref, dest)


def _base_run(tree: Path, every: int, limit: int, path: Path) -> tuple[float, float]:
    """The serial run's wall and CPU seconds in ``tree`` (its rows written to ``path``)."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, "-c", _BASE_RUN, str(every), str(limit), str(path)],
                         cwd=tree, env=env, check=True, capture_output=True, text=True).stdout
    wall, cpu = out.split()[-2:]
    return float(wall), float(cpu)


def _noop(x: int) -> int:
    return x


def _cpu(client=None) -> float:
    """CPU seconds so far of this process, plus its Dask workers' when ``client`` is given
    (each worker process's own clock: the work done, whatever else the machine runs)."""
    here = time.process_time()
    if client is None:
        return here
    return here + sum(client.run(time.process_time).values())


def _timed_run(probs, path: Path, **kw) -> tuple[float, float, list[dict]]:
    """Wall and CPU seconds of one run (CPU: this process and, on Dask, its workers)."""
    client = kw.get("scheduler")
    c0 = _cpu(client)
    t0 = time.perf_counter()
    run_benchmark(probs, path, **kw)
    t = time.perf_counter() - t0
    return t, _cpu(client) - c0, read_rows(path)


# size: the runs, interleaved round by round, and their table in one place
def _whole(which: str, every_: list, refs: dict) -> str:
    """The whole set once on two local worker processes (``graspopt bench ycb --workers 2``)
    with every installed solver (``which="default"``) or :data:`CI_SOLVERS` (``"ci"``):
    its wall time, and whether its rows of the subset's problems are the subset runs'."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "whole.csv"
        load = os.getloadavg()[0]
        c0 = resource.getrusage(resource.RUSAGE_CHILDREN)  # the workers, once reaped
        t0 = time.perf_counter()
        run_benchmark(every_, path, workers=2, solvers=CI_SOLVERS if which == "ci" else None)
        t = time.perf_counter() - t0
        c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
        rows = read_rows(path)
    done = sum(r["stage"] == "done" for r in rows)
    ans, ref = _answers(rows), refs["ci" if which == "ci" else "all"]
    same = all(ans.get(k) == v for k, v in ref.items())
    what = "the CI-installed solvers" if which == "ci" else "every installed solver"
    return (f"- the whole set, run once on 2 local worker processes ({what}): {t:.0f} s wall "
            f"(load {load:.1f} at its start), the workers' CPU {cpu:.0f} s ({cpu / 2:.0f} s on "
            f"two idle cores at perfect efficiency), {done} problems, {len(rows) - done} rows; "
            f"the subset's rows the same: {'yes' if same else 'NO'}")


def run(limit: int = 12, every: int = 100, rounds: int = 3, base: str | None = None,
        whole: str = "none", profile_out: str | None = None, what: str = "all") -> str:
    if what == "withstand":
        return withstand_ab(base or "main", every, limit, max(rounds, 2))
    import dask
    from dask.distributed import Client, LocalCluster, wait

    dask.config.set(DASK_CONFIG)  # the workers' profiler and monitors quieted

    every_ = load_set("ycb")
    probs = every_[::every][:limit]
    n = len(probs)
    plan = [("serial", 0, 1), ("serial-ci", 0, 1)] + [
        (f"w{w}{m}", w, c) for w in (1, 2) for m, c in (("one", 1), ("auto", chunk_size(n, w)))]
    plan += [("base", 0, 1)] if base else []
    times: dict = {t: [] for t, _, _ in plan}
    cpus: dict = {t: [] for t, _, _ in plan}
    loads: dict = {t: [] for t, _, _ in plan}
    same: dict = {t: True for t, _, _ in plan}
    refs: dict = {}
    cost: dict = {}
    with tempfile.TemporaryDirectory() as tmp, \
            LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                         dashboard_address=None) as c1, Client(c1) as k1, \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                         dashboard_address=None) as c2, Client(c2) as k2:
        folder, clients = Path(tmp), {1: k1, 2: k2}
        tree = _base_tree(base, folder) if base else None
        run_benchmark(probs[:1], folder / "warm.csv", workers=1)  # this process warmed
        for w, k in clients.items():  # each worker's kernels loaded, solvers imported
            run_benchmark(probs[:w], folder / f"warm{w}.csv", scheduler=k, chunk=1)
            t0 = time.perf_counter()
            wait(k.map(_noop, range(400), pure=False))
            cost[w] = (time.perf_counter() - t0) / 400  # Dask's own cost of a task
        for r in range(rounds):
            for tag, w, c in plan[r % len(plan):] + plan[:r % len(plan)]:  # rotated
                kw = {"workers": 1} if w == 0 else {"scheduler": clients[w], "chunk": c}
                if tag == "serial-ci":
                    kw["solvers"] = CI_SOLVERS
                loads[tag].append(os.getloadavg()[0])
                if tag == "base":
                    path = folder / f"base-{r}.csv"
                    (t, cpu), rows = _base_run(tree, every, limit, path), read_rows(path)
                else:
                    t, cpu, rows = _timed_run(probs, folder / f"{tag}-{r}.csv", **kw)
                times[tag].append(t)
                cpus[tag].append(cpu)
                ref = refs.setdefault("ci" if tag == "serial-ci" else "all", _answers(rows))
                same[tag] &= _answers(rows) == ref
                print(f"round {r + 1} {tag}: {t:.1f} s, CPU {cpu:.1f} s, load "
                      f"{loads[tag][-1]:.1f}", file=sys.stderr, flush=True)
        ser = read_rows(folder / f"serial-{rounds - 1}.csv")
    if profile_out:
        profile(probs, profile_out)
    whole_lines = [_whole(w, every_, refs) for w in ("default", "ci") if whole in (w, "both")]
    med = {t: statistics.median(v) for t, v in times.items()}
    cmed = {t: statistics.median(v) for t, v in cpus.items()}
    lmed = {t: statistics.median(v) for t, v in loads.items()}
    t_ser = med["serial"]
    timed = collections.Counter()
    for r in ser:
        if r["stage"] != "done" and not math.isnan(r["seconds"]):
            timed[f"{r['stage']} {r['formulation']} ({r['solver']})"] += r["seconds"]
    total_timed = sum(timed.values())
    L = ["# The YCB library benchmark: serial and on Dask, and where its time goes", "",
         f"python {platform.python_version()}, {platform.machine()}, 2 cores shared with "
         f"other jobs. {n} of the {len(every_)} sections of the `ycb` set (every {every}-th),"
         " every stage, every installed solver (`graspopt bench ycb`'s defaults); each run's "
         f"median of {rounds} rounds, the runs interleaved (the order rotated each round)."
         f" The machine's load (1-minute average, {os.cpu_count()} cores) at the start of "
         f"the runs: median {statistics.median(sum(loads.values(), [])):.1f}, "
         f"{min(sum(loads.values(), [])):.1f} to {max(sum(loads.values(), [])):.1f}: "
         "the wall times stretch with it; the CPU times (each process's own clock, the Dask "
         "workers' summed) are the work done, whatever else runs.",
         "", "| run | tasks | wall s | CPU s | s / problem | CPU s / problem | load | "
         "same rows in every run |", "|---|---|---|---|---|---|---|---|"]
    for tag, w, c in plan:
        what = {"serial": "serial, this process",
                "serial-ci": "serial, this process, the CI-installed solvers",
                "base": f"serial, the tree at {base} (a subprocess)"}.get(
            tag, f"Dask, {w} worker(s), {c} problem(s) per task")
        L.append(f"| {what} | {'-' if w == 0 else -(-n // c)} | {med[tag]:.1f} | "
                 f"{cmed[tag]:.1f} | {med[tag] / n:.3f} | {cmed[tag] / n:.3f} | "
                 f"{lmed[tag]:.1f} | {'yes' if same[tag] else 'NO'} |")
    L += [""]
    for mode in ("one", "auto"):
        c1_ = next(c for t, w, c in plan if t == f"w1{mode}")
        c2_ = next(c for t, w, c in plan if t == f"w2{mode}")
        t1, t2 = med[f"w1{mode}"], med[f"w2{mode}"]
        task_s = t_ser / n * c1_
        L.append(f"- {'one problem per task' if mode == 'one' else 'chunked'} ({c1_} and "
                 f"{c2_} problems per task with 1 and 2 workers): efficiency from 1 to 2 "
                 f"workers T1 / (2 T2) = {t1 / (2 * t2):.2f}; Dask's cost of a task "
                 f"{cost[1] * 1e3:.1f} ms (1 worker), {100 * cost[1] / task_s:.2f} % of a "
                 f"task ({task_s:.2f} s at the serial rate); CPU on the cluster over the "
                 f"serial run's {cmed[f'w2{mode}'] / cmed['serial']:.2f} (2 workers)")
    for tag, what in (("serial", "every installed solver"), ("serial-ci", "the CI-installed "
                                                              "solvers")):
        t = med[tag] / n * len(every_)
        c = cmed[tag] / n * len(every_)
        L.append(f"- whole set at the serial rate, {what}: {t:.0f} s on one core, "
                 f"{t / 2:.0f} s on two at perfect efficiency; at its CPU rate {c:.0f} s of "
                 f"CPU, {c / 2:.0f} s on two idle cores at perfect efficiency")
    if base:
        L.append(f"- this tree against {base}, serial: {med['base']:.1f} s / {t_ser:.1f} s = "
                 f"{med['base'] / t_ser:.2f}x faster; CPU {cmed['base']:.1f} s / "
                 f"{cmed['serial']:.1f} s = {cmed['base'] / cmed['serial']:.2f}x; the same "
                 f"rows ({'yes' if same['base'] else 'NO'})")
    L += whole_lines
    L += [
          f"- time inside the timed calls (the last serial run): {total_timed:.1f} s of its "
          f"{times['serial'][-1]:.1f} s ({100 * total_timed / times['serial'][-1]:.0f} %)",
          "",
          "| timed call (solver) | s | share |", "|---|---|---|"]
    for k, v in timed.most_common(12):
        L.append(f"| {k} | {v:.2f} | {100 * v / total_timed:.1f} % |")
    per_solver = collections.Counter()
    for k, v in timed.items():
        per_solver[k.rsplit("(", 1)[1].rstrip(")").removeprefix("lp:")] += v
    L += ["", "| solver (every stage) | s | share |", "|---|---|---|"]
    for k, v in per_solver.most_common():
        L.append(f"| {k} | {v:.2f} | {100 * v / total_timed:.1f} % |")
    L += ["", f"Median problem: {statistics.median(_per_problem(ser)):.3f} s in its timed "
          "calls."]
    return "\n".join(L)


def profile(probs: list, path: str, top: int = 30) -> None:
    """cProfile of the serial run of ``probs`` (every stage, every installed solver) on this
    process's CPU clock (``time.process_time``: the machine's other jobs do not count),
    written to ``path``: CPU seconds per stage and solver family, then the functions by
    cumulative and by own CPU time."""
    import cProfile
    import io
    import pstats

    from graspopt.bench.stages import run_problem, solvers_by_kind

    sk = solvers_by_kind()
    run_problem(probs[0], solvers=sk)  # warm: the kernels loaded, the solvers imported
    pr = cProfile.Profile(time.process_time)
    pr.enable()
    for p in probs:
        run_problem(p, solvers=sk)
    pr.disable()
    st = pstats.Stats(pr)
    total = st.total_tt
    stage = {n: ct for (f, _, n), (_, _, _, ct, _) in st.stats.items()
             if f.endswith("bench/stages.py") and n.startswith("_stage_")}
    per = {n: ct for (f, _, n), (_, _, _, ct, _) in st.stats.items()
           if (f.endswith("withstand/queries.py") and n == "_per_wrench")
           or (f.endswith("cvxpy/problems/problem.py") and n == "solve")}
    L = [f"# Profile: the ycb benchmark's run_problem on {len(probs)} sections, CPU time", "",
         f"python {platform.python_version()}, {platform.machine()}, 2 cores shared with other "
         f"jobs (load {os.getloadavg()[0]:.1f}); the profiler's clock is this process's CPU "
         f"time: {total:.2f} s under the profiler (its own cost included).", "",
         "| part | CPU s | share |", "|---|---|---|"]
    names = {"_per_wrench": "withstands' per-wrench solves (daqp, clarabel)",
             "solve": "cvxpy's Problem.solve (every stage)"}
    for n, ct in sorted({**stage, **per}.items(), key=lambda kv: -kv[1]):
        what = names.get(n, f"stage {n.removeprefix('_stage_')}")
        L.append(f"| {what} | {ct:.2f} | {100 * ct / total:.1f} % |")
    for key, title in (("cumulative", "by cumulative CPU time"), ("tottime", "by own CPU time")):
        buf = io.StringIO()
        pstats.Stats(pr, stream=buf).sort_stats(key).print_stats(top)
        text = buf.getvalue().replace(str(Path.cwd()) + "/", "")
        text = text.replace(sys.prefix + "/lib/python" + platform.python_version()[:4], "")
        body = text[text.index("ncalls"):] if "ncalls" in text else text
        L += ["", f"## {title}", "", "```", body.rstrip(), "```"]
    Path(path).write_text("\n".join(L) + "\n")


#: One tree's per-wrench ``withstands`` calls of the benchmark's withstand stage (200
#: wrenches per section, daqp and clarabel), on this process's CPU clock, best of 3 after a
#: warm-up; prints ``daqp_s clarabel_s answers_hash``.
_WITHSTAND_RUN = """
import sys, time, hashlib, warnings
warnings.simplefilter("ignore")
import numpy as np
from graspopt.bench import load_set
from graspopt.bench.stages import _grasp
from graspopt.withstand import withstands
every, limit = int(sys.argv[1]), int(sys.argv[2])
cases = []
for p in load_set("ycb")[::every][:limit]:
    ctx = {"obj": p.obj()}
    g = _grasp(ctx)
    W = np.random.default_rng(0).uniform(-1, 1, (200, 3)) * [40, 40, 40 * ctx["mic"].radius]
    cases.append((g, W))
h, out = hashlib.sha256(), []
for s in ("daqp", "clarabel"):
    withstands(cases[0][0], cases[0][1], solver=s, method="lp", f_max=45.9)
    best = float("inf")
    for rep in range(3):
        c0 = time.process_time()
        for g, W in cases:
            a = withstands(g, W, solver=s, method="lp", f_max=45.9)
            if rep == 0:
                h.update(a.tobytes())
        best = min(best, time.process_time() - c0)
    out.append(best)
print(out[0], out[1], h.hexdigest()[:16])
"""


def withstand_ab(base: str, every: int = 100, limit: int = 12, rounds: int = 4) -> str:
    """The withstand stage's per-wrench calls in this tree and at ``base``, each in a
    subprocess, interleaved round by round: CPU seconds per solver (medians), their ratio,
    and whether every answer (the boolean arrays, hashed) is the same."""
    here = Path(__file__).resolve().parents[1]
    res: dict = {"this tree": [], base: []}
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"this tree": here, base: _base_tree(base, Path(tmp))}
        for r in range(rounds):
            for tag in (list(trees) if r % 2 == 0 else list(trees)[::-1]):
                env = {**os.environ, "PYTHONPATH": str(trees[tag])}
                out = subprocess.run([sys.executable, "-c", _WITHSTAND_RUN, str(every),
                                      str(limit)], cwd=trees[tag], env=env, check=True,
                                     capture_output=True, text=True).stdout.split()
                res[tag].append((float(out[-3]), float(out[-2]), out[-1], os.getloadavg()[0]))
    L = [f"# The withstand stage's per-wrench calls: this tree beside {base}", "",
         f"python {platform.python_version()}, {platform.machine()}, 2 cores shared with other "
         f"jobs (load {statistics.median(x[3] for v in res.values() for x in v):.1f} at the "
         f"median). `withstands(g, W, solver=s, method=\"lp\", f_max=45.9)` on the 200 wrenches "
         f"of the benchmark's withstand stage, {limit} sections of the `ycb` set (every "
         f"{every}-th); each tree in its own process, CPU seconds (best of 3 after a warm-up), "
         f"the trees interleaved over {rounds} rounds, medians.", "",
         f"| solver | {base} s | this tree s | {base} / this tree | the same answers |",
         "|---|---|---|---|---|"]
    same = len({x[2] for v in res.values() for x in v}) == 1
    for k, s in enumerate(("daqp", "clarabel")):
        a = statistics.median(x[k] for x in res[base])
        b = statistics.median(x[k] for x in res["this tree"])
        L.append(f"| {s} | {a:.3f} | {b:.3f} | {a / b:.2f} | {'yes' if same else 'NO'} |")
    return "\n".join(L)


def _per_problem(rows: list[dict]) -> list[float]:
    per = collections.Counter()
    for r in rows:
        if r["stage"] != "done" and not math.isnan(r["seconds"]):
            per[r["problem"]] += r["seconds"]
    return list(per.values())


if __name__ == "__main__":
    raise SystemExit(script_main(__doc__, run, [
        ("--limit", {"type": int, "default": 12, "help": "sections run"}),
        ("--every", {"type": int, "default": 100, "help": "every N-th section of the set"}),
        ("--rounds", {"type": int, "default": 3}),
        ("--base", {"default": None, "help": "also run serially at this git ref (speed-up)"}),
        ("--whole", {"choices": ("none", "default", "ci", "both"), "default": "none",
                     "help": "also run the whole set once on 2 local workers"}),
        ("--what", {"choices": ("all", "withstand"), "default": "all",
                    "help": "withstand: only the per-wrench withstands calls, beside --base"}),
        ("--profile-out", {"default": None, "dest": "profile_out",
                           "help": "also write a CPU-time profile of the serial subset here"})]))
