"""The whole process with every bundled hand and the MDH, side by side: objects grasped,
median time, the capacity and the peak joint torque of the grasps found.

For each hand (the bundled MJCF hands of graspopt/data/hands/*.xml, then the thesis's
MDH) ``run_pipeline(obj, hand=...)`` on the same bundled objects with the default task
(lift 0.2 kg, safety factor 2): how many succeed (a force-closed grasp, a placement on its
contacts and joint torques within the hand's limits holding twice every task wrench;
the MDH's also a certified path, the other hands' path stage skipped), the median wall
time per object, the median capacity (the largest multiple of the task's load held
within the joint limits, :func:`graspopt.pipeline.hand_forces.hand_forces`; for the MDH
the same measure at the configuration its run chose) and the median peak joint torque
(N m; N for the parallel jaw's slides), and the reason of the most common failure. One
run of each hand on a throwaway object first, so no row pays for first-use compilation.
``--max-attempts`` bounds the candidates per object for the MJCF hands (the MDH keeps
its default of 60).

A second table gives each object's outcome per hand (``ok`` or the stage that failed), a
third the mesh route (``grasp_mesh(mesh, hand=...)``) on three generated solids (a box
50 x 60 x 100 mm, a cylinder of radius 30 mm and height 120 mm, a cone of radius 40 mm
and height 100 mm: slanted sides, so seated contacts tilt out of the plane), at most 3
planes each: grasped, and the capacity with the true contacts.

Run: ``python benchmarks/hand_pipeline.py [--objects a,b,...] [--max-attempts 8] [--out FILE]``.
"""

from __future__ import annotations

import collections
import platform
import statistics
import time
import warnings

import mujoco
import numpy as np
from common import script_main

import graspopt as go
from graspopt.hand import place_contacts
from graspopt.hand.mjcf import BUNDLED
from graspopt.pipeline.hand_forces import hand_forces

OBJECTS = ("triangle_345", "triangle_equilateral", "square", "rectangle_2x1",
           "regular_6gon", "L_shape", "star_5", "ellipse_64")


def _mdh_capacity(r) -> float:
    """The MDH's chosen configuration measured as any hand's: the smallest capacity over
    the task's wrenches (hand_forces at its placement)."""
    st = r.state
    p = next(p for p in place_contacts(r.context.hand, st.grasp)
             if np.allclose(p.q, st.ik.theta, atol=1e-9))
    hf = hand_forces(st.grasp, r.context.wrenches, r.context.hand, p, f_min=0.5)
    return float(np.min(hf.capacity))


def _row(name: str, runs: list) -> str:
    ok = [r for r, _ in runs if r.success]
    times = [t for _, t in runs]
    caps, peaks = [], []
    for r in ok:
        f = r.forces
        if r.hand:
            caps.append(min(c for c in f["capacity"] if c is not None))
            peaks.append(f["peak_torque"])
        else:
            caps.append(_mdh_capacity(r))
            peaks.append(float(np.max(np.abs(f["torques"]))))
    fails = collections.Counter(r.message.split(":")[0] for r, _ in runs if not r.success)
    why = "; ".join(f"{n} x {m}" for m, n in fails.most_common(2)) or "-"
    med = (lambda v, spec: format(statistics.median(v), spec) if v else "-")  # noqa: E731
    return (f"| {name} | {len(ok)}/{len(runs)} | {statistics.median(times):.2f} "
            f"| {med(caps, '.3g')} | {med(peaks, '.3g')} | {why} |")


def _meshes() -> list[str]:
    """The mesh route per hand on three generated solids (module docstring)."""
    import trimesh

    solids = {"box": trimesh.creation.box((0.05, 0.06, 0.10)),
              "cylinder": trimesh.creation.cylinder(radius=0.03, height=0.12),
              "cone": trimesh.creation.cone(radius=0.04, height=0.10, sections=48)}
    lines = ["| mesh route | " + " | ".join(solids) + " | median time (s) |",
             "|---|" + "---|" * (len(solids) + 1)]
    for name in (*BUNDLED, "mdh"):
        cells, times = [], []
        for tm in solids.values():
            t0 = time.perf_counter()
            if name == "mdh":
                r = go.grasp_mesh(tm, max_planes=3)
                cap = r.torques.max_factor if r.success and r.torques is not None else None
                cells.append("ok" if r.success else "failed")
            else:
                r = go.grasp_mesh(tm, hand=name, max_planes=3)
                cap = float(np.min(r.forces.capacity)) if r.success else None
                cells.append(f"ok, {cap:.3g} x" if r.success else "failed")
            times.append(time.perf_counter() - t0)
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {statistics.median(times):.1f} |")
    lines += ["", "mesh route: ok with the capacity (x the task: the largest multiple of the "
              "lift held with the seated, true contacts within the joint limits) for an MJCF "
              "hand; ok or failed for the MDH's own mesh route (its torques are fixed "
              "torques for the safety factor)."]
    return lines


def run(objects: str, max_attempts: int) -> str:
    objs = [o for o in objects.split(",") if o]
    out = ["# The whole process with any hand", "",
           f"python {platform.python_version()}, numpy {np.__version__}, mujoco "
           f"{mujoco.__version__}, {platform.machine()}, 2 cores shared (other sessions "
           f"running: times are wall clock under load); objects: {', '.join(objs)}; default "
           f"task (lift 0.2 kg), safety factor 2, mu 0.5; at most {max_attempts} candidates "
           "per object for the MJCF hands.", "",
           "| hand | grasped | median time (s) | median capacity (x the task) "
           "| median peak joint torque | most common failures |",
           "|---|---|---|---|---|---|"]
    warnings.simplefilter("ignore")  # physics flags are the report's, not this table's
    outcomes = {}
    for name in (*BUNDLED, "mdh"):
        go.run_pipeline("rectangle_4x1", hand=None if name == "mdh" else name, max_attempts=1)
        runs = []
        for o in objs:
            t0 = time.perf_counter()
            if name == "mdh":
                r = go.run_pipeline(o)
            else:
                r = go.run_pipeline(o, hand=name, max_attempts=max_attempts)
            runs.append((r, time.perf_counter() - t0))
        out.append(_row(name, runs))
        outcomes[name] = ["ok" if r.success else r.failed_stage for r, _ in runs]
    out += ["", "| object | " + " | ".join(outcomes) + " |",
            "|---|" + "---|" * len(outcomes)]
    out += [f"| {o} | " + " | ".join(outcomes[h][i] for h in outcomes) + " |"
            for i, o in enumerate(objs)]
    out += ["", *_meshes()]
    out += ["", "capacity: the smallest over the task's wrenches of the largest multiple "
            "held within the joint limits with every fingertip pressing at least 0.5 N "
            "(report.forces['capacity'] for an MJCF hand; the same problem at the MDH's "
            "chosen configuration, whose commanded fixed torques are the 2-D route's). "
            "peak joint torque: the largest |tau| over the joints and the task's wrenches of "
            "the torques reported. The MDH row's time includes its path."]
    return "\n".join(out)


if __name__ == "__main__":
    raise SystemExit(script_main(__doc__, run, [
        ("--objects", {"default": ",".join(OBJECTS)}),
        ("--max-attempts", {"type": int, "default": 8, "dest": "max_attempts"})]))
