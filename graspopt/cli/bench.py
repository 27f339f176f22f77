"""``graspopt bench``: run a test set through the batch runner, with a progress bar.

New runs go to a fresh folder (``bench-runs/<set>-<date>-<time>``) unless
``--out`` names one; a folder that already holds this set's results is only
added to with ``--resume`` (which continues an interrupted run), so committed
results are never overwritten by accident. The counts printed are the
report's (``done`` markers are not counted as rows).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from ..errors import InvalidInputError

__all__ = ["BENCH_HELP", "BENCH_DESCRIPTION", "DEFAULT_STAGES", "PLAIN_EVERY", "fill_bench",
           "bench", "resume_command"]

#: the stages ``bench`` runs by default
DEFAULT_STAGES = "mic,closure,forces,withstand"


#: seconds between two plain progress lines (standard error not a terminal)
PLAIN_EVERY = 5.0


def _plain_progress(desc: str):
    """A progress line on standard error every :data:`PLAIN_EVERY` seconds (and at the
    start and the end): for logs and pipes, where a bar would be noise or nothing."""
    state = {"t0": time.monotonic(), "last": -math.inf}

    def progress(done: int, total: int) -> None:
        now = time.monotonic()
        if now - state["last"] < PLAIN_EVERY and 0 < done < total:
            return
        state["last"] = now
        dt = now - state["t0"]
        left = f", about {dt / done * (total - done):.0f} s left" if 0 < done < total else ""
        print(f"{desc}: {done}/{total} problems done, {dt:.0f} s{left}", file=sys.stderr,
              flush=True)

    return progress


def _progress_bar(desc: str):
    """A tqdm bar (rate, time left) on standard error when it is a terminal, else plain
    lines every few seconds (:func:`_plain_progress`)."""
    state = {}
    if not sys.stderr.isatty():
        return _plain_progress(desc), state

    def progress(done: int, total: int) -> None:
        if "bar" not in state:
            from tqdm import tqdm

            state["bar"] = tqdm(total=total, desc=desc, unit="problem", file=sys.stderr,
                                dynamic_ncols=True, mininterval=0.5)
        bar = state["bar"]
        bar.update(done - bar.n)
        if done >= total:
            bar.close()

    return progress, state


def resume_command(args, out: Path) -> str:
    """The command line that continues this run (``--out`` the run's folder, ``--resume``,
    the options that chose its problems and solvers)."""
    import shlex

    parts = ["graspopt", "bench", args.set, "--out", str(out), "--resume"]
    for flag, value in (("--limit", args.limit), ("--stages", args.stages),
                        ("--solvers", ",".join(args.solvers) if args.solvers else None),
                        ("--workers", args.workers), ("--scheduler", args.scheduler)):
        if value is not None and not (flag == "--stages" and value == DEFAULT_STAGES):
            parts += [flag, str(value)]
    return " ".join(shlex.quote(p) for p in parts)


# size: the bench command's options, each checked and dispatched in order
def bench(args) -> int:
    from ..bench import STAGES, load_set, read_rows, run_benchmark, write_report
    from .inputs import given

    stages = tuple(s.strip() for s in args.stages.split(",") if s.strip())
    bad = [s for s in stages if s not in STAGES]
    if bad or not stages:
        raise InvalidInputError(f"--stages: unknown {bad}; choose a comma-separated subset of "
                                f"{','.join(STAGES)}" if bad else "--stages: name at least one "
                                f"of {','.join(STAGES)}")
    if args.scheduler and given(args, "workers"):
        raise InvalidInputError("--workers applies to local runs; with --scheduler the "
                                "cluster's workers run the problems")
    probs = load_set(args.set, limit=args.limit)
    stem = Path(args.set).stem
    out = Path(args.out) if args.out else Path("bench-runs") / time.strftime(
        f"{stem}-%Y%m%d-%H%M%S")
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out: {str(out)!r} is a file; give a folder")
    csv_path = out / f"{stem}.csv"
    if csv_path.exists() and not args.resume:
        raise InvalidInputError(f"--out: {str(out)!r} already holds results of {stem}: pass "
                                "--resume to continue that run, or give another folder")
    before = {r["problem"] for r in read_rows(csv_path) if r["stage"] == "done"}
    progress, state = _progress_bar(f"bench {stem}")
    t0 = time.perf_counter()
    try:
        run_benchmark(probs, csv_path, stages=stages, workers=args.workers,
                      scheduler=args.scheduler, progress=progress, solvers=args.solvers)
    except KeyboardInterrupt:
        if "bar" in state:
            state["bar"].close()
        print(f"\ngraspopt: the finished problems are in {csv_path}; continue with:\n  "
              f"{resume_command(args, out)}", file=sys.stderr, flush=True)
        raise
    finally:
        if "bar" in state:
            state["bar"].close()
    dt = time.perf_counter() - t0
    rows = read_rows(csv_path)
    ran = len({r["problem"] for r in rows if r["stage"] == "done"} - before)
    report = out / f"{stem}.md"
    if ran == 0 and report.exists():
        print(f"nothing to run: all {len(probs)} problems are in {csv_path}; report {report} "
              "kept")
        return 0
    n_rows = sum(1 for r in rows if r["stage"] != "done")
    n_probs = len({r["problem"] for r in rows if r["stage"] != "done"})
    rep = write_report(rows, report, f"Benchmark: {args.set} ({n_probs} problems)",
                       wall_time=dt if not before else None)
    print(f"{n_rows} rows of {n_probs} problems in {csv_path} ({ran} problems run now, "
          f"{dt:.1f} s); report {rep}")
    return 0


def _doc() -> list[str]:
    return __doc__.replace("``", "'").split("\n\n")


#: ``bench``'s line in ``--help``, and its description
BENCH_HELP = "benchmark solvers and formulations on a test set"
BENCH_DESCRIPTION = _doc()[0].split(": ", 1)[1] + " " + _doc()[1]


def fill_bench(p) -> None:
    """``bench``'s arguments."""
    from .inputs import positive_int, solver_list

    p.add_argument("set", help="builtin, ycb, ycb-prismatic, procedural, procedural-sample, or "
                               "a JSON file of sections")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="folder for the CSV and the report (default a new "
                        "bench-runs/<set>-<date>-<time>)")
    p.add_argument("--resume", action="store_true",
                   help="continue the run already in --out (adds only what is missing)")
    p.add_argument("--workers", type=positive_int, default=None,
                   help="local processes (default one per core; 1 runs in this process)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on this Dask scheduler (tcp://host:port) instead")
    p.add_argument("--limit", type=positive_int, default=None, metavar="N",
                   help="the first N problems only")
    p.add_argument("--stages", default=DEFAULT_STAGES,
                   help=f"comma-separated stages (default {DEFAULT_STAGES})")
    p.add_argument("--solvers", type=solver_list, default=None, metavar="A,B",
                   help="comma-separated solvers to run (each on the problem kinds it "
                        "solves; the reference, clarabel, runs too); default every "
                        "installed backend ('graspopt solvers' lists them)")
    p.set_defaults(fn=bench, json=None)
