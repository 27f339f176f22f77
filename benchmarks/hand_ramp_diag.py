"""Per-load diagnosis of a hand's weight ramp on a YCB mesh: MuJoCo's contact forces against
the servo model's, the two slip protocols side by side.

For one (hand, mesh) pair: the hand's mesh route (``go.grasp_mesh(mesh, hand=h)``), the
shake's commanded torques (:func:`graspopt.sim.hand_servo.shake_torques`, as
``go.simulate(..., torques="shake")``), the servo model's predicted load ``s_p``
(:func:`graspopt.sim.hand_mesh_ramp.servo_ramp_scale`), then the grasp settled as the
ramp settles it (welded under the weight, then free for 0.3 s) and the load along the
weight held still at shares of ``s_p`` for 0.3 s each, a staircase. Printed per step: each
fingertip's MuJoCo normal force and cone use ``|f_t| / (mu f_n)`` beside the servo model's
at that load, the contacts other than the fingertips', the object's motion from the
settled pose and its rate over the step's last 0.1 s (creep), and the model's predicted
motion. Then the ramp by the sim layer's default protocol
(:data:`graspopt.sim.slip.SLIP_DEFAULTS`) and by :data:`graspopt.sim.slip.CONE_RAMP` (the
MDH's), each as :func:`graspopt.sim.hand_mesh_ramp.hand_mesh_ramp` runs it.

Run: ``PYTHONPATH=. nice python benchmarks/hand_ramp_diag.py --pairs
barrett:003_cracker_box,barrett:006_mustard_bottle,allegro:009_gelatin_box,allegro:004_sugar_box
> benchmarks/results/hand_ramp_diag.md`` (committed).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from hand_pair import route_pair

from graspopt.sim.hand_mesh import simulate_hand_mesh
from graspopt.sim.hand_mesh_ramp import WEIGHT_DOWN, hand_mesh_ramp, servo_ramp_scale
from graspopt.sim.hand_run import settle_grasp
from graspopt.sim.hand_servo import servo_forces
from graspopt.sim.run import contacts
from graspopt.sim.shake import G
from graspopt.sim.slip import CONE_RAMP, SLIP_DEFAULTS

SHARES = (0.0, 0.25, 0.5, 0.75, 0.9, 1.0, 1.1, 1.25, 1.5)
HOLD = 0.3  # s per step


def _v(a) -> str:
    return "(" + ", ".join(f"{float(x):.3g}" for x in np.ravel(a)) + ")"


def _tips(scene, d, k: int) -> np.ndarray:
    """Per placed finger: summed normal force (N), tangential (N), cone use, count."""
    fi = list(scene.placement.fingers)
    out = np.zeros((k, 4))
    for c in contacts(scene, d):
        if c["kind"] == "tip-object" and c["finger"] in fi:
            j = fi.index(c["finger"])
            out[j] += [c["force"], c["tangential"], 0.0, 1]
            mu = c["mu"]
    out[:, 2] = out[:, 1] / np.maximum(mu * out[:, 0], 1e-12) if out[:, 3].any() else 0.0
    return out


def _pose(scene, d) -> np.ndarray:
    from graspopt.sim.mesh3d import pose_6d

    return pose_6d(scene, d)


def _moved(p, p0, half) -> float:
    from scipy.spatial.transform import Rotation

    rel = Rotation.from_rotvec(p[3:]) * Rotation.from_rotvec(p0[3:]).inv()
    return float(np.linalg.norm(p[:3] - p0[:3]) + half * rel.magnitude())


# size: one pair's report, its staircase and its two ramps, printed in turn
def one(hand_name: str, mesh_name: str) -> None:
    import mujoco

    from graspopt.sim.mesh3d import apply_wrench_6d

    t0 = time.perf_counter()
    p = route_pair(hand_name, mesh_name, f"{hand_name} on {mesh_name}")
    if p is None:
        return
    m, hand, pl, g, mass, com, st = p.m, p.hand, p.placement, p.grasp, p.mass, p.com, p.st
    tau = st.torques if st.feasible else p.torques
    print(f"torques: {'shake' if st.feasible else 'report (no shake squeeze)'} "
          f"{np.round(tau, 3).tolist()}, limits {np.round(hand.torque_limits, 3).tolist()}")
    out = simulate_hand_mesh(hand, pl, m, g, tau, mass=mass, shake=False)
    if not out.success:
        print(f"not simulated: {out.message}\n```\n")
        return
    scene = out.objects["scene"]
    w = mass * G
    s_p = servo_ramp_scale(hand, pl, g, tau, WEIGHT_DOWN, mass, com)
    print(f"tips start in the pieces (mm): {_v(out.geometry['tip_depth'] * 1e3)}; "
          f"predicted {1 + s_p / w:.4g} weights (s_p {s_p:.4g} N)")
    d, _ = settle_grasp(scene, g, tau, weld=True, weight=w * WEIGHT_DOWN)
    dt = scene.model.opt.timestep
    p_a = _pose(scene, d)
    for _ in range(int(round(0.3 / dt))):
        mujoco.mj_step(scene.model, d)
    scene.hold(scene.hand_q(d))
    p0 = _pose(scene, d)
    half = 0.5 * scene.obj.size
    print(f"second settling: moved {_moved(p0, p_a, half) * 1e3:.3g} mm")
    base = np.r_[w * WEIGHT_DOWN, np.cross(com, w * WEIGHT_DOWN)]
    dvec = np.r_[WEIGHT_DOWN, np.cross(com, WEIGHT_DOWN)]
    loads = base[None] + np.outer(np.asarray(SHARES) * s_p, dvec)
    sv = servo_forces(hand, pl, g.points, g.normals, g.mu, tau, loads)
    for i, sh in enumerate(SHARES):
        apply_wrench_6d(scene, d, loads[i])
        n = int(round(HOLD / dt))
        p_b = None
        for k in range(n):
            mujoco.mj_step(scene.model, d)
            if k == n - 101:
                p_b = _pose(scene, d)
        p = _pose(scene, d)
        tf = _tips(scene, d, g.k)
        ftm = np.linalg.norm(sv.forces[i] - sv.normal[i][:, None] * g.normals, axis=1)
        use_m = ftm / (g.mu * np.maximum(sv.normal[i], 1e-12))
        oth = [(c["kind"], round(c["force"], 3)) for c in contacts(scene, d)
               if c["kind"] != "tip-object" and c["force"] > 0]
        mot = sv.motion[i]
        lim = [j for j in range(d.nefc)
               if d.efc_type[j] == mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT]
        act = np.asarray(d.actuator_force, dtype=float)
        print(f"{sh:.2f} s_p ({1 + sh * s_p / w:.3g} W): moved {_moved(p, p0, half) * 1e3:.3g}"
              f" mm, creep {_moved(p, p_b, half) / 0.1 * 1e3:.3g} mm/s | MuJoCo fn "
              f"{_v(tf[:, 0])} use {_v(tf[:, 2])} n {tf[:, 3].astype(int).tolist()} | model fn "
              f"{_v(sv.normal[i])} use {_v(use_m)} held {bool(sv.held[i])} sliding "
              f"{list(sv.sliding[i])} motion {np.linalg.norm(mot[:3]) * 1e3:.3g} mm "
              f"{np.degrees(np.linalg.norm(mot[3:])):.3g} deg | others {oth[:4]} | joint "
              f"limits on {len(lim)} | MuJoCo torque - model's max "
              f"{np.max(np.abs(act - sv.torques[i])):.3g} N m (joint "
              f"{int(np.argmax(np.abs(act - sv.torques[i])))})")
    old = {k: SLIP_DEFAULTS[k] for k in CONE_RAMP}
    s_h = servo_ramp_scale(hand, pl, g, tau, WEIGHT_DOWN, mass, com, criterion="held")
    print(f"the model's multiples: first contact at its cone {1 + s_p / w:.4g} (the "
          f"prediction), with sliding contacts {1 + s_h / w:.4g}")
    for lab, opts in (("motion threshold, SLIP_DEFAULTS", old), ("CONE_RAMP, the MDH's", {})):
        x = hand_mesh_ramp(scene, g, tau, tip_depth=out.geometry["tip_depth"], **opts)
        print(f"ramp ({lab}): simulated {x.simulated:.4g} / predicted {x.predicted:.4g} "
              f"weights ({x.error:+.1%}, {x.trigger})" + "".join(f"; flag: {f}" for f in x.flags))
        lj = (x.diagnosis or {}).get("limit_joints") or []
    if lj:  # the cause checked: the same ramp with those joints' range limits off
        ids = [mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_JOINT, f"hand/{j}")
               for j in lj]
        saved = scene.model.jnt_limited[ids].copy()
        scene.model.jnt_limited[ids] = 0
        try:
            x = hand_mesh_ramp(scene, g, tau, tip_depth=out.geometry["tip_depth"])
        finally:
            scene.model.jnt_limited[ids] = saved
        print(f"ramp (CONE_RAMP) with {lj}'s range limits off in MuJoCo: simulated "
              f"{x.simulated:.4g} / predicted {x.predicted:.4g} weights ({x.error:+.1%}, "
              f"{x.trigger})")
    print(f"{time.perf_counter() - t0:.0f} s\n```\n")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pairs", default="barrett:003_cracker_box")
    a = ap.parse_args(argv)
    print("# Weight ramps of hands on YCB meshes, load by load (benchmarks/hand_ramp_diag.py)")
    print()
    for p in a.pairs.split(","):
        h, n = p.split(":")
        one(h, n)


if __name__ == "__main__":
    main()
