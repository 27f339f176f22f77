"""Cold start: the first ``graspopt grasp`` on a fresh install, and numba's compile per kernel.

First the command line as a new user runs it (the README's main command exactly,
and ``graspopt grasp`` on the square and the L shape), each in a fresh process
with a new empty ``NUMBA_CACHE_DIR``: the first run (the default
``GRASPOPT_JIT=auto``: the kernels run uncompiled and a background process
compiles them after it, :mod:`graspopt.cli.warm`), the time from its exit until
that background warm-up is done, a later run on the cache it filled, and the
first run when it compiles in the command (``GRASPOPT_JIT=compile``, the
behaviour before). The first run's output is compared with the later run's
(the uncompiled and the compiled kernels). Repeated, interleaved, medians.

Then the compile cost per kernel. Each scenario runs in a fresh interpreter
with ``NUMBA_CACHE_DIR`` pointing at a new empty folder, so every compiled
kernel it touches is compiled from scratch; a second run with the same folder
shows the cost of loading the cache. Per kernel, the compile time is read from
numba's own compile events (``numba.core.event``), nested compiles (inlined
helpers) counted once in their caller.

Run: ``python benchmarks/coldstart.py [--out FILE] [--repeats N]``.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
from numba.core import event
records = []
class L(event.Listener):
    def on_start(self, ev):
        self.t = getattr(self, "t", {}); self.t[id(ev.data["dispatcher"])] = time.perf_counter()
    def on_end(self, ev):
        d = ev.data["dispatcher"]
        records.append((d.py_func.__module__ + "." + d.py_func.__qualname__,
                        time.perf_counter() - self.t.pop(id(d)), len(self.t)))
event.register("numba:compile", L())
import numpy as np
import graspopt as go
t_import = time.perf_counter() - t0
steps = {}
def step(name, f):
    t = time.perf_counter(); f(); steps[name] = time.perf_counter() - t
a = np.linspace(0, 2 * np.pi, 40, endpoint=False)
star = np.c_[(0.04 + 0.012 * np.cos(7 * a)) * np.cos(a), (0.04 + 0.012 * np.cos(7 * a)) * np.sin(a)]
big = np.c_[0.05 * np.cos(np.linspace(0, 6.2, 300)), 0.03 * np.sin(np.linspace(0, 6.2, 300))]
holed = {"exterior": [[0, 0], [0.1, 0], [0.1, 0.08], [0, 0.08]],
         "holes": [[[0.02, 0.02], [0.05, 0.02], [0.05, 0.05], [0.02, 0.05]]]}
step("as_object(triangle)", lambda: go.as_object([[0, 0], [0.1, 0], [0.03, 0.07]]))
step("as_object(300-gon)", lambda: go.as_object(big))
step("mic(triangle)", lambda: go.maximal_inscribed_circle([[0, 0], [0.1, 0], [0.03, 0.07]]))
step("mic(convex 300-gon)", lambda: go.maximal_inscribed_circle(big))
step("mic(star, 40 vertices)", lambda: go.maximal_inscribed_circle(star))
step("mic(holed)", lambda: go.maximal_inscribed_circle(holed))
step("mic(L_shape file)", lambda: go.maximal_inscribed_circle("problems/objects/L_shape.json"))
print(json.dumps({"import": t_import, "steps": steps, "kernels": records}))
"""


CUTS = """## What was done

Compiling cannot reach the 5 s target (the table above: some twenty kernels of 0.1
to 5 s each, mostly numba's own typing and lowering). What was cut first (measured
one kernel at a time, empty cache): the closure kernel's default path no longer
compiles numba's SVD (LAPACK) binding, slice copies (numba compiles a formatted
shape-mismatch message for each, `raise_with_shape_context`: 4 s) nor
`np.abs(W).max()` (13.5 -> 4.2 s at load 2.7); the IK triangle kernel passes its
branch index and root counter as run-time integers and the placement its mirror
flag as a run-time bool (`roots_small` 4.0 -> 3.1 s); turning LLVM's vectorisers
off or `NUMBA_OPT=1` measured no gain.

So a first run does not compile (graspopt/cli/warm.py): a one-shot command on a cold
cache runs the same kernels uncompiled (plain Python, what `NUMBA_DISABLE_JIT=1`
does, numba not imported) and, when it exits, starts a detached background
process at nice 10 that compiles them into the cache by running a small workload
(`graspopt.cli.warm.WORKLOAD`), then writes a marker keyed by the kernel sources,
graspopt's, numba's and Python's versions; later commands find the marker and
load the compiled kernels. The package import is lazy (PEP 562), so the command
chooses before any kernel is imported. The uncompiled run's one slow loop, the
self-collision certification of the planner (`certify_pairs`, most of an
uncompiled L_shape run, cProfile), uses the equivalent array code of `graspopt.planning.certify`
when uncompiled (the same pieces and decisions). `graspopt bench` and library use
compile as before; `GRASPOPT_JIT=compile|interpret` overrides."""


def _env(cache: str, **extra) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("GRASPOPT_JIT", "NUMBA_DISABLE_JIT", "GRASPOPT_WARM_WORKLOAD")}
    return dict(env, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT), MPLBACKEND="Agg", **extra)


def _run(cache: str) -> dict:
    env = _env(cache, GRASPOPT_JIT="compile")
    out = subprocess.run([sys.executable, "-c", CHILD], cwd=ROOT, env=env, check=True,
                         capture_output=True, text=True, timeout=600).stdout
    return json.loads(out.strip().splitlines()[-1])


# the whole command line in-process, numba's compile events recorded per kernel
CLI_CHILD = CHILD.split("import numpy as np")[0] + r"""
import contextlib, io
from graspopt import cli
with contextlib.redirect_stdout(io.StringIO()):
    rc = cli.main(json.loads(sys.argv[1]))
print(json.dumps({"rc": rc, "kernels": records}))
"""


#: the README's main command exactly (the figure written into a temporary folder), and two
README_CMD = ["grasp", "problems/objects/triangle_345.json", "--task",
              "problems/tasks/lift_300g.json", "--plot", "PLOT"]
COMMANDS = {"triangle_345 (README)": README_CMD,
            "square": ["grasp", "problems/objects/square.json"],
            "L_shape": ["grasp", "problems/objects/L_shape.json"]}


def _command(argv: list[str], cache: str, tmp: str, **extra) -> tuple[float, int, str, str]:
    """Wall time (s), exit code, stdout and stderr of ``graspopt ARGV`` in a fresh process."""
    argv = [str(Path(tmp) / "grasp_report.png") if a == "PLOT" else a for a in argv]
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "graspopt.cli", *argv], cwd=ROOT,
                       env=_env(cache, **extra), capture_output=True, text=True, timeout=900)
    return time.perf_counter() - t0, p.returncode, p.stdout, p.stderr


def _warm_up_done(cache: str, timeout: float = 900.0) -> float:
    """Seconds until the background warm-up has written its marker and let go of its lock."""
    sys.path.insert(0, str(ROOT))
    from graspopt.cli import warm as _warm

    folder = Path(cache) / "graspopt"
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < timeout:
        if (folder / "warm.json").exists() and not _warm.running(folder):
            return time.perf_counter() - t0
        time.sleep(0.05)
    raise RuntimeError("the background warm-up did not finish")


def first_runs(repeats: int) -> dict:
    """Per command: lists of the first run (auto), warm-up, later run, first run compiling."""
    out = {name: {"auto": [], "warm_up": [], "later": [], "compile": [], "same": [],
                  "notice": [], "rc": []} for name in COMMANDS}
    for _ in range(repeats):
        for name, argv in COMMANDS.items():  # interleaved: the load drifts
            r = out[name]
            with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as tmp:
                t, rc, first, err = _command(argv, cache, tmp)
                r["auto"].append(t)
                r["rc"].append(rc)
                r["notice"].append("graspopt: first run:" in err)
                r["warm_up"].append(_warm_up_done(cache))
                t, rc2, later, _ = _command(argv, cache, tmp)
                r["later"].append(t)
                r["rc"].append(rc2)
                r["same"].append(first == later)
            with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as tmp:
                t, rc3, _, _ = _command(argv, cache, tmp, GRASPOPT_JIT="compile")
                r["compile"].append(t)
                r["rc"].append(rc3)
    return out


def _cli_kernels(argv: list[str]) -> list:
    """Top-level compiles (name, s) of one ``graspopt ARGV`` (in-process, compiling) on an
    empty cache."""
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as tmp:
        argv = [str(Path(tmp) / "grasp_report.png") if a == "PLOT" else a for a in argv]
        out = subprocess.run([sys.executable, "-c", CLI_CHILD, json.dumps(argv)], cwd=ROOT,
                             env=_env(cache, GRASPOPT_JIT="compile"), check=True,
                             capture_output=True, text=True, timeout=900).stdout
    recs = json.loads(out.strip().splitlines()[-1])["kernels"]
    return sorted([(r[0], r[1]) for r in recs if r[2] == 0], key=lambda r: -r[1])


def _med(xs: list[float]) -> str:
    return f"{statistics.median(xs):.2f}"


def _rng(xs: list[float]) -> str:
    return f"{min(xs):.2f}-{max(xs):.2f}"


def run(repeats: int = 3) -> str:
    load0 = os.getloadavg()[0]
    runs = first_runs(repeats)
    load1 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as cache:
        cold = _run(cache)
        warm = _run(cache)
    kern = {name: dict(_cli_kernels(argv)) for name, argv in COMMANDS.items()}
    load2 = os.getloadavg()[0]
    lines = ["# Cold start: the first `graspopt grasp` on a fresh install", "",
             f"python {platform.python_version()}, numba "
             f"{__import__('numba').__version__}, {os.cpu_count()} cores shared with other "
             f"sessions; load average {load0:.1f} at the start, {load1:.1f} after the "
             f"command lines, {load2:.1f} at the end (times scale with it). Each run a "
             "fresh process (`python -m graspopt.cli`, what the `graspopt` script runs) "
             f"with a new empty `NUMBA_CACHE_DIR`; {repeats} rounds, the commands "
             "interleaved; median (range).", "",
             "| command | first run (s) | background warm-up done after (s) | later run (s) "
             "| first run compiling, `GRASPOPT_JIT=compile` (s) | output first = later |",
             "|---|---|---|---|---|---|"]
    for name, r in runs.items():
        lines.append(f"| `{name}` | {_med(r['auto'])} ({_rng(r['auto'])}) | "
                     f"{_med(r['warm_up'])} ({_rng(r['warm_up'])}) | {_med(r['later'])} "
                     f"({_rng(r['later'])}) | {_med(r['compile'])} ({_rng(r['compile'])}) | "
                     f"{'yes' if all(r['same']) else 'NO'} |")
    rcs = sorted({c for r in runs.values() for c in r["rc"]})
    notices = sum(n for r in runs.values() for n in r["notice"])
    total = sum(len(r["notice"]) for r in runs.values())
    auto = [t for r in runs.values() for t in r["auto"]]
    comp = [t for r in runs.values() for t in r["compile"]]
    lines += ["", "The README's command: `graspopt grasp problems/objects/triangle_345.json "
              "--task problems/tasks/lift_300g.json --plot grasp_report.png` (the figure "
              "into a temporary folder). First run: the default `GRASPOPT_JIT=auto`, the "
              "kernels uncompiled; the warm-up (`graspopt.cli.warm`, nice 10) starts when it "
              "exits and compiles the kernels by running its workload; the later run loads "
              "them. Exit codes seen: " + ", ".join(map(str, rcs)) + f"; the one-line notice "
              f"printed on {notices} of {total} first runs. Over all first runs the median "
              f"is {statistics.median(auto):.2f} s uncompiled against "
              f"{statistics.median(comp):.2f} s compiling "
              f"({statistics.median(comp) / statistics.median(auto):.1f}x).", "",
              "## Compile per kernel", "",
              "The library (`import graspopt` and calls, which compile as before), a "
              "fresh interpreter with an empty `NUMBA_CACHE_DIR`, then a second one on "
              "the cache the first wrote:", "",
              "| step | empty cache (s) | cache loaded (s) |", "|---|---|---|",
              f"| import graspopt | {cold['import']:.2f} | {warm['import']:.2f} |"]
    for k, v in cold["steps"].items():
        lines.append(f"| {k} | {v:.2f} | {warm['steps'][k]:.3f} |")
    tc = cold["import"] + sum(cold["steps"].values())
    tw = warm["import"] + sum(warm["steps"].values())
    lines += [f"| **total** | **{tc:.2f}** | **{tw:.2f}** |", "",
              "Per kernel (compiled with an empty cache; top-level compiles only):", "",
              "| kernel | compile (s) |", "|---|---|"]
    top = sorted([r for r in cold["kernels"] if r[2] == 0], key=lambda r: -r[1])
    for name, t, _ in top:
        lines.append(f"| `{name}` | {t:.2f} |")
    lines += [f"| **sum** | **{sum(r[1] for r in top):.2f}** |"]
    names = sorted(set().union(*kern.values()), key=lambda k: -max(v.get(k, 0.0)
                                                                   for v in kern.values()))
    lines += ["", "Per kernel of the whole command compiling (`GRASPOPT_JIT=compile`; a "
              "separate run with an empty cache and numba's compile events; top-level "
              "compiles, nested ones counted in their caller):", "",
              "| kernel | " + " | ".join(f"`{n.split()[0]}` (s)" for n in kern) + " |",
              "|---|" + "---|" * len(kern)]
    for k in names:
        lines.append(f"| `{k}` | " + " | ".join(
            f"{v[k]:.2f}" if k in v else "-" for v in kern.values()) + " |")
    lines.append("| **sum** | " + " | ".join(f"**{sum(v.values()):.2f}**"
                                              for v in kern.values()) + " |")
    lines += ["", CUTS, ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", help="also write the report to this file")
    p.add_argument("--repeats", type=int, default=3, help="rounds of the command lines")
    a = p.parse_args(argv)
    text = run(a.repeats)
    print(text)
    if a.out:
        Path(a.out).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
