"""The parallel jaw's soft pads in MuJoCo: the torsion that makes a squeezed box turn about
the line between the jaws, against the soft-finger bound graspopt reads from the MJCF.

The jaw (``graspopt/data/hands/parallel_jaw.xml``: pads ``condim="4"``, torsion length
``rho = friction[1] / friction[0]`` = 4.5 mm) squeezes a 40 mm prism in its scene
(:func:`graspopt.sim.hand_scene.build_hand_scene`: the scene's friction ``mu`` on every
contact, the pads' torsional coefficient ``mu * rho``, elliptic cones), gravity off; after
0.3 s of settling a torque about the line between the pads is applied to the object for
1 s, bisected (to 0.05 %) between the largest held (turned less than 1 deg) and the
smallest that turns it. The prediction is the two pads' soft-finger bound
``2 mu rho f_n`` with ``f_n`` MuJoCo's settled normal force per pad (the analysis's cone
``|(f_t, m_n / rho)| <= mu f_n`` with no tangential load), side by side per squeeze and
friction; the ratio is simulated over predicted.

Run: ``PYTHONPATH=. nice python benchmarks/soft_pad_torsion.py [--out FILE]``
(committed: ``results/soft_pad_torsion.md``).
"""

from __future__ import annotations

import platform
import sys
import time

import numpy as np
from common import script_main

import graspopt as go
from graspopt.geometry import Object2D
from graspopt.hand import Placement
from graspopt.sim.hand_scene import build_hand_scene

SQUEEZES = (5.0, 10.0, 20.0)
MUS = (0.5, 0.8)
SETTLE, HOLD = 300, 1000  # steps of 1 ms


def _scene(mu: float):
    import mujoco

    jaw = go.load_hand("parallel_jaw")
    q = np.array([0.02, 0.02])
    c = jaw.fingertips(q)
    R = np.array([[0.0, 1, 0], [0, 0, 1], [1, 0, 0]])  # hand y, z, x -> object x, y, z
    pl = Placement(q, R, -R @ c.mean(axis=0), (0, 1), 0.0, (), float("nan"), True, "")
    half = 0.02 + 1e-4
    box = Object2D(np.array([[-half, -0.03], [half, -0.03], [half, 0.03], [-half, 0.03]]))
    sc = build_hand_scene(jaw, pl, box, mu=mu, thickness=0.04)
    return sc, mujoco.mj_name2id(sc.model, mujoco.mjtObj.mjOBJ_BODY, "object"), jaw


def _turns(sc, ob: int, squeeze: float, torque: float) -> tuple[bool, float]:
    """Whether ``torque`` (N m about the object's x, the pads' line) turns the object by
    1 deg or more within the hold, and the settled normal force per pad (N)."""
    import mujoco

    m, d = sc.model, sc.data()
    d.ctrl[:] = -squeeze
    for _ in range(SETTLE):
        mujoco.mj_step(m, d)
    f = np.zeros(6)
    fn = []
    for i in range(d.ncon):
        mujoco.mj_contactForce(m, d, i, f)
        fn.append(f[0])
    q0 = d.xquat[ob].copy()
    d.xfrc_applied[ob, 3] = torque
    for _ in range(HOLD):
        mujoco.mj_step(m, d)
    ang = 2 * np.degrees(np.arccos(min(1.0, abs(float(np.dot(q0, d.xquat[ob]))))))
    return ang >= 1.0, float(np.mean(fn))


def run() -> str:
    import mujoco

    t0 = time.perf_counter()
    lines = ["# The parallel jaw's soft pads: MuJoCo's slip torque about the pads' line "
             "against 2 mu rho f_n (benchmarks/soft_pad_torsion.py)", "",
             f"python {sys.version.split()[0]}, mujoco {mujoco.__version__}, "
             f"{platform.machine()}, run with nice on 2 shared cores.", ""]
    rows = []
    for mu in MUS:
        sc, ob, jaw = _scene(mu)
        rho = jaw.torsion_radius
        for sq in SQUEEZES:
            fn = _turns(sc, ob, sq, 0.0)[1]
            pred = 2 * mu * rho * fn
            lo, hi = 0.5 * pred, 1.5 * pred
            assert not _turns(sc, ob, sq, lo)[0] and _turns(sc, ob, sq, hi)[0]
            while hi - lo > 0.0005 * pred:
                mid = 0.5 * (lo + hi)
                if _turns(sc, ob, sq, mid)[0]:
                    hi = mid
                else:
                    lo = mid
            sim = 0.5 * (lo + hi)
            rows.append((mu, rho, sq, fn, pred, sim, sim / pred))
    lines += ["| mu | rho (mm) | commanded squeeze (N) | settled f_n per pad (N) | "
              "predicted 2 mu rho f_n (N m) | simulated slip torque (N m) | simulated / "
              "predicted |", "|---|---|---|---|---|---|---|"]
    lines += [f"| {mu:g} | {rho * 1e3:.3g} | {sq:g} | {fn:.4g} | {p:.4g} | {s:.4g} | "
              f"{r:.4f} |" for mu, rho, sq, fn, p, s, r in rows]
    ratios = np.array([r[-1] for r in rows])
    lines += ["", f"Median simulated / predicted {np.median(ratios):.4f} (range "
              f"{ratios.min():.4f} to {ratios.max():.4f}) over {len(rows)} cases; the "
              "simulated value is the middle of the last bracket (0.05 % of the prediction "
              "wide), so a ratio within 1 +- 0.0005 is the prediction itself.", "",
              f"Whole run {time.perf_counter() - t0:.0f} s."]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(script_main(__doc__, run))
