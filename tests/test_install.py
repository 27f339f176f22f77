"""A new user's install: the README's two set-up commands, in a fresh virtual environment.

A copy of the repository (tracked and new files, nothing ignored) is installed
into a new virtual environment that sees the running one's packages (the
dependencies are found, not downloaded: ``--system-site-packages`` where the suite
runs in the system's Python, a path file naming the running virtual environment's
packages, graspopt's own left out, where it runs in one, as ``.ci/run`` does) with
the README's command 1, then its command 2 (pytest only
collects a file of the suite: this test is part of it). After each, ``import
graspopt`` and several subcommands run from a folder outside the repository.
The checks that matter: nothing is written into the install folder beyond
pip's own record (numba's cache goes to ``NUMBA_CACHE_DIR``), so the
uninstall in command 2 leaves no ``site-packages/graspopt`` behind to be
imported as a namespace package; the bundled libraries work from anywhere.

A one-shot command runs its kernels uncompiled and starts no background
process (graspopt.cli.warm): nothing is left running when the test replaces or
deletes the install it imports from; ``bench`` compiles into ``NUMBA_CACHE_DIR``.

The virtual environment lives at a fixed path. numba's cache starts with the kernels
the suite compiled already (the same sources, so the same entries, wherever they are
installed: graspopt._jit), less the convex MIC's, which the installed copy compiles into
``NUMBA_CACHE_DIR``; the editable install then loads every kernel it runs, compiling
none.
"""

from __future__ import annotations

import fcntl
import importlib.util
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BASE = Path(tempfile.gettempdir()) / f"graspopt-install-test-{os.getuid()}"
OFFLINE = ("No matching distribution", "Could not find a version", "NewConnectionError",
           "Temporary failure in name resolution", "Network is unreachable")

pytestmark = pytest.mark.skipif(shutil.which("git") is None or os.name != "posix",
                                reason="needs git and a POSIX shell")


def readme_setup_commands() -> list[str]:
    """The commands of the README's set-up block, in order."""
    text = (ROOT / "README.md").read_text()
    sec = text.split("## Set-up", 1)[1]
    block = re.search(r"```bash\n(.*?)```", sec, re.S).group(1)
    cmds = [ln.strip() for ln in block.splitlines() if ln.strip() and not ln.startswith("#")]
    assert len(cmds) == 2, cmds
    return cmds


def _copy_repo(dst: Path) -> None:
    files = subprocess.run(["git", "ls-files", "-z", "--cached", "--others",
                            "--exclude-standard"], cwd=ROOT, capture_output=True,
                           check=True).stdout.decode().split("\0")
    for f in filter(None, files):
        src = ROOT / f
        if src.is_file():
            (dst / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst / f)


def _sh(cmd: str, cwd: Path, env: dict, timeout: int = 600) -> subprocess.CompletedProcess:
    p = subprocess.run(["bash", "-c", cmd], cwd=cwd, env=env, capture_output=True, text=True,
                       timeout=timeout)
    if p.returncode and any(s in p.stdout + p.stderr for s in OFFLINE):
        pytest.skip("no package index reachable for the build backend")
    assert p.returncode == 0, f"{cmd!r} exited {p.returncode}:\n{p.stdout[-3000:]}\n" \
                              f"{p.stderr[-3000:]}"
    return p


def _make_venv(venv: Path) -> None:
    """A new virtual environment that finds the running interpreter's packages (pip among
    them where the running one is a virtual environment: the new one is then made without
    a pip of its own, whose install, ``ensurepip``, cost some 5 s of CPU)."""
    inside = sys.prefix != sys.base_prefix
    parent = next((Path(p) for p in sys.path if p.endswith("site-packages")
                   and Path(p).resolve().is_relative_to(Path(sys.prefix).resolve())), None)
    pip = importlib.util.find_spec("pip")
    linked_pip = (inside and parent is not None and pip is not None and pip.origin is not None
                  and Path(pip.origin).resolve().is_relative_to(parent.resolve()))
    subprocess.run([sys.executable, "-m", "venv", *([] if inside else
                                                    ["--system-site-packages"]),
                    *(["--without-pip"] if linked_pip else []), str(venv)],
                   check=True, timeout=300)
    if not inside:
        return
    # python -m venv from a virtual environment bases the new one on the system's Python,
    # whose site-packages lacks the dependencies: name the running environment's packages
    # in a path file instead, through a folder of links without graspopt's own (pip must
    # see the dependencies installed, and no graspopt but the one it installs)
    assert parent is not None, sys.path
    links = venv / "parent-site-packages"
    links.mkdir()
    for entry in parent.iterdir():
        if not entry.name.lower().startswith(("graspopt", "__editable__.graspopt",
                                              "__editable___graspopt")):
            (links / entry.name).symlink_to(entry)
    (_site_packages(venv) / "_parent_env.pth").write_text(f"{links}\n")


def _site_packages(venv: Path) -> Path:
    (sp,) = (venv / "lib").glob("python3*/site-packages")
    return sp


def _stray_files(sp: Path) -> list[str]:
    """Files under site-packages/graspopt that pip did not record (its .pyc aside)."""
    recs = list(sp.glob("graspopt-*.dist-info/RECORD"))
    assert len(recs) == 1, recs
    recorded = {ln.split(",")[0] for ln in recs[0].read_text().splitlines()}
    out = []
    for f in (sp / "graspopt").rglob("*"):
        rel = f.relative_to(sp).as_posix()
        if f.is_file() and rel not in recorded and f.suffix != ".pyc":
            out.append(rel)
    return out


OUTSIDE = """
import sys, graspopt as go
from graspopt.cli import main
assert go.__file__ is not None, "graspopt is a namespace package"
print(go.__file__)
from graspopt.hand.mjcf import BUNDLED, hand_path
assert all(hand_path(n).is_file() for n in BUNDLED), "the bundled hands are not installed"
assert abs(go.maximal_inscribed_circle(go.as_object([[0, 0], [0.08, 0], [0, 0.06]])).radius
           - 0.02) < 1e-9
for argv in BENCH:
    assert main(argv) == 0, argv
assert main(["mic", "no_such_object"]) == 2
"""


def _outside_checks(env: dict, where: Path, expect_in: Path,
                    bench: list) -> subprocess.CompletedProcess:
    """import graspopt and run subcommands from a folder outside the repository (the
    console script once, the rest in one interpreter through ``main``, whose run this
    returns)."""
    r = _sh("graspopt --version && graspopt grasp triangle_345 --task lift_300g --plot fig.png",
            where, env)
    assert "SUCCESS" in r.stdout and (where / "fig.png").exists()
    r = _sh("python3 -c " + shlex.quote(OUTSIDE.replace("BENCH", repr(bench))), where, env)
    first = r.stdout.splitlines()[0]
    assert Path(first).resolve().is_relative_to(expect_in.resolve()), first
    for argv in bench:
        out = argv[argv.index("--out") + 1]
        assert list((where / out).glob("*.md")), (argv, r.stdout)
    shutil.rmtree(where)
    where.mkdir()
    return r


# the bench compiles (the check that numba's cache goes to NUMBA_CACHE_DIR): one object and
# the MIC stage compile enough for that (the stages themselves are tests/bench's job)
BENCH1 = [["bench", "builtin", "--limit", "1", "--stages", "mic", "--workers", "1",
           "--out", "b1"],
          ["bench", "ycb", "--limit", "1", "--stages", "mic", "--workers", "1", "--out", "b2"]]
BENCH2 = [["bench", "builtin", "--limit", "1", "--stages", "mic", "--workers", "1", "--out",
           "b1"]]
#: the kernel files left out of the cache the test starts with (the suite's compiled
#: kernels, :func:`conftest._seed_kernels`): mic/_convex.py's, the convex MIC's, which
#: the library call on a triangle runs (measured: these and geometry/_simple.py's, no
#: other), so that compiling and saving in the installed copy is checked (their index
#: files must appear in NUMBA_CACHE_DIR) without compiling the rest again. A whole file's
#: kernels: a caller loaded from the cache carries its callees' code, so leaving out one
#: callee (convex_mic, then _grid's) compiled nothing
UNSEEDED = ("_convex.",)
COMPILING = "graspopt: compiling numba kernels"  # graspopt._jit's notice, on a cache miss


@pytest.mark.slow
def test_readme_setup_commands_leave_a_working_tool(seed_kernels):
    cmd1, cmd2 = readme_setup_commands()
    assert cmd2.endswith("python3 -m pytest"), cmd2
    BASE.mkdir(exist_ok=True)
    with open(BASE / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        for d in ("venv", "repo", "elsewhere", "parent", "numba"):
            shutil.rmtree(BASE / d, ignore_errors=True)
        # the copies (installed, editable) share the suite's compiled kernels: the same
        # sources, so the same cache entries (graspopt._jit), the convex MIC's left out
        seed_kernels(BASE / "numba", UNSEEDED)
        venv, repo, elsewhere = BASE / "venv", BASE / "repo", BASE / "elsewhere"
        _make_venv(venv)
        _copy_repo(repo)
        elsewhere.mkdir()
        env = {k: v for k, v in os.environ.items()
               if k not in ("PYTHONPATH", "PYTHONHOME", "PIP_USER", "GRASPOPT_JIT",
                            "NUMBA_DISABLE_JIT")}
        env.update(PATH=f"{venv / 'bin'}:{env.get('PATH', '')}", VIRTUAL_ENV=str(venv),
                   NUMBA_CACHE_DIR=str(BASE / "numba"), PIP_DISABLE_PIP_VERSION_CHECK="1",
                   MPLBACKEND="Agg")
        sp = _site_packages(venv)

        _sh(cmd1, repo, env)  # 1. pip install . && the main job (uncompiled)
        assert (repo / "grasp_report.png").exists()
        assert not _stray_files(sp), _stray_files(sp)
        _outside_checks(env, elsewhere, sp, BENCH1)  # bench compiles
        assert [f for f in (BASE / "numba").rglob("*.nbi") if f.name.startswith(UNSEEDED)], \
            "numba's cache is not in NUMBA_CACHE_DIR"
        assert not _stray_files(sp), _stray_files(sp)

        # 2. the editable install; pytest collects a test file of the suite from it (running
        # the suite is the suite's own job)
        install2 = cmd2.removesuffix("python3 -m pytest").rstrip().removesuffix("&&").strip()
        _sh(install2, repo, env)
        assert not (sp / "graspopt").exists(), "pip left site-packages/graspopt behind"
        # in this process (-n 0): the suite's two workers would each start and collect it
        r = _sh("python3 -m pytest --collect-only -q -n 0 tests/test_cli.py", repo, env)
        assert re.search(r"\d+ tests? collected", r.stdout), r.stdout[-500:]
        # the editable install's kernels sit at another path with the same sources: the
        # library call and the bench load what command 1's install compiled, none compiles
        r = _outside_checks(env, elsewhere, repo, BENCH2)
        assert COMPILING not in r.stderr, r.stderr[-2000:]
        # a clone named graspopt in the folder Python starts in must not shadow the editable
        # install as an empty namespace package (pypa/setuptools#3537; pyproject's
        # package-dir makes the editable install a path entry, which a regular package wins)
        parent = BASE / "parent"
        shutil.rmtree(parent, ignore_errors=True)
        parent.mkdir()
        (parent / "graspopt").symlink_to(repo, target_is_directory=True)
        r = _sh("python3 -c 'import graspopt as go; print(go.__file__); "
                "print(go.maximal_inscribed_circle)'", parent, env)
        assert Path(r.stdout.splitlines()[0]).resolve().is_relative_to(repo.resolve()), r.stdout
        for d in ("venv", "repo", "elsewhere", "parent"):
            shutil.rmtree(BASE / d, ignore_errors=True)
