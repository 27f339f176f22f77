"""Per-push diagnosis of a hand's shake on a YCB mesh: MuJoCo's contact forces against the
certified ones.

For one (hand, mesh) pair: the hand's mesh route (``go.grasp_mesh(mesh, hand=h)``), then the
shake of :func:`graspopt.sim.hand_mesh.simulate_hand_mesh_report` step by step; printed per
push (every ``--every`` s): each fingertip's MuJoCo normal and tangential force and their
ratio against mu, the servo's torque per joint against its limit, the joints' deflection
from the settled pose, the object's motion; before the pushes the report's certified
forces at its contacts beside MuJoCo's settled ones.

Run: ``PYTHONPATH=. nice python benchmarks/hand_shake_diag.py --hand barrett
--mesh 003_cracker_box --every 0.5 > benchmarks/results/hand_shake_diag.md`` (committed).
"""

from __future__ import annotations

import argparse

import numpy as np

import graspopt as go
from graspopt.sim.hand_mesh import (
    capacity_pushes,
    hand_mesh_report_fields,
    mesh_object_xml,
    predict_pushes,
)
from graspopt.sim.hand_run import _close
from graspopt.sim.hand_scene import build_hand_scene
from graspopt.sim.run import contacts
from graspopt.sim.shake import LABELS, SHAKE_DEFAULTS, G, shake_directions, shake_motion


def tip_forces(scene, d, k: int) -> np.ndarray:
    """Per placed finger: summed normal force, tangential force (N), their ratio, count."""
    fi = list(scene.placement.fingers)
    out = np.zeros((k, 4))
    for c in contacts(scene, d):
        if c["kind"] == "tip-object" and c["finger"] in fi:
            j = fi.index(c["finger"])
            out[j, 0] += c["force"]
            out[j, 1] += c["tangential"]
            out[j, 3] += 1
    out[:, 2] = out[:, 1] / np.maximum(out[:, 0], 1e-12)
    return out


def _v(a) -> str:
    """A vector as ``(a, b, c)`` to 3 significant digits."""
    return "(" + ", ".join(f"{float(x):.3g}" for x in np.ravel(a)) + ")"


def others(scene, d) -> list:
    return [(c["kind"], round(c["force"], 3)) for c in contacts(scene, d)
            if c["kind"] != "tip-object"]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hand", default="barrett")
    ap.add_argument("--mesh", default="003_cracker_box")
    ap.add_argument("--every", type=float, default=0.25)
    ap.add_argument("--planes", type=int, default=3)
    a = ap.parse_args(argv)
    import mujoco

    m = go.as_mesh(a.mesh)
    r = go.grasp_mesh(m, hand=a.hand, max_planes=a.planes)
    print(f"# {a.hand} on {a.mesh}: the shake step by step (benchmarks/hand_shake_diag.py)")
    print()
    print("```")
    if not r.success:
        print(f"not grasped: {r.message}")
        print("```")
        return
    print(f"grasped: plane {r.plane_index}, the report's (task-load) torques commanded")
    f = hand_mesh_report_fields(r, m)
    hand, pl, g, tau = f["hand"], f["placement"], f["grasp"], f["torques"]
    print("mass", f["mass"], "mu", g.mu, "fingers", pl.fingers)
    print("torques", np.round(tau, 4), "limits", hand.torque_limits)
    print("certified forces (task row 0, N, mesh frame):")
    F = np.asarray(r.forces.forces)[0]
    for j in range(len(F)):
        fn = float(F[j] @ g.normals[j])
        ft = float(np.linalg.norm(F[j] - fn * g.normals[j]))
        print(f"  contact {j}: fn {fn:.3f} ft {ft:.3f} ratio {ft / fn:.3f}")
    print("capacity", r.forces.capacity, "capacity-predicted pushes",
          capacity_pushes(f).astype(int), "servo-predicted", predict_pushes(f).held[1:].astype(int))
    from graspopt.sim.hand_servo import servo_forces

    com = m.center_mass(hull=not m.watertight)
    Fl = np.r_[[[0, 0, -f["mass"] * G]], np.array([0, 0, -f["mass"] * G])
               + f["mass"] * SHAKE_DEFAULTS["accel"] * shake_directions()]
    Wl = np.c_[Fl, np.cross(com, Fl)]
    sv = servo_forces(hand, pl, g.points, g.normals, g.mu, tau, Wl)
    print("servo model (weight, then pushes): cond", f"{sv.condition:.3g}")
    for i in range(len(Wl)):
        lab = "weight" if i == 0 else LABELS[i - 1]
        ft = np.linalg.norm(sv.forces[i] - sv.normal[i][:, None] * g.normals, axis=1)
        print(f"  {lab}: fn {_v(sv.normal[i])} N, ft/fn {_v(ft / sv.normal[i])} "
              f"use {sv.friction_use[i]:.3g} torque use {sv.torque_use[i]:.3g} "
              f"held {bool(sv.held[i])} dx(mm) {(sv.motion[i, :3] * 1e3).round(3)}")
    lo, hi = np.asarray(m.vertices).min(axis=0), np.asarray(m.vertices).max(axis=0)
    origin = 0.5 * (lo + hi)
    xml = mesh_object_xml(m, origin, f["mass"], float(g.mu[0]))
    scene = build_hand_scene(hand, pl, m, mu=float(g.mu[0]), mass=f["mass"], object_xml=xml,
                             origin=origin)
    mdl = scene.model
    b = mujoco.mj_name2id(mdl, mujoco.mjtObj.mjOBJ_BODY, "object")
    print("model mass", mdl.body_mass[b], "inertia", mdl.body_inertia[b],
          "pieces", scene.info["n_pieces"])
    o = SHAKE_DEFAULTS
    d = scene.data()
    print("start: tips", tip_forces(scene, d, g.k).round(3).tolist(), "others", others(scene, d))
    p0, R0 = d.xipos[b].copy(), d.xmat[b].reshape(3, 3).copy()
    weight = np.array([0.0, 0.0, -f["mass"] * G])
    d.xfrc_applied[b] = np.r_[weight, 0, 0, 0]
    _close(scene, d, tau, o["close"], o["close"] + o["settle"], True)
    scene.hold(scene.hand_q(d))
    q_set = scene.hand_q(d)
    print("settled: motion", np.round(shake_motion(p0, R0, d.xipos[b],
                                                   d.xmat[b].reshape(3, 3)), 4))
    tf = tip_forces(scene, d, g.k)
    print("settled tips [fn, ft, ft/fn, n]:", tf.round(3).tolist(), "others", others(scene, d))
    print("settled actuator force", np.round(d.actuator_force, 4))
    snap = mujoco.MjData(mdl)
    mujoco.mj_copyData(snap, mdl, d)
    dt = mdl.opt.timestep
    lim = np.asarray(hand.torque_limits, dtype=float)
    for i, e in enumerate(shake_directions()):
        mujoco.mj_copyData(d, mdl, snap)
        d.xfrc_applied[b] = np.r_[weight + f["mass"] * o["accel"] * e, 0, 0, 0]
        print(f"push {LABELS[i]}:")
        n_ev = int(round(a.every / dt))
        for k in range(int(round(o["seconds"] / dt))):
            mujoco.mj_step(mdl, d)
            if (k + 1) % n_ev == 0 or k == 0:
                tr, rot = shake_motion(p0, R0, d.xipos[b], d.xmat[b].reshape(3, 3))
                tf = tip_forces(scene, d, g.k)
                use = np.abs(d.actuator_force) / lim
                dq = scene.hand_q(d) - q_set
                print(f"  t {(k + 1) * dt:.3f} tr {tr * 1e3:.2f} mm rot {np.degrees(rot):.2f}"
                      f" deg | fn {_v(tf[:, 0])} N, ft/fn {_v(tf[:, 2])} n "
                      f"{tf[:, 3].astype(int)} | servo use {use.round(2)} | dq "
                      f"{np.degrees(dq).round(2)} | others {others(scene, d)[:4]}")
                if tr > o["max_translation"] or rot > o["max_rotation"]:
                    break
    print("```")


if __name__ == "__main__":
    main()
