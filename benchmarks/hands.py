"""Every bundled hand executed in MuJoCo from its own MJCF, side by side with the MDH.

Per hand (``parallel_jaw``, ``barrett``, ``robotiq3f``, ``allegro``) and bundled 2-D object
(simulated as a prism, :func:`graspopt.sim.hand_run.simulate_hand`):

- **contacts**: two fingers: the most nearly antipodal pair of boundary points (rays cast
  along the inward normals of points sampled on every edge, the pair whose two cone angles'
  larger is smallest, within the friction cone); three or more fingers: the MIC selector's
  three contacts (:func:`graspopt.select_grasp`) on fingers ``0, 1, 2`` or, for the
  four-finger hand, on the finger sets of ``FINGER_SETS`` in turn (the thumb and two
  fingers first); where no placement of those works, two against one
  (:func:`two_against_one`: the antipodal pair with one contact split in two along its
  edge, as far apart as the hand's side-by-side fingertips at mid-range joints, on
  fingers ``0, 1`` against ``2``, the four-finger hand's thumb ``3``);
- **placement**: :func:`graspopt.hand.place_contacts` (4 seeds); the first reachable
  placement at which only the fingertips meet the object (the prism's MuJoCo contacts at
  the placement) is simulated;
- **torques**: the squeeze of :func:`graspopt.sim.hand_run.squeeze_torques` (half of the
  limit on the most loaded joint), from :func:`graspopt.forces.hand_torques.hand_load_factor`;
- **slip ramps** along +-x, +-y (unit forces at the centroid), the scheduled law, each
  against ``hand_load_factor``'s prediction; **shake**: DexGraspBench's six pushes, each
  in-plane push predicted by ``hand_load_factor >= 1``.

The MDH row is the baseline: :func:`graspopt.simulate` (its pipeline's grasp and IK, the
scheduled law against ``max_wrench_scale``, same four directions; no shake, which the MDH
runs on meshes only). Time per object: placement (or the pipeline) plus simulation, wall
clock on this machine. A documented subset: five convex bundled objects (the run stays
within the session's 15 minutes on 2 shared cores).

YCB meshes (:data:`YCB`, six of ``benchmarks/ycb3d_shake.py``'s): each hand's own mesh
route (``go.grasp_mesh(mesh, hand=h, max_planes=MESH_PLANES)``), then
``go.simulate(mesh, report=r, torques="shake")`` and ``torques="report"``
(:func:`graspopt.sim.hand_mesh.simulate_hand_mesh_report`: settled under the weight, the
shake with gravity on, under the shake's torques of
:func:`graspopt.sim.hand_servo.shake_torques` and under the report's own; each push
predicted by the servo model, :func:`graspopt.sim.hand_mesh.predict_pushes`, and by the
torque-limited capacity, :func:`graspopt.sim.hand_mesh.capacity_pushes`, side by side);
the MDH as the baseline row through its own mesh route as ``ycb3d_shake.py`` runs it
(``go.grasp_mesh(mesh)``, the thesis hand and every default; ``shake_test``; the weight
ramp ``ycb3d_shake.weight_ramp``: its rigid fixed-torque multiple against a ramp with
``CONE_RAMP``), about half a minute a mesh (``--baseline 0``: no MDH row). Every mesh a
hand does not hold says why (not grasped and the planes' reasons, not simulated because
a link starts inside the mesh's pieces, the settled grasp not the analysed one, or the
pushes that fell out against their prediction, with the flags of each wrong one).

Each simulated pair also runs the weight ramp under each torque set
(``go.simulate(..., ramp=True)``, :func:`graspopt.sim.hand_mesh_ramp.hand_mesh_ramp`: the
load along the weight ramped under the held torques until a fingertip's MuJoCo force
reaches 99 % of its cone, the MDH's ``CONE_RAMP``, its multiple of the weight against the
servo model's first contact at its cone, :func:`graspopt.sim.hand_mesh_ramp.servo_ramp_scale`;
each beyond 10 % with the flags naming its causes, :func:`graspopt.sim.hand_mesh_ramp.ramp_flags`).

Run: ``PYTHONPATH=. nice python benchmarks/hands.py [--objects a,b] [--hands a,b] [--ycb a,b]
[--pairs hand:mesh,...] [--jobs N] [--out FILE]`` (``--pairs``: only those YCB pairs;
``--ycb ""``: the prisms alone). The YCB part alone, every hand and the MDH row, committed
as ``results/hands_ycb.md``: ``PYTHONPATH=. nice python benchmarks/hands.py --objects ""
--jobs 2 --budget 3000 --out benchmarks/results/hands_ycb.md``; barrett and allegro with
the MDH row, ``results/hands_ycb_ramp.md``: the same with ``--hands barrett,allegro``;
``--servo 0.01,0.02,0.05,0.1`` instead runs the prisms once per hinge deflection of the
servo (rad), side by side (committed: ``results/hands_servo.md``, the multi-joint
hands); the prisms' run is committed as ``results/hands.md``.
"""

from __future__ import annotations

import platform
import sys
import time

import numpy as np
import shapely
from common import script_main

import graspopt as go
from graspopt.hand import place_contacts
from graspopt.sim.hand_run import simulate_hand
from graspopt.sim.hand_scene import build_hand_scene
from graspopt.sim.run import contacts

OBJECTS = ("square", "rectangle_2x1", "rectangle_4x1", "regular_6gon", "triangle_equilateral")
HANDS = ("parallel_jaw", "barrett", "robotiq3f", "allegro")
MU = 0.5
DIRS = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])


def antipodal_pair(obj, mu: float = MU, per_edge: int = 5) -> go.Grasp | None:
    """The most nearly antipodal pair of boundary points (module docstring)."""
    ring = np.asarray(obj.exterior, dtype=float)
    poly = obj.polygon
    best, cands = None, []
    n = len(ring)
    for i in range(n):
        a, b = ring[i], ring[(i + 1) % n]
        e = b - a
        nin = np.array([-e[1], e[0]]) / np.linalg.norm(e)
        if not poly.contains(shapely.Point(*(0.5 * (a + b) + 1e-6 * nin))):
            nin = -nin
        for f in (np.arange(per_edge) + 0.5) / per_edge:
            cands.append((a + f * e, nin))
    for p, nrm in cands:
        ray = shapely.LineString([p + 1e-7 * nrm, p + nrm * 10 * obj.size])
        hit = ray.intersection(poly.exterior)
        pts = [np.array(g.coords[0]) for g in getattr(hit, "geoms", [hit]) if not g.is_empty]
        if not pts:
            continue
        q = max(pts, key=lambda x: np.linalg.norm(x - p))
        qn = None
        # the far point's inward normal: the edge it lies on
        for j in range(n):
            a, b = ring[j], ring[(j + 1) % n]
            if shapely.LineString([a, b]).distance(shapely.Point(*q)) < 1e-9:
                e = b - a
                qn = np.array([-e[1], e[0]]) / np.linalg.norm(e)
                if not poly.contains(shapely.Point(*(q + 1e-6 * qn))):
                    qn = -qn
                break
        if qn is None:
            continue
        u = (q - p) / np.linalg.norm(q - p)
        ang = max(np.arccos(np.clip(u @ nrm, -1, 1)), np.arccos(np.clip(-u @ qn, -1, 1)))
        key = (round(ang, 9), np.linalg.norm(0.5 * (p + q) - obj.centroid))
        if ang < np.arctan(mu) and (best is None or key < best[0]):
            best = (key, p, q, nrm, qn)
    if best is None:
        return None
    _, p, q, n1, n2 = best
    return go.Grasp(points=[p, q], normals=[n1, n2], mu=mu)


#: Finger assignments tried in turn (contacts 0, 1, 2 on these fingers).
FINGER_SETS = {3: [(0, 1, 2)], 4: [(3, 0, 1), (0, 1, 2), (3, 1, 2), (3, 0, 2)]}
SEEDS = 8


#: Two fingers side by side against one (the two-against-one rule): those fingers.
SIDE_BY_SIDE = {3: (0, 1, 2), 4: (0, 1, 3)}


def two_against_one(obj, spread: float, mu: float = MU) -> go.Grasp | None:
    """The antipodal pair ``(p, q)`` with ``p`` split into two contacts ``spread`` apart
    along its edge (clipped to the edge less 5 mm at each end): two fingers side by side
    on one face, one opposite."""
    g = antipodal_pair(obj, mu)
    if g is None:
        return None
    p, q = g.points
    ring = np.asarray(obj.exterior, dtype=float)
    n = len(ring)
    for j in range(n):
        a, b = ring[j], ring[(j + 1) % n]
        if shapely.LineString([a, b]).distance(shapely.Point(*p)) < 1e-9:
            L = float(np.linalg.norm(b - a))
            t = (b - a) / L
            f = float((p - a) @ t)
            h = min(spread / 2, f - 5e-3, L - f - 5e-3)
            if h < 5e-3:
                return None
            pts = [p - h * t, p + h * t, q]
            return go.Grasp(points=pts, normals=[g.normals[0], g.normals[0], g.normals[1]],
                            mu=mu)
    return None


def _spread(hand) -> float:
    """The distance between the side-by-side fingertips at mid-range joints (m)."""
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    mid = (np.where(np.isfinite(lo), lo, 0.0) + np.where(np.isfinite(hi), hi, 0.0)) / 2
    tips = hand.fingertips(mid)
    a, b, _ = SIDE_BY_SIDE[hand.n_fingers]
    return float(np.linalg.norm(tips[a] - tips[b]))


def _contacts_for(hand, obj):
    """Candidate (grasp, finger sets) pairs, tried in turn."""
    if hand.n_fingers == 2:
        g = antipodal_pair(obj)
        return [(g, [(0, 1)])] if g is not None else []
    out = [(go.select_grasp(obj, mu=MU), FINGER_SETS[hand.n_fingers])]
    g2 = two_against_one(obj, _spread(hand))
    return out + ([(g2, [SIDE_BY_SIDE[hand.n_fingers]])] if g2 is not None else [])


def _placed(hand, obj, g, fingers, scene=None):
    """The first reachable placement at which only the fingertips meet the object."""
    why = "no reachable placement"
    contacts_ = g if isinstance(g, go.Grasp) else (g.points, g.normals)
    for fi in fingers:
        for p in place_contacts(hand, contacts_, fingers=fi, seeds=SEEDS):
            if not p.reachable:
                continue
            sc = build_hand_scene(hand, p, obj, mu=MU) if scene is None else scene(p)
            bad = [c for c in contacts(sc, sc.data()) if c["dist"] < 1e-4
                   and c["kind"] != "tip-object"]
            if not bad:
                return p, ""
            why = "every reachable placement puts a link or the palm on the object"
    return None, why


def _hand_row(name: str, objects) -> dict:
    hand = go.load_hand(name)
    row = {"hand": name, "tried": 0, "placed": 0, "sim": 0, "times": [], "err": [],
           "shake": 0, "shaken": 0, "agree": 0, "pushes": 0, "notes": []}
    for oname in objects:
        obj = go.as_object(f"problems/objects/{oname}.json")
        row["tried"] += 1
        t0 = time.perf_counter()
        p, why = None, "no contacts"
        for g, fingers in _contacts_for(hand, obj):
            p, why = _placed(hand, obj, g, fingers)
            if p is not None:
                break
        if p is None:
            row["notes"].append(f"{oname}: {why}")
            continue
        row["placed"] += 1
        D = np.c_[DIRS, obj.centroid[0] * DIRS[:, 1] - obj.centroid[1] * DIRS[:, 0]]
        r = simulate_hand(hand, p, obj, g, directions=D, shake=True, mu=MU)
        row["times"].append(time.perf_counter() - t0)
        if not r.success:
            row["notes"].append(f"{oname}: {r.message}")
            continue
        row["sim"] += 1
        row["err"] += [s.error for s in r.slip]
        row["notes"].append(f"{oname}: slip errors "
                            + ", ".join(f"{s.error:+.2%}" for s in r.slip)
                            + "; tips settled within "
                            + f"{np.max(r.geometry['tip_error']) * 1e3:.3f} mm")
        sh = r.shake
        row["shaken"] += 1
        row["shake"] += int(sh.passed)
        plane = np.abs(sh.directions[:, 2]) < 0.5
        row["pushes"] += int(plane.sum())
        row["agree"] += int(np.sum(sh.predicted[plane] == sh.held[plane]))
    return row


def _mdh_row(objects) -> dict:
    row = {"hand": "mdh (baseline)", "tried": 0, "placed": 0, "sim": 0, "times": [], "err": [],
           "shake": 0, "shaken": 0, "agree": 0, "pushes": 0, "notes": []}
    for oname in objects:
        obj = go.as_object(f"problems/objects/{oname}.json")
        row["tried"] += 1
        t0 = time.perf_counter()
        D = np.c_[DIRS, obj.centroid[0] * DIRS[:, 1] - obj.centroid[1] * DIRS[:, 0]]
        r = go.simulate(obj, directions=D, laws=("scheduled",), mu=MU)
        row["times"].append(time.perf_counter() - t0)
        if not r.success:
            row["notes"].append(f"{oname}: {r.message}")
            continue
        row["placed"] += 1
        row["sim"] += 1
        errs = [s["scheduled"]["error"] for s in r.slip]
        row["err"] += errs
        row["notes"].append(f"{oname}: slip errors " + ", ".join(f"{e:+.2%}" for e in errs))
    return row


#: YCB meshes of ``benchmarks/ycb3d_shake.py``'s (boxes, cans and a bottle the hands'
#: openings span).
YCB = ("005_tomato_soup_can", "009_gelatin_box", "003_cracker_box", "004_sugar_box",
       "010_potted_meat_can", "006_mustard_bottle")
#: Grasp planes each hand's mesh route tries.
MESH_PLANES = 3
#: The weight ramps' protocols, side by side (:func:`graspopt.sim.hand_mesh_ramp.hand_mesh_ramp`).
PROTOCOLS = ("cone", "motion")


def _mesh_row(hand: str) -> dict:
    return {"hand": hand, "tried": 0, "grasped": 0, "sim": 0, "times": [], "shake": 0,
            "held": 0, "agree": 0, "pred_hold": 0, "cap_agree": 0, "r_sim": 0, "r_held": 0,
            "r_agree": 0, "r_cap_agree": 0, "ramp": [], "r_ramp": [], "notes": []}


def _shake_note(sh, name: str, extra: str = "") -> dict:
    """One shake's counts and note (held, predicted per push along +x-x+y-y+z-z)."""
    held, pred = np.asarray(sh.held, bool), np.asarray(sh.predicted, bool)
    wrong = [lab for lab, h, q in zip(sh.labels, held, pred, strict=True) if h != q]
    return {"sim": 1, "shake": int(sh.passed), "held": int(held.sum()),
            "agree": int(np.sum(held == pred)), "pred_hold": int(pred.sum()),
            "note": f"{name}: shake {'passed' if sh.passed else 'failed'} (held "
                    f"{''.join('1' if h else '0' for h in held)}, predicted "
                    f"{''.join('1' if q else '0' for q in pred)} along +x-x+y-y+z-z"
                    + (f"; predicted wrong: {', '.join(wrong)}" if wrong else "")
                    + f"{extra})"}


def _mdh_mesh(name: str) -> dict:
    """The MDH baseline on one mesh, by its own mesh route as ``ycb3d_shake.py`` runs it:
    ``go.grasp_mesh(mesh)`` (the thesis hand, the lift task, every default), its shake
    (``shake_test``, the report's torques, the rigid fixed-torque prediction per push)
    and its weight ramp (``ycb3d_shake.weight_ramp``: the rigid fixed-torque multiple
    against the fixed-torque ramp with ``CONE_RAMP``)."""
    from ycb3d_shake import weight_ramp

    from graspopt.pipeline.mesh_contacts import lift_task
    from graspopt.sim.shake import shake_test

    m = go.as_mesh(f"ycb:{name}")
    t0 = time.perf_counter()
    mass = lift_task(m).mass
    r = go.grasp_mesh(m)
    if not r.success:
        return {"note": f"{name}: not grasped: {r.message}"}
    if r.forces is None or not r.forces.feasible:
        return {"grasped": 1, "note": f"{name}: the report commands no torques"}
    sh = shake_test(r, mass=mass)
    wr = weight_ramp(r, mass)
    dt = time.perf_counter() - t0
    ramp = {"sim": wr["sim_x"], "pred": wr["pred_x"], "trigger": wr["trig"],
            "err": (wr["sim_x"] / wr["pred_x"] - 1.0 if np.isfinite(wr["pred_x"])
                    and wr["pred_x"] > 0 else float("nan")), "flags": []}
    res = {"grasped": 1, "time": dt, "ramp": [ramp],
           **_shake_note(sh, name, f"; plane {r.plane.describe()}")}
    res["note"] += (f"; weight ramp: simulated {ramp['sim']:.4g} / predicted "
                    f"{ramp['pred']:.4g} weights ({ramp['err']:+.1%}, {ramp['trigger']})")
    return res


def _hand_mesh(hand_name: str, name: str) -> dict:
    """One hand on one mesh: its own mesh route, then ``go.simulate`` of the report; why
    not, when it does not get to a shake."""
    hand, m = go.load_hand(hand_name), go.as_mesh(f"ycb:{name}")
    t0 = time.perf_counter()
    try:
        r = go.grasp_mesh(m, hand=hand, max_planes=MESH_PLANES)
    except go.GraspOptError as e:  # recorded, the run goes on
        return {"note": f"{name}: grasp_mesh raised {type(e).__name__}: {e}"}
    if not r.success:
        why = "; ".join(f"plane {a.plane}: {a.reason}" for a in r.attempts[:2])
        return {"note": f"{name}: not grasped: {r.message} ({why})"}
    out = go.simulate(m, report=r, torques="shake", ramp=True, ramp_protocol=PROTOCOLS)
    dt = time.perf_counter() - t0
    rep = go.simulate(m, report=r, torques="report", ramp=True, ramp_protocol=PROTOCOLS)
    shake_err = ""
    f = r.forces
    where = (f"plane {r.plane_index}, fingers {list(r.placement.fingers)}, capacity "
             f"{float(np.min(f.capacity)):.3g} x the lift, safety {f.achieved:.2g}, peak "
             f"joint torque {f.peak_torque:.2g}")
    if not out.success:
        return {"grasped": 1, "time": dt, "note": f"{name}: not simulated: {out.message} "
                f"({where}{shake_err})"}
    depth = out.geometry.get("tip_depth")
    extra = f"; {where}" + ("" if depth is None else
                            f"; tips start up to {float(np.max(depth)) * 1e3:.2g} mm in the "
                            "pieces") + shake_err
    extra += f"; commanded peak joint torque {float(np.max(np.abs(out.torques))):.2g}"
    extra += "".join(f"; flag: {f}" for f in out.flags)
    res = {"grasped": 1, "time": dt, **_shake_note(out.shake, name, extra),
           "ramp": [_ramp(x) for x in out.ramp]}
    res["note"] += "".join(f"; weight ramp: {_ramp_note(x)}" for x in out.ramp)
    cap = np.asarray(out.geometry["capacity_predicted"], bool)
    res["cap_agree"] = int(np.sum(cap == np.asarray(out.shake.held, bool)))
    if rep.success and rep.shake is not None:
        rh, rp = np.asarray(rep.shake.held, bool), np.asarray(rep.shake.predicted, bool)
        rc = np.asarray(rep.geometry["capacity_predicted"], bool)
        res.update(r_sim=1, r_held=int(rh.sum()), r_agree=int(np.sum(rh == rp)),
                   r_cap_agree=int(np.sum(rh == rc)), r_ramp=[_ramp(x) for x in rep.ramp])
        bits = lambda v: "".join("1" if b else "0" for b in v)  # noqa: E731
        res["note"] += (f"; with the report's torques: held {bits(rh)}"
                        f", predicted {''.join('1' if q else '0' for q in rp)}, capacity "
                        f"{''.join('1' if q else '0' for q in rc)}"
                        + "".join(f"; flag: {f}" for f in rep.flags)
                        + "".join(f"; weight ramp: {_ramp_note(x)}" for x in rep.ramp))
    elif not rep.success:
        res["note"] += f"; with the report's torques not simulated: {rep.message}"
    return res


def _ramp(x) -> dict:
    """A weight ramp's numbers (:class:`graspopt.sim.hand_mesh_ramp.HandRamp`)."""
    return {"sim": x.simulated, "pred": x.predicted, "err": x.error, "trigger": x.trigger,
            "flags": list(x.flags), "protocol": x.protocol, "censored": x.censored}


def _ramp_note(x) -> str:
    """A weight ramp in words: the multiples of the weight at slip, and its flags."""
    if x.slip is None:
        return x.describe()
    return (f"({x.protocol}) {x.describe()[:-1]}; the object moved "
            f"{x.slip.settled_motion * 1e3:.2g} mm in the second settling under its weight)"
            + "".join(f"; ramp flag: {f}" for f in x.flags))


def _one(job: tuple) -> tuple:
    hand, name = job
    return job, (_mdh_mesh(name) if hand == "mdh (baseline)" else _hand_mesh(hand, name))


def _mesh_rows(names, hands, jobs: int = 1, budget: float = 1500.0,
               baseline: bool = True, pairs: list | None = None) -> tuple[list, list]:
    """Per hand: YCB meshes grasped by its own mesh route, time, shake (module docstring);
    ``jobs`` processes over the (hand, mesh) pairs, those not done within ``budget`` (s)
    noted as such; ``baseline``: the MDH's row too; ``pairs`` ``[(hand, mesh), ...]``:
    only those (then ``names`` and ``hands`` are theirs)."""
    if pairs:
        hands = list(dict.fromkeys(h for h, _ in pairs))
        names = list(dict.fromkeys(n for _, n in pairs))
    rows = {h: _mesh_row(h) for h in (*(("mdh (baseline)",) if baseline else ()), *hands)}
    todo = ([(h, n) for n in names for h in rows if (h, n) in pairs or h not in hands]
            if pairs else [(h, n) for n in names for h in rows])
    done, t0 = {}, time.perf_counter()
    import multiprocessing as mp

    with mp.get_context("fork").Pool(max(jobs, 1)) as pool:
        it = pool.imap_unordered(_one, todo)
        for _ in todo:
            left = budget - (time.perf_counter() - t0)
            try:
                job, res = it.next(timeout=max(left, 1e-3))
            except mp.TimeoutError:
                break
            done[job] = res
        pool.terminate()
    for job in todo:  # in order: per mesh, per hand
        row = rows[job[0]]
        res = done.get(job, {"note": f"{job[1]}: not finished within the run's budget of "
                                     f"{budget:.0f} s"})
        row["tried"] += 1
        for k in ("grasped", "sim", "shake", "held", "agree", "pred_hold", "cap_agree",
                  "r_sim", "r_held", "r_agree", "r_cap_agree"):
            row[k] += res.get(k, 0)
        if "time" in res:
            row["times"].append(res["time"])
        row["ramp"] += res.get("ramp", [])
        row["r_ramp"] += res.get("r_ramp", [])
        row["notes"].append(res["note"])
    return list(rows.values()), names


def _fmt_mesh(rows) -> list[str]:
    out = ["| hand | meshes | grasped (certified) | simulated | median time per mesh (s) | "
           "shake passed | pushes held | pushes predicted to hold | pushes predicted right | "
           "capacity's right | weight ramps within 10 % | beyond 10 %: cause flagged | "
           "report torques: pushes held | "
           "predicted right | capacity's right | weight ramps within 10 % |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        tm = f"{np.median(r['times']):.1f}" if r["times"] else "-"
        n, nr = 6 * r["sim"], 6 * r["r_sim"]
        mdh = r["hand"].startswith("mdh")  # its torques are the report's; no capacity
        cap = "-" if mdh else f"{r['cap_agree']} / {n}"
        rep = ("- | - | -" if mdh else
               f"{r['r_held']} / {nr} | {r['r_agree']} / {nr} | {r['r_cap_agree']} / {nr}")
        out.append(f"| {r['hand']} | {r['tried']} | {r['grasped']} | {r['sim']} | {tm} | "
                   f"{r['shake']} / {r['sim']} | {r['held']} / {n} | {r['pred_hold']} / {n} | "
                   f"{r['agree']} / {n} | {cap} | {_within(r.get('ramp', []))} | "
                   f"{_flagged(r.get('ramp', []))} | {rep} | "
                   + ("-" if mdh else f"{_within(r.get('r_ramp', []))}; beyond 10 %, cause "
                      f"flagged: {_flagged(r.get('r_ramp', []))}") + " |")
    return out


def _within(ramps: list, tol: float = 0.10) -> str:
    """``k / n`` of the cone protocol's ramps (:func:`_within_of`), then the motion
    protocol's in brackets where there are any."""
    cone = _within_of([x for x in ramps if x.get("protocol", "cone") == "cone"], tol)
    mot = [x for x in ramps if x.get("protocol") == "motion"]
    return cone + (f" (motion: {_within_of(mot, tol)})" if mot else "")


def _flagged(ramps: list) -> str:
    """``k / m``: of the ``m`` ramps beyond 10 %, the ``k`` carrying a flag other than
    ``unexplained``."""
    out = []
    for pr in ("cone", "motion"):
        off = [x for x in ramps if x.get("protocol", "cone") == pr
               and not (np.isfinite(x["err"]) and abs(x["err"]) <= 0.10)]
        named = [x for x in off
                 if x.get("flags") and not x["flags"][0].startswith("unexplained")]
        if off:
            out.append(f"{len(named)} / {len(off)}" if pr == "cone" else
                       f"(motion: {len(named)} / {len(off)})")
    return " ".join(out) or "-"


def _ramp_table(mrows) -> list[str]:
    """Per hand and torque set, the cone protocol's weight ramps (:func:`_ramp`): how
    many, within 10 %, the median ``|sim / pred - 1|`` over those with both numbers (a
    censored ramp's bound), the censored ones, and the misses beyond 10 % with a cause
    flagged or ``unexplained``."""
    out = ["| hand | torques | weight ramps | within 10 % | median abs(sim / pred - 1) | "
           "censored | beyond 10 % | cause flagged | unexplained |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in mrows:
        mdh = r["hand"].startswith("mdh")
        for tq, key in (("report", "ramp"),) if mdh else (("shake", "ramp"),
                                                          ("report", "r_ramp")):
            xs = [x for x in r.get(key, []) if x.get("protocol", "cone") == "cone"]
            if not xs:
                continue
            e = np.abs(np.asarray([x["err"] for x in xs], dtype=float))
            fin = e[np.isfinite(e)]
            off = [x for x, v in zip(xs, e, strict=True) if not (np.isfinite(v) and v <= 0.10)]
            un = sum(1 for x in off if not x.get("flags")
                     or x["flags"][0].startswith("unexplained"))
            med = f"{np.median(fin):.1%}" if len(fin) else "-"
            cen = sum(1 for x in xs if x.get("censored"))
            out.append(f"| {r['hand']} | {tq} | {len(xs)} | {len(xs) - len(off)} / "
                       f"{len(xs)} | {med} | {cen} | {len(off)} | "
                       + ("- | -" if mdh else f"{len(off) - un} | {un}") + " |")
    return out


def _within_of(ramps: list, tol: float = 0.10) -> str:
    """``k / n``: the ramps whose simulated multiple is within ``tol`` of the predicted
    (one not simulated or without a prediction counts as not within)."""
    if not ramps:
        return "-"
    e = np.abs(np.asarray([x["err"] for x in ramps], dtype=float))
    return f"{int(np.sum(np.isfinite(e) & (e <= tol)))} / {len(ramps)}"


def _fmt(rows) -> list[str]:
    out = ["| hand | objects | placed | simulated | median time per object (s) | ramps | "
           "median abs slip error | ramps within 2 % | within 5 % | shake passed | "
           "in-plane pushes predicted right |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        e = np.abs(np.asarray(r["err"], dtype=float))
        fin = e[np.isfinite(e)]
        med = f"{np.median(fin):.2%}" if len(fin) else "-"
        sh = f"{r['shake']} / {r['shaken']}" if r["shaken"] else "-"
        ag = f"{r['agree']} / {r['pushes']}" if r["pushes"] else "-"
        tm = f"{np.median(r['times']):.1f}" if r["times"] else "-"
        out.append(f"| {r['hand']} | {r['tried']} | {r['placed']} | {r['sim']} | {tm} | "
                   f"{len(e)} | {med} | {int(np.sum(e <= 0.02))} / {len(e)} | "
                   f"{int(np.sum(e <= 0.05))} / {len(e)} | {sh} | {ag} |")
    return out


def _servo_rows(hs, objs, servo: str) -> list:
    """The prism rows again per hinge deflection of the servo (rad), the default restored."""
    from graspopt.sim.hand_scene import SERVO

    rows, default = [], SERVO["deflection_hinge"]
    try:
        for v in [float(x) for x in servo.split(",") if x]:
            SERVO["deflection_hinge"] = v
            for h in hs:
                r = _hand_row(h, objs)
                r["hand"] = f"{h}, servo {v:g} rad"
                rows.append(r)
    finally:
        SERVO["deflection_hinge"] = default
    return rows


def _prism_lines(objs, rows) -> list[str]:
    lines = [f"Objects: {', '.join(objs)} (bundled, simulated as prisms; a documented "
             f"subset). mu {MU}; slip ramps along +-x, +-y (unit forces at the centroid), "
             "scheduled law, against hand_load_factor (the MDH: max_wrench_scale through "
             "go.simulate); shake: DexGraspBench's six pushes (1 g, 2 s, 5 cm / 15 deg), "
             "gravity off, the squeeze torques held under the servo.", ""]
    lines += _fmt(rows) + ["", "Per object:", ""]
    return lines + [f"- {r['hand']}: {n}" for r in rows for n in r["notes"]]


def _mesh_lines(names, mrows) -> list[str]:
    lines = [f"## YCB meshes: {', '.join(names)}", "",
             "Each hand runs its own mesh route, certified and torque-limited "
             f"(`go.grasp_mesh(mesh, hand=h, max_planes={MESH_PLANES})`: the lift task, mu "
             "0.5, its safety factor and limits; the links and palm clear of the mesh), then "
             "`go.simulate(mesh, report=r, torques=\"shake\")` (`simulate_hand_mesh_report`: "
             "the report's placement and contacts, the commanded torques `shake_torques`'s "
             "(the least squeeze under which the servo model holds the weight and the six "
             "pushes; the report's task-load torques where no squeeze fits the limits), the "
             "mesh as CoACD's pieces, not simulated when a link starts inside them, settled "
             "under the weight, then the shake with gravity on under the servo). Each push "
             "(the weight plus 1 g along an axis) is predicted by the servo law's "
             "rigid-contact model (`predict_pushes`, `graspopt.sim.hand_servo`: sticking "
             "point contacts, a contact sliding where its force leaves its cone, the joints "
             "springs about the settled pose); `pushes predicted right` is its "
             "predicted-vs-held agreement, `capacity's right` that of the torque-limited "
             "capacity (`capacity_pushes`, the prediction before). The last three columns: "
             "the same shake with the report's own torques (`torques=\"report\"`). "
             "The MDH row is the baseline, through its own mesh route as `ycb3d_shake.py` "
             "runs it: `go.grasp_mesh(mesh)` (the thesis hand, every default), its own "
             "`shake_test` (the report's torques, its rigid fixed-torque prediction per "
             "push) and its weight ramp (`ycb3d_shake.weight_ramp`: the rigid fixed-torque "
             "multiple, the ramp with `CONE_RAMP`). Weight "
             "ramps (`ramp=True`, `graspopt.sim.hand_mesh_ramp.hand_mesh_ramp`), under each "
             "torque set: settled welded under the weight, the load along the weight ramped "
             "on top of it with the torques held under the servo until a fingertip's MuJoCo "
             "force reaches 99 % of its friction cone (the MDH's `CONE_RAMP`), its multiple "
             "of the weight against the servo model's first contact at its cone "
             "(`servo_ramp_scale`; a joint resting on its range limit a one-sided spring of "
             "MuJoCo's limit stiffness, `hand_scene.limit_stiffness`; the internal forces "
             "the rigid model leaves undetermined the least); `within 10 %` counts those "
             "whose simulated multiple is within 10 % of the predicted (where the model "
             "loses the weight alone its multiple is 1 weight and MuJoCo's ramp is run all "
             "the same; a ramp held to its end with no slip is censored, `held to the "
             "ramp's end X`, its error a lower bound; per mesh below); "
             "`cause flagged`: of those beyond 10 %, the ones whose flags name a cause "
             "(creep, extra contacts, tips inside the pieces, a joint at its range limit "
             "with the simulated multiple between the model without the limit and with it "
             "locked, a fingertip at its cone in MuJoCo as the ramp starts, MuJoCo's "
             "fingertip contacts as the ramp starts off the model's where the same model "
             "on them agrees with the simulated multiple within 10 %, "
             "the model outside its small-motion range: `ramp_flags`; the rest "
             "`unexplained`; the MDH's ramps carry no flags). In brackets, `motion`: the "
             "same ramp by the protocol used before (slip at 1 mm of motion or sliding per "
             "unit of load, the sim layer's defaults) against the model continued with "
             "its sliding contacts (`criterion=\"held\"`), side by side. Time per "
             "mesh: the mesh route plus the simulation under the shake's torques (its "
             "ramp included; the MDH's: route, shake and ramp).", ""]
    lines += _fmt_mesh(mrows) + [
        "", "The weight ramps by the cone protocol, per hand and torque set (the MDH's: "
        "the report's; a censored ramp's error its lower bound; `unexplained`: beyond "
        "10 % with no flag naming a cause):", ""] + _ramp_table(mrows)
    lines += ["", "Per mesh:", ""]
    return lines + [f"- {r['hand']}: {n}" for r in mrows for n in r["notes"]]


def _pairs(pairs: str) -> list:
    """``"hand:mesh,hand:mesh"`` as ``[(hand, mesh), ...]``."""
    out = []
    for p in (x for x in pairs.split(",") if x):
        if p.count(":") != 1:
            raise ValueError(f"--pairs: {p!r} is not HAND:MESH")
        out.append(tuple(p.split(":")))
    return out


def run(objects: str = ",".join(OBJECTS), hands: str = ",".join(HANDS),
        ycb: str = ",".join(YCB), servo: str = "", jobs: int = 1,
        budget: float = 1500.0, baseline: int = 1, pairs: str = "") -> str:
    t0 = time.perf_counter()
    objs = [o for o in objects.split(",") if o]
    hs = [h for h in hands.split(",") if h]
    if servo:  # the servo's gain side by side, prisms only
        rows = _servo_rows(hs, objs, servo)
        return "\n".join(["# The servo's hinge gain on bundled prisms (benchmarks/hands.py "
                          "--servo)", "", f"Objects: {', '.join(objs)}; k_p = tau_max / "
                          "deflection per hinge (slides unchanged, 20 mm); otherwise as "
                          "hands.md.", ""] + _fmt(rows)
                         + ["", f"Whole run {time.perf_counter() - t0:.0f} s."])
    import mujoco

    names = [n for n in ycb.split(",") if n]
    title = ("Every bundled hand in MuJoCo from its own MJCF" if objs else
             "Every bundled hand on YCB meshes in MuJoCo from its own MJCF")
    lines = [f"# {title} (benchmarks/hands.py)", "",
             f"python {sys.version.split()[0]}, mujoco {mujoco.__version__}, "
             f"{platform.machine()}, run with nice on 2 shared cores"
             + (f", {jobs} processes over the (hand, mesh) pairs" if jobs > 1 else "") + ".", ""]
    if objs:
        lines += _prism_lines(objs, [_mdh_row(objs)] + [_hand_row(h, objs) for h in hs]) + [""]
    if names:
        pr = _pairs(pairs)
        lines += _mesh_lines(*_mesh_rows(names, hs, jobs, budget, bool(baseline),
                                         pr)[::-1]) + [""]
    lines += [f"Whole run {time.perf_counter() - t0:.0f} s."]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(script_main(__doc__, run, [("--objects", {"default": ",".join(OBJECTS)}),
                                        ("--hands", {"default": ",".join(HANDS)}),
                                        ("--ycb", {"default": ",".join(YCB)}),
                                        ("--jobs", {"type": int, "default": 1,
                                                    "help": "processes over the YCB part's "
                                                    "(hand, mesh) pairs"}),
                                        ("--budget", {"type": float, "default": 1500.0,
                                                      "help": "seconds for the YCB part; "
                                                      "pairs not done are noted"}),
                                        ("--baseline", {"type": int, "default": 1,
                                                        "help": "0: no MDH row"}),
                                        ("--pairs", {"default": "",
                                                     "help": "HAND:MESH,... : only these "
                                                     "(hand, YCB mesh) pairs"}),
                                        ("--servo", {"default": "",
                                                     "help": "hinge deflections (rad) to "
                                                     "compare on the prisms"})]))
