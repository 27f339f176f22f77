"""The benchmark runner: end to end, resume after a crash, Dask, failing solvers."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import textwrap
import time
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspopt.bench import load_set, read_rows, run_benchmark, write_report
from graspopt.bench.runner import CHUNKS_PER_WORKER, chunk_size, repair
from graspopt.bench.stages import FIELDS, row_key
from graspopt.errors import InvalidInputError

TINY = load_set("builtin")[:3]
STAGES = ("mic", "closure", "forces")


def _keys(rows):
    return sorted(row_key(r) for r in rows)


def test_end_to_end_and_report(tmp_path):
    csv = run_benchmark(TINY, tmp_path / "r.csv", stages=STAGES, workers=1)
    rows = read_rows(csv)
    assert {r["problem"] for r in rows} == {p.name for p in TINY}
    # third-party backends behind qpsolvers may crash or be inaccurate (rows say so); the
    # backends graspopt wraps itself must not
    own = [r for r in rows if not r["solver"].startswith("qpsolvers:")]
    assert not [r for r in own if r["error"]]
    # a reference row is not compared with itself (agree None); every other row is compared
    # with its stage's reference and agrees
    closure = [r for r in own if r["stage"] == "closure"]
    per_problem = {r["problem"] for r in closure}
    assert sum(r["agree"] is None for r in closure) == len(per_problem)
    assert [r for r in closure if r["agree"] is not None]
    assert all(r["agree"] for r in closure if r["agree"] is not None)
    assert all(r["agree"] is None for r in rows if r["solver"] == "exact")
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
    assert not [r for r in rows if r["error"] and not r["solver"].startswith("qpsolvers:")]


def test_dask_chunks_give_the_rows_of_one_problem_per_task(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    serial = read_rows(run_benchmark(TINY, tmp_path / "s.csv", stages=("mic",), workers=1))
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        chunked = read_rows(run_benchmark(TINY, tmp_path / "c.csv", stages=("mic",),
                                          scheduler=client, chunk=2))
    assert sorted(_keys(chunked)) == sorted(_keys(serial))
    st_ = {row_key(r): (r["status"], str(r["objective"])) for r in serial}
    assert all(st_[row_key(r)] == (r["status"], str(r["objective"])) for r in chunked)
    with pytest.raises(InvalidInputError, match="chunk"):
        run_benchmark(TINY, tmp_path / "x.csv", stages=("mic",), scheduler="tcp://x:1",
                      chunk=0)


@given(st.integers(0, 100_000), st.integers(1, 64))
@settings(max_examples=30, deadline=None)
def test_chunk_size_splits_into_tasks_per_worker(n, w):
    c = chunk_size(n, w)
    assert 1 <= c <= 64
    tasks = -(-n // c)
    # at most CHUNKS_PER_WORKER tasks per worker (unless the cap of 64 binds) ...
    assert tasks <= CHUNKS_PER_WORKER * w or c == 64
    # ... and the smallest chunk that does it: one problem fewer would exceed that count
    assert c == 1 or -(-n // (c - 1)) > CHUNKS_PER_WORKER * w


def test_failing_solver_gives_failure_rows_and_the_rest_continue(tmp_path):
    rows = read_rows(run_benchmark(TINY[:2], tmp_path / "f.csv", stages=("closure", "forces"),
                                   workers=1, fail_solver="nosuch-solver"))
    bad = [r for r in rows if r["solver"] == "nosuch-solver"]
    assert bad and all("SolverNotFoundError" in r["error"] for r in bad)
    good = [r for r in rows if r["solver"] == "clarabel" and r["stage"] == "closure"]
    assert len(good) == 2 and not any(r["error"] for r in good)


# -- resume: cut lines, empty files, unfinished problems, duplicates (issue 16 item 7) --

MIC = ("mic",)


@pytest.fixture(scope="module")
def full_mic(tmp_path_factory):
    path = tmp_path_factory.mktemp("full") / "full.csv"
    run_benchmark(TINY, path, stages=MIC, workers=1)
    return path.read_text()


def _resume_equals_full(path, full_text):
    run_benchmark(TINY, path, stages=MIC, workers=1)
    got, want = read_rows(path), list(csv.DictReader(full_text.splitlines()))
    assert Counter(map(row_key, got)) == Counter(map(row_key, want))  # nothing lost or doubled
    assert path.read_text().splitlines()[0] == ",".join(FIELDS)
    assert sum(1 for line in path.read_text().splitlines() if line.startswith("problem,")) == 1


@settings(max_examples=12, deadline=None)
@given(cut=st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.01, 0.05, 0.0625])))
def test_resume_after_the_file_is_cut_anywhere(tmp_path_factory, full_mic, cut):
    """A kill can stop the file at any byte: resume drops the partial line and the rows of
    unfinished problems, then gives exactly the uninterrupted run's rows."""
    path = tmp_path_factory.mktemp("cut") / "r.csv"
    path.write_text(full_mic[: int(cut * len(full_mic))])
    _resume_equals_full(path, full_mic)


def test_resume_on_an_empty_file_writes_the_header(tmp_path, full_mic):
    path = tmp_path / "r.csv"
    path.write_text("")
    _resume_equals_full(path, full_mic)
    run_benchmark(TINY, path, stages=MIC, workers=1)  # and a later run reads it fine
    assert len(read_rows(path)) == len(list(csv.DictReader(full_mic.splitlines())))


def test_rows_without_their_done_row_are_run_again_not_duplicated(tmp_path, full_mic):
    lines = full_mic.splitlines(keepends=True)
    first_done = next(i for i, line in enumerate(lines) if ",done," in line)
    path = tmp_path / "r.csv"
    path.write_text("".join(lines[: first_done + 1] + lines[first_done + 1: -1]))  # last done cut
    done = repair(path)
    assert len(done) == len(TINY) - 1
    _resume_equals_full(path, full_mic)


def test_a_file_that_is_not_a_results_csv_is_refused(tmp_path):
    path = tmp_path / "r.csv"
    path.write_text("a,b\n1,2\n")
    with pytest.raises(InvalidInputError, match="not a graspopt results CSV"):
        run_benchmark(TINY, path, stages=MIC, workers=1)


@pytest.mark.parametrize("stages", [("bogus",), (), ("mic", "nope")])
def test_unknown_stages_are_refused(tmp_path, stages):
    with pytest.raises(InvalidInputError, match="stages"):
        run_benchmark(TINY, tmp_path / "r.csv", stages=stages, workers=1)
    assert not (tmp_path / "r.csv").exists()


@pytest.mark.parametrize("text, match", [
    ('{"sections": 5}', "non-empty list"),
    ('[{"exterior": [[0, 0], [1, 0], [0, 1]]}]', "name"),
    ('[{"name": "a", "exterior": 5}]', "exterior"),
    ('[{"name": "a", "exterior": [[0, 0], [1, 0], [0, 1]], "holes": 5}]', "holes"),
    ('[{"name": "a", "exterior": [[0, 0], [1, 0], [0, 1]]}, '
     '{"name": "a", "exterior": [[0, 0], [1, 0], [0, 1]]}]', "twice"),
    ("[" * 100000 + "]" * 100000, "JSON"),
    ("not json", "JSON")])
def test_bad_set_files_are_refused(tmp_path, text, match):
    f = tmp_path / "set.json"
    f.write_text(text)
    with pytest.raises(InvalidInputError, match=match):
        load_set(str(f))


@pytest.mark.parametrize("limit", [0, -1, 1.5, True])
def test_bad_limits_are_refused(limit):
    with pytest.raises(InvalidInputError, match="limit"):
        load_set("builtin", limit=limit)


# -- workers die with their parent --

def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads /proc")
def test_workers_die_when_the_parent_is_killed(tmp_path):
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(Path(__file__).resolve().parents[2])!r})
        from graspopt.bench import load_set, run_benchmark
        run_benchmark(load_set("builtin") * 1, {str(tmp_path / "k.csv")!r},
                      stages=("mic", "closure", "forces", "withstand"), workers=2)
    """)
    parent = subprocess.Popen([sys.executable, "-c", script])
    kids: list[int] = []
    try:
        deadline = time.time() + 60
        while time.time() < deadline and len(kids) < 2:
            time.sleep(0.2)
            kids = _children(parent.pid)
        assert kids, "the pool's workers did not start"
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait()
        deadline = time.time() + 10
        while time.time() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.1)
        assert not [k for k in kids if _alive(k)]
    finally:
        for k in kids:
            if _alive(k):
                os.kill(k, signal.SIGKILL)
