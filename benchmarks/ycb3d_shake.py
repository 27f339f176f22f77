"""YCB meshes the 3-D route grasps, shaken in MuJoCo the way the field checks grasps.

For each mesh (default every YCB mesh; ``--limit N`` the first N): the mesh pipeline as
``benchmarks/ycb3d.py`` runs it (:func:`graspopt.run_pipeline_3d`, the lift task of
:func:`graspopt.pipeline.mesh_contacts.lift_task`, mu 0.5, the thesis's MDH, at most
:data:`MAX_PLANES` planes of the :data:`N_EVALUATE` candidates evaluated). With
``--from-ycb3d LOG`` (``ycb3d.py --log``'s rows, comma-separated files) only the meshes
that run grasped are shaken, each from its logged plane: the same selection is made
again and the logged plane (its ``describe()``) run alone (``planes=[plane]``), the grasp
checked against the logged fingertip centres (within :data:`SAME_TIPS`); a plane not found
again, or another grasp, falls back to the whole search (counted in the header);
each grasp executed with the report's commanded torques (``report.forces.torques``) and
shake-tested (:func:`graspopt.sim.shake.shake_test`: DexGraspBench's protocol, a push of
1 g times the mass along +-x, +-y, +-z of the mesh frame for 2 s each, passed when the
centre of mass moves less than 5 cm and the object turns less than 15 deg; gravity on;
a stable-pose plane shaken in its resting pose, the load its torques are for).

Per mesh: predicted to hold (the report's 6-D check of the task, ``report.stability``;
and the rigid fixed-torque prediction of each push, ``ShakeResult.predicted``) against
held under the shake, with the confusion counts; the slip ramp along the weight with
the commanded torques fixed (:func:`graspopt.sim.slip.slip_test`, ``law="fixed"``,
:data:`graspopt.sim.slip.CONE_RAMP`: slip where a fingertip's MuJoCo force reaches 99 %
of its friction cone; the committed runs before it slipped at 1 mm of motion, counting
the creep of the torque-limited grasps: ``results/ycb3d_ramp_limits.md``): the
predicted multiple of the weight (:func:`graspopt.sim.shake.fixed_torque_scale_6d`)
against the simulated one. Where the report's ``shake_predicted`` and the shake disagree:
each disagreeing push's cause from what the simulation saw (:func:`push_cause`: a slide
within the 5 cm, a contact the three-contact model lacks, settling, a slip that caught, no
slip) and the report's flags (:func:`flag_kinds`), with how many agreeing meshes are
flagged too. For ``--coacd K`` grasped meshes with a non-convex grasp
section (hull area more than 1 % above the section's): the band's convex pieces by
the slabs (default) and by CoACD, their fidelity (:func:`graspopt.sim.decompose.piece_fidelity`:
the share of the mesh's band volume they miss and add), their time, and the shake with
CoACD's pieces.

Run: ``nice python benchmarks/ycb3d_shake.py [--names all|a,b] [--limit N] [--coacd K]
[--from-ycb3d LOG] [--shard k/n] [--log FILE.jsonl] [--from-log FILES] [--out FILE]``
(committed: ``results/ycb3d_shake.md``; ``--from-log`` with the shards' logs,
comma-separated, and the same ``--from-ycb3d`` writes their merged report: the names
not logged yet are run first).
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time

import numpy as np
from common import script_main
from ycb3d import read_logs, shard

import graspopt as go
from graspopt.geometry.mesh import ycb_names
from graspopt.pipeline import run_pipeline_3d
from graspopt.pipeline.mesh_contacts import lift_task
from graspopt.pipeline.mesh_pushes import LOW_MARGIN, rest_axes, tip_gaps
from graspopt.sim.decompose import COACD_DEFAULTS, piece_fidelity
from graspopt.sim.mesh3d import (
    apply_wrench_6d,
    band_pieces,
    build_mesh_model,
    contact_core,
    pose_6d,
)
from graspopt.sim.shake import LABELS, G, fixed_torque_scale_6d, shake_test
from graspopt.sim.slip import CONE_RAMP, slip_test

SAMPLES = 2000  # Monte Carlo samples of the pieces' fidelity
MAX_PLANES, N_EVALUATE = 16, 48  # as benchmarks/ycb3d.py
SAME_TIPS = 1e-6  # m: the logged grasp found again when every tip is within this


def _shake_row(s) -> dict:
    return {"held": s.held.tolist(), "pred": s.predicted.tolist(), "rest": bool(s.rest),
            "extra": [int(x) for x in s.extra_contacts], "settle_extra": int(s.settled_extra),
            "use": [float(x) for x in s.friction_use],
            "tr": s.translation.tolist(), "rot": np.degrees(s.rotation).tolist(),
            "settle_mm": 1e3 * s.settled_translation,
            "settle_deg": float(np.degrees(s.settled_rotation)), "passed": s.passed}


def weight_ramp(r, mass: float) -> dict:
    """The fixed-torque slip ramp along the weight: predicted and simulated multiples."""
    c3, fr, m = r.contacts, r.plane.frame, r.mesh
    tau = np.asarray(r.forces.torques, dtype=float)
    com = m.center_mass(hull=not m.watertight)
    turn = rest_axes(r.plane)  # a stable-pose plane: its resting pose's down
    down = np.array([0.0, 0.0, -1.0]) if turn is None else turn @ [0.0, 0.0, -1.0]
    dvec = np.r_[down, np.cross(com, down)]  # 1 N down at the com
    s_p = fixed_torque_scale_6d(c3.grasp, c3.axes, tau, dvec)
    out = {"pred_x": s_p / (mass * G)}
    if not (np.isfinite(s_p) and s_p > 0):
        out.update(sim_x=float("nan"), trig="not run (prediction 0 or unbounded)")
        return out
    sm = build_mesh_model(r, mass=mass)
    f, mo = fr.vectors_to_plane(dvec[:3]), dvec[3:] + np.cross(-fr.origin, dvec[:3])
    res = slip_test(sm, c3.ik.theta, np.r_[f, fr.vectors_to_plane(mo)], s_p, tau,
                    law="fixed", pose=pose_6d, load=apply_wrench_6d, **CONE_RAMP)
    out.update(sim_x=res.simulated / (mass * G), trig=res.trigger)
    return out


def nonconvex(r) -> float:
    """The grasp section's hull area over its area, less 1."""
    ob = r.plane.section.obj
    return float(ob.polygon.convex_hull.area / ob.area - 1.0)


def compare_pieces(r, mass: float) -> dict:
    """Slabs against CoACD in the band: pieces, seconds, fidelity; the shake with CoACD."""
    m, fr, hand = r.mesh, r.plane.frame, r.hand
    o = np.r_[r.plane.section.obj.centroid, 0.0]
    V, F = fr.to_plane(m.vertices) - o, np.asarray(m.faces)
    h = hand.tube_height / 2
    out, P = {}, {}
    for kind in ("slabs", "coacd"):
        t = time.perf_counter()
        P[kind] = band_pieces(V, F, h, kind, core=contact_core(r))
        out[kind] = {"n": len(P[kind]), "s": time.perf_counter() - t}
    for kind, fid in piece_fidelity(V, F, P, -h, h, samples=SAMPLES).items():
        out[kind].update(missing=fid["missing"], excess=fid["excess"])
    out["coacd"]["shake"] = _shake_row(shake_test(r, mass=mass, model={"pieces": "coacd"}))
    return out


def grasp(m, task, logged: dict | None) -> tuple:
    """The mesh's report as ``benchmarks/ycb3d.py`` found it, and how: ``"logged plane"``
    (the logged row's plane found again in the same selection and run alone, its grasp
    the logged one), else ``"searched"`` (the whole search; with a reason where a logged
    plane was not reproduced)."""
    hand = go.MDH.thesis()
    if logged is not None:
        ranked = go.select_grasp_plane(m, hand, task, mu=0.5, n_evaluate=N_EVALUATE)
        same = [p for p in ranked if p.describe() == logged["plane"]]
        if same:
            r = run_pipeline_3d(m, task=task, hand=hand, planes=same[:1], max_planes=1)
            if r.success and np.abs(r.contacts.centers - np.asarray(logged["centers"])
                                    ).max() <= SAME_TIPS:
                return r, "logged plane"
            why = "searched (the logged plane gave another grasp)"
        else:
            why = "searched (the logged plane not found again)"
    else:
        why = "searched"
    return run_pipeline_3d(m, task=task, hand=hand, max_planes=MAX_PLANES,
                           n_evaluate=N_EVALUATE), why


def one(name: str, coacd: list, logged: dict | None = None) -> dict:
    """One mesh's row; ``coacd``: a one-element list, how many piece comparisons remain
    (one is spent here when the grasp section is non-convex); ``logged``: its row of
    ``ycb3d.py --log`` (:func:`grasp`)."""
    t0 = time.perf_counter()
    m = go.as_mesh(f"ycb:{name}")
    task = lift_task(m)
    r, how = grasp(m, task, logged)
    row = {"name": name, "ok": bool(r.success), "pipeline_s": time.perf_counter() - t0,
           "how": how}
    if not r.success:
        row["why"] = r.message
        return row
    if r.forces is None or not r.forces.feasible:
        row.update(ok=False, why="the report commands no torques")
        return row
    row["stable"] = bool(r.stability.stable)
    pw = r.shake_pushes
    if pw is not None:  # the report's prediction of the shake
        row.update(rp_pass=bool(r.shake_predicted), rp_held=pw.held.tolist(),
                   rp_mult=[float(x) for x in pw.multiples],
                   rp_weight=float(pw.weight_multiple),
                   weight_flag=any("x the weight alone" in f for f in r.flags),
                   flags=list(r.flags),
                   tip_gap=float(tip_gaps(r.contacts.centers, r.hand.tip_radius).min()),
                   pose=rest_axes(r.plane) is not None)
    row["tau"] = np.asarray(r.forces.torques, dtype=float).tolist()
    row["nonconvex"] = nonconvex(r)
    t = time.perf_counter()
    try:
        s = shake_test(r, mass=task.mass)
        row.update(_shake_row(s))
        row["shake_s"] = time.perf_counter() - t
        t = time.perf_counter()
        row.update(weight_ramp(r, task.mass))
        row["ramp_s"] = time.perf_counter() - t
        if coacd[0] > 0 and row["nonconvex"] > 0.01:
            coacd[0] -= 1
            row["pieces"] = compare_pieces(r, task.mass)
    except go.GraspOptError as e:
        row.update(ok=False, why=f"simulation: {e}")
    row["s"] = time.perf_counter() - t0
    return row


def run(names: str = "all", limit: int = 0, coacd: int = 6, log: str | None = None,
        from_log: str | None = None, from_ycb3d: str | None = None,
        shard_: str | None = None) -> str:
    t0 = time.perf_counter()
    todo = ycb_names() if names == "all" else names.split(",")
    logged: dict[str, dict] = {}
    if from_ycb3d:  # only the meshes that run grasped, each from its plane
        logged = {r["name"]: r for r in read_logs(from_ycb3d) if r["ok3"]}
        todo = [n for n in todo if n in logged]
    todo = shard(todo[:limit] if limit > 0 else todo, shard_)
    rows: list[dict] = []
    if from_log:
        rows = read_logs(from_log)
        done = {r["name"] for r in rows}
        todo = [n for n in todo if n not in done]
    budget = [coacd - sum(1 for r in rows if "pieces" in r)]
    for n in todo:
        rows.append(one(n, budget, logged.get(n)))
        line = json.dumps(rows[-1], default=float)
        print(line, file=sys.stderr, flush=True)
        if log:
            with open(log, "a") as f:
                f.write(line + "\n")
    wall = time.perf_counter() - t0
    if from_log:
        wall = sum(r.get("s", r.get("pipeline_s", 0.0)) for r in rows)
    return report(rows, wall)


def _confusion(pairs: list[tuple[bool, bool]]) -> str:
    tp = sum(p and h for p, h in pairs)
    tn = sum(not p and not h for p, h in pairs)
    fp = sum(p and not h for p, h in pairs)
    fn = sum(not p and h for p, h in pairs)
    agree = (tp + tn) / len(pairs) if pairs else float("nan")
    return (f"predicted and held {tp}, predicted and lost {fp}, not predicted and held "
            f"{fn}, neither {tn}: agreement {tp + tn} / {len(pairs)} ({100 * agree:.0f} %)")


#: The report's flags, by the words that name them (the flags of MeshGraspReport.flags).
FLAG_KINDS = (("low margin", "low margin"), ("crowded", "crowded fingertips"),
              ("mechanism", "near a mechanism"), ("touches", "also touch the object"),
              ("weight", "x the weight alone"), ("safety", "is not achievable"))


def flag_kinds(r: dict) -> list[str]:
    """The kinds of the report's flags on a row (the low-margin flag also from the row's
    push multiples, for rows logged before the report set it: the same test)."""
    fl = list(r.get("flags", []))
    if any(LOW_MARGIN <= x < 1.0 for x in r.get("rp_mult", [])):
        fl.append("low margin")
    return [k for k, words in FLAG_KINDS if any(words in f for f in fl)]


def push_cause(r: dict, k: int) -> str:
    """Why push ``k`` of a row's report prediction and its shake disagree, from what the
    simulation saw: a slip of 1 cm or more that the protocol still passes (under its 5 cm:
    the rigid model's slip is real), a contact the three-contact model lacks, the grasp
    moved while it settled, a slip that caught (the object moved, then held), no slip at
    all, a slip the model does not predict."""
    if not r["rp_held"][k] and r["held"][k] and r["tr"][k] >= 0.01:
        return "slid 1 cm or more, within 5 cm"
    if r["extra"][k] > 0 or r["settle_extra"] > 0:
        return "extra contact"
    if r["settle_mm"] > 1.0 or r["settle_deg"] > 1.0:
        return "settling moved the grasp"
    if r["rp_held"][k]:
        return "slip not predicted"
    return "slip and catch" if r["tr"][k] > 5e-4 or r["rot"][k] > 0.5 else "no slip"


def _lenient(r: dict) -> bool:
    """Every push of a row held or marginal (a multiple of at least LOW_MARGIN)."""
    return all(x >= LOW_MARGIN for x in r["rp_mult"])


def disagreements(rp: list[dict]) -> list[str]:
    """The per-mesh lines of the meshes whose report prediction the shake contradicts,
    each push's cause (:func:`push_cause`) and the report's flags; with the counts of
    flagged meshes among those and among the others."""
    bad = [r for r in rp if r["rp_pass"] != r["passed"]]
    good = [r for r in rp if r["rp_pass"] == r["passed"]]
    flagged = [r for r in bad if flag_kinds(r)]
    causes: dict = {}
    lines = []
    for r in bad:
        cells = []
        for k, lab in enumerate(LABELS):
            if r["rp_held"][k] != r["held"][k]:
                c = push_cause(r, k)
                causes[c] = causes.get(c, 0) + 1
                cells.append(f"{lab} {c} (x {r['rp_mult'][k]:.2f}, {1e3 * r['tr'][k]:.0f} mm "
                             f"{r['rot'][k]:.0f} deg)")
        lines.append(f"  - {r['name']}: predicted {'pass' if r['rp_pass'] else 'fail'}, "
                     f"shake {'PASS' if r['passed'] else 'fail'}; " + "; ".join(cells)
                     + "; flags: " + (", ".join(flag_kinds(r)) or "none"))
    kinds = {k: sum(k in flag_kinds(r) for r in bad) for k, _ in FLAG_KINDS}
    kinds_ok = {k: sum(k in flag_kinds(r) for r in good) for k, _ in FLAG_KINDS}
    head = [f"- the report's prediction contradicted by the shake: {len(bad)} / {len(rp)} "
            f"meshes, flagged {len(flagged)} / {len(bad)} (by kind: "
            + ", ".join(f"{k} {v}" for k, v in kinds.items() if v) + "); the meshes where "
            f"they agree, flagged {sum(bool(flag_kinds(r)) for r in good)} / {len(good)} ("
            + ", ".join(f"{k} {v}" for k, v in kinds_ok.items() if v) + "); the "
            "disagreeing pushes by cause: "
            + ", ".join(f"{c} {n}" for c, n in sorted(causes.items())),
            "  - were a mesh whose every push is held or marginal (at least "
            f"{LOW_MARGIN:g} x) counted a pass: agreement "
            f"{sum(_lenient(r) == r['passed'] for r in rp)} / {len(rp)}, but predicted "
            f"to pass and lost {sum(_lenient(r) and not r['passed'] for r in rp)} (silent "
            "holds: the report keeps the strict prediction and flags the margin)",
            f"  - unflagged disagreements: {len(bad) - len(flagged)}"
            + (" (" + ", ".join(r["name"] for r in bad if not flag_kinds(r)) + ")"
               if len(bad) > len(flagged) else "")]
    return head + lines


def _fmt(x: float, spec: str = ".2f") -> str:
    return format(x, spec) if np.isfinite(x) else str(x)


def report(rows: list[dict], wall: float) -> str:
    rows = sorted(rows, key=lambda r: r["name"])
    ok = [r for r in rows if r["ok"]]

    def med(key: str) -> float:
        v = [r[key] for r in rows if key in r]
        return float(np.median(v)) if v else float("nan")

    out = ["# YCB meshes shaken in MuJoCo (DexGraspBench's protocol)", "",
           f"python {platform.python_version()}, numpy {np.__version__}, "
           f"{platform.machine()}, 2 cores shared with other jobs (load "
           f"{os.getloadavg()[1]:.1f} at the end, the 5-minute average). "
           f"Whole run {wall:.0f} s (the rows' times summed); per mesh, median: pipeline "
           f"{med('pipeline_s'):.1f} s, model and shake {med('shake_s'):.1f} s, weight ramp "
           f"{med('ramp_s'):.1f} s, all {med('s'):.1f} s.", "",
           f"{len(ok)} of {len(rows)} meshes grasped by the 3-D route (lift task 0.2 kg, "
           f"1 m/s^2 up, mu 0.5, thesis MDH, at most {MAX_PLANES} planes of {N_EVALUATE} "
           "candidates as `ycb3d.py`; the grasp found: " + ", ".join(
               f"{k} {v}" for k, v in sorted(_counts(r.get("how", "-") for r in rows).items()))
           + "), executed with the report's "
           "commanded torques (`report.forces.torques`), the object as slab convex pieces "
           "of the mesh in the tube-height band, the analysis's tangent plane where the "
           "fingertips touch; shake: 1 g x 0.2 kg = 1.96 N at the centre of mass along "
           "+-x, +-y, +-z (mesh frame, z up) for 2 s each from the settled grasp, "
           "gravity on (the weight on the object), pass: the centre of mass within 5 cm and "
           "the rotation under 15 deg of the start throughout.", ""]
    if ok:
        pairs = [(r["stable"], r["passed"]) for r in ok]
        dirs = [(p, h) for r in ok for p, h in zip(r["pred"], r["held"], strict=True)]
        out += [f"- shake passed (all 6 pushes held): {sum(r['passed'] for r in ok)} / "
                f"{len(ok)}; pushes held: {sum(h for _, h in dirs)} / {len(dirs)}",
                "- the report's 6-D check (task held) against the shake: "
                + _confusion(pairs)]
        rp = [r for r in ok if "rp_pass" in r]
        if rp:
            out += [f"- the report's shake prediction (`report.shake_predicted`: every push "
                    f"held by the commanded torques, rigid contacts, the weight on; "
                    f"{len(rp)} reports) against the shake: "
                    + _confusion([(r["rp_pass"], r["passed"]) for r in rp]),
                    "  - per push (`report.pushes.held`) against held: " + _confusion(
                        [(p, h) for r in rp for p, h in zip(r["rp_held"], r["held"],
                                                            strict=True)]),
                    f"  - the report's weight flag (the commanded torques hold under "
                    f"1 x the weight alone): set on {sum(r['weight_flag'] for r in rp)} / "
                    f"{len(rp)}; weight ramp's prediction below 1 on "
                    f"{sum(r['pred_x'] < 1 for r in rp if 'pred_x' in r)}, flagged among "
                    f"those {sum(r['weight_flag'] for r in rp if r.get('pred_x', 1) < 1)}"]
            if all("extra" in r and "flags" in r for r in rp):
                out += disagreements(rp)
        out += [
                "- per push, the rigid fixed-torque prediction (the commanded torques' "
                "contact forces inside every cone) against held: " + _confusion(dirs)]
        for k, lab in enumerate(LABELS):
            held = sum(r["held"][k] for r in ok)
            out.append(f"  - {lab}: held {held} / {len(ok)}, predicted "
                       f"{sum(r['pred'][k] for r in ok)} / {len(ok)}")
        ramps = [r for r in ok if np.isfinite(r.get("sim_x", np.nan))
                 and np.isfinite(r.get("pred_x", np.nan)) and r["pred_x"] > 0]
        if ramps:
            err = [r["sim_x"] / r["pred_x"] - 1 for r in ramps if np.isfinite(r["sim_x"])]
            out.append(f"- weight ramp with the commanded torques fixed: {len(ramps)} run "
                       f"(prediction > 0); simulated / predicted multiple - 1: median "
                       f"{100 * np.median(np.abs(err)):.1f} % (absolute), within 10 %: "
                       f"{sum(abs(e) <= 0.1 for e in err)} / {len(err)}; predicted "
                       f"multiple of the weight: median "
                       f"{np.median([r['pred_x'] for r in ok if np.isfinite(r['pred_x'])]):.2f}"
                       f", below 1 (the commanded torques alone do not hold the weight): "
                       f"{sum(r['pred_x'] < 1 for r in ok)} / {len(ok)}; simulated below 1: "
                       f"{sum(r['sim_x'] < 1 for r in ramps)} / {len(ramps)} ("
                       + ", ".join(f"{r['name']} {r['sim_x']:.2f}, predicted {r['pred_x']:.2f}"
                                   + (f" (flags: {', '.join(flag_kinds(r)) or 'none'})"
                                      if "flags" in r else "")
                                   for r in ramps if r["sim_x"] < 1) + ")")
    out += ["", "| mesh | 6-D check | predicted | shake | " + " | ".join(LABELS)
            + " | settle mm / deg | weight x pred | x sim | s |",
            "|---|---|---|---|" + "---|" * len(LABELS) + "---|---|---|---|"]
    for r in ok:
        cells = [("held" if h else "lost") + ("" if p else "*") + f" {t * 1e3:.0f} mm "
                 f"{a:.0f} deg" for h, p, t, a in zip(r["held"], r["pred"], r["tr"], r["rot"],
                                                      strict=True)]
        rp = "-" if "rp_pass" not in r else "pass" if r["rp_pass"] else "fail"
        out.append(f"| {r['name']} | {'holds' if r['stable'] else 'no'} | {rp} | "
                   f"{'PASS' if r['passed'] else 'fail'} | " + " | ".join(cells)
                   + f" | {r['settle_mm']:.1f} / {r['settle_deg']:.1f} | "
                   f"{_fmt(r['pred_x'])} | {_fmt(r['sim_x'])} | {r['s']:.0f} |")
    out += ["", "Predicted: the report's `shake_predicted` (every push held by the commanded "
            "torques, rigid contacts). A push's cell: held or lost, `*` where the rigid "
            "fixed-torque prediction says it slips, the largest motion of the centre of mass "
            "and rotation during the push (measured from the placement before the fingers "
            "closed; a lost push stops at the threshold). Weight x: the load along the "
            "weight, as a multiple of the weight, that the commanded torques hold, predicted "
            "(rigid, fixed torques) and simulated (fixed-torque ramp, slip where a fingertip "
            "reaches 99 % of its friction cone: `CONE_RAMP`)."]
    cmp = [r for r in ok if "pieces" in r]
    if cmp:
        out += ["", f"Convex pieces, slabs against CoACD {_coacd_version()} "
                f"(threshold {COACD_DEFAULTS['threshold']}, at most "
                f"{COACD_DEFAULTS['max_convex_hull']} hulls, resolution "
                f"{COACD_DEFAULTS['resolution']}, the whole mesh decomposed, the pieces "
                "clipped to the band), on the first grasped meshes whose grasp section is "
                "non-convex; fidelity over " f"{SAMPLES} samples of the band's box (missing: the "
                "share of the mesh's band volume no piece covers; excess: the pieces' volume "
                "outside the mesh, as a share of it):", "",
                "| mesh | section hull excess % | slabs: pieces | s | missing % | excess % "
                "| CoACD: pieces | s | missing % | excess % | shake slabs | shake CoACD |",
                "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in cmp:
            a, b = r["pieces"]["slabs"], r["pieces"]["coacd"]
            out.append(f"| {r['name']} | {100 * r['nonconvex']:.1f} | {a['n']} | {a['s']:.1f} "
                       f"| {100 * a['missing']:.1f} | {100 * a['excess']:.1f} | {b['n']} | "
                       f"{b['s']:.1f} | {100 * b['missing']:.1f} | {100 * b['excess']:.1f} | "
                       f"{sum(r['held'])}/6 | {sum(b['shake']['held'])}/6 |")
    bad = [r for r in rows if not r["ok"]]
    if bad:
        out += ["", f"Not shaken ({len(bad)}: no grasp, or the simulation failed): "
                + ", ".join(f"{r['name']} ({r['why'][:50]})" for r in bad)]
    return "\n".join(out)


def _counts(items) -> dict:
    out: dict = {}
    for x in items:
        out[x] = out.get(x, 0) + 1
    return out


def _coacd_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("coacd")
    except PackageNotFoundError:
        return "(not installed)"


if __name__ == "__main__":
    raise SystemExit(script_main(__doc__, run, [
        ("--names", {"default": "all", "help": "'all' or comma-separated YCB names"}),
        ("--limit", {"type": int, "default": 0, "help": "only the first N names (0: all)"}),
        ("--coacd", {"type": int, "default": 6, "help": "compare slabs and CoACD on this "
                     "many grasped meshes with a non-convex section"}),
        ("--log", {"default": None, "help": "append each mesh's row (JSON) here"}),
        ("--from-log", {"default": None, "dest": "from_log",
                        "help": "resume from earlier runs' --log files, comma-separated "
                        "(their rows kept)"}),
        ("--from-ycb3d", {"default": None, "dest": "from_ycb3d",
                          "help": "ycb3d.py --log files (comma-separated): shake the meshes "
                          "they grasped, each from its logged plane"}),
        ("--shard", {"default": None, "dest": "shard_",
                     "help": "k/n: every n-th name from the k-th (1-based)"})]))
