"""The YCB library benchmark (``graspopt bench ycb``: every stage, every installed
solver, 1214 sections) on a subset, serial and on Dask, with where its time goes
(issue 30, item 5).

One run, side by side on the same problems (every ``--every``-th section of the
``ycb`` set, ``--limit`` of them):

1. serial, in this process (``run_benchmark(workers=1)``): the wall time and the time
   inside the timed calls (the rows' ``seconds``), per stage and formulation, and the
   whole set's time extrapolated from the subset's per-problem time;
2. a Dask ``LocalCluster`` of 1 worker, then of 2 (one thread each, worker processes),
   one problem per task and then chunked (:func:`graspopt.bench.runner.chunk_size`):
   the wall times, the efficiency from 1 to 2 workers ``T1 / (2 T2)``, and the per-task
   overhead: Dask's own cost of a task on that cluster (the wall time of 400 empty
   tasks over 400) as a share of a task's time (its problems at the serial rate); the
   Dask run's wall time beyond the serial run's is given beside it (it holds the
   workers' first calls too).

Every row's answer (status, objective, agreement) is compared with the serial run's:
the runs must give the same rows, whatever runs them.

Run: ``python benchmarks/bench_dask.py [--limit 24] [--every 50] [--out FILE]``.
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


def _serial(probs, folder: Path) -> tuple[float, list[dict]]:
    t0 = time.perf_counter()
    path = run_benchmark(probs, folder / "serial.csv", workers=1)
    return time.perf_counter() - t0, read_rows(path)


def _noop(x: int) -> int:
    return x


def _dask(probs, folder: Path, n_workers: int, chunk: int, tag: str
          ) -> tuple[float, list, float]:
    """The Dask run's wall time (s), its rows, and Dask's own cost of a task on this
    cluster (s: the wall time of 400 empty tasks, each its own, over 400)."""
    from dask.distributed import Client, LocalCluster, wait

    with LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        client.run(lambda: __import__("graspopt.bench.stages"))  # imports before the clock
        run_benchmark(probs[:n_workers], folder / f"warm-{tag}.csv", scheduler=client,
                      chunk=1)  # each worker's kernels loaded, solvers imported
        t0 = time.perf_counter()
        path = run_benchmark(probs, folder / f"{tag}.csv", scheduler=client, chunk=chunk)
        wall = time.perf_counter() - t0
        t0 = time.perf_counter()
        wait(client.map(_noop, range(400), pure=False))
        return wall, read_rows(path), (time.perf_counter() - t0) / 400


# size: the runs and their table in one place
def run(limit: int = 24, every: int = 50) -> str:
    every_ = load_set("ycb")
    probs = every_[::every][:limit]
    n = len(probs)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        run_benchmark(probs[:1], folder / "warm.csv", workers=1)  # this process warmed
        t_ser, ser = _serial(probs, folder)
        ref = _answers(ser)
        runs, same = {}, {}
        for w in (1, 2):
            for mode, c in (("one", 1), ("auto", chunk_size(n, w))):
                tag = (w, mode, c)
                runs[tag] = _dask(probs, folder, w, c, f"w{w}{mode}")
                same[tag] = _answers(runs[tag][1]) == ref
                print(f"{tag}: {runs[tag][0]:.1f} s", file=sys.stderr, flush=True)
    timed = collections.Counter()
    for r in ser:
        if r["stage"] != "done" and not math.isnan(r["seconds"]):
            timed[f"{r['stage']} {r['formulation']} ({r['solver']})"] += r["seconds"]
    total_timed = sum(timed.values())
    L = ["# The YCB library benchmark: serial and on Dask, and where its time goes", "",
         f"python {platform.python_version()}, {platform.machine()}, 2 cores shared with "
         f"other jobs. {n} of the {len(every_)} sections of the `ycb` set (every {every}-th),"
         " every stage, every installed solver (`graspopt bench ycb`'s defaults).", "",
         "| run | tasks | wall s | s / problem | same rows as serial |", "|---|---|---|---|---|",
         f"| serial, this process | - | {t_ser:.1f} | {t_ser / n:.3f} | - |"]
    for tag, (t, _, _) in runs.items():
        w, mode, c = tag
        L.append(f"| Dask, {w} worker(s), {c} problem(s) per task ({mode}) | {-(-n // c)} | "
                 f"{t:.1f} | {t / n:.3f} | {'yes' if same[tag] else 'NO'} |")
    L += [""]
    for mode in ("one", "auto"):
        (t1, _, o1), c1 = runs[(1, mode, _c(runs, 1, mode))], _c(runs, 1, mode)
        t2, c2 = runs[(2, mode, _c(runs, 2, mode))][0], _c(runs, 2, mode)
        task_s = t_ser / n * c1
        L.append(f"- {'one problem per task' if mode == 'one' else 'chunked'} ({c1} and "
                 f"{c2} problems per task): efficiency from 1 to 2 workers T1 / (2 T2) = "
                 f"{t1 / (2 * t2):.2f}; Dask's cost of a task {o1 * 1e3:.1f} ms, "
                 f"{100 * o1 / task_s:.2f} % of a task ({task_s:.2f} s); the 1-worker run "
                 f"beyond serial {(t1 - t_ser) / -(-n // c1) * 1e3:.0f} ms per task")
    L += [f"- whole set at the serial rate: {t_ser / n * len(every_):.0f} s on one core, "
          f"{t_ser / n * len(every_) / 2:.0f} s on two at perfect efficiency",
          f"- time inside the timed calls: {total_timed:.1f} s of the serial "
          f"{t_ser:.1f} s ({100 * total_timed / t_ser:.0f} %)", "",
          "| timed call (solver) | s | share |", "|---|---|---|"]
    for k, v in timed.most_common(12):
        L.append(f"| {k} | {v:.2f} | {100 * v / total_timed:.1f} % |")
    L += ["", f"Median problem: {statistics.median(_per_problem(ser)):.3f} s in its timed "
          "calls."]
    return "\n".join(L)


def _c(runs: dict, w: int, mode: str) -> int:
    return next(c for (w_, m, c) in runs if w_ == w and m == mode)


def _per_problem(rows: list[dict]) -> list[float]:
    per = collections.Counter()
    for r in rows:
        if r["stage"] != "done" and not math.isnan(r["seconds"]):
            per[r["problem"]] += r["seconds"]
    return list(per.values())


if __name__ == "__main__":
    raise SystemExit(script_main(__doc__, run, [
        ("--limit", {"type": int, "default": 24, "help": "sections run"}),
        ("--every", {"type": int, "default": 50, "help": "every N-th section of the set"})]))
