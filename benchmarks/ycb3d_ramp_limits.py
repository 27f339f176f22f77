"""The torque-limited YCB grasps' weight ramps (issue #27): what MuJoCo does against the model.

``ycb3d_shake.md``'s fixed-torque weight ramp fell about 40 % short of the prediction on
exactly the four grasps whose squeeze sits at the MDH's 3.5 N m motor limit (the report's
"safety 2 is not achievable" flag), at 0.60 to 0.65 of it on all four. Per mesh (each
grasp from ``ycb3d.jsonl``'s logged plane, as ``ycb3d_shake.py --from-ycb3d``), side by
side in one run:

- the squeeze and the joints: the commanded torques, MuJoCo's actuator forces and the
  joints' constraint torques once the grasp has settled (the actuators do not clamp);
- the contact forces, loads held still: the load along the weight held at 0, 0.5 and 0.9
  of the predicted multiple for 0.3 s each, MuJoCo's fingertip forces (each contact's
  normal and tangential components in the model's contact frames) against the rigid
  fixed-torque model's (:func:`graspopt.pipeline.mesh_pushes.fixed_torque_forces_6d`):
  the largest difference as a share of the largest normal force, and the largest friction
  use ``|f_t| / (mu f_n)`` of each at 0.9;
- creep: the object's motion (the translation of the centre of mass plus the arc at the
  half-size) over 0.5 s with the load held at 0.6 of the prediction, per second;
- the ramp itself, the two protocols on the same model: ``ycb3d_shake.md``'s (slip at 1 mm
  of motion or a slide of 3 mm per predicted load, :data:`graspopt.sim.slip.SLIP_DEFAULTS`)
  and :data:`graspopt.sim.slip.CONE_RAMP` (slip where a fingertip's MuJoCo force reaches
  99 % of its friction cone, motion checks loosened to catch a fall: 5 mm, 30 mm per
  predicted load): simulated over predicted multiple and what triggered it.

Run: ``nice python benchmarks/ycb3d_ramp_limits.py [--names a,b] [--out FILE]``
(committed: ``results/ycb3d_ramp_limits.md``; default the four and four controls: the
torque-limited 031_spoon, whose ramp agreed, and three that agreed).
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import time

import numpy as np
from common import script_main
from ycb3d import read_logs
from ycb3d_shake import grasp

import graspopt as go
from graspopt.contacts import contact_frames
from graspopt.pipeline.mesh_contacts import lift_task
from graspopt.pipeline.mesh_pushes import fixed_torque_forces_6d, rest_axes
from graspopt.sim.mesh3d import apply_wrench_6d, build_mesh_model, pose_6d
from graspopt.sim.run import settle
from graspopt.sim.shake import G, fixed_torque_scale_6d
from graspopt.sim.slip import CONE_RAMP, slip_test

NAMES = ("007_tuna_fish_can,033_spatula,048_hammer,072-a_toy_airplane,"
         "031_spoon,002_master_chef_can,073-g_lego_duplo,003_cracker_box")
LOG = os.path.join(os.path.dirname(__file__), "results", "ycb3d.jsonl")
HOLDS = (0.0, 0.5, 0.9)  # loads held still, as shares of the prediction
CREEP_LOAD, CREEP_S = 0.6, 0.5


def _close(sm, d, tau: np.ndarray) -> None:
    """Close as slip_test does: the torques ramped in over 0.1 s, settled to 0.3 s."""
    import mujoco

    dt = sm.model.opt.timestep
    for k in range(int(round(0.3 / dt))):
        d.ctrl[:] = tau * min(1.0, (k + 1) * dt / 0.1)
        mujoco.mj_step(sm.model, d)


def _tip_forces(sm, d, points: np.ndarray, frames: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """MuJoCo's force on the object at each model contact (nearest), (3, 3): normal and
    two tangential components in the model's contact frames (mesh frame)."""
    import mujoco

    f6, out = np.zeros(6), np.zeros((3, 3))
    tips = [int(g) for g in sm.tip_geoms]
    origin = np.asarray(sm.info.get("origin", np.zeros(3)), dtype=float)
    for c in range(d.ncon):
        con = d.contact[c]
        g = {int(con.geom1), int(con.geom2)} & set(tips)
        if not g:
            continue
        mujoco.mj_contactForce(sm.model, d, c, f6)
        fw = con.frame.reshape(3, 3).T @ f6[:3]  # on geom2, plane frame
        fw = fw if int(con.geom2) not in tips else -fw  # on the object
        j = int(np.argmin(np.linalg.norm(points - (np.array(con.pos) + origin), axis=1)))
        out[j] += frames[j] @ (fw @ axes)
    return out


def _use(x: np.ndarray, mu: np.ndarray) -> float:
    return float(np.max(np.hypot(x[:, 1], x[:, 2]) / (mu * x[:, 0])))


def one(name: str, logged: dict) -> dict:
    t0 = time.perf_counter()
    m = go.as_mesh(f"ycb:{name}")
    task = lift_task(m)
    r, how = grasp(m, task, logged.get(name))
    c3, fr, W = r.contacts, r.plane.frame, task.mass * G
    tau = np.asarray(r.forces.torques, dtype=float)
    turn = rest_axes(r.plane)
    down = np.array([0.0, 0.0, -1.0]) if turn is None else turn @ [0.0, 0.0, -1.0]
    dvec = np.r_[down, np.cross(m.center_mass(hull=not m.watertight), down)]
    s_p = fixed_torque_scale_6d(c3.grasp, c3.axes, tau, dvec)
    sm = build_mesh_model(r, mass=task.mass)
    w = np.r_[fr.vectors_to_plane(dvec[:3]),
              fr.vectors_to_plane(dvec[3:] + np.cross(-fr.origin, dvec[:3]))]
    row = {"name": name, "how": how, "tau": tau, "pred": s_p / W,
           "limited": bool(np.max(np.abs(tau)) >= r.hand.torque_limit * (1 - 1e-5))}
    d = sm.data(c3.ik.theta)
    _close(sm, d, tau)
    import mujoco

    row["act"] = d.actuator_force.copy()
    row["limits"] = int(np.sum(d.efc_type[:d.nefc] == mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT))
    P, Fr, mu = fr.to_plane(c3.grasp.points), contact_frames(c3.grasp.normals), c3.grasp.mu
    err = []
    for a in HOLDS:
        apply_wrench_6d(sm, d, a * s_p * w)
        settle(sm, d, 0.3)
        x = fixed_torque_forces_6d(c3.grasp, c3.axes, tau, a * s_p * dvec)
        xs = _tip_forces(sm, d, P, Fr, fr.axes)
        err.append(float(np.abs(xs - x).max() / x[:, 0].max()))
    row.update(force_err=max(err), use_model=_use(x, mu), use_sim=_use(xs, mu))
    d = sm.data(c3.ik.theta)
    _close(sm, d, tau)
    apply_wrench_6d(sm, d, CREEP_LOAD * s_p * w)
    settle(sm, d, 0.2)
    half, p = 0.5 * sm.obj.size, pose_6d(sm, d)
    settle(sm, d, CREEP_S)
    q = pose_6d(sm, d)
    from scipy.spatial.transform import Rotation

    rot = (Rotation.from_rotvec(q[3:]) * Rotation.from_rotvec(p[3:]).inv()).magnitude()
    row["creep"] = (np.linalg.norm(q[:3] - p[:3]) + half * rot) / CREEP_S
    for key, opts in (("old", {}), ("cone", CONE_RAMP)):
        res = slip_test(sm, c3.ik.theta, w, s_p, tau, law="fixed", pose=pose_6d,
                        load=apply_wrench_6d, **opts)
        row[key] = (res.simulated / W, res.trigger)
    row["s"] = time.perf_counter() - t0
    return row


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True,
                              text=True, cwd=os.path.dirname(__file__)).stdout.strip()
    except OSError:
        return "(unknown)"


def run(names: str = NAMES) -> str:
    logged = {r["name"]: r for r in read_logs(LOG) if r["ok3"]}
    rows = []
    for n in names.split(","):
        rows.append(one(n, logged))
        print(n, f"{rows[-1]['s']:.0f} s", file=sys.stderr, flush=True)
    load = os.getloadavg()[1]
    out = ["# Weight ramps of the torque-limited YCB grasps (issue #27)", "",
           f"python {platform.python_version()}, numpy {np.__version__}, "
           f"{platform.machine()}, 2 cores shared with other jobs (load {load:.1f}, the "
           f"5-minute average); graspopt at {_commit()} (the run's HEAD, this script and "
           f"CONE_RAMP as committed with it); {sum(r['s'] for r in rows):.0f} s in all.",
           "", "Each grasp from `ycb3d.jsonl`'s logged plane (`ycb3d_shake.py "
           "--from-ycb3d`), executed with the report's commanded torques, the load along "
           "the weight at the centre of mass (mass 0.2 kg). Limited: a joint at the 3.5 N m "
           "limit. Actuator: the largest |MuJoCo actuator force - commanded torque| (N m) "
           "and the joints at their range's limit (MuJoCo's limit constraints) once settled. "
           "Forces: the largest |MuJoCo - model| contact-force component over the loads "
           "held still at 0, 0.5 and 0.9 of the prediction, as a share of the largest "
           "normal force; use at 0.9: the largest |f_t| / (mu f_n), model and MuJoCo. "
           "Creep: the object's motion per second held at 0.6 of the prediction (mm/s). "
           "Ramps: simulated / predicted multiple of the weight and the trigger, "
           "`ycb3d_shake.md`'s protocol (old: slip at 1 mm of motion, or a slide of 3 mm per "
           "predicted load) and `CONE_RAMP` (cone: slip where a fingertip's force reaches "
           "99 % of its friction cone, the motion checks at 5 mm and 30 mm per predicted "
           "load).", "",
           "| mesh | limited | predicted x W | actuator N m | joints at a limit | forces % | "
           "use at 0.9 model / sim | creep mm/s | old sim / pred | old trigger | cone sim / "
           "pred | cone trigger | s |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(
            f"| {r['name']} | {'yes' if r['limited'] else 'no'} | {r['pred']:.2f} | "
            f"{np.abs(r['act'] - r['tau']).max():.1e} | {r['limits']} | "
            f"{100 * r['force_err']:.1f} | {r['use_model']:.3f} / {r['use_sim']:.3f} | "
            f"{1e3 * r['creep']:.2f} | {r['old'][0] / r['pred']:.3f} | {r['old'][1]} | "
            f"{r['cone'][0] / r['pred']:.3f} | {r['cone'][1]} | {r['s']:.0f} |")
    lim = [r for r in rows if r["limited"]]
    within = lambda key, rs: sum(abs(r[key][0] / r["pred"] - 1) <= 0.10 for r in rs)  # noqa: E731
    out += ["", f"- within 10 % of the prediction: old protocol {within('old', rows)} / "
            f"{len(rows)}, cone {within('cone', rows)} / {len(rows)}; of the torque-limited "
            f"{len(lim)}: old {within('old', lim)}, cone {within('cone', lim)}",
            f"- MuJoCo's contact forces against the model's, loads held still: at most "
            f"{100 * max(r['force_err'] for r in rows):.1f} % of the largest normal force",
            f"- creep held at 0.6 of the prediction: torque-limited median "
            f"{1e3 * np.median([r['creep'] for r in lim]):.2f} mm/s, the others median "
            f"{1e3 * np.median([r['creep'] for r in rows if not r['limited']] or [np.nan]):.3f}"
            f" mm/s"]
    return "\n".join(out)


if __name__ == "__main__":
    raise SystemExit(script_main(__doc__, run, [
        ("--names", {"default": NAMES, "help": "comma-separated YCB names"})]))
