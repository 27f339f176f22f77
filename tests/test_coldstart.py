"""Cold start (graspopt.cli.warm): a one-shot command runs its kernels uncompiled (faster
for one run, benchmarks/results/first_run.md), with the same results as compiled, says
nothing and starts no background process; a large object compiles, loading what library
use compiled; the foreground warm-up writes one marker per installation; GRASPOPT_JIT
overrides; Ctrl-C while the command starts is one line and exit 130."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from graspopt import _jit
from graspopt.cli import warm as _warm

ROOT = Path(__file__).resolve().parents[1]
NOTICE = "graspopt: first run:"  # the notice of the background compile, gone
COMPILING = "graspopt: compiling numba kernels"  # graspopt._jit, on a cache miss

#: command lines compared compiled and uncompiled (JSON output): bundled objects through
#: the whole process, a non-convex MIC and a certified path
COMPARED = [["grasp", "triangle_345", "--task", "lift_300g"], ["grasp", "square"],
            ["grasp", "L_shape"], ["mic", "noisy_star_100"], ["plan", "1,2,3", "2,3,4"]]

RUN_ALL = """
import contextlib, io, json, sys
from graspopt import _jit
from graspopt.cli import main
out = []
for argv in json.loads(sys.argv[1]):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        code = main(argv + ["--json", "-"])
    out.append([code, buf.getvalue()])
print(json.dumps({"mode": _jit.jit_mode(), "out": out}))
"""


def _env(cache: Path | None = None, **extra) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("GRASPOPT_JIT", "NUMBA_DISABLE_JIT", "GRASPOPT_WARM_WORKLOAD")}
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    env.update(extra)
    return env


def _py(code: str, *args: str, env: dict, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code, *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def _cli(*args: str, env: dict) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "graspopt.cli", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)


def test_uncompiled_results_equal_compiled_ones():
    """The same command lines' JSON, byte for byte: in this (compiled) process and in a
    process that runs every kernel uncompiled."""
    import contextlib
    import io

    from graspopt.cli import main

    if _jit.jit_mode() != "compile":
        pytest.skip("the suite itself runs uncompiled (GRASPOPT_JIT)")
    r = _py(RUN_ALL, json.dumps(COMPARED), env=_env(GRASPOPT_JIT="interpret"))
    assert r.returncode == 0, r.stderr[-2000:]
    got = json.loads(r.stdout.splitlines()[-1])
    assert got["mode"] == "interpret"
    for argv, (code, text) in zip(COMPARED, got["out"], strict=True):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
            want = main([*argv, "--json", "-"])
        assert code == want == 0, argv
        assert text == buf.getvalue(), argv


def test_a_cold_one_shot_command_is_uncompiled_quiet_and_leaves_nothing(tmp_path):
    cache = tmp_path / "cache"
    env = _env(cache)
    first = _cli("mic", "triangle_345", env=env)
    assert first.returncode == 0, first.stderr
    assert "MIC (exact)" in first.stdout
    assert first.stderr == ""  # no notice, nothing compiled
    time.sleep(0.5)
    assert not cache.exists() or not list(cache.rglob("*"))  # no background compile
    second = _cli("mic", "triangle_345", env=env)
    assert second.returncode == 0 and second.stdout == first.stdout and second.stderr == ""


def test_a_large_object_compiles_and_finds_what_library_use_compiled(tmp_path, seed_kernels):
    """``mic noisy_star_10000`` (462 kB) runs compiled by default once numba's cache holds
    kernels: after library use compiled them, it loads them (numba's compile notice only
    appears on a cache miss). The cache starts with the kernels the suite compiled less
    mic/_grid.py's (the MIC search's, which both runs need): library use compiles those,
    the command must find them."""
    cache = tmp_path / "cache"
    seed_kernels(cache, ("_grid.",))
    env = _env(cache)
    lib = _py("import graspopt as go; from graspopt._jit import jit_mode; "
              "m = go.maximal_inscribed_circle('problems/objects/noisy_star_10000.json'); "
              "print(jit_mode())", env=env)
    assert lib.returncode == 0 and lib.stdout.split() == ["compile"], lib.stderr
    assert COMPILING in lib.stderr
    assert list(cache.rglob("_grid.*.nbi"))  # what the command needs and library use saved
    probe = "from graspopt.cli import warm; print(warm.compiled_kernels())"
    assert int(_py(probe, env=env).stdout) > 0
    r = _cli("mic", "noisy_star_10000", env=env)
    assert r.returncode == 0 and "MIC (exact)" in r.stdout, r.stderr
    assert COMPILING not in r.stderr and NOTICE not in r.stderr


def test_the_marker_follows_the_kernel_sources(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    (tmp_path / "graspopt").mkdir()
    k = _warm.key()
    _warm.marker_path(k).write_text(json.dumps({"key": k}))
    assert _warm.is_warm()
    assert not _warm.is_warm({**k, "kernels": "0" * 64})  # another source: not warm
    assert not _warm.is_warm({**k, "numba": "0.0"})
    _warm.marker_path(k).write_text("{not json")  # a torn marker is no marker
    assert not _warm.is_warm()


def test_one_marker_per_installation(tmp_path, monkeypatch):
    """Two installations sharing the cache folder (keys differ by the kernels' paths) keep
    a marker each: warming one does not unwarm the other."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    (tmp_path / "graspopt").mkdir()
    a, b = _warm.key(), {**_warm.key(), "kernels": "1" * 64}
    assert _warm.marker_path(a) != _warm.marker_path(b)
    assert _warm.marker_path(a).parent == _warm.marker_path(b).parent == _jit.cache_dir()
    for k in (a, b):
        _warm.marker_path(k).write_text(json.dumps({"key": k}))
    assert _warm.is_warm(a) and _warm.is_warm(b)


def test_the_kernel_module_list_is_complete():
    """Every file that decorates kernels is in the marker's key (grep, no import)."""
    found = {f.relative_to(ROOT / "graspopt").as_posix()
             for f in (ROOT / "graspopt").rglob("*.py")
             if "_jit import njit" in f.read_text()}
    assert found == set(_warm.KERNEL_MODULES)


@pytest.fixture
def fresh_mode(monkeypatch, tmp_path):
    """This process as if no kernel were imported yet (restored after), a cold cache."""
    monkeypatch.setattr(_jit, "_mode", None)
    monkeypatch.setattr(_jit, "_chosen", None)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("GRASPOPT_JIT", raising=False)
    spawned = []
    monkeypatch.setattr(subprocess, "Popen", lambda *a, **k: spawned.append(a))
    return spawned


@pytest.mark.parametrize(("argv", "mode"), [
    (["grasp", "triangle_345", "--task", "lift_300g"], "interpret"),
    (["grasp", "ycb:013_apple"], "interpret"),  # a mesh: uncompiled is faster too
    (["mic", "noisy_star_1000"], "interpret"),  # 46 kB
    (["plan", "1,2,3", "2,3,4"], "interpret"),
    (["bench", "builtin"], "compile"), (["solvers"], "compile")])
def test_choose_by_command_and_object(fresh_mode, capsys, tmp_path, argv, mode, monkeypatch):
    monkeypatch.chdir(ROOT)
    assert _warm.choose(argv[0], argv) == mode
    assert capsys.readouterr().err == ""  # says nothing
    assert not fresh_mode and not list(tmp_path.iterdir())  # starts and writes nothing


@pytest.mark.parametrize("obj", ["noisy_star_10000", "problems/objects/noisy_star_10000.json"])
def test_a_large_object_compiles_only_on_a_cache_holding_kernels(fresh_mode, capsys, tmp_path,
                                                                 monkeypatch, obj):
    monkeypatch.chdir(ROOT)
    assert _warm.choose("mic", ["mic", obj]) == "interpret"  # an empty cache: uncompiled
    (hint,) = capsys.readouterr().err.splitlines()
    assert "uncompiled" in hint and "graspopt.cli.warmup" in hint
    index = tmp_path / "graspopt" / f"k-{_jit.sources_digest()}" / "mic" / "k.nbi"
    index.parent.mkdir(parents=True)
    index.write_text("")  # a kernel library use compiled
    monkeypatch.setattr(_jit, "_chosen", None)
    assert _warm.compiled_kernels() == 1
    assert _warm.choose("mic", ["mic", obj]) == "compile"
    assert capsys.readouterr().err == "" and not fresh_mode


def test_choose_without_a_command_is_uncompiled(fresh_mode):
    assert _warm.choose(None) == "interpret"


@pytest.mark.parametrize(("env", "command", "mode"), [
    ("compile", "grasp", "compile"), ("interpret", "grasp", "interpret"),
    ("interpret", "bench", "interpret"), ("compile", "mic", "compile")])
def test_choose_honours_the_override(fresh_mode, monkeypatch, capsys, env, command, mode):
    monkeypatch.setenv("GRASPOPT_JIT", env)
    assert _warm.choose(command, [command, "noisy_star_10000"]) == mode
    assert not fresh_mode
    assert capsys.readouterr().err == ""


def test_choose_after_kernels_were_imported_changes_nothing(monkeypatch, tmp_path):
    monkeypatch.setattr(_jit, "_mode", "compile")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("GRASPOPT_JIT", raising=False)
    assert _warm.choose("grasp") == "compile"
    assert not (tmp_path / "graspopt").exists()


def test_a_bad_override_is_one_line_and_exit_2(tmp_path):
    r = _cli("mic", "triangle_345", env=_env(tmp_path, GRASPOPT_JIT="fast"))
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "GRASPOPT_JIT" in r.stderr and "interpret" in r.stderr


def test_a_second_warm_up_exits_at_once(tmp_path):
    """Two warm-ups never write at once: the one that finds the lock held leaves."""
    (tmp_path / "graspopt").mkdir()
    env = _env(tmp_path, GRASPOPT_JIT="compile")
    code = "import sys; from graspopt.cli.warmup import run; sys.exit(run(background=True))"
    with _warm._lock(tmp_path / "graspopt" / "warm.lock") as got:
        assert got
        r = _py(code, env=env, cwd=tmp_path)
    assert r.returncode == 0 and not list((tmp_path / "graspopt").glob("warm-*.json"))


def test_the_foreground_warm_up_writes_this_installations_marker(tmp_path):
    env = _env(tmp_path, GRASPOPT_WARM_WORKLOAD='[["solvers"]]')
    r = _py("import sys; from graspopt.cli.warmup import run; sys.exit(run())", env=env)
    assert r.returncode == 0, r.stderr
    probe = "from graspopt.cli import warm; print(warm.is_warm(), warm.marker_path().name)"
    warm, name = _py(probe, env=env).stdout.split()
    assert warm == "True" and [p.name for p in (tmp_path / "graspopt").glob("warm-*")] == [name]


def test_the_library_compiles_by_default(tmp_path):
    """``import graspopt`` imports no kernel; a kernel imported by the library compiles."""
    code = ("import sys, graspopt as go; assert 'numba' not in sys.modules; "
            "import graspopt.cli; assert 'numba' not in sys.modules; "
            "from graspopt.planning import _kernels; from graspopt import _jit; "
            "print(_jit.jit_mode(), hasattr(_kernels.certify_pairs, 'py_func'))")
    r = _py(code, env=_env(tmp_path))
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["compile", "True"]


def test_ctrl_c_while_the_command_starts_is_one_line_and_exit_130(tmp_path):
    """KeyboardInterrupt during the command's imports (here: numpy's)."""
    code = ("import sys\n"
            "class Stop:\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name == 'numpy':\n"
            "            raise KeyboardInterrupt\n"
            "sys.meta_path.insert(0, Stop())\n"
            "sys.argv = ['graspopt', 'grasp', 'triangle_345']\n"
            "from graspopt.cli import main\n")
    r = _py(code, env=_env(tmp_path))
    assert r.returncode == 130, r.stderr
    assert r.stderr.strip() == "graspopt: interrupted"


def test_every_public_name_is_reachable_lazily():
    """``go.X``, ``from graspopt import X``, ``dir()`` and the subpackages, in a fresh
    process (names are imported on first use)."""
    code = ("import graspopt as go\n"
            "names = list(go.__all__)\n"
            "assert all(n in dir(go) for n in names), set(names) - set(dir(go))\n"
            "ns = {}\n"
            "exec('from graspopt import *', ns)\n"
            "assert set(names) <= set(ns)\n"
            "assert go.mic.maximal_inscribed_circle is go.maximal_inscribed_circle\n"
            "assert go.solvers.available_solvers and go.simulate and go.SimReport\n"
            "try:\n"
            "    go.no_such_name\n"
            "except AttributeError as e:\n"
            "    assert 'no_such_name' in str(e)\n"
            "else:\n"
            "    raise SystemExit('no AttributeError')\n"
            "print(len(names))\n")
    r = _py(code, env=_env())
    assert r.returncode == 0, r.stderr
    assert int(r.stdout) == len(__import__("graspopt").__all__)
