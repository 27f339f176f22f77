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

The five runs take turns, round by round (the machine's speed drifts). Every row's
answer (status, objective, agreement) is compared with the first run's: the runs must
give the same rows, whatever runs them.

Run: ``python benchmarks/bench_dask.py [--limit 12] [--every 100] [--rounds 3]
[--out FILE]``.
"""

from __future__ import annotations

import collections
import math
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

from common import script_main

from graspopt.bench import load_set, read_rows, run_benchmark
from graspopt.bench.runner import chunk_size
from graspopt.bench.stages import row_key


def _answers(rows: list[dict]) -> dict:
    def val(x):
        return "nan" if isinstance(x, float) and math.isnan(x) else repr(x)
    return {row_key(r): (r["status"], val(r["objective"]), r["agree"], bool(r["error"]))
            for r in rows}


def _noop(x: int) -> int:
    return x


def _timed_run(probs, path: Path, **kw) -> tuple[float, list[dict]]:
    t0 = time.perf_counter()
    run_benchmark(probs, path, **kw)
    return time.perf_counter() - t0, read_rows(path)


# size: the runs, interleaved round by round, and their table in one place
def run(limit: int = 12, every: int = 100, rounds: int = 3) -> str:
    from dask.distributed import Client, LocalCluster, wait

    every_ = load_set("ycb")
    probs = every_[::every][:limit]
    n = len(probs)
    plan = [("serial", 0, 1)] + [(f"w{w}{m}", w, c) for w in (1, 2)
                                 for m, c in (("one", 1), ("auto", chunk_size(n, w)))]
    times: dict = {t: [] for t, _, _ in plan}
    same: dict = {t: True for t, _, _ in plan}
    cost: dict = {}
    with tempfile.TemporaryDirectory() as tmp, \
            LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                         dashboard_address=None) as c1, Client(c1) as k1, \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                         dashboard_address=None) as c2, Client(c2) as k2:
        folder, clients = Path(tmp), {1: k1, 2: k2}
        run_benchmark(probs[:1], folder / "warm.csv", workers=1)  # this process warmed
        for w, k in clients.items():  # each worker's kernels loaded, solvers imported
            run_benchmark(probs[:w], folder / f"warm{w}.csv", scheduler=k, chunk=1)
            t0 = time.perf_counter()
            wait(k.map(_noop, range(400), pure=False))
            cost[w] = (time.perf_counter() - t0) / 400  # Dask's own cost of a task
        ref = None
        for r in range(rounds):
            for tag, w, c in plan[r % len(plan):] + plan[:r % len(plan)]:  # rotated
                kw = {"workers": 1} if w == 0 else {"scheduler": clients[w], "chunk": c}
                t, rows = _timed_run(probs, folder / f"{tag}-{r}.csv", **kw)
                times[tag].append(t)
                ref = _answers(rows) if ref is None else ref
                same[tag] &= _answers(rows) == ref
                print(f"round {r + 1} {tag}: {t:.1f} s", file=sys.stderr, flush=True)
        ser = rows if tag == "serial" else read_rows(folder / f"serial-{rounds - 1}.csv")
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
        what = "serial, this process" if w == 0 else \
            f"Dask, {w} worker(s), {c} problem(s) per task"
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
    L += [f"- whole set at the serial rate: {t_ser / n * len(every_):.0f} s on one core, "
          f"{t_ser / n * len(every_) / 2:.0f} s on two at perfect efficiency",
          f"- time inside the timed calls (the last serial run): {total_timed:.1f} s of its "
          f"{times['serial'][-1]:.1f} s ({100 * total_timed / times['serial'][-1]:.0f} %)",
          "",
          "| timed call (solver) | s | share |", "|---|---|---|"]
    for k, v in timed.most_common(12):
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
        ("--rounds", {"type": int, "default": 3})]))
