"""Physics in the loop: graspopt's grasps executed in MuJoCo, predicted against simulated slip.

For each object (every bundled object of problems/objects, and one mid-height
section of each of ``--ycb`` (default 16) of the 76 YCB meshes, evenly spaced
in name order: a subset of problems/ycb's 1,214 sections): the pipeline's grasp, IK and task
torques; the geometry check (contacts against the prediction, second
touches by MuJoCo and by graspopt.hand.touch, link collisions); the task
executed (closed with the pipeline's torques, and with twice them, lifted:
held or not; the squeeze force error is the 1x run's); then 6
slip ramps (forces at the centroid every 60 degrees), each with two torque
laws:

- scheduled: torques moved with the load towards max_wrench_scale's optimum
  (the prediction is max_wrench_scale, with the hand's normal-force limit
  tau_max / l_f);
- fixed: the max-margin squeeze held fixed (the prediction is the
  fixed-torque closed form of graspopt.sim.predict).

The pipeline's contact moves keep every fingertip touching once where they
can (graspopt.pipeline.candidates.touch_once: 2 mm clear of every other
feature and of its edge's ends); the summary counts the grasps they moved
and those no touch-once candidate passed for (the last resort: the
reachable-only constructions, second touches flagged).
Where a fingertip touches a second feature at rest, the scheduled ramps are
repeated against the every-touch model (graspopt.withstand.touching); and the
physics-aware choice of configuration (graspopt.withstand.robust.physics_rank)
is slip-tested beside the pipeline's where they differ.

Error = simulated / predicted - 1 ("held": no slip up to 2.5 times the prediction).
Columns: rcond (graspopt.withstand.conditioning), sens/mm
(graspopt.withstand.sensitivity along the 6 directions: the largest relative
capacity change per mm of one contact's move along the boundary; not a flag: the
summary compares the clean grasps' errors above and below 0.1), robust (the smallest share of
the capacity kept under the perturbations of graspopt.withstand.robust:
contacts +-3 mm, mu +-20 %, palm pose +-1 mm / 0.01 rad). Flags per grasp:
ill-conditioned (rcond < 0.1 or a finger pushing through its joint axis),
second touch (MuJoCo's contacts within 0.2 mm; graspopt.hand.touch within
1 mm, the motion before slip). Summary: the
errors of clean grasps (well-conditioned, no second touch) against the
flagged ones.

Run from the repository root: ``PYTHONPATH=. python benchmarks/physics.py [--ycb 16]
[--limit N] [--out FILE]``.
"""

from __future__ import annotations

import glob
import inspect
import json
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from common import script_main

import graspopt as go
from graspopt.hand.touch import secondary_touches
from graspopt.pipeline import DEFAULT_TASK
from graspopt.pipeline.candidates import CLEARANCE, END_MARGIN, FALLBACK
from graspopt.sim.experiments import (
    execute,
    geometry_check,
    planar_directions,
    slip_tests,
    slip_tests_touching,
)
from graspopt.withstand.conditioning import THROUGH_AXIS, WELL_CONDITIONED, conditioning
from graspopt.withstand.robust import physics_rank, robust_capacity
from graspopt.withstand.sensitivity import SENSITIVE, contact_sensitivity

ROOT = Path(__file__).resolve().parents[1]
NEAR = 1e-3  # a second feature within 1 mm of a fingertip: the pre-slip motion reaches it


def objects(n_ycb: int) -> list:
    out = [go.as_object(p) for p in sorted(glob.glob(str(ROOT / "problems/objects/*.json")))]
    secs = json.loads((ROOT / "problems/ycb/sections.json").read_text())["sections"]
    meshes = sorted({s["mesh"] for s in secs})
    pick = [meshes[int(i)] for i in np.linspace(0, len(meshes) - 1, n_ycb)] if n_ycb else []
    for m in pick:
        cand = [s for s in secs if s["mesh"] == m]
        s = min(cand, key=lambda s: abs(s["height_fraction"] - 0.5))
        out.append(go.as_object({"exterior": s["exterior"], "holes": s["holes"]},
                                name=f"{m}@{s['height_fraction']:.2f}"))
    return out


def one(o) -> dict:
    t0 = time.perf_counter()
    r = go.run_pipeline(o)
    if not r.success:
        return {"name": o.name, "ok": False, "why": f"{r.failed_stage}: {r.message}",
                "time": time.perf_counter() - t0}
    h, g, ik = r.context.hand, r.state.grasp, r.state.ik
    gc = geometry_check(h, o, g, ik)
    sec = secondary_touches(h, o, g, ik, tol=NEAR)
    cond = conditioning(g, h, ik)
    rob = robust_capacity(o, g, h, ik, planar_directions(6, o.centroid))
    ex = execute(h, o, g, ik, r.forces["torques"], DEFAULT_TASK, r.path["pregrasp"])
    ex2 = execute(h, o, g, ik, 2 * np.asarray(r.forces["torques"]), DEFAULT_TASK,
                  r.path["pregrasp"])
    rows = slip_tests(h, o, g, ik, planar_directions(6, o.centroid))
    err = {law: [row[law].error for row in rows] for law in ("scheduled", "fixed")}
    sens = contact_sensitivity(o, g, h, ik, planar_directions(6, o.centroid))
    return {"name": o.name, "ok": True, "rcond": cond.rcond, "well": cond.well_conditioned,
            "sens": sens.per_mm, "sensitive": sens.sensitive,
            "axis": cond.through_axis, "robust": rob.retained,
            "gap": min([t.gap for t in sec], default=np.inf),
            "touch_sim": len(gc.secondary), "touch_geo": len(sec),
            "links": len(gc.link_collisions), "cerr": float(np.max(gc.contact_error)),
            "held": ex.held, "held2": ex2.held,
            "ferr": float(np.max(np.abs(ex.forces / ex.predicted - 1))),
            "err": err, "mws": [row["max_wrench_scale"] for row in rows],
            "ranked": ranked(o, g, h, ik), "touching": touching(o, g, h, ik),
            "construction": r.grasp.get("construction", ""),
            "fallback": any(FALLBACK in a.description for a in r.attempts
                            if a.stage == "analyse" and a.success),
            "time": time.perf_counter() - t0}


def touching(o, g, h, ik):
    """Where a fingertip touches twice at rest (0.2 mm): the scheduled ramps against the
    every-touch model (graspopt.withstand.touching); None elsewhere."""
    if not secondary_touches(h, o, g, ik):
        return None
    rows = slip_tests_touching(h, o, g, ik, planar_directions(6, o.centroid))
    return [row["scheduled"].error for row in rows]


def ranked(o, g, h, ik) -> dict:
    """The physics-aware choice among the grasp's IK solutions (graspopt.withstand.robust
    .physics_rank) against the pipeline's (fewest joint torque), each slip-tested."""
    sols = [s for s in go.solve_ik(h, g, labelings="all", obj=o) if s.in_range][:8]
    D = planar_directions(6, o.centroid)
    best = physics_rank(o, g, h, sols, D)[0] if sols else None
    if best is None or (np.allclose(best[1].theta, ik.theta) and
                        best[1].labeling == ik.labeling and best[1].mirrored == ik.mirrored):
        return {"changed": False}
    rows = slip_tests(h, o, g, best[1], D, laws=("scheduled",))
    return {"changed": True, "flagged": bool(best[0][0]),
            "err": [row["scheduled"].error for row in rows]}


def _robust_settings() -> str:
    """The perturbations of the robust column (robust_capacity's defaults)."""
    par = inspect.signature(robust_capacity).parameters
    shift, mu_rel = par["shift"].default, par["mu_rel"].default
    pose = par["pose_error"].default
    return (f"robust: the share of the capacity kept under contacts moved {shift * 1e3:g} mm "
            f"either way along the boundary, mu {100 * mu_rel:g}% up or down, palm pose off by "
            f"{pose[0] * 1e3:g} mm / {pose[2]:g} rad")


def _fmt(v):
    return "held" if v == np.inf else ("n/a" if not np.isfinite(v) else f"{100 * v:+.1f}%")


def _stats(errs):
    a = np.abs([e for e in errs if not np.isnan(e)])  # inf: held to 2.5x the prediction
    if not len(a):
        return "n/a"
    worst = "held to 2.5x" if np.isinf(a.max()) else f"{100 * a.max():.1f}%"
    return (f"median {100 * statistics.median(a):.2f}%, worst {worst}, "
            f"within 2%: {np.mean(a <= 0.02):.0%}, within 10%: {np.mean(a <= 0.10):.0%} "
            f"({len(a)} ramps)")


def run(ycb: int = 16, limit: int | None = None) -> str:
    t0 = time.perf_counter()
    objs = objects(ycb)[:limit] if limit else objects(ycb)
    res = [one(o) for o in objs]
    lines = ["# Physics in the loop: predicted against simulated slip (MuJoCo)", "",
             f"python {platform.python_version()}, mujoco {__import__('mujoco').__version__}, "
             f"{platform.machine()}; {len(objs)} objects; 6 directions x 2 torque laws", "",
             _robust_settings(), "",
             "| object | rcond | sens/mm | robust | flags | held (1x, 2x torques) "
             "| contact err (mm) | squeeze force err | scheduled: sim/pred - 1 (6 dirs) "
             "| fixed: sim/pred - 1 (6 dirs) | s |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in res:
        if not r["ok"]:
            lines.append(f"| {r['name']} | | | | pipeline failed ({r['why'][:60]}) | | | | | | "
                         f"{r['time']:.1f} |")
            continue
        flags = []
        if not r["well"]:
            flags.append("ill-conditioned" + (f" (finger {list(r['axis'])} through its axis)"
                                              if r["axis"] else ""))
        if r["touch_sim"] or r["touch_geo"]:
            flags.append(f"second touch (MuJoCo at 0.2 mm: {r['touch_sim']}, geometry at "
                         f"1 mm: {r['touch_geo']}, gap {r['gap'] * 1e3:.2f} mm)")
        if r["links"]:
            flags.append("link collision")
        lines.append(
            f"| {r['name']} | {r['rcond']:.3f} | {r['sens']:.3f} | {r['robust']:.2f} | "
            f"{', '.join(flags) or 'clean'} | "
            f"{'yes' if r['held'] else 'NO'}, {'yes' if r['held2'] else 'NO'} | "
            f"{r['cerr'] * 1e3:.1e} | {100 * r['ferr']:.2f}% | "
            + " ".join(_fmt(e) for e in r["err"]["scheduled"]) + " | "
            + " ".join(_fmt(e) for e in r["err"]["fixed"]) + f" | {r['time']:.1f} |")
    ok = [r for r in res if r["ok"]]
    clean = [r for r in ok if r["well"] and not r["touch_sim"] and not r["touch_geo"]]
    flagged = [r for r in ok if r not in clean]
    lines += ["", "## Summary", "",
              f"- pipeline succeeded on {len(ok)} of {len(res)} objects; the lift task held "
              f"on {sum(r['held'] for r in ok)} of {len(ok)} with the pipeline's torques, on "
              f"{sum(r['held2'] for r in ok)} with twice them",
              f"- well-conditioned (rcond >= {WELL_CONDITIONED}, no finger through its axis: "
              f"torque per newton >= {THROUGH_AXIS} l_f) and no second touch: "
              f"{len(clean)} grasps; flagged: {len(flagged)}"]
    for law, what in (("scheduled", "max_wrench_scale"), ("fixed", "fixed-torque prediction")):
        lines.append(f"- {law} torques against {what}: clean grasps "
                     + _stats([e for r in clean for e in r["err"][law]])
                     + "; flagged grasps " + _stats([e for r in flagged for e in r["err"][law]]))
    once = [r for r in ok if "touch-once" in r["construction"]]
    fb = [r for r in ok if r["fallback"]]
    lines.append("- contact moves (graspopt.pipeline.candidates.touch_once: "
                 f"{CLEARANCE * 1e3:g} mm clearance, {END_MARGIN * 1e3:g} mm from an edge's "
                 "ends) slid contacts of "
                 f"{len(once)} grasps ("
                 + ", ".join(r["name"] for r in once) + f"); {len(fb)} grasps are a "
                 "last-resort reachable-only candidate (no touch-once candidate passed: "
                 + ", ".join(r["name"] for r in fb) + ")")
    tw = [r for r in ok if r["touching"] is not None]
    lines.append(f"- {len(tw)} grasps touch a second feature at rest (0.2 mm): scheduled ramps "
                 "against max_wrench_scale (one contact per fingertip) "
                 + _stats([e for r in tw for e in r["err"]["scheduled"]])
                 + "; against the every-touch model (graspopt.withstand.touching) "
                 + _stats([e for r in tw for e in r["touching"]]) + " ("
                 + ", ".join(r["name"] for r in tw) + ")")
    ch = [r for r in ok if r["ranked"]["changed"]]
    before = [r for r in ch if r in flagged]
    fixed = [r for r in before if not r["ranked"]["flagged"]]
    lines.append(f"- physics-aware choice of configuration (unflagged first, then robust quality) "
                 f"differs from the pipeline's on {len(ch)} grasps; of the {len(before)} of "
                 f"them the pipeline's choice was flagged on, {len(fixed)} became clean; "
                 "scheduled ramps of the changed grasps: pipeline's configuration "
                 + _stats([e for r in ch for e in r["err"]["scheduled"]])
                 + "; physics-aware configuration "
                 + _stats([e for r in ch for e in r["ranked"]["err"]]))
    steep = [r for r in clean if r["sensitive"]]
    lines.append(f"- contact sensitivity >= {SENSITIVE} per mm on {len(steep)} clean grasps ("
                 + ", ".join(f"{r['name']} {r['sens']:.3f}" for r in steep) + "): scheduled "
                 + _stats([e for r in steep for e in r["err"]["scheduled"]])
                 + "; the other clean grasps "
                 + _stats([e for r in clean if r not in steep for e in r["err"]["scheduled"]]))
    worst = [max(abs(e) for e in r["err"]["scheduled"] if not np.isnan(e)) for r in clean
             if any(not np.isnan(e) for e in r["err"]["scheduled"])]
    if worst:
        lines.append(f"- clean grasps with every scheduled ramp within 10%: "
                     f"{sum(w <= 0.10 for w in worst)} of {len(worst)}")
    lines.append(f"- whole run {time.perf_counter() - t0:.0f} s")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(script_main(__doc__, run, [("--ycb", {"type": int, "default": 16}),
                                        ("--limit", {"type": int, "default": None})]))
