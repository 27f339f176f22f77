"""Checks of the hands' weight-ramp misses (issue 29): each suspected cause switched off in
MuJoCo or in the model, the same ramp run again, side by side.

1. MuJoCo's range-limit stiffness (:func:`graspopt.sim.hand_scene.limit_stiffness`) on a
   constructed single finger joint pushed into its limit by a motor: torque over the
   penetration at rest against the value computed from ``solreflimit``,
   ``solimplimit`` and ``dof_invweight0``.
2. Per (hand, mesh, torques) pair: the mesh route (``go.grasp_mesh(mesh, hand=h,
   max_planes=3)``), the torques (``shake``: :func:`graspopt.sim.hand_servo.shake_torques`,
   the report's where none fits; ``report``), the servo model's multiples (free of the
   range limits, with MuJoCo's soft limits as one-sided springs: the prediction, with the
   limit joints locked), then the cone-protocol weight ramp
   (:func:`graspopt.sim.hand_mesh_ramp.hand_mesh_ramp`) under MuJoCo variants: ``base``
   (the scene as built), ``limit off`` (the joints resting on a limit unlimited in MuJoCo,
   against the model free of the limit), ``stiff contacts`` (every geom's ``solref``
   0.001 s, the step 0.5 ms), ``slow ramp`` (the slow phase at a fifth of the rate),
   ``noslip 200`` (``noslip_iterations`` 200, ``noslip_tolerance`` 1e-12),
   ``impratio 1000``, and ``placement`` (the servo's reference put back at the placement
   after each settling instead of the settled pose, ``reference="placement"``), and
   ``model`` (the settled pose less the model's own joint deflection under the weight,
   kept, ``reference="model"``). Printed
   per variant: the simulated and predicted multiples, the
   error, the trigger, the second settling's motion (creep) and the flags.
3. Per pair, MuJoCo's fingertip contacts as the ramp starts (the grasp settled as the
   ramp settles it, :func:`graspopt.sim.hand_mesh_ramp._tip_frames`: force-weighted
   per fingertip) against the route's: each tip's offset (mm) and normal's angle (deg),
   and the servo model (with MuJoCo's soft limits) on MuJoCo's points and normals, on
   its normals alone and on its points alone.

Run: ``PYTHONPATH=. nice python benchmarks/hand_ramp_checks.py >
benchmarks/results/hand_ramp_checks.md`` (committed).
"""

from __future__ import annotations

import argparse
import time
from types import SimpleNamespace

import numpy as np
from hand_pair import route_pair

from graspopt.sim.hand_mesh import simulate_hand_mesh
from graspopt.sim.hand_mesh_ramp import LIMIT_TOL, WEIGHT_DOWN, hand_mesh_ramp, servo_ramp_scale
from graspopt.sim.hand_scene import limit_stiffness
from graspopt.sim.hand_servo import limit_springs
from graspopt.sim.shake import G

#: (hand, mesh, torques, variants): the misses of ``hands_ycb.md`` and their suspects (with
#: the two left unexplained at 570cc3d, barrett's soup can and robotiq3f's sugar box, the
#: soup can under the report's torques, and the Allegro-like potted meat can's creep).
CASES = (
    ("barrett", "003_cracker_box", "shake", ("base", "limit off", "stiff contacts",
                                              "slow ramp")),
    ("parallel_jaw", "009_gelatin_box", "shake", ("base", "placement", "model")),
    ("barrett", "004_sugar_box", "report", ("base", "placement", "model")),
    ("allegro", "009_gelatin_box", "report", ("base", "noslip 200", "impratio 1000",
                                              "placement")),
    ("allegro", "004_sugar_box", "report", ("base", "noslip 200", "placement", "model")),
    ("allegro", "004_sugar_box", "shake", ("base", "placement", "model")),
    ("allegro", "010_potted_meat_can", "shake", ("base", "placement", "model")),
    ("barrett", "005_tomato_soup_can", "shake", ("base",)),
    ("barrett", "005_tomato_soup_can", "report", ("base",)),
    ("robotiq3f", "004_sugar_box", "shake", ("base",)),
)


def _contacts(sc, g, tau, hand, pl, mass, com, ls) -> None:
    """MuJoCo's fingertip contacts as the ramp starts against the route's, and the
    model's multiple on them, on their normals alone and on their points alone."""
    import dataclasses

    import mujoco

    from graspopt.sim.hand_mesh_ramp import _Settled, _tip_frames

    w = mass * G
    d = _Settled(sc, g, tau, w * WEIGHT_DOWN).data()
    for _ in range(int(round(0.3 / sc.model.opt.timestep))):  # slip_test's settling
        mujoco.mj_step(sc.model, d)
    t = _tip_frames(sc, d, g)
    if not np.all(t["ok"]):
        print(f"MuJoCo's contacts as the ramp starts: fingertips {np.flatnonzero(~t['ok'])} "
              "touch nothing")
        return
    off = np.linalg.norm(t["points"] - g.points, axis=1) * 1e3
    ang = np.degrees(np.arccos(np.clip(np.sum(t["normals"] * g.normals, axis=1), -1, 1)))
    mult = {}
    for lab, kw in (("points and normals", {"points": t["points"], "normals": t["normals"]}),
                    ("normals alone", {"normals": t["normals"]}),
                    ("points alone", {"points": t["points"]})):
        gg = dataclasses.replace(g, **kw)
        mult[lab] = 1 + servo_ramp_scale(hand, pl, gg, tau, WEIGHT_DOWN, mass, com,
                                         limits=ls) / w
    print(f"MuJoCo's contacts as the ramp starts: offsets {np.round(off, 2).tolist()} mm, "
          f"normals {np.round(ang, 2).tolist()} deg off the route's; the model on them "
          + ", ".join(f"({k}) {v:.4g}" for k, v in mult.items()) + " weights")


def single_joint(kind: str, tc: float, zeta: float, dmax: float, mass: float) -> tuple:
    """A hinge or slide with a motor pushing it 10 mrad (10 mm) into its upper limit:
    (computed stiffness, MuJoCo's torque over penetration at rest)."""
    import mujoco

    xml = f"""<mujoco><compiler angle="radian"/>
    <option timestep="0.001" gravity="0 0 0" integrator="implicitfast"/>
    <worldbody><body><joint name="j" type="{kind}" axis="0 0 1" range="-0.5 0.3"
     solreflimit="{tc} {zeta}" solimplimit="0.9 {dmax} 0.001 0.5 2" damping="0.01"/>
    <geom type="capsule" fromto="0 0 0 0.05 0 0" size="0.008" mass="{mass}"/></body>
    </worldbody><actuator><motor joint="j"/></actuator></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    k = float(limit_stiffness(SimpleNamespace(model=m, joint_dof=np.array([0])))[0])
    d = mujoco.MjData(m)
    d.qpos[0] = 0.3
    d.ctrl[0] = 0.01 * k
    for _ in range(4000):
        mujoco.mj_step(m, d)
    return k, d.ctrl[0] / (d.qpos[0] - 0.3)


def _variant(scene, name: str, side: np.ndarray) -> dict:
    """Switch the variant on in the scene's model; returns the slip options and an undo."""
    M = scene.model
    saved = {"limited": M.jnt_limited.copy(), "solref": M.geom_solref.copy(),
             "dt": M.opt.timestep, "ns": M.opt.noslip_iterations,
             "nt": M.opt.noslip_tolerance, "imp": M.opt.impratio}
    opts = {"reference": name} if name in ("placement", "model") else {}
    if name == "limit off":
        M.jnt_limited[M.dof_jntid[scene.joint_dof][side != 0]] = 0
    elif name == "stiff contacts":
        M.geom_solref[:, 0] = 0.001
        M.opt.timestep = 0.0005
    elif name == "slow ramp":
        opts = {"slow_rate": 0.05}
    elif name == "noslip 200":
        M.opt.noslip_iterations, M.opt.noslip_tolerance = 200, 1e-12
    elif name == "impratio 1000":
        M.opt.impratio = 1000.0

    def undo() -> None:
        M.jnt_limited[:], M.geom_solref[:] = saved["limited"], saved["solref"]
        M.opt.timestep, M.opt.noslip_iterations = saved["dt"], saved["ns"]
        M.opt.noslip_tolerance, M.opt.impratio = saved["nt"], saved["imp"]

    return {"opts": opts, "undo": undo}


# size: one pair's route, torques, model multiples and its variants' ramps, printed
def one(hand_name: str, mesh_name: str, which: str, variants: tuple) -> None:
    t0 = time.perf_counter()
    p = route_pair(hand_name, mesh_name, f"{hand_name} on {mesh_name}, {which} torques")
    if p is None:
        return
    m, hand, pl, g, mass, com = p.m, p.hand, p.placement, p.grasp, p.mass, p.com
    tau = p.torques
    if which == "shake":
        st = p.st
        tau = st.torques if st.feasible else tau
        which = which if st.feasible else "report (no shake squeeze fits)"
    out = simulate_hand_mesh(hand, pl, m, g, tau, mass=mass, shake=False)
    print(f"torques: {which} {np.round(tau, 3).tolist()}")
    if not out.success:
        print(f"not simulated: {out.message}\n```\n")
        return
    sc = out.objects["scene"]
    kl = limit_stiffness(sc)
    ls = limit_springs(hand, pl, kl, LIMIT_TOL)
    w = mass * G
    at = np.flatnonzero(ls.side)
    print(f"servo k_p {np.round(sc.kp, 3).tolist()}; MuJoCo's limit stiffness "
          f"{np.round(kl, 3).tolist()}; joints resting on a limit "
          f"{[hand.joint_names[j] for j in at]}")
    free = 1 + servo_ramp_scale(hand, pl, g, tau, WEIGHT_DOWN, mass, com) / w
    soft = 1 + servo_ramp_scale(hand, pl, g, tau, WEIGHT_DOWN, mass, com, limits=ls) / w
    lock = 1 + servo_ramp_scale(hand, pl, g, tau, WEIGHT_DOWN, mass, com,
                                locked=ls.side != 0) / w
    print(f"the model's multiples: free of the limits {free:.4g}, with MuJoCo's soft "
          f"limits {soft:.4g} (the prediction), locked {lock:.4g} weights")
    _contacts(sc, g, tau, hand, pl, mass, com, ls)
    for v in variants:
        var = _variant(sc, v, ls.side)
        try:
            x = hand_mesh_ramp(sc, g, tau, tip_depth=out.geometry["tip_depth"],
                               **var["opts"])
        finally:
            var["undo"]()
        ref = (f"; against the model free of the limit {free:.4g}: "
               f"{(x.held_to if x.censored else x.simulated) / free - 1:+.1%}"
               if v == "limit off" else "")
        print(f"{v}: {x.describe()}; second settling {x.slip.settled_motion * 1e3:.3g} mm"
              f"{ref}" + "".join(f"; flag: {fl}" for fl in x.flags))
    print(f"{time.perf_counter() - t0:.0f} s\n```\n")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", default="", help="indices into CASES (default all)")
    a = ap.parse_args(argv)
    print("# Checks of the hands' weight-ramp misses (benchmarks/hand_ramp_checks.py)\n")
    print("## MuJoCo's range-limit stiffness on a single joint pushed into its limit\n")
    print("| joint | solreflimit | d_max | mass (kg) | computed (N m/rad; N/m) | MuJoCo "
          "at rest | ratio |")
    print("|---|---|---|---|---|---|---|")
    for kind, tc, zeta, dmax, mass in (("hinge", 0.02, 1.0, 0.95, 0.05),
                                       ("hinge", 0.005, 0.7, 0.99, 0.2),
                                       ("slide", 0.02, 1.0, 0.95, 0.05),
                                       ("slide", 0.01, 1.5, 0.9, 0.1)):
        k, sim = single_joint(kind, tc, zeta, dmax, mass)
        print(f"| {kind} | {tc} {zeta} | {dmax} | {mass} | {k:.5g} | {sim:.5g} | "
              f"{sim / k:.5f} |")
    print()
    idx = [int(i) for i in a.cases.split(",") if i] or range(len(CASES))
    for i in idx:
        one(*CASES[i])


if __name__ == "__main__":
    main()
