"""The benchmark runner: end to end, resume after a crash, Dask, failing solvers."""

from __future__ import annotations

import pytest

from graspopt.bench import load_set, read_rows, run_benchmark, write_report
from graspopt.bench.stages import row_key

TINY = load_set("builtin")[:3]
STAGES = ("mic", "closure", "forces")


def _keys(rows):
    return sorted(row_key(r) for r in rows)


def test_end_to_end_and_report(tmp_path):
    csv = run_benchmark(TINY, tmp_path / "r.csv", stages=STAGES, workers=1)
    rows = read_rows(csv)
    assert {r["problem"] for r in rows} == {p.name for p in TINY}
    assert not [r for r in rows if r["error"]]
    assert all(r["agree"] for r in rows if r["stage"] == "closure")
    rep = write_report(rows, tmp_path / "r.md", "tiny", plots=True)
    text = rep.read_text()
    assert "| closure | lp | clarabel |" in text and (tmp_path / "r_times.png").exists()


def test_resume_after_a_crash_equals_an_uninterrupted_run(tmp_path):
    full = read_rows(run_benchmark(TINY, tmp_path / "full.csv", stages=STAGES, workers=1))
    part = tmp_path / "part.csv"
    run_benchmark(TINY, part, stages=STAGES, workers=1, stop_after=1)  # "crash" after one
    assert len({r["problem"] for r in read_rows(part)}) == 1
    run_benchmark(TINY, part, stages=STAGES, workers=1)  # resume
    resumed = read_rows(part)
    assert len(resumed) == len(full)
    assert _keys(resumed) == _keys(full)
    st = {row_key(r): r["status"] for r in full}
    assert all(st[row_key(r)] == r["status"] for r in resumed)


def test_local_processes(tmp_path):
    rows = read_rows(run_benchmark(TINY, tmp_path / "p.csv", stages=("mic",), workers=2))
    assert {r["problem"] for r in rows} == {p.name for p in TINY}


def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        rows = read_rows(run_benchmark(TINY[:2], tmp_path / "d.csv", stages=("mic", "closure"),
                                       scheduler=client))
    assert {r["problem"] for r in rows} == {p.name for p in TINY[:2]}
    assert not [r for r in rows if r["error"]]


def test_failing_solver_gives_failure_rows_and_the_rest_continue(tmp_path):
    rows = read_rows(run_benchmark(TINY[:2], tmp_path / "f.csv", stages=("closure", "forces"),
                                   workers=1, fail_solver="nosuch-solver"))
    bad = [r for r in rows if r["solver"] == "nosuch-solver"]
    assert bad and all("SolverNotFoundError" in r["error"] for r in bad)
    good = [r for r in rows if r["solver"] == "clarabel" and r["stage"] == "closure"]
    assert len(good) == 2 and not any(r["error"] for r in good)
