"""Cold start of the ``graspopt`` command: run uncompiled now, compile in the background.

numba compiles graspopt's kernels on first use, some twenty of them, for 20 s or
more on a small machine, while the same kernels run uncompiled (as plain
Python, same results) through a one-shot command in a few seconds. So a
one-shot command (``grasp``, ``mic``, ``closure``, ``ik``, ``forces``,
``withstand``, ``plan``, ``demo``, ``simulate``) that finds the kernel cache
cold (:func:`is_warm`):

1. runs its kernels uncompiled (:func:`graspopt._jit.select`);
2. when it is done, starts one detached, low-priority background process (``nice`` 10, its own
   session, output to the null device) that compiles the kernels into the
   cache by running a small representative workload (:data:`WORKLOAD`), then
   writes the marker :func:`marker_path`, keyed by what invalidates numba's
   cache (:func:`key`: graspopt's and numba's versions, Python, the kernel
   sources' paths, sizes, times and contents);
3. prints one line to standard error saying so (on that first run only).

Later runs find the marker and load the compiled kernels. ``graspopt bench``
and library use (``import graspopt``) always compile, as does any process in
which a kernel was imported before the command chose. ``GRASPOPT_JIT``
overrides: ``compile`` (always compile, the command waits for it), ``interpret``
(never compile), ``auto`` (the default: as above).

Only one warm-up runs at a time: it holds an exclusive lock on
``warm.lock`` in the cache folder (a second one exits at once), writes the
marker atomically (a temporary file renamed over it) and numba writes its own
index and data files. A warm-up that dies is started again by a later run, at
most :data:`ATTEMPTS` times per key.

The warm-up runs the command through the entry point it is given
(:func:`main`'s ``entry``, :func:`graspopt.cli.main`): this module imports
nothing of the command's. Run ``python -m graspopt.cli.warmup`` to warm the cache
in the foreground (exit 0 when the marker is written). ``GRASPOPT_WARM_WORKLOAD``
(a JSON list of argument lists) replaces :data:`WORKLOAD`, for tests.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from .. import _jit

__all__ = ["ONE_SHOT", "WORKLOAD", "choose", "is_warm", "key", "main", "marker_path",
           "running", "start_pending"]

#: the subcommands that run uncompiled on a cold cache (bench always compiles)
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

#: warm-ups started per key before the command stops trying (and stays uncompiled)
ATTEMPTS = 3

PACKAGE = Path(__file__).resolve().parents[1]


def marker_path() -> Path:
    """The marker a completed warm-up writes: ``warm.json`` in :func:`graspopt._jit.cache_dir`."""
    return _jit.cache_dir() / "warm.json"


def key() -> dict:
    """What the compiled cache depends on: numba's cache is keyed by each kernel file's
    path, size and modification time, graspopt's folder by the sources' digest
    (:func:`graspopt._jit.sources_digest`); a new graspopt, numba or Python invalidates it."""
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
    """True when a warm-up for the current :func:`key` completed (the marker holds it)."""
    return _read(marker_path()).get("key") == (k or key())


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


def _spawn(cache: Path) -> None:
    """Start the warm-up: detached, low priority, output to the null device, the same
    graspopt as this process (its folder first on the path), compiling."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_DISABLE_JIT"}
    env["GRASPOPT_JIT"] = "compile"
    code = (f"import sys; sys.path.insert(0, {str(PACKAGE.parent)!r}); "
            "from graspopt.cli.warmup import run; sys.exit(run(background=True))")
    kw: dict = {"stdin": subprocess.DEVNULL, "stdout": subprocess.DEVNULL,
                "stderr": subprocess.DEVNULL, "cwd": str(cache), "env": env, "close_fds": True}
    if os.name == "posix":
        kw["start_new_session"] = True
    else:  # pragma: no cover - Windows
        kw["creationflags"] = (subprocess.CREATE_NEW_PROCESS_GROUP | subprocess.DETACHED_PROCESS
                               | subprocess.BELOW_NORMAL_PRIORITY_CLASS)
    subprocess.Popen([sys.executable, "-c", code], **kw)


_pending: Path | None = None  # the cache folder a warm-up is to be started for


def choose(command: str | None) -> str:
    """How the command ``command`` runs its kernels (call before any kernel is imported).

    On a cold cache a one-shot command runs uncompiled, prints the notice (on the
    first such run only) and leaves the warm-up to :func:`start_pending`, called
    when the command is done (so the compile does not slow the command down).
    ``None`` (``--help``, ``--version``: no kernel runs) is uncompiled.

    Returns
    -------
    str
        ``"compile"`` or ``"interpret"`` (what :func:`graspopt._jit.jit_mode` reports
        after the call).
    """
    global _pending
    env = _jit.env_mode()
    if env != "auto" or _jit.decided():  # overridden, or kernels already imported
        return _jit.jit_mode()
    if command is None:
        _jit.select("interpret")
        return _jit.jit_mode()
    if command not in ONE_SHOT:
        _jit.select("compile")
        return _jit.jit_mode()
    k = key()
    if is_warm(k):
        _jit.select("compile")
        return _jit.jit_mode()
    _jit.select("interpret")
    cache = _jit.cache_dir()
    try:
        cache.mkdir(parents=True, exist_ok=True)
        if running(cache):
            return _jit.jit_mode()
        attempts = cache / "warm.attempts.json"
        seen = _read(attempts)
        n = seen.get("n", 0) if seen.get("key") == k else 0
        if n >= ATTEMPTS:
            return _jit.jit_mode()
        _write_atomic(attempts, {"key": k, "n": n + 1, "time": time.time()})
    except OSError as e:  # the cache folder is not writable: stay uncompiled
        if _first_notice():
            print(f"graspopt: running uncompiled: numba's cache folder {cache} is not "
                  f"writable ({e.strerror or e}); set NUMBA_CACHE_DIR", file=sys.stderr)
        return _jit.jit_mode()
    _pending = cache
    if n == 0:
        print("graspopt: first run: the kernels run uncompiled; numba compiles them in the "
              f"background after this command (into {cache}) for later runs "
              "(GRASPOPT_JIT=compile compiles them now)", file=sys.stderr, flush=True)
    return _jit.jit_mode()


def start_pending() -> bool:
    """Start the warm-up :func:`choose` left pending, if any; True when started."""
    global _pending
    cache, _pending = _pending, None
    if cache is None:
        return False
    try:
        _spawn(cache)
    except OSError:
        return False
    return True


_said = False


def _first_notice() -> bool:
    """True the first time it is called in a process."""
    global _said
    first, _said = not _said, True
    return first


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
        _write_atomic(marker_path(), {"key": k, "seconds": round(time.perf_counter() - t0, 2),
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
