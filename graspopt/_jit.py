"""numba's ``njit`` for graspopt's kernels, cached in a per-user folder.

``numba.njit(cache=True)`` writes its cache beside the source, into the
install folder (``site-packages/graspopt/*/__pycache__``), where pip's
uninstall does not see it: the folder survives an uninstall without its
``__init__.py`` and is then imported as a namespace package. graspopt's
kernels use :func:`njit` from here instead. It compiles with numba as usual
and caches the machine code in

- ``$NUMBA_CACHE_DIR/graspopt/`` when ``NUMBA_CACHE_DIR`` is set,
- otherwise the platform's user cache folder (``~/.cache/graspopt/numba`` on
  Linux, ``~/Library/Caches/graspopt/numba`` on macOS,
  ``%LOCALAPPDATA%\\graspopt\\Cache\\numba`` on Windows),

and never in the install folder; within it, in a subfolder ``k-<digest>`` named by
a digest of every kernel module's source (:func:`sources_digest`), since numba
notices an edit of a kernel's own file but not of a callee's in another file.
Below that folder a kernel file's cache is named by its package-relative folder
and keyed by its content, not by where the file is: two copies of the same
sources (a clone, its wheel's install, an editable install) share the kernels
one of them compiled.
The warm-up (:mod:`graspopt.cli.warm`) removes the subfolders of other digests.
Only graspopt's own functions get this
cache (a locator of their own is attached to each dispatcher); numba's
caching of the user's code is untouched. If the folder cannot be written the
kernels are compiled in every process instead, never cached elsewhere.

The first compilation in a process prints one line to standard error, so a
pause of several seconds on first use is explained.

Compiled or interpreted. The kernels are plain Python that numba compiles;
they also run as they are, uncompiled (what ``NUMBA_DISABLE_JIT=1`` does),
with the same results, slower in loops but without the compile. The mode is
taken once per process, when the first kernel is decorated:

- ``GRASPOPT_JIT=compile``: compile (and cache) every kernel a call needs;
- ``GRASPOPT_JIT=interpret``: run the kernels uncompiled (numba is not
  imported);
- ``GRASPOPT_JIT=auto`` or unset: compile, unless the ``graspopt`` command
  chose otherwise before any kernel was imported (:func:`select`; see
  :mod:`graspopt.cli.warm`: a one-shot command runs uncompiled, which is
  faster for one run).
"""

from __future__ import annotations

import inspect
import os
import sys
from pathlib import Path

__all__ = ["njit", "cache_dir", "jit_mode", "select", "MODES", "KERNEL_MODULES", "sources_digest",
           "env_mode", "decided"]

#: the values of ``GRASPOPT_JIT``
MODES = ("auto", "compile", "interpret")

_noticed = False
_mode: str | None = None  # "compile" or "interpret" once the first kernel is decorated
_chosen: str | None = None  # what select() asked for before that


def env_mode() -> str:
    """What ``GRASPOPT_JIT`` asks for (one of :data:`MODES`; ``ValueError`` naming them
    when it is something else)."""
    v = os.environ.get("GRASPOPT_JIT", "auto").strip().lower() or "auto"
    if v not in MODES:
        raise ValueError(f"GRASPOPT_JIT={v!r}: choose one of {', '.join(MODES)}")
    return v


_env_mode = env_mode  # the name the module used before


def decided() -> bool:
    """True once the first kernel is decorated: :func:`jit_mode` is fixed from then on."""
    return _mode is not None


def jit_mode() -> str:
    """``"compile"`` or ``"interpret"``: how this process runs graspopt's kernels.

    Fixed when the first kernel is decorated; before that, what it would be.
    """
    if _mode is not None:
        return _mode
    env = env_mode()
    if env != "auto":
        return env
    return _chosen or "compile"


def select(mode: str) -> bool:
    """Ask for ``mode`` (``"compile"`` or ``"interpret"``) for ``GRASPOPT_JIT=auto``.

    Returns
    -------
    bool
        True when this process will run in ``mode``: no kernel has been decorated
        yet and ``GRASPOPT_JIT`` does not say otherwise.
    """
    global _chosen
    if mode not in ("compile", "interpret"):
        raise ValueError(f"mode must be 'compile' or 'interpret', got {mode!r}")
    if _mode is None:
        _chosen = mode
    return jit_mode() == mode


#: the kernel modules (the files that define graspopt's numba kernels), package-relative
KERNEL_MODULES = (
    "_libm.py",
    "closure/_exact.py",
    "geometry/_simple.py",
    "hand/_place_jit.py",
    "hand/_triangle_jit.py",
    "mic/_contacts.py",
    "mic/_convex.py",
    "mic/_grid.py",
    "mic/_kernels.py",
    "planning/_kernels.py",
    "planning/_query.py",
    "withstand/membership.py",
    "withstand/scale_kernel.py",
)

_digest: str | None = None


def sources_digest() -> str:
    """A digest of every kernel module's source (16 hex digits), computed once per process.

    numba invalidates a cached kernel when its own file changes, not when a kernel it
    calls in another file does: a caller cached before an edit of its callee's file would
    run the old callee's machine code. The compiled kernels are therefore cached in a
    folder named by this digest (``cache_dir() / "k-<digest>"``): any change to any kernel
    module starts a fresh folder.
    """
    global _digest
    if _digest is None:
        import hashlib

        h = hashlib.sha256()
        package = Path(__file__).resolve().parent
        for rel in KERNEL_MODULES:
            try:
                h.update(rel.encode() + b"\0" + (package / rel).read_bytes())
            except OSError:
                h.update(rel.encode() + b"\0missing")
        _digest = h.hexdigest()[:16]
    return _digest


def cache_dir() -> Path:
    """The folder graspopt's compiled kernels are cached in (see the module doc)."""
    env = os.environ.get("NUMBA_CACHE_DIR")
    if env:
        return Path(env).expanduser() / "graspopt"
    try:
        from numba.misc.appdirs import AppDirs

        base = Path(AppDirs(appname="graspopt", appauthor=False).user_cache_dir)
    except ImportError:  # pragma: no cover - numba without its vendored appdirs
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "graspopt"
    return base / "numba"


def _notice(where: Path) -> None:
    global _noticed
    if not _noticed:
        _noticed = True
        print(f"graspopt: compiling numba kernels on first use (cached in {where}); "
              "a first run compiles for up to half a minute, once", file=sys.stderr, flush=True)


def _cache_subpath(py_file: str, numba_subpath) -> str:
    """The subfolder of ``k-<digest>`` a kernel file's cache goes to.

    A file of the package: its folder's package-relative path (``mic``, ``planning``),
    the same in every copy of the same sources (a clone, a wheel's install, an editable
    install): the ``k-<digest>`` folder above names every kernel module's content, and
    numba's index keys each entry by the function's bytecode and the file's content
    (:func:`_content_stamp`), so copies share their compiled kernels. Any other file
    (the user's code decorated with :func:`njit`): numba's own subfolder, named by the
    file's absolute folder.
    """
    package = Path(__file__).resolve().parent
    try:
        rel = Path(py_file).resolve().parent.relative_to(package)
    except ValueError:
        return numba_subpath(py_file)
    return "pkg-" + ("-".join(rel.parts) or "root")


def _content_stamp(py_file: str) -> str:
    """A digest of the file's content (numba's index is fresh while it is unchanged)."""
    import hashlib

    return hashlib.sha256(Path(py_file).read_bytes()).hexdigest()


def _cache_classes():
    """The locator and cache classes (built on first use: numba is imported lazily)."""
    from numba.core.caching import (
        CompileResultCacheImpl,
        FunctionCache,
        _CacheLocator,
        _SourceFileBackedLocatorMixin,
    )

    class Locator(_SourceFileBackedLocatorMixin, _CacheLocator):
        """graspopt's functions, cached under :func:`cache_dir`."""

        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            self._cache_path = str(cache_dir() / f"k-{sources_digest()}"
                                   / _cache_subpath(py_file, self.get_suitable_cache_subpath))

        def get_cache_path(self):
            return self._cache_path

        def get_source_stamp(self):
            # the file's content (numba >= 0.61 does the same; 0.60 stamps its time
            # and size, which differ between two copies of the same source)
            return _content_stamp(self._py_file)

    class Impl(CompileResultCacheImpl):
        # numba's own __init__ walks its list of locators (the first is the install
        # folder's __pycache__); this one knows only the per-user locator.
        def __init__(self, py_func):
            self._lineno = py_func.__code__.co_firstlineno
            source = inspect.getfile(py_func)
            locator = Locator.from_function(py_func, source)
            if locator is None:
                raise OSError(f"cannot write numba's cache folder {cache_dir()}")
            self._locator = locator
            name = f"{os.path.splitext(os.path.basename(source))[0]}.{py_func.__qualname__}"
            self._filename_base = self.get_filename_base(name, getattr(sys, "abiflags", ""))

    class Cache(FunctionCache):
        _impl_class = Impl

        def load_overload(self, sig, target_context):
            data = super().load_overload(sig, target_context)
            if data is None:
                _notice(cache_dir())
            return data

    return Cache


_CACHE = None


def _attach_cache(dispatcher) -> None:
    global _CACHE
    if not hasattr(dispatcher, "_cache"):  # NUMBA_DISABLE_JIT: a plain function
        return
    if _CACHE is None:
        _CACHE = _cache_classes()
    try:
        dispatcher._cache = _CACHE(dispatcher.py_func)
    except OSError:
        pass  # not writable: compile in every process, write nothing anywhere


def njit(*args, cache: bool = True, **options):
    """``numba.njit`` with graspopt's per-user cache (``cache=False`` for none).

    Used as ``@njit`` or ``@njit(inline="always", ...)``; the options are numba's.
    ``nogil=True`` (the kernels :func:`graspopt.score_grasps` calls: the closure's,
    the triangle IK's, the placement's, the scale simplex's) releases the GIL while the
    compiled code runs, so that worker threads (``score_grasps(threads=N)``) run kernels
    side by side; numba's cache keys an entry by the signature and the file's content,
    and the option is in the file, so a kernel cached without it is never loaded with it.
    numba's ``parallel=True`` is not used (its workqueue layer aborts when two Python
    threads call a parallel kernel, and OpenMP is not fork-safe).
    In the interpreted mode (:func:`jit_mode`) the function is returned as it is.
    """
    global _mode
    if _mode is None:
        _mode = jit_mode()

    def decorate(fn):
        if _mode == "interpret":
            return fn
        import numba

        dispatcher = numba.njit(**options)(fn)
        if cache:
            _attach_cache(dispatcher)
        return dispatcher

    if args and callable(args[0]) and len(args) == 1:
        return decorate(args[0])
    if args:
        raise TypeError("graspopt._jit.njit takes the function or keyword options only")
    return decorate
