"""The benchmark runner: problems x stages x solvers, resumable, local or on Dask.

Rows are appended to a CSV file as each problem finishes (one row per run,
a crash included, then the problem's ``done`` row), so an interrupted run
loses nothing: run it again and it first repairs the file (a line cut by the
interruption and the rows of problems without their ``done`` row are
dropped), then runs the problems that are not done. Work is spread over
local processes (``workers``; they die with the parent process) or a Dask
cluster (``scheduler`` address, or a ``dask.distributed.Client``); there is
no scheduler of graspopt's own.
"""

from __future__ import annotations

import csv
import io
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterable
from pathlib import Path

from .._validate import as_count
from ..errors import InvalidInputError
from .sets import Problem
from .stages import FIELDS, run_problem, solvers_by_kind

__all__ = ["run_benchmark", "read_rows", "repair", "chunk_size", "CHUNKS_PER_WORKER",
           "DASK_CONFIG"]


def _parse(r: dict) -> dict:
    for k in ("seconds", "objective", "residual"):
        r[k] = float(r[k]) if r[k] not in ("", "nan", None) else float("nan")
    r["agree"] = {"True": True, "False": False}.get(r["agree"])
    return r


def read_rows(path: str | os.PathLike) -> list[dict]:
    """Rows of a results CSV (types restored: floats, bools, None), ``done`` rows included.

    Rows cut short (fewer fields than the header) are skipped.
    """
    p = Path(path)
    if not p.exists() or p.stat().st_size == 0:
        return []
    with open(p, newline="") as f:
        return [_parse(r) for r in csv.DictReader(f) if None not in r.values()]


def repair(path: str | os.PathLike) -> set[str]:
    """Make a results CSV safe to append to; returns the problems that are done.

    A last line cut by an interruption is dropped, and so are the rows of every
    problem without its ``done`` row (they are run again); an empty file gets
    its header back. The file is rewritten atomically, and only when needed.

    Raises
    ------
    InvalidInputError
        If the file exists but is not a results CSV (its header differs).
    """
    p = Path(path)
    if not p.exists():
        return set()
    text = p.read_text()
    if not text.strip():
        p.unlink()
        return set()
    lines = text.splitlines(keepends=True)
    if not lines[-1].endswith("\n"):
        lines = lines[:-1]  # cut mid-line
    if not lines:  # cut inside the header: nothing was recorded
        p.unlink()
        return set()
    if lines[0].rstrip("\r\n").split(",") != FIELDS:
        raise InvalidInputError(f"{p} is not a graspopt results CSV (its header is not "
                                f"{','.join(FIELDS)}): choose another output folder")
    rows = list(csv.DictReader(io.StringIO("".join(lines))))
    done = {r["problem"] for r in rows if r["stage"] == "done" and None not in r.values()}
    keep = [r for r in rows if r["problem"] in done and None not in r.values()]
    if len(keep) != len(rows) or len(lines) != len(text.splitlines()):
        tmp = p.with_name(p.name + ".tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=FIELDS)
            w.writeheader()
            w.writerows(keep)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, p)
    return done


def _append(path: Path, rows: list[dict]) -> None:
    new = not path.exists() or path.stat().st_size == 0
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=FIELDS)
    if new:
        w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k, "") for k in FIELDS})
    with open(path, "a", newline="") as f:  # one write per problem: a kill cuts at most it
        f.write(buf.getvalue())
        f.flush()
        os.fsync(f.fileno())


def _task(args):
    p, stages, fail_solver, solvers = args
    rows = run_problem(p, stages, solvers=solvers, fail_solver=fail_solver)
    rows.append({"problem": p.name, "klass": p.klass, "stage": "done", "formulation": "-",
                 "solver": "-", "seconds": float("nan"), "status": "done"})
    return rows


def _chunk_task(chunk: list) -> list[list[dict]]:
    """One Dask task: several problems in turn, each problem's rows apart."""
    return [_task(a) for a in chunk]


#: Dask's own guidance: a task costs the scheduler about a millisecond, so tasks should
#: take well over 100 ms; a problem of the libraries takes 0.1 to 2 s, so a chunk of a few
#: problems keeps the per-task overhead far below 1 % while leaving every worker several
#: chunks to balance with.
CHUNKS_PER_WORKER = 4


#: Dask settings for a cluster that runs benchmark problems (``dask.config.set(DASK_CONFIG)``
#: before the cluster starts; ``benchmarks/bench_dask.py``'s clusters use them): each worker's
#: statistical profiler off (it samples the worker's threads every 10 ms) and its system
#: monitor and event-loop tick checked less often. Tasks of seconds need none of the three,
#: and on two shared cores they cost a share of the workers' CPU time that the tasks
#: could use. The answers do not depend on them.
DASK_CONFIG = {"distributed.worker.profile.enabled": False,
               "distributed.admin.system-monitor.interval": "5s",
               "distributed.admin.tick.interval": "1s"}


def chunk_size(n_problems: int, n_workers: int) -> int:
    """Problems per Dask task: ``n_problems`` split into :data:`CHUNKS_PER_WORKER` tasks per
    worker (at least 1 problem, at most 64, so a lost task reruns little)."""
    n = as_count("n_problems", n_problems)
    w = as_count("n_workers", n_workers, low=1)
    return int(min(64, max(1, -(-n // (CHUNKS_PER_WORKER * w)))))


def _run_dask(args, scheduler, chunk: int | None, record) -> None:
    """The problems on a Dask cluster, ``chunk`` problems per task (None: :func:`chunk_size`
    for the cluster's workers), each problem recorded as its task returns."""
    from dask.distributed import Client, as_completed

    client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
    try:
        if chunk is None:
            chunk = chunk_size(len(args), max(1, len(client.scheduler_info()["workers"])))
        parts = [args[i:i + chunk] for i in range(0, len(args), chunk)]
        for fut in as_completed(client.map(_chunk_task, parts, pure=False)):
            for rows in fut.result():
                record(rows)
    finally:
        if not isinstance(scheduler, Client):
            client.close()


def _worker_init(parent: int) -> None:
    """In each worker process: die with the parent, leave Ctrl-C to the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)

    def watch():  # portable fallback: re-parented means orphaned
        import time

        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _check_stages(stages) -> tuple:
    from .stages import STAGES

    st = tuple(stages)
    bad = [s for s in st if s not in STAGES]
    if bad or not st:
        raise InvalidInputError(f"unknown stages {bad}: choose from {', '.join(STAGES)}"
                                if bad else "stages: give at least one of " + ", ".join(STAGES))
    return st


def _check_problems(problems, workers) -> list:
    if workers is not None:
        workers = as_count("workers", workers, low=1)
    problems = list(problems)
    names = [p.name for p in problems]
    if len(set(names)) != len(names):
        raise InvalidInputError("problem names must be unique (they identify rows on resume)")
    return problems


def _run_local(args, n: int, record) -> None:
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ex = ProcessPoolExecutor(max_workers=n, initializer=_worker_init, initargs=(os.getpid(),))
    try:
        futs = [ex.submit(_task, a) for a in args]
        for f in as_completed(futs):
            record(f.result())
    except BaseException:
        procs = list(getattr(ex, "_processes", {}).values())
        ex.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            proc.terminate()
        raise
    ex.shutdown()


def run_benchmark(problems: Iterable[Problem], out: str | os.PathLike,
                  stages: tuple = ("mic", "closure", "forces", "withstand"),
                  workers: int | None = None, scheduler=None, fail_solver: str | None = None,
                  progress: Callable[[int, int], None] | None = None,
                  stop_after: int | None = None, solvers=None,
                  chunk: int | None = None) -> Path:
    """Run (or resume) a benchmark; returns the CSV path.

    Parameters
    ----------
    problems : iterable of Problem
        Names must be unique (they identify rows when resuming).
    out : path
        Results CSV (repaired, then appended to; complete problems are skipped).
    stages : tuple of str
        Stages of :mod:`graspopt.bench.stages`.
    workers : int, optional
        Local processes (default: one per core); 1 runs in this process.
    scheduler : str or dask.distributed.Client, optional
        Run on a Dask cluster instead.
    fail_solver : str, optional
        A solver name added to every list (to test failure rows).
    progress : callable (done, total), optional
        Called once with ``(0, total)``, then after each problem.
    stop_after : int, optional
        Stop after this many problems (to test resuming).
    solvers : list of str, optional
        Run only these installed solvers (each on the problem kinds it solves; the
        reference, clarabel, runs as well); default every installed backend
        (:func:`graspopt.bench.stages.solvers_by_kind`). A run resumed with other
        solvers keeps the rows already written.
    chunk : int, optional
        With ``scheduler``: problems per Dask task (>= 1); default :func:`chunk_size`
        (about :data:`CHUNKS_PER_WORKER` tasks per worker). The rows are the same
        whatever the chunking; each problem is still written as its task returns.
    """
    stages = _check_stages(stages)
    if chunk is not None:
        chunk = as_count("chunk", chunk, low=1)
    by_kind = solvers_by_kind(solvers)
    problems = _check_problems(problems, workers)
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    done = repair(path)
    todo = [p for p in problems if p.name not in done]
    args = [(p, stages, fail_solver, by_kind) for p in todo]
    if stop_after is not None:
        args = args[:stop_after]
    total, finished = len(args), 0
    if progress:
        progress(0, total)

    def record(rows):
        nonlocal finished
        _append(path, rows)
        finished += 1
        if progress:
            progress(finished, total)

    if scheduler is not None:
        _run_dask(args, scheduler, chunk, record)
        return path
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n <= 1 or len(args) <= 1:
        for a in args:
            record(_task(a))
    else:
        _run_local(args, min(n, len(args)), record)
    return path
