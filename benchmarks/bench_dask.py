"""The YCB library benchmark (``graspopt bench ycb``: every stage, every installed
solver, 1214 sections) on a subset, serial and on Dask, with where its time goes
(issue 30, item 5).

One run, side by side on the same problems (every ``--every``-th section of the
``ycb`` set, ``--limit`` of them):

1. serial, in this process (``run_benchmark(workers=1)``): the wall time and the time
   inside the timed calls (the rows' ``seconds``), per stage and formulation, and the
   whole set's time extrapolated from the subset's per-problem time;
2. a Dask ``LocalCluster`` of 1 worker and one of 2 (one thread each, worker processes),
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

Run: ``python benchmarks/bench_dask.py [--limit 12] [--every 100] [--rounds 3]
[--base REF] [--whole none|default|ci|both] [--out FILE]``.
"""

from __future__ import annotations

import collections
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import script_main

from graspopt.bench import load_set, read_rows, run_benchmark
from graspopt.bench.runner import chunk_size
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
t0 = time.perf_counter()
run_benchmark(probs, out, workers=1)
print(time.perf_counter() - t0)
"""


def _base_tree(ref: str, folder: Path) -> Path:
    """The repository at ``ref`` extracted into ``folder / "base"`` (git archive)."""
    here = Path(__file__).resolve().parents[1]
    dest = folder / "base"
    dest.mkdir()
    arch = subprocess.run(["git", "-C", str(here), "archive", ref], check=True,
                          capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=arch, check=True)
    return dest


def _base_run(tree: Path, every: int, limit: int, path: Path) -> float:
    """The serial run's seconds in ``tree`` (its rows written to ``path``)."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, "-c", _BASE_RUN, str(every), str(limit), str(path)],
                         cwd=tree, env=env, check=True, capture_output=True, text=True).stdout
    return float(out.split()[-1])


def _noop(x: int) -> int:
    return x


def _timed_run(probs, path: Path, **kw) -> tuple[float, list[dict]]:
    t0 = time.perf_counter()
    run_benchmark(probs, path, **kw)
    return time.perf_counter() - t0, read_rows(path)


# size: the runs, interleaved round by round, and their table in one place
def _whole(which: str, every_: list, refs: dict) -> str:
    """The whole set once on two local worker processes (``graspopt bench ycb --workers 2``)
    with every installed solver (``which="default"``) or :data:`CI_SOLVERS` (``"ci"``):
    its wall time, and whether its rows of the subset's problems are the subset runs'."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "whole.csv"
        t0 = time.perf_counter()
        run_benchmark(every_, path, workers=2, solvers=CI_SOLVERS if which == "ci" else None)
        t = time.perf_counter() - t0
        rows = read_rows(path)
    done = sum(r["stage"] == "done" for r in rows)
    ans, ref = _answers(rows), refs["ci" if which == "ci" else "all"]
    same = all(ans.get(k) == v for k, v in ref.items())
    what = "the CI-installed solvers" if which == "ci" else "every installed solver"
    return (f"- the whole set, run once on 2 local worker processes ({what}): {t:.0f} s wall, "
            f"{done} problems, {len(rows) - done} rows; the subset's rows the same: "
            f"{'yes' if same else 'NO'}")


def run(limit: int = 12, every: int = 100, rounds: int = 3, base: str | None = None,
        whole: str = "none") -> str:
    from dask.distributed import Client, LocalCluster, wait

    every_ = load_set("ycb")
    probs = every_[::every][:limit]
    n = len(probs)
    plan = [("serial", 0, 1), ("serial-ci", 0, 1)] + [
        (f"w{w}{m}", w, c) for w in (1, 2) for m, c in (("one", 1), ("auto", chunk_size(n, w)))]
    plan += [("base", 0, 1)] if base else []
    times: dict = {t: [] for t, _, _ in plan}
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
                if tag == "base":
                    path = folder / f"base-{r}.csv"
                    t, rows = _base_run(tree, every, limit, path), read_rows(path)
                else:
                    t, rows = _timed_run(probs, folder / f"{tag}-{r}.csv", **kw)
                times[tag].append(t)
                ref = refs.setdefault("ci" if tag == "serial-ci" else "all", _answers(rows))
                same[tag] &= _answers(rows) == ref
                print(f"round {r + 1} {tag}: {t:.1f} s", file=sys.stderr, flush=True)
        ser = read_rows(folder / f"serial-{rounds - 1}.csv")
    whole_lines = [_whole(w, every_, refs) for w in ("default", "ci") if whole in (w, "both")]
    med = {t: statistics.median(v) for t, v in times.items()}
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
         f"median of {rounds} rounds, the runs interleaved (the order rotated each round).",
         "", "| run | tasks | wall s | s / problem | same rows in every run |",
         "|---|---|---|---|---|"]
    for tag, w, c in plan:
        what = {"serial": "serial, this process",
                "serial-ci": "serial, this process, the CI-installed solvers",
                "base": f"serial, the tree at {base} (a subprocess)"}.get(
            tag, f"Dask, {w} worker(s), {c} problem(s) per task")
        L.append(f"| {what} | {'-' if w == 0 else -(-n // c)} | {med[tag]:.1f} | "
                 f"{med[tag] / n:.3f} | {'yes' if same[tag] else 'NO'} |")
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
                 f"task ({task_s:.2f} s at the serial rate)")
    for tag, what in (("serial", "every installed solver"), ("serial-ci", "the CI-installed "
                                                              "solvers")):
        t = med[tag] / n * len(every_)
        L.append(f"- whole set at the serial rate, {what}: {t:.0f} s on one core, "
                 f"{t / 2:.0f} s on two at perfect efficiency")
    if base:
        L.append(f"- this tree against {base}, serial: {med['base']:.1f} s / {t_ser:.1f} s = "
                 f"{med['base'] / t_ser:.2f}x faster, the same rows "
                 f"({'yes' if same['base'] else 'NO'})")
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
                     "help": "also run the whole set once on 2 local workers"})]))
