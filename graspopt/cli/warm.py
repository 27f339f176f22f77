"""How the ``graspopt`` command runs its kernels, and the warm-up of numba's cache.

graspopt's kernels (some twenty of them) run compiled by numba or uncompiled, as
plain Python with the same results (:mod:`graspopt._jit`). Measured on the bundled
objects and a YCB mesh (``benchmarks/first_run.py``, results in
``benchmarks/results/first_run.md``), a one-shot command is faster uncompiled even
when numba's cache is warm: importing numba and loading the machine code costs
more than the kernels save on inputs of a few hundred vertices. Compiled kernels
win on large inputs, in batches and benchmarks and in long library use. So, for
``GRASPOPT_JIT=auto`` (the default), :func:`choose`:

- runs a one-shot command (:data:`ONE_SHOT`) uncompiled, except on a large
  planar object (a file of more than :data:`LARGE_OBJECT_BYTES`) when numba's
  cache holds compiled kernels (library use, ``bench`` or a warm-up put them
  there), which it runs compiled, loading them (and compiling any missing one);
  on an empty cache a large object runs uncompiled too (compiling first costs
  more) and one line says how to compile the kernels once;
- compiles for ``graspopt bench`` (and library use compiles: ``import graspopt``);
- starts no background process.

The compiled kernels are cached per user (:func:`graspopt._jit.cache_dir`), shared
by library use, ``bench`` and the commands that compile: a command finds what any
of them compiled (:func:`compiled_kernels`). ``GRASPOPT_JIT=compile`` compiles in
every command, ``GRASPOPT_JIT=interpret`` never compiles.

``python -m graspopt.cli.warmup`` compiles every kernel into the cache in the
foreground (for benchmarks and library use, before a timed run) by running a small
workload (:data:`WORKLOAD`) through the entry point it is given (:func:`main`'s
``entry``, :func:`graspopt.cli.main`: this module imports nothing of the command's),
then writes its marker :func:`marker_path`: one per installation, named by what
invalidates numba's cache (:func:`key`: graspopt's and numba's versions, Python,
the kernel sources' paths, sizes, times and contents), so two installations that
share the cache folder keep one marker each. Only one warm-up runs at a time (an
exclusive lock on ``warm.lock`` in the cache folder; the marker is written
atomically). ``GRASPOPT_WARM_WORKLOAD`` (a JSON list of argument lists) replaces
:data:`WORKLOAD`, for tests.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

from .. import _jit

__all__ = ["ONE_SHOT", "WORKLOAD", "LARGE_OBJECT_BYTES", "choose", "compiled_kernels",
           "is_warm", "key", "main", "marker_path", "running"]

#: the subcommands that run uncompiled under ``GRASPOPT_JIT=auto`` (bench compiles)
ONE_SHOT = frozenset({"grasp", "mic", "closure", "ik", "forces", "withstand", "plan", "demo",
                      "simulate"})

#: the kernel modules (see :data:`graspopt._jit.KERNEL_MODULES`)
KERNEL_MODULES = _jit.KERNEL_MODULES

#: the command lines the warm-up runs (through its entry point, :func:`graspopt.cli.main`)
WORKLOAD = (
    ["grasp", "triangle_345", "--task", "lift_300g"],
    ["grasp", "square"],
    ["grasp", "L_shape"],
    ["mic", "star_5"],
    ["mic", "noisy_star_100"],
    ["mic", "square_with_hole"],
    ["closure", "cross"],
    ["forces", "square"],
    ["withstand", "triangle_345", "--f-max", "10"],
    ["plan", "1,2,3", "2,3,4"],
)

#: a planar object file larger than this (bytes; some 4,000 vertices in JSON) runs its
#: one-shot command compiled: ``mic noisy_star_10000`` takes 30 s uncompiled, 4 s compiled
#: (``benchmarks/results/first_run.md``), ``grasp noisy_star_1000`` (46 kB) is faster
#: uncompiled
LARGE_OBJECT_BYTES = 200_000

PACKAGE = Path(__file__).resolve().parents[1]


def marker_path(k: dict | None = None) -> Path:
    """The marker a completed warm-up writes for this installation (``k``: :func:`key`):
    ``warm-<digest>.json`` in :func:`graspopt._jit.cache_dir`, the digest of the key, so
    that installations sharing the cache folder keep one marker each."""
    digest = hashlib.sha256(json.dumps(k or key(), sort_keys=True).encode()).hexdigest()
    return _jit.cache_dir() / f"warm-{digest[:16]}.json"


def key() -> dict:
    """What the warm-up's marker is for: graspopt's cache folder is named by the sources'
    digest (:func:`graspopt._jit.sources_digest`) and its entries are keyed by content, so
    copies of the same sources share them; each kernel file's path, size and modification
    time make the marker one per installation; a new graspopt, numba or Python invalidates
    it."""
    h = hashlib.sha256(_jit.sources_digest().encode())
    for rel in KERNEL_MODULES:
        f = PACKAGE / rel
        try:
            st = f.stat()
            h.update(f"{f}\0{st.st_size}\0{st.st_mtime_ns}\0".encode())
        except OSError:
            h.update(f"{f}\0missing\0".encode())
    try:
        from importlib.metadata import version

        numba_version = version("numba")
    except Exception:  # noqa: BLE001 - numba missing or unreadable metadata: a key anyway
        numba_version = "?"
    from .. import __version__

    return {"graspopt": __version__, "numba": numba_version, "python": sys.version,
            "kernels": h.hexdigest()}


def _read(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def is_warm(k: dict | None = None) -> bool:
    """True when a warm-up for the current :func:`key` completed (its marker holds it)."""
    k = k or key()
    return _read(marker_path(k)).get("key") == k


def compiled_kernels() -> int:
    """How many compiled kernels of these sources numba's cache holds (index files in
    ``k-<digest>`` of :func:`graspopt._jit.cache_dir`, whoever compiled them: library use,
    ``bench``, a warm-up or a compiling command)."""
    folder = _jit.cache_dir() / f"k-{_jit.sources_digest()}"
    try:
        return sum(1 for _ in folder.rglob("*.nbi"))
    except OSError:
        return 0


def _write_atomic(path: Path, data: dict) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, path)


@contextlib.contextmanager
def _lock(path: Path, blocking: bool = False):
    """An exclusive lock on ``path`` (yields False when another process holds it)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        fcntl = None
    f = open(path, "a+")  # noqa: SIM115 - held for the block
    try:
        try:
            if fcntl is not None:
                fcntl.flock(f, fcntl.LOCK_EX | (0 if blocking else fcntl.LOCK_NB))
            else:  # pragma: no cover - Windows
                import msvcrt

                msvcrt.locking(f.fileno(), msvcrt.LK_LOCK if blocking else msvcrt.LK_NBLCK, 1)
        except OSError:
            yield False
            return
        yield True
    finally:
        f.close()  # releases the lock


def running(cache: Path) -> bool:
    """True when a warm-up holds the lock of the cache folder ``cache`` now."""
    lock = cache / "warm.lock"
    if not lock.exists():
        return False
    with _lock(lock) as got:
        return not got


def _large_object(argv: list[str] | None) -> bool:
    """Whether the object a command line names (its first argument after the subcommand:
    a file or a bundled name) is a planar object file of more than
    :data:`LARGE_OBJECT_BYTES`. Reads no file and imports no layer: a file's size only."""
    pos = [a for a in (argv or []) if not a.startswith("-")]
    if len(pos) < 2:
        return False
    arg = pos[1]
    p = Path(arg)
    if not p.suffix:  # a bundled object's name
        try:
            from ..data import data_root

            p = data_root() / "objects" / f"{arg}.json"
        except Exception:  # noqa: BLE001 - no bundled libraries: the command will say so
            return False
    if p.suffix.lower() not in (".json", ".geojson", ".wkt"):
        return False  # meshes: uncompiled is faster (first_run.md)
    try:
        return p.stat().st_size > LARGE_OBJECT_BYTES
    except OSError:
        return False


def choose(command: str | None, argv: list[str] | None = None) -> str:
    """How the command ``command`` (its arguments ``argv``, the subcommand first) runs
    its kernels; call before any kernel is imported.

    Under ``GRASPOPT_JIT=auto``: a one-shot command (:data:`ONE_SHOT`) runs uncompiled
    (faster for one run, cache warm or cold), unless its object is a large planar file
    (:data:`LARGE_OBJECT_BYTES`) and numba's cache holds compiled kernels
    (:func:`compiled_kernels`, or this installation's warm-up marker): then it runs
    compiled, loading them (a large object on an empty cache runs uncompiled, faster
    than compiling first, and says in one line how to compile once). ``bench`` and the
    other subcommands compile; ``None`` (``--help``, ``--version``: no kernel runs) is
    uncompiled. Another ``GRASPOPT_JIT``, or kernels already imported, decide instead.

    Returns
    -------
    str
        ``"compile"`` or ``"interpret"`` (what :func:`graspopt._jit.jit_mode` reports
        after the call).
    """
    if _jit.env_mode() != "auto" or _jit.decided():  # overridden, or kernels imported
        return _jit.jit_mode()
    if command is None:
        mode = "interpret"
    elif command not in ONE_SHOT:
        mode = "compile"
    elif not _large_object(argv):
        mode = "interpret"
    elif compiled_kernels() > 0 or is_warm():
        mode = "compile"  # what library use, bench or a warm-up compiled: loaded
    else:  # compiling them here costs more than the uncompiled run (first_run.md)
        mode = "interpret"
        print("graspopt: a large object runs uncompiled on an empty kernel cache; "
              "'python -m graspopt.cli.warmup' (or GRASPOPT_JIT=compile on one run) compiles "
              "the kernels once for later runs", file=sys.stderr, flush=True)
    _jit.select(mode)
    return _jit.jit_mode()


def _run_workload(entry: Callable[[list[str]], int]) -> list[str]:
    """Run :data:`WORKLOAD` through ``entry``; the command lines that exited 2 or raised."""
    work = WORKLOAD
    if os.environ.get("GRASPOPT_WARM_WORKLOAD"):
        work = json.loads(os.environ["GRASPOPT_WARM_WORKLOAD"])
    failures = []
    for argv in work:
        out = io.StringIO()
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
                code = entry(list(argv))
        except Exception as e:  # noqa: BLE001 - one failing command does not stop the warm-up
            code = f"{type(e).__name__}: {e}"
        if code not in (0, 1):
            failures.append(f"{' '.join(argv)}: {code}")
    return failures


def main(entry: Callable[[list[str]], int], background: bool = False) -> int:
    """Compile the kernels into the cache and write the marker.

    ``entry`` runs one command line and returns its exit code (the command's
    :func:`graspopt.cli.main`); ``background``: at low priority, and leave at once when
    another warm-up holds the lock.

    The marker is written once the workload has run, also when a command of it
    failed (the failures are listed in it: a later run then compiles what is missing
    itself, instead of starting warm-ups that fail again).

    Returns
    -------
    int
        0 when the marker is written (or another warm-up is running, for a background
        one), 1 when a workload command failed, 2 when the cache folder cannot be
        written.
    """
    os.environ["GRASPOPT_JIT"] = "compile"
    if _jit.decided() and _jit.jit_mode() == "interpret":
        print("graspopt: the kernels were imported uncompiled in this process",
              file=sys.stderr)
        return 1
    if background:
        with contextlib.suppress(OSError, AttributeError):
            os.nice(10)
    cache = _jit.cache_dir()
    try:
        cache.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        print(f"graspopt: cannot create the cache folder {cache}: {e}", file=sys.stderr)
        return 2
    with _lock(cache / "warm.lock", blocking=not background) as got:
        if not got:
            return 0  # another warm-up is at it
        k = key()
        if is_warm(k):
            return 0
        t0 = time.perf_counter()
        failures = _run_workload(entry)
        _write_atomic(marker_path(k), {"key": k, "seconds": round(time.perf_counter() - t0, 2),
                                      "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                                      "failures": failures})
    _prune(cache)
    for f in failures:
        print(f"graspopt: warm-up: {f}", file=sys.stderr)
    return 1 if failures else 0


def _prune(cache: Path) -> None:
    """Remove the compiled kernels of other sources (``k-<digest>`` folders of another
    digest: an upgrade or an edit left them; nothing loads them again)."""
    import shutil

    keep = f"k-{_jit.sources_digest()}"
    for d in cache.glob("k-*"):
        if d.is_dir() and d.name != keep:
            shutil.rmtree(d, ignore_errors=True)
