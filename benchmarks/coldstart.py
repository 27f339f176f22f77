"""Cold start: numba's first-compile cost per kernel, with an empty cache.

Each scenario runs in a fresh interpreter with ``NUMBA_CACHE_DIR`` pointing at a new
empty folder, so every compiled kernel it touches is compiled from scratch; a
second run with the same folder shows the cost of loading the cache. Per kernel,
the compile time is read from numba's own compile events
(``numba.core.event``), nested compiles (inlined helpers) counted once in their
caller.

Run: ``python benchmarks/coldstart.py [--out FILE]``.
"""

from __future__ import annotations

import json
import os
import platform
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


CUTS = """What was cut (measured one kernel at a time, empty cache, same load):
the closure kernel's default path no longer compiles numba's SVD (LAPACK) binding,
slice copies (numba compiles a formatted shape-mismatch message for each,
`raise_with_shape_context`: 4 s) nor `np.abs(W).max()`: the full kernel with the
singular values compiles only when the Gram certificates fail (13.5 -> 4.2 s at load
2.7); the IK triangle kernel passes its branch index and root counter as run-time
integers and the placement its mirror flag as a run-time bool (numba compiled a
callee once per literal value: `roots_small` 4.0 -> 3.1 s). Not reached: the 5 s
target. What remains is spread over some twenty kernels of 0.1 to 3 s each, mostly
numba's own typing and lowering (turning LLVM's vectorisers off or `NUMBA_OPT=1`
measured no gain)."""


def _run(cache: str) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", CHILD], cwd=ROOT, env=env, check=True,
                         capture_output=True, text=True, timeout=600).stdout
    return json.loads(out.strip().splitlines()[-1])


# the whole command line in-process, numba's compile events recorded per kernel
CLI_CHILD = CHILD.split("import numpy as np")[0] + r"""
import contextlib, io
from graspopt import cli
with contextlib.redirect_stdout(io.StringIO()):
    rc = cli.main(["grasp", sys.argv[1]])
print(json.dumps({"rc": rc, "kernels": records}))
"""


def _cli(cache: str, obj: str) -> tuple[float, int]:
    """Wall time (s) and exit code of ``graspopt grasp obj`` in a fresh interpreter."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT))
    t0 = time.perf_counter()
    rc = subprocess.run([sys.executable, "-m", "graspopt.cli", "grasp", obj], cwd=ROOT,
                        env=env, capture_output=True, timeout=600).returncode
    return time.perf_counter() - t0, rc


def _cli_kernels(obj: str) -> list:
    """Top-level compiles (name, s) of one ``graspopt grasp obj`` on an empty cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT))
        out = subprocess.run([sys.executable, "-c", CLI_CHILD, obj], cwd=ROOT, env=env,
                             check=True, capture_output=True, text=True,
                             timeout=600).stdout
    recs = json.loads(out.strip().splitlines()[-1])["kernels"]
    return sorted([(r[0], r[1]) for r in recs if r[2] == 0], key=lambda r: -r[1])


def run() -> str:
    with tempfile.TemporaryDirectory() as cache:
        cold = _run(cache)
        warm = _run(cache)
    cli = {}
    for obj in ("problems/objects/square.json", "problems/objects/L_shape.json"):
        with tempfile.TemporaryDirectory() as cache:
            cli[obj] = (_cli(cache, obj), _cli(cache, obj))
    lines = ["# Cold start: numba compile per kernel, empty cache", "",
             f"python {platform.python_version()}, numba "
             f"{__import__('numba').__version__}; a fresh interpreter with an empty "
             "`NUMBA_CACHE_DIR`, then a second one on the cache the first wrote. Load "
             f"average at the start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores "
             "(the machine is shared: compile times scale with it).", "",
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
    lines += [f"| **sum** | **{sum(r[1] for r in top):.2f}** |", "",
              "The whole command line, `graspopt grasp OBJECT` (wall time of the process, "
              "empty cache, then on its cache):", "",
              "| object | empty cache (s) | cache loaded (s) | exit |", "|---|---|---|---|"]
    for obj, ((tc_, rc), (tw_, _)) in cli.items():
        lines.append(f"| `{obj}` | {tc_:.2f} | {tw_:.2f} | {rc} |")
    kern = {obj: dict(_cli_kernels(obj)) for obj in cli}
    names = sorted(set().union(*kern.values()), key=lambda k: -max(v.get(k, 0.0)
                                                                   for v in kern.values()))
    lines += ["", "Per kernel of the whole `graspopt grasp OBJECT` (a separate run with an "
              "empty cache and numba's compile events; top-level compiles, nested ones "
              "counted in their caller):", "",
              "| kernel | " + " | ".join(f"`{Path(o).stem}` (s)" for o in kern) + " |",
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
    a = p.parse_args(argv)
    text = run()
    print(text)
    if a.out:
        Path(a.out).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
