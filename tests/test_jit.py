"""graspopt._jit: numba's cache in a per-user folder, never beside the source; the user's
own numba code untouched; one notice on first compilation."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

KERNEL = textwrap.dedent("""
    from graspopt._jit import njit

    @njit
    def twice(x):
        return 2.0 * x

    @njit(cache=True, inline="never")
    def thrice(x):
        return 3.0 * x
""")

USER = textwrap.dedent("""
    from numba import njit

    @njit(cache=True)
    def mine(x):
        return x + 1.0
""")

RUN = "import kern, user; print(kern.twice(2.0), kern.thrice(1.0), user.mine(1.0))"


def _run(tmp_path, cache):
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{ROOT}",
           "NUMBA_CACHE_DIR": str(cache)}
    env.pop("NUMBA_DISABLE_JIT", None)
    return subprocess.run([sys.executable, "-c", RUN], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)


def test_cache_goes_to_the_cache_folder_and_the_notice_is_printed_once(tmp_path):
    (tmp_path / "kern.py").write_text(KERNEL)
    (tmp_path / "user.py").write_text(USER)
    cache = tmp_path / "cache"
    first = _run(tmp_path, cache)
    assert first.returncode == 0, first.stderr
    assert first.stdout.split() == ["4.0", "3.0", "2.0"]
    notices = [ln for ln in first.stderr.splitlines() if "compiling numba kernels" in ln]
    assert len(notices) == 1 and str(cache / "graspopt") in notices[0]
    ours = list((cache / "graspopt").rglob("kern.*.nbi"))
    assert len(ours) == 2  # both kernels cached in graspopt's folder
    assert not list((tmp_path / "__pycache__").glob("kern.*.nb*"))  # never beside the source
    # numba's own caching of the user's function is untouched (NUMBA_CACHE_DIR: its folder)
    assert not list((cache / "graspopt").rglob("user.*"))
    assert list(cache.rglob("user.mine-*.nbi"))
    second = _run(tmp_path, cache)  # warm: loaded from the cache, no notice
    assert second.returncode == 0 and "compiling numba kernels" not in second.stderr


def test_default_folder_follows_platform_conventions(monkeypatch):
    from graspopt import _jit

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    d = _jit.cache_dir()
    assert d.name == "numba" and d.parent.name.lower() == "graspopt"
    assert not d.resolve().is_relative_to(Path(_jit.__file__).resolve().parent)
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/some/where")
    assert _jit.cache_dir() == Path("/some/where/graspopt")


def test_the_package_kernels_use_it():
    """Every @njit of the package comes from graspopt._jit (grep, no import)."""
    import re

    numba_cache = re.compile(r"@(numba\.)?(g?u?vectorize|jit|cfunc|stencil)\(.*cache\s*=\s*True")
    offenders = []
    for f in (ROOT / "graspopt").rglob("*.py"):
        text = f.read_text()
        if f.name != "_jit.py" and ("from numba import njit" in text or "numba.njit(" in text
                                    or "@jit" in text or numba_cache.search(text)):
            offenders.append(str(f.relative_to(ROOT)))
    assert not offenders, offenders


def test_interpreted_mode_returns_the_plain_functions_and_imports_no_numba(tmp_path):
    (tmp_path / "kern.py").write_text(KERNEL)
    code = ("import sys, kern; from graspopt import _jit; "
            "print(_jit.jit_mode(), type(kern.twice).__name__, kern.twice(2.0), "
            "'numba' in sys.modules)")
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{ROOT}",
           "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "GRASPOPT_JIT": "interpret"}
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["interpret", "function", "4.0", "False"]
    assert "compiling numba kernels" not in r.stderr
    assert not (tmp_path / "cache").exists()


def test_the_mode_is_fixed_by_the_first_kernel(monkeypatch):
    from graspopt import _jit

    monkeypatch.setattr(_jit, "_mode", None)
    monkeypatch.setattr(_jit, "_chosen", None)
    monkeypatch.delenv("GRASPOPT_JIT", raising=False)
    assert _jit.jit_mode() == "compile"  # library use: compile
    assert _jit.select("interpret") and _jit.jit_mode() == "interpret"
    plain = _jit.njit(lambda x: x)  # the first kernel fixes it
    assert not hasattr(plain, "py_func")
    assert not _jit.select("compile") and _jit.jit_mode() == "interpret"
    monkeypatch.setattr(_jit, "_mode", None)
    monkeypatch.setenv("GRASPOPT_JIT", "compile")  # the variable wins over select()
    assert not _jit.select("interpret") and _jit.jit_mode() == "compile"
    monkeypatch.setenv("GRASPOPT_JIT", "fast")
    with pytest.raises(ValueError, match="GRASPOPT_JIT"):
        _jit.jit_mode()


def test_cache_folder_named_by_every_kernel_source(tmp_path, monkeypatch):
    """An edit of any kernel module moves the cache to a new folder: numba alone would
    keep a caller compiled against the old version of a callee in another file."""
    from graspopt import _jit

    monkeypatch.setattr(_jit, "_digest", None)
    a = _jit.sources_digest()
    assert len(a) == 16 and a == _jit.sources_digest()
    pkg = tmp_path / "graspopt"
    for rel in _jit.KERNEL_MODULES:
        f = pkg / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_bytes((Path(_jit.__file__).parent / rel).read_bytes())
    (pkg / "_jit.py").write_bytes(Path(_jit.__file__).read_bytes())
    monkeypatch.setattr(_jit, "__file__", str(pkg / "_jit.py"))
    monkeypatch.setattr(_jit, "_digest", None)
    assert _jit.sources_digest() == a  # same sources, same folder
    callee = pkg / _jit.KERNEL_MODULES[-1]
    callee.write_bytes(callee.read_bytes() + b"\n# edited\n")
    monkeypatch.setattr(_jit, "_digest", None)
    assert _jit.sources_digest() != a
    monkeypatch.setattr(_jit, "_digest", None)


def test_warm_up_prunes_other_digests(tmp_path, monkeypatch):
    from graspopt import _jit
    from graspopt.cli import warm as _warm

    (tmp_path / "k-0000000000000000").mkdir()
    keep = tmp_path / f"k-{_jit.sources_digest()}"
    keep.mkdir()
    _warm._prune(tmp_path)
    assert [d.name for d in tmp_path.iterdir()] == [keep.name]
