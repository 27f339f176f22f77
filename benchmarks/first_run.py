"""First run: one-shot commands compiled and uncompiled, warm cache and cold, side by side.

Each command line runs as a user runs it (``python -m graspopt.cli``, what the
``graspopt`` script runs), in a fresh process, under every variant:

- ``default``: no ``GRASPOPT_JIT`` (what a user gets), on a warm cache;
- ``interpret``: ``GRASPOPT_JIT=interpret`` (the kernels uncompiled, numba not
  imported);
- ``compile, warm``: ``GRASPOPT_JIT=compile`` on a cache a first compiling run
  filled (numba imported, the machine code loaded from the cache);
- ``compile, cold``: ``GRASPOPT_JIT=compile`` on a new empty cache (every kernel
  the command needs compiled in it);
- ``default, cold``: no ``GRASPOPT_JIT`` on a new empty cache (a fresh install).

The variants alternate within each round (the machine's load drifts), the
commands too; the table gives medians over the rounds, and the ratios to the
uncompiled run. The outputs of the variants are compared (the same summary).

Run: ``python benchmarks/first_run.py [--out FILE] [--repeats N] [--cold-repeats N]``.
"""

from __future__ import annotations

import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import script_main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

#: the one-shot command lines measured: bundled objects through the whole process, a
#: non-convex MIC, a planned path, a YCB mesh (the 3-D route) and a large object (462 kB,
#: above graspopt.cli.warm.LARGE_OBJECT_BYTES: the default compiles it)
COMMANDS = {
    "grasp triangle_345 --task lift_300g": ["grasp", "triangle_345", "--task", "lift_300g"],
    "grasp square": ["grasp", "square"],
    "grasp L_shape": ["grasp", "L_shape"],
    "mic noisy_star_100": ["mic", "noisy_star_100"],
    "plan 1,2,3 2,3,4": ["plan", "1,2,3", "2,3,4"],
    "grasp 013_apple (mesh)": ["grasp", "ycb:013_apple"],
    "mic noisy_star_10000 (large)": ["mic", "noisy_star_10000"],
}
LARGE = "mic noisy_star_10000 (large)"

#: variant -> (GRASPOPT_JIT or None, warm cache)
VARIANTS = {"default": (None, True), "interpret": ("interpret", True),
            "compile, warm": ("compile", True)}
COLD = {"compile, cold": ("compile", False), "default, cold": (None, False)}


def _env(cache: str, jit: str | None) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("GRASPOPT_JIT", "NUMBA_DISABLE_JIT", "GRASPOPT_WARM_WORKLOAD")}
    env.update(NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    if jit:
        env["GRASPOPT_JIT"] = jit
    return env


def _command(argv: list[str], cache: str, jit: str | None) -> tuple[float, int, str]:
    """Wall time (s), exit code and standard output of ``graspopt ARGV``, a fresh process."""
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "graspopt.cli", *argv], cwd=ROOT,
                       env=_env(cache, jit), capture_output=True, text=True, timeout=900)
    # the mesh summary's own timing line differs from run to run: left out of the comparison
    out = "\n".join(ln for ln in p.stdout.splitlines() if not ln.lstrip().startswith("time:"))
    return time.perf_counter() - t0, p.returncode, out


def measure(repeats: int, cold_repeats: int, commands: dict = COMMANDS) -> dict:
    """name -> variant -> {"t": [s, ...], "out": {stdout, ...}, "rc": {codes}}."""
    res = {n: {v: {"t": [], "out": set(), "rc": set()} for v in (*VARIANTS, *COLD)}
           for n in commands}
    with tempfile.TemporaryDirectory() as warm:
        for argv in commands.values():  # fill the warm cache: compile every kernel once
            _command(argv, warm, "compile")
        for i in range(max(repeats, cold_repeats)):
            for name, argv in commands.items():
                order = list(VARIANTS) if i % 2 == 0 else list(VARIANTS)[::-1]
                if i < cold_repeats:
                    order += list(COLD)
                if i >= repeats:
                    order = list(COLD)
                for v in order:
                    jit, is_warm = {**VARIANTS, **COLD}[v]
                    with tempfile.TemporaryDirectory() as cold:
                        t, rc, out = _command(argv, warm if is_warm else cold, jit)
                    r = res[name][v]
                    r["t"].append(t)
                    r["out"].add(out)
                    r["rc"].add(rc)
    return res


def _cell(ts: list[float], base: float) -> str:
    if not ts:
        return "-"
    m = statistics.median(ts)
    return f"{m:.2f} ({m / base:.2f}x)"


def run(repeats: int = 5, cold_repeats: int = 2, large_only: bool = False) -> str:
    """Measure and return the Markdown report (``large_only``: the large object alone)."""
    load0 = os.getloadavg()[0]
    res = measure(repeats, cold_repeats, {LARGE: COMMANDS[LARGE]} if large_only else COMMANDS)
    load1 = os.getloadavg()[0]
    cols = [*VARIANTS, *COLD]
    lines = ["# First run: one-shot commands compiled and uncompiled", "",
             f"python {platform.python_version()}, numba "
             f"{__import__('numba').__version__}, {os.cpu_count()} cores shared with other "
             f"sessions; load average {load0:.1f} at the start, {load1:.1f} at the end. Each "
             "run a fresh process (`python -m graspopt.cli`); the variants alternate within "
             f"each round; median wall time (s) over {repeats} rounds ({cold_repeats} for "
             "the cold-cache columns), and in brackets the ratio to the uncompiled run "
             "(`interpret`; below 1 is faster).", "",
             "| command | " + " | ".join(f"{c} (s)" for c in cols) + " | same output |",
             "|---|" + "---|" * (len(cols) + 1)]
    for name, r in res.items():
        base = statistics.median(r["interpret"]["t"])
        outs = set().union(*(r[c]["out"] for c in cols if r[c]["t"]))
        lines.append(f"| `{name}` | " + " | ".join(_cell(r[c]["t"], base) for c in cols)
                     + f" | {'yes' if len(outs) == 1 else 'NO'} |")
    rcs = sorted({c for r in res.values() for v in r.values() for c in v["rc"]})
    lines += ["", "Variants: `default` no `GRASPOPT_JIT` (what a user runs) on a warm "
              "cache; `interpret` the kernels uncompiled (numba not imported); `compile, "
              "warm` `GRASPOPT_JIT=compile` on a cache filled beforehand (numba imported, "
              "the machine code loaded); `compile, cold` the same on a new empty cache "
              "(every kernel compiled in the command); `default, cold` no `GRASPOPT_JIT` on "
              "a new empty cache (a fresh install). Exit codes seen: "
              + ", ".join(map(str, rcs)) + ".", "", DECISION, ""]
    return "\n".join(lines)


DECISION = """## What the default does

A one-shot command is faster uncompiled on the bundled objects, the path and the
YCB mesh, with a warm cache as with a cold one (the `interpret` column against
`compile, warm`): importing numba and loading some twenty compiled kernels from
the cache costs more than the kernels save on a few hundred vertices, and a
cold cache adds the compile itself. So `GRASPOPT_JIT=auto` (the default) runs
one-shot commands uncompiled and starts no background compile (the detached
warm-up of before made later runs slower, not faster). Compiled kernels win on
large inputs on a warm cache: a planar object file above
`graspopt.cli.warm.LARGE_OBJECT_BYTES` (200 kB; `noisy_star_10000`, 462 kB) runs
compiled by default when the cache holds compiled kernels (library use, `bench`
and the warm-up share it), and uncompiled on an empty cache, where compiling
first costs more than the uncompiled run (its `compile, cold` column); `graspopt
bench` and library use (`import graspopt`) compile.
`GRASPOPT_JIT=compile` or `interpret` overrides for every command;
`python -m graspopt.cli.warmup` fills the cache in the foreground and writes one
marker per installation."""


OPTIONS = [("--repeats", {"type": int, "default": 5, "help": "rounds of the warm variants"}),
           ("--cold-repeats", {"type": int, "default": 2, "dest": "cold_repeats",
                               "help": "rounds of the cold-cache variants"}),
           ("--large-only", {"action": "store_true", "dest": "large_only",
                             "help": "measure the large object alone"})]

if __name__ == "__main__":
    sys.exit(script_main(__doc__, run, OPTIONS))
