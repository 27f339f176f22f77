"""Does a hand's grasp move with the object? ``run_pipeline(obj, hand=...)`` (the default
``frame="canonical"``) on bundled objects and random convex polygons, each also turned
and moved (37 deg; 10 km away; 123 deg and a few metres), the chosen placement's joint
torques for the task compared with
the unmoved run's (the largest joint's difference over the largest torque) and the
chosen grasp's capacity (its smallest multiple of the task). Torques are frame-free: a
grasp that moves with the object gives the same ones to rounding, so a difference above
``TOL`` is another grasp. The MDH row is the baseline (its route is tested invariant in
``tests/``).

Run: ``PYTHONPATH=. nice python benchmarks/hand_invariance.py --out
benchmarks/results/hand_invariance.md``.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import time
import warnings

import numpy as np
from shapely.geometry import MultiPoint

import graspopt as go

if __package__ in (None, ""):  # run as a script: benchmarks/ holds common.py
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import script_main  # noqa: E402

#: bundled objects: asymmetric ones first, then shapes with symmetric or degenerate MICs
OBJECTS = ("triangle_345", "noisy_star_10", "L_shape", "C_shape", "fig3_2a_arcs",
           "notched_square", "cross", "star_5", "rectangle_2x1", "regular_5gon", "square")
#: random convex polygons (9 uniform points' hull in a 80 mm square), by seed
RANDOM = (0, 1, 2, 3)
#: (rotation (deg), offset (m)) of each moved run
MOTIONS = ((37.0, (0.0, 0.0)), (0.0, (1e4, -1e4)), (123.0, (3.0, 7.0)))
HANDS = ("mdh", "parallel_jaw", "barrett", "allegro")
#: relative torque difference beyond which a moved run is another grasp (the solvers'
#: tolerances move a grasp's torques by up to about 1e-6; another grasp by 1e-2 or more)
TOL = 1e-4


def _random(seed: int):
    P = np.random.default_rng(seed).uniform(-0.04, 0.04, (9, 2))
    return go.as_object(np.asarray(MultiPoint(P).convex_hull.exterior.coords)[:-1],
                        name=f"random_{seed}")


def _torques(r) -> tuple[np.ndarray, float] | None:
    """The chosen grasp's task-load torques (N m) and capacity (x the task), or None."""
    if not r.success or r.state is None:
        return None
    if getattr(r.state, "hand", None) is not None:  # another hand's stages
        hf = r.state.hand.forces
        return np.asarray(hf.torques[0], dtype=float), float(np.min(hf.capacity))
    f = r.to_dict()["forces"]
    cap = f["max_safety"] if f["max_safety"] is not None else f["achieved_safety"]
    return np.asarray(f["torques"], dtype=float).ravel(), float(np.nan if cap is None else cap)


def _case(hand: str, obj) -> list[dict]:
    base = _torques(go.run_pipeline(obj, hand=None if hand == "mdh" else hand))
    out = []
    for deg, off in MOTIONS:
        moved = go.run_pipeline(obj.transformed(np.radians(deg), np.array(off)),
                                hand=None if hand == "mdh" else hand)
        m = _torques(moved)
        row = {"hand": hand, "object": obj.name, "motion": f"{deg:g} deg, {off} m"}
        if base is None or m is None:
            row.update(diff=np.nan, same=(base is None) == (m is None),
                       note="both fail" if base is None and m is None else "one fails")
        else:
            a, b = np.sort(np.abs(base[0])), np.sort(np.abs(m[0]))
            d = float(np.max(np.abs(b - a)) / max(a[-1], 1e-300))
            row.update(diff=d, same=d <= TOL, note=f"capacity {base[1]:.4g} -> {m[1]:.4g}")
        out.append(row)
    return out


def run() -> str:
    warnings.simplefilter("ignore")
    t0 = time.perf_counter()
    objs = [go.as_object(n) for n in OBJECTS] + [_random(s) for s in RANDOM]
    rows = [r for h in HANDS for o in objs for r in _case(h, o)]
    rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                         text=True).stdout.strip()
    lines = ["# Does a hand's grasp move with the object? (benchmarks/hand_invariance.py)", "",
             f"python {platform.python_version()}, {platform.machine()}, commit {rev}; "
             f"whole run {time.perf_counter() - t0:.0f} s. {len(OBJECTS)} bundled objects "
             f"({', '.join(OBJECTS)}) and {len(RANDOM)} random convex polygons (the hull of "
             f"9 uniform points in an 80 mm square, seeds {', '.join(map(str, RANDOM))}), "
             f"{len(OBJECTS) + len(RANDOM)} objects, {len(MOTIONS)} motions each: "
             f"{(len(OBJECTS) + len(RANDOM)) * len(MOTIONS)} moved runs per hand. Each object "
             "run unmoved and "
             f"moved ({'; '.join(f'{d:g} deg, {o} m' for d, o in MOTIONS)}); a moved run "
             f"gives the same grasp when its task-load joint torques are within {TOL:g} "
             "(relative to the largest) of the unmoved run's, compared as sorted magnitudes; "
             "capacity: the task's largest multiple held (another hand's smallest "
             "`capacity`; the MDH's safety factor achieved, or its `max_safety` where the "
             "asked one is not).", "",
             "| hand | moved runs | same grasp | another grasp | largest difference | "
             "random polygons: another grasp |", "|---|---|---|---|---|---|"]
    for h in HANDS:
        hr = [r for r in rows if r["hand"] == h]
        bad = [r for r in hr if not r["same"]]
        rnd = [r for r in bad if r["object"].startswith("random_")]
        big = max((r["diff"] for r in hr if np.isfinite(r["diff"])), default=np.nan)
        lines.append(f"| {h} | {len(hr)} | {len(hr) - len(bad)} | {len(bad)} | {big:.3g} | "
                     f"{len(rnd)} / {sum(r['object'].startswith('random_') for r in hr)} |")
    lines += ["", "Every moved run that gives another grasp:", ""]
    lines += [f"- {r['hand']}: {r['object']}, {r['motion']}: torques differ by "
              f"{r['diff']:.3g} ({r['note']})" for r in rows if not r["same"]]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(script_main(__doc__, run))
