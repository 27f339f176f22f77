"""What the pipeline does on every bundled object (issue 25): the outcome the tests pin
(success, failed stage, chosen contacts) beside what they do not pin (attempts, the
construction, the message, the time), with the installed versions of the dependencies
that decide the search's order (the solvers, numpy, scipy, shapely).

The attempt counts live here, not in an assertion: they depend on the dependency versions
an install resolves (a fresh install with the newest versions took 68 attempts on the C
shape where an older one took 70, with the same outcome). Run the script under two
installs (for example the newest versions and ``tools/check_floor.sh``'s lowest ones) and
compare the tables.

Run: ``python benchmarks/pipeline_outcomes.py [--out FILE]``.
"""

from __future__ import annotations

import importlib.metadata as md
import json
import platform
import time
import warnings
from pathlib import Path

import numpy as np
from common import script_main

import graspopt as go

ROOT = Path(__file__).resolve().parents[1]
TASK = ROOT / "problems" / "tasks" / "lift_300g.json"
PIN = ROOT / "tests" / "data" / "pipeline_outcomes.json"
DEPS = ("numpy", "scipy", "shapely", "clarabel", "highspy", "osqp", "daqp", "qpsolvers",
        "numba")


def _versions() -> str:
    out = []
    for d in DEPS:
        try:
            out.append(f"{d} {md.version(d)}")
        except md.PackageNotFoundError:
            out.append(f"{d} -")
    return ", ".join(out)


def _match(got_mm, pin_mm) -> float:
    """Largest distance (mm) from a pinned contact to its nearest chosen one."""
    got, pin = np.asarray(got_mm), np.asarray(pin_mm)
    return float(np.linalg.norm(pin[:, None] - got[None], axis=2).min(axis=1).max())


def run() -> str:
    pins = json.loads(PIN.read_text())["objects"]
    lines = ["# Pipeline outcomes per bundled object (lift_300g)", "",
             f"Python {platform.python_version()}; {_versions()}.", "",
             "ms: the wall time of each object's one `run_pipeline` call in this run (the "
             "path stage included, and the compile of any kernel not yet in numba's cache): "
             "an outcome check, not a latency benchmark (`perf_pipeline.md` times the calls "
             "warm, without the path).", "",
             "| object | success | failed stage | contacts vs pin (mm) | attempts | ms | "
             "construction / message |", "|---|---|---|---:|---:|---:|---|"]
    same = 0
    for p in sorted((ROOT / "problems" / "objects").glob("*.json")):
        name = json.loads(p.read_text())["name"]
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = go.run_pipeline(p, task=TASK)
        ms = 1e3 * (time.perf_counter() - t0)
        pin = pins[name]
        dist = (_match(1e3 * np.asarray(r.grasp["points"]), pin["contacts_mm"])
                if r.success and pin["success"] else float("nan"))
        ok = (r.success == pin["success"] and r.failed_stage == pin["failed_stage"]
              and (not r.success or dist <= json.loads(PIN.read_text())["tolerance_mm"]))
        same += ok
        what = r.grasp.get("construction", "") if r.success else r.message
        lines.append(f"| {name} | {r.success} | {r.failed_stage or '-'} | {dist:.3f} | "
                     f"{len(r.attempts)} | {ms:.0f} | {what} |")
    lines += ["", f"{same} of {len(pins)} objects give their pinned outcome "
              "(success, failed stage, contacts within tolerance_mm)."]
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(script_main(__doc__, run))
