"""Do the grasps graspopt prefers hold in physics? The default and the robust choice in MuJoCo.

For each object (the bundled objects and ``--ycb`` YCB sections, built by
benchmarks/physics.py's ``objects``): ``run_pipeline(o)`` (the default choice:
the first candidate that passes, joint torques with the default safety factor 2)
and ``run_pipeline(o, robust=True)`` (the first ROBUST_CANDIDATES passing
candidates compared by robust quality). Each choice is executed in MuJoCo
(``graspopt.sim.experiments.execute``: follow the path to the pre-grasp
configuration, close with the chosen torques, lift: the default task, 0.2 kg at
1 m/s^2 with the palm horizontal, centre of mass at the section's centroid) and its
slip margin measured: the largest multiple of the lift load (gravity and
acceleration scaled together, object mass unchanged) the execution holds, by
bisection between 0 and 4 (resolution 3/16 above 1; "4+" held at 4). The default
choice is also executed with the baseline torques (``forces["baseline"]``: the
distribution that just balances the load, what the pipeline commanded before the
safety factor). The fixed-torque model predicts a slip margin equal to the factor
the torques achieve (``forces["achieved_safety"]``).

Robust quality: ``graspopt.withstand.robust.robust_capacity`` along
``graspopt.pipeline.stages.robust_directions`` (N per unit direction; contacts
+-3 mm, mu +-20 %, palm pose +-1 mm / 0.01 rad).

Run from the repository root: ``PYTHONPATH=. python benchmarks/physics_rank.py
[--ycb 16] [--limit N] [--out FILE]``.
"""

from __future__ import annotations

import dataclasses
import platform
import statistics
import sys
import time
import warnings

import numpy as np
from common import script_main
from physics import objects

import graspopt as go
from graspopt.errors import PhysicsWarning
from graspopt.pipeline import DEFAULT_TASK
from graspopt.pipeline.run import ROBUST_CANDIDATES
from graspopt.pipeline.stages import robust_directions
from graspopt.sim.experiments import execute
from graspopt.withstand.robust import robust_capacity

#: The largest load multiple tried, and the bisection steps above the first bracket.
F_TOP = 4.0
STEPS = 4


def _scaled(task, f: float):
    """The task with its load ``m (g gravity - a)`` times ``f`` (same mass)."""
    return dataclasses.replace(task, g=task.g * f, accel=tuple(np.asarray(task.accel) * f))


def slip_margin(h, o, g, ik, tau, pre, task) -> tuple[bool, float]:
    """(held at 1x, largest held load multiple in [0, F_TOP])."""
    def held(f):
        return execute(h, o, g, ik, tau, _scaled(task, f), pre).held

    h1 = held(1.0)
    if h1 and held(F_TOP):
        return True, F_TOP
    lo, hi = (1.0, F_TOP) if h1 else (0.0, 1.0)
    for _ in range(STEPS):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if held(mid) else (lo, mid)
    return h1, lo


def _choice(o, r, task) -> dict:
    h, g, ik = r.context.hand, r.state.grasp, r.state.ik
    held, margin = slip_margin(h, o, g, ik, np.asarray(r.forces["torques"]), r.path["pregrasp"],
                               task)
    q = (r.physics.get("robust") or {}).get("quality")
    if q is None:
        q = robust_capacity(o, g, h, ik, robust_directions(g)).quality
    return {"construction": r.grasp["construction"], "held": held, "margin": margin,
            "achieved": r.forces.get("achieved_safety", float("nan")), "quality": float(q),
            "flags": len(r.physics.get("flags", ())), "g": g, "ik": ik,
            "baseline": np.asarray(r.forces["baseline"]["torques"]), "pre": r.path["pregrasp"]}


def one(o) -> dict:
    t0 = time.perf_counter()
    task = DEFAULT_TASK.at(o)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        rd = go.run_pipeline(o)
        rr = go.run_pipeline(o, robust=True)
    out = {"name": o.name, "ok": rd.success and rr.success,
           "why": "" if rd.success else f"{rd.failed_stage}: {rd.message}"}
    if not out["ok"]:
        out["why"] = out["why"] or f"robust: {rr.failed_stage}: {rr.message}"
        out["time"] = time.perf_counter() - t0
        return out
    d, r = _choice(o, rd, task), _choice(o, rr, task)
    h = rd.context.hand
    base_held, base_margin = slip_margin(h, o, d["g"], d["ik"], d["baseline"], d["pre"], task)
    same = (d["construction"] == r["construction"]
            and np.allclose(d["ik"].theta, r["ik"].theta) and d["ik"].labeling == r["ik"].labeling)
    out.update(default=d, robust=r, base_held=base_held, base_margin=base_margin, same=same,
               compared=sum(a.stage == "analyse" and a.success for a in rr.attempts),
               time=time.perf_counter() - t0)
    return out


def _m(v: float) -> str:
    return f"{v:.2f}" + ("+" if v >= F_TOP else "")


def _median(xs) -> str:
    return f"{statistics.median(xs):.2f}" if xs else "n/a"


def run(ycb: int = 16, limit: int | None = None) -> str:
    t0 = time.perf_counter()
    objs = objects(ycb)[:limit] if limit else objects(ycb)
    res = [one(o) for o in objs]
    lines = ["# Physics confirms the ranking? The default and the robust choice in MuJoCo", "",
             f"python {platform.python_version()}, mujoco {__import__('mujoco').__version__}, "
             f"{platform.machine()}; {len(objs)} objects; lift task (0.2 kg, 1 m/s^2, com at "
             f"the centroid); robust=True compares up to {ROBUST_CANDIDATES} passing "
             "candidates", "",
             "| object | default choice | robust choice | robust quality (default, robust) "
             "| baseline torques: held, slip margin | default: factor, held, slip margin "
             "| robust: factor, held, slip margin | s |",
             "|---|---|---|---|---|---|---|---|"]
    for x in res:
        if not x["ok"]:
            lines.append(f"| {x['name']} | pipeline failed ({x['why'][:60]}) | | | | | | "
                         f"{x['time']:.1f} |")
            continue
        d, r = x["default"], x["robust"]
        yn = {True: "yes", False: "NO"}
        what = "same" if x["same"] else (
            "same grasp, other configuration" if d["construction"] == r["construction"]
            else r["construction"][:48])
        lines.append(
            f"| {x['name']} | {d['construction'][:48]} | "
            f"{what} | "
            f"{d['quality']:.2f}, {r['quality']:.2f} | "
            f"{yn[x['base_held']]}, {_m(x['base_margin'])} | "
            f"{d['achieved']:.2f}, {yn[d['held']]}, {_m(d['margin'])} | "
            f"{r['achieved']:.2f}, {yn[r['held']]}, {_m(r['margin'])} | {x['time']:.1f} |")
    ok = [x for x in res if x["ok"]]
    ch = [x for x in ok if not x["same"]]
    n = len(ok)

    def held(xs, key):
        return sum(x[key]["held"] if key != "base" else x["base_held"] for x in xs)

    lines += ["", "## Summary", "",
              f"- both runs succeeded on {n} of {len(res)} objects",
              f"- lift held at 1x: baseline torques (just balancing the load) on "
              f"{held(ok, 'base')} of {n}; the default choice with the safety-factor torques "
              f"on {held(ok, 'default')}; the robust choice on {held(ok, 'robust')}",
              f"- slip margin (largest load multiple held, up to {F_TOP:g}): median baseline "
              f"{_median([x['base_margin'] for x in ok])}, default choice "
              f"{_median([x['default']['margin'] for x in ok])}, robust choice "
              f"{_median([x['robust']['margin'] for x in ok])}; the torques' predicted "
              f"factor: median {_median([x['default']['achieved'] for x in ok])}",
              f"- safety-factor torques holding at least 90% of their predicted factor in "
              f"the simulation: default choice "
              f"{sum(x['default']['margin'] >= 0.9 * x['default']['achieved'] for x in ok)} of "
              f"{n}, robust choice "
              f"{sum(x['robust']['margin'] >= 0.9 * x['robust']['achieved'] for x in ok)} of {n}",
              f"- the robust choice differs from the default on {len(ch)} objects"
              + (f": robust quality median {_median([x['default']['quality'] for x in ch])} -> "
                 f"{_median([x['robust']['quality'] for x in ch])}; held at 1x "
                 f"{held(ch, 'default')} -> {held(ch, 'robust')} of {len(ch)}; slip margin "
                 f"median {_median([x['default']['margin'] for x in ch])} -> "
                 f"{_median([x['robust']['margin'] for x in ch])}; robust choice's margin "
                 f">= the default's on "
                 f"{sum(x['robust']['margin'] >= x['default']['margin'] for x in ch)} of "
                 f"{len(ch)}" if ch else ""),
              f"- whole run {time.perf_counter() - t0:.0f} s"]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(script_main(__doc__, run, [("--ycb", {"type": int, "default": 16}),
                                        ("--limit", {"type": int, "default": None})]))
