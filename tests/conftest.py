"""Shared fixtures and the hypothesis profiles.

Profiles (``HYPOTHESIS_PROFILE``):

- ``default`` (what ``python3 -m pytest`` runs): derandomised, so every run of the
  suite draws the same examples on every machine and a failure is reproducible;
- ``explore``: fresh random draws, three times as many examples, and a local example
  database, for ``HYPOTHESIS_PROFILE=explore python3 -m pytest -m property``. Run it
  before every stop; every failure it finds becomes a fixed regression example (an
  ``@example`` or a plain test) in the module that found it.

Every hypothesis test is marked ``property`` here, so ``-m property`` selects them all.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest
from hypothesis import settings
from hypothesis.database import DirectoryBasedExampleDatabase

settings.register_profile("default", derandomize=True, database=None, print_blob=True)
# "ci" is the name CI used before the default became derandomised; kept as an alias
settings.register_profile("ci", parent=settings.get_profile("default"))
settings.register_profile(
    "explore", derandomize=False, print_blob=True,
    max_examples=3 * settings.get_profile("default").max_examples,
    database=DirectoryBasedExampleDatabase(str(Path(__file__).resolve().parents[1]
                                               / ".hypothesis" / "examples")))
_profile = os.environ.get("HYPOTHESIS_PROFILE", "default")
if _profile not in ("default", "ci", "explore"):
    raise ValueError(f"HYPOTHESIS_PROFILE={_profile!r}: choose default, ci or explore")
settings.load_profile(_profile)

ROOT = Path(__file__).resolve().parents[1]
OBJECTS = sorted((ROOT / "problems" / "objects").glob("*.json"))


#: test modules holding the longest items after the install test (measured on fresh-clone
#: runs, ``benchmarks/results/test_suite.md``: the site build and the guides' blocks, the
#: notebooks, the cold-start compiles, the slow ramps), run right after it: collected last
#: (the top-level files come after the folders), one of them left for the end kept one
#: worker busy while the other idled
LONG_MODULES = ("tests/test_docs.py", "tests/test_notebooks.py", "tests/test_coldstart.py",
                "tests/sim/test_contact_settings.py")


def pytest_collection_modifyitems(config, items):
    """Mark every hypothesis test ``property`` (selected by ``-m property``), and run the
    ``slow`` ones first, so that under pytest-xdist one worker starts the install test
    at once while the other runs the rest; then the modules of :data:`LONG_MODULES`
    (whole modules, in their own order: their module-scoped fixtures are built once)."""
    for item in items:
        fn = getattr(item, "obj", None)
        if getattr(fn, "is_hypothesis_test", False) or hasattr(fn, "hypothesis"):
            item.add_marker(pytest.mark.property)

    def rank(item) -> tuple[bool, bool]:
        module = item.nodeid.split("::", 1)[0]
        return item.get_closest_marker("slow") is None, module not in LONG_MODULES

    items.sort(key=rank)  # stable: the order within each group is kept


# -- numba's kernels compiled once, while pytest-xdist's workers start ------------------------
#
# Every worker compiled each kernel it used for itself (both at once, on an empty cache:
# the same machine code twice, some 100 s of CPU each on the 2-core CI machine). Under
# xdist the controller runs no test: it compiles the kernels into numba's cache
# (NUMBA_CACHE_DIR) in two processes at once, while the workers start and collect, and
# holds the tests back until they are done; the workers then load them. A kernel or
# signature the warm-up does not reach is compiled by the worker that needs it, as before
# (the summary lists them); with the cache already warm (graspopt.cli.warm's marker)
# nothing runs.

#: the warm-up's workload (graspopt.cli.warm.WORKLOAD) in two parts, one per process:
#: the planner (59 s of CPU alone, measured on a busy machine), then closure, forces and
#: withstand (loaded if the other process compiled them first: numba looks in the cache
#: when it is about to compile); and the MIC and grasp lines (29 s for the MIC's kernels,
#: then 82 s for the first grasp's hand, closure and geometry ones)
_PART_A = (["plan", "1,2,3", "2,3,4"], ["closure", "cross"], ["forces", "square"],
           ["withstand", "triangle_345", "--f-max", "10"])

_RUN_PART = """
import contextlib, io, json, sys
from graspopt.cli import main
for argv in json.loads(sys.argv[1]):
    with contextlib.redirect_stdout(io.StringIO()):
        main(list(argv))
exec(sys.argv[2])
"""

# then the library calls no command reaches, whose kernels (the batched closure and
# scale LPs, the batched path queries, the many-polygon MIC, the bulk membership test)
# the workers compiled each for itself before (measured on a loaded machine: 47 s, 32 s
# and 16 s of compiling for score_grasps, plan_paths and maximal_inscribed_circles),
# after each part's command lines, whose kernels they reuse
_LIBRARY_A = """
import numpy as np, graspopt as go
H = go.MDH.thesis()
A = np.array([[0.9, 1.2, 1.4], [1.0, 1.1, 1.3]])
for metric in ("euclidean", "time"):
    go.plan_paths(H, A, A[::-1].copy(), metric=metric)
obj = go.as_object("problems/objects/triangle_345.json")
rng = np.random.default_rng(0)
P, N = obj.sample_boundary(obj.size / 60)
cands = [go.Grasp(P[i], N[i], mu=0.5) for i in (rng.choice(len(P), 3, replace=False)
                                                for _ in range(6))]
go.score_grasps(obj, cands + [go.select_grasp(obj)], hand=H, directions=rng.normal(size=(2, 3)))
"""
_LIBRARY_B = """
import numpy as np, graspopt as go
ang = np.linspace(0, 2 * np.pi, 7)[:-1]
go.maximal_inscribed_circles([np.c_[np.cos(ang), np.sin(ang)] * 0.05,
                              np.array([[0, 0], [0.1, 0], [0.1, 0.02], [0, 0.03]])])
g = go.select_grasp(go.as_object("problems/objects/triangle_345.json"))
go.withstands(g, np.random.default_rng(0).normal(size=(2000, 3)), f_max=10.0)
"""

_warmed: list[str] = []  # what the warm-up said (the report header prints it)
_t0 = time.perf_counter()


def _is_xdist_controller(config) -> bool:
    return (not hasattr(config, "workerinput") and bool(getattr(config.option, "numprocesses",
                                                                 0))
            and getattr(config.option, "dist", "no") != "no"
            and not config.option.collectonly)


def _wait(p: subprocess.Popen, timeout: float = 900.0) -> str:
    """Wait for a warm-up process (killed after ``timeout`` s: the workers then compile
    what it did not); its standard error."""
    try:
        return p.communicate(timeout=timeout)[1]
    except subprocess.TimeoutExpired:
        p.kill()
        return p.communicate()[1] + f"\n(killed after {timeout:.0f} s)"


def _kernel_files() -> set[str]:
    """The compiled kernel files (``.nbc``, one per kernel and signature) in numba's cache
    for these sources."""
    from graspopt import _jit

    folder = _jit.cache_dir() / f"k-{_jit.sources_digest()}"
    try:
        return {f.relative_to(folder).as_posix() for f in folder.rglob("*.nbc")}
    except OSError:
        return set()


class _WarmUp:
    """The kernels compiled into numba's cache in two processes while pytest-xdist's workers
    start and collect (importing the test modules compiles nothing: a kernel compiles on
    its first call); the controller holds the tests back until both processes are done
    (:meth:`wait`, from the first worker's collection report), then the warm-up itself
    (``python -m graspopt.cli.warmup``: it loads them all and writes its marker, so the next
    session skips all this) runs beside the tests, a few seconds of loading."""

    def __init__(self) -> None:
        from graspopt import _jit

        self.env = {**os.environ, "GRASPOPT_JIT": "compile",
                    "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT),
                                                                os.environ.get("PYTHONPATH")]))}
        self.cache = _jit.cache_dir()
        from graspopt.cli import warm

        work = {tuple(a) for a in warm.WORKLOAD}
        part_a = [list(a) for a in _PART_A if tuple(a) in work]  # in this order: the planner
        part_b = [list(a) for a in warm.WORKLOAD if tuple(a) not in set(map(tuple, _PART_A))]
        self.t = time.perf_counter()
        self.procs = [self._start([sys.executable, "-c", _RUN_PART, json.dumps(part), lib])
                      for part, lib in ((part_a, _LIBRARY_A), (part_b, _LIBRARY_B))]
        self.errs: list[str] = []
        self.said: str | None = None
        self.compiled: set[str] = set()

    def _start(self, argv: list[str]) -> subprocess.Popen:
        return subprocess.Popen(argv, cwd=ROOT, env=self.env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)

    def wait(self) -> None:
        """Wait for the two compiling processes (once), then start the marker's warm-up."""
        if self.said is not None:
            return
        self.errs = [_wait(p) for p in self.procs]
        self.said = (f"graspopt kernels: compiled into {self.cache} while the workers "
                     f"started, in {time.perf_counter() - self.t:.1f} s (two processes; the "
                     f"tests waited for them)")
        self.compiled = _kernel_files()
        self.procs.append(self._start([sys.executable, "-m", "graspopt.cli.warmup"]))

    def finish(self) -> str:
        """Wait for the marker's warm-up; what happened, in words (exit codes, the errors
        of a failed process, and the kernel files the workers compiled for themselves: what
        the warm-up does not reach)."""
        self.wait()
        if len(self.errs) < len(self.procs):
            self.errs.append(_wait(self.procs[-1]))
        codes = [p.returncode for p in self.procs]
        said = f"{self.said}; exit codes {codes} (the last: the marker's warm-up)"
        if any(codes):  # the workers compile what is missing; the tests say what fails
            said += "\n" + "\n".join(e.strip()[-2000:] for e in self.errs if e.strip())
        more = sorted(_kernel_files() - self.compiled)
        if more:
            said += (f"\ngraspopt kernels compiled by the workers (the warm-up does not "
                     f"reach them): {len(more)} files: " + ", ".join(more))
        return said


_warm_up: list[_WarmUp] = []  # the warm-up under way (started by pytest_sessionstart)


def _start_warm_up() -> _WarmUp | None:
    """Start compiling the kernels into numba's cache (None: nothing to do: the suite runs
    uncompiled or the cache is warm already)."""
    if os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0") or \
            os.environ.get("GRASPOPT_JIT", "auto").strip().lower() == "interpret":
        return None
    from graspopt.cli import warm

    if warm.is_warm():
        return None
    return _WarmUp()


def pytest_sessionstart(session):
    """Under pytest-xdist, the controller starts compiling the kernels before the workers
    start (xdist starts them in its own, later, ``pytest_sessionstart``)."""
    if _is_xdist_controller(session.config):
        w = _start_warm_up()
        if w is not None:
            _warm_up.append(w)


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_node_collection_finished(node, ids):
    """The controller schedules the tests once every worker has collected: before that,
    wait for the kernels (the workers then load them instead of compiling them each)."""
    for w in _warm_up:
        w.wait()


def pytest_sessionfinish(session):
    for w in _warm_up:
        _warmed.append(w.finish())


def pytest_terminal_summary(terminalreporter):
    for said in _warmed:
        terminalreporter.write_line(said)
    if _warmed:
        terminalreporter.write_line(
            f"the session took {time.perf_counter() - _t0:.1f} s in all, the kernels' "
            "warm-up included")


def library(max_vertices: int | None = None) -> list[tuple[str, dict, Path]]:
    """(name, data, path) of every library object, optionally only small ones."""
    out = []
    for p in OBJECTS:
        d = json.loads(p.read_text())
        if max_vertices is None or len(d["exterior"]) <= max_vertices:
            out.append((d["name"], d, p))
    return out


@pytest.fixture(scope="session")
def objects_dir() -> Path:
    return ROOT / "problems" / "objects"


def _seed_kernels(dst: Path, drop: tuple[str, ...]) -> list[str]:
    """Copy the compiled kernels of this process's numba cache (graspopt's ``k-<digest>``
    folder: every copy of the same sources shares it) into the cache folder ``dst`` (a
    ``NUMBA_CACHE_DIR``), less the kernel files whose names start with one of ``drop``
    (``"_grid."``: mic/_grid.py's), so a test's subprocess compiles those (and saves
    them) and loads the rest instead of compiling everything again.

    Returns
    -------
    list of str
        The names of the files copied (none when this process's cache is empty: the test
        then compiles everything, as on a fresh machine).
    """
    from graspopt import _jit

    name = f"k-{_jit.sources_digest()}"
    src = _jit.cache_dir() / name
    copied = []
    for f in sorted(src.rglob("*.nb[ic]")) if src.is_dir() else []:
        if f.name.startswith(drop):
            continue
        target = dst / "graspopt" / name / f.relative_to(src)
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, target)  # numba replaces its files atomically: whole or absent
        except OSError:
            continue  # removed meanwhile (a newer one replaced it): compiled again instead
        copied.append(f.name)
    return copied


@pytest.fixture(scope="session")
def seed_kernels():
    """:func:`_seed_kernels`: ``seed_kernels(dst, drop)`` fills a fresh numba cache folder
    with what the suite compiled already, less the kernels named by ``drop``."""
    return _seed_kernels
