"""The benchmark runner: problems x stages x solvers, resumable, local or on Dask.

Rows are appended to a CSV file as each problem finishes (one row per run,
a crash included), so an interrupted run loses nothing: run it again and it
skips the problems whose rows are all there. Work is spread over local
processes (``workers``) or a Dask cluster (``scheduler`` address, or a
``dask.distributed.Client``); there is no scheduler of graspopt's own.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Iterable
from pathlib import Path

from .sets import Problem
from .stages import FIELDS, run_problem

__all__ = ["run_benchmark", "read_rows"]


def read_rows(path: str | os.PathLike) -> list[dict]:
    """Rows of a results CSV (types restored: floats, bools, None)."""
    p = Path(path)
    if not p.exists():
        return []
    out = []
    with open(p, newline="") as f:
        for r in csv.DictReader(f):
            for k in ("seconds", "objective", "residual"):
                r[k] = float(r[k]) if r[k] not in ("", "nan") else float("nan")
            r["agree"] = {"True": True, "False": False}.get(r["agree"])
            out.append(r)
    return out


def _append(path: Path, rows: list[dict]) -> None:
    new = not path.exists()
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        if new:
            w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in FIELDS})
        f.flush()
        os.fsync(f.fileno())


def _done_problems(path: Path) -> set[str]:
    """Problems whose rows are complete (marked by the final 'done' row)."""
    return {r["problem"] for r in read_rows(path) if r["stage"] == "done"}


def _task(args):
    p, stages, fail_solver = args
    rows = run_problem(p, stages, fail_solver=fail_solver)
    rows.append({"problem": p.name, "klass": p.klass, "stage": "done", "formulation": "-",
                 "solver": "-", "seconds": float("nan"), "status": "done"})
    return rows


def run_benchmark(problems: Iterable[Problem], out: str | os.PathLike,
                  stages: tuple = ("mic", "closure", "forces", "withstand"),
                  workers: int | None = None, scheduler=None, fail_solver: str | None = None,
                  progress: Callable[[int, int], None] | None = None,
                  stop_after: int | None = None) -> Path:
    """Run (or resume) a benchmark; returns the CSV path.

    Parameters
    ----------
    problems : iterable of Problem
    out : path
        Results CSV (appended to; existing complete problems are skipped).
    stages : tuple of str
        Stages of :mod:`graspopt.bench.stages`.
    workers : int, optional
        Local processes (default: one per core); 1 runs in this process.
    scheduler : str or dask.distributed.Client, optional
        Run on a Dask cluster instead.
    fail_solver : str, optional
        A solver name added to every list (to test failure rows).
    progress : callable (done, total), optional
    stop_after : int, optional
        Stop after this many problems (to test resuming).
    """
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    done = _done_problems(path)
    todo = [p for p in problems if p.name not in done]
    total = len(todo)
    args = [(p, tuple(stages), fail_solver) for p in todo]
    finished = 0

    def record(rows):
        nonlocal finished
        _append(path, rows)
        finished += 1
        if progress:
            progress(finished, total)

    if stop_after is not None:
        args = args[:stop_after]
    if scheduler is not None:
        from dask.distributed import Client, as_completed

        client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
        futures = client.map(_task, args, pure=False)
        for fut in as_completed(futures):
            record(fut.result())
        if not isinstance(scheduler, Client):
            client.close()
        return path
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n <= 1:
        for a in args:
            record(_task(a))
        return path
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures import as_completed as done_

    with ProcessPoolExecutor(max_workers=n) as ex:
        futs = [ex.submit(_task, a) for a in args]
        for f in done_(futs):
            record(f.result())
    return path
