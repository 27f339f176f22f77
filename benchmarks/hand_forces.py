"""Any hand through the force calls: one-shot distribute_forces per bundled hand, beside the
MDH, and its agreement with an independent LP.

For each bundled MJCF hand (graspopt/data/hands/*.xml) and configurations drawn uniformly
in the middle 40 % of the joint ranges: three of its fingertips (the first three fingers)
squeeze towards their middle in the plane through them, turned onto the grasp plane
``z = 0`` by a random rigid motion; a random wrench about the contacts' centroid scaled
to 15 % of the weakest joint's limit over the largest entry of the torque map (N).
Per configuration: the one-shot time of ``distribute_forces(grasp, w, hand, placement,
method="lp")`` (a fresh grasp each call: model, build and solve; the best of 5,
the machine being shared), and
the same problem written here from the contact Jacobian by central finite differences of
the MJCF's forward kinematics (``fingertips``, ``tip_frames``) and solved by scipy's
linprog (HiGHS): the relative difference of the two minimum squeezes, and whether both
agree on feasibility. The MDH's row: the same call with its exact IK solution (the grasp
made by the MDH at joints in the middle of their ranges), its reference written from its
``jacobians`` and its ``f_max`` off (the reference's limits are the torques'). Also the
mesh-contact call ``distribute_forces_mesh(g, w, hand=, ik=)`` on the same contacts as
3-D points (one-shot).

Run: ``python benchmarks/hand_forces.py [--configs 8] [--out FILE]``.
"""

from __future__ import annotations

import os
import platform
import statistics
import time

import mujoco
import numpy as np
from common import script_main
from scipy.optimize import linprog

import graspopt as go
from graspopt.contacts.contacts3d import Grasp3D
from graspopt.forces import distribute_forces_mesh
from graspopt.hand import Placement
from graspopt.hand.mjcf import BUNDLED

MU = 0.6


def _config(hand, rng):
    """(grasp, placement, FD Jacobians (3, 3, n), R) of one configuration."""
    lo, hi = hand.joint_range.T
    q = lo + (hi - lo) * rng.uniform(0.3, 0.7, hand.n_joints)
    fingers = tuple(range(min(3, hand.n_fingers)))
    c = hand.fingertips(q)[list(fingers)]
    mid = c.mean(axis=0)
    e1 = (c[1] - c[0]) / np.linalg.norm(c[1] - c[0])
    e3 = np.cross(e1, [0.0, 0.0, 1.0]) if len(c) == 2 else np.cross(c[1] - c[0], c[2] - c[0])
    e3 /= np.linalg.norm(e3)
    phi = rng.uniform(-np.pi, np.pi)
    Rz = np.array([[np.cos(phi), -np.sin(phi), 0], [np.sin(phi), np.cos(phi), 0], [0, 0, 1]])
    R = Rz @ np.vstack([e1, np.cross(e3, e1), e3])
    t = -R @ mid + np.r_[rng.normal(size=2) * 0.3, 0.0]
    n_hand = (mid - c) / np.linalg.norm(mid - c, axis=1)[:, None]
    p_hand = c + hand.tip_radii[list(fingers), None] * n_hand
    p, n = p_hand @ R.T + t, n_hand @ R.T
    grasp = go.Grasp(p[:, :2], n[:, :2], mu=MU)
    pl = Placement(q, R, t, fingers, 0.0, (), float("nan"), True, "")
    fr0 = hand.tip_frames(q)[list(fingers)]
    local = [fr0[j].T @ (p_hand[j] - c[j]) for j in range(len(c))]
    J = np.zeros((len(c), 3, hand.n_joints))
    for i in range(hand.n_joints):
        e = np.zeros(hand.n_joints)
        e[i] = 1e-6
        for j, f in enumerate(fingers):
            up = hand.fingertips(q + e)[f] + hand.tip_frames(q + e)[f] @ local[j]
            dn = hand.fingertips(q - e)[f] + hand.tip_frames(q - e)[f] @ local[j]
            J[j, :, i] = (up - dn) / 2e-6
    return grasp, pl, J, R


def _reference(grasp, T, tau, w):
    """min sum f_n s.t. G x = -w (about the origin), friction, f_n >= 0, |T x| <= tau."""
    k = grasp.k
    tang = np.c_[-grasp.normals[:, 1], grasp.normals[:, 0]]
    G, F = np.zeros((3, 2 * k)), np.zeros((2 * k, 2 * k))
    for j in range(k):
        for c, d in enumerate((grasp.normals[j], tang[j])):
            G[:2, 2 * j + c] = d
            G[2, 2 * j + c] = grasp.points[j, 0] * d[1] - grasp.points[j, 1] * d[0]
        F[2 * j, [2 * j, 2 * j + 1]] = [-MU, 1.0]
        F[2 * j + 1, [2 * j, 2 * j + 1]] = [-MU, -1.0]
    cost = np.zeros(2 * k)
    cost[0::2] = 1.0
    r = linprog(cost, A_ub=np.vstack([F, T, -T]), b_ub=np.r_[np.zeros(2 * k), tau, tau],
                A_eq=G, b_eq=-w, method="highs",
                bounds=[(0, None) if i % 2 == 0 else (None, None) for i in range(2 * k)])
    return r.fun if r.status == 0 else None


def _about_origin(grasp, w_c):
    """A wrench (3,) given about the contacts' centroid, about the object origin."""
    c = grasp.points.mean(axis=0)
    return np.r_[w_c[:2], w_c[2] + c[0] * w_c[1] - c[1] * w_c[0]]


def _torque_map(grasp, J, R):
    tang = np.c_[-grasp.normals[:, 1], grasp.normals[:, 0]]
    T = np.zeros((J.shape[2], 2 * grasp.k))
    for j in range(grasp.k):
        for c, d in enumerate((grasp.normals[j], tang[j])):
            T[:, 2 * j + c] = J[j].T @ (R.T @ np.r_[d, 0.0])
    return T


def _one(grasp, w, hand, ik, reps=5, **limits):
    """The best one-shot time (s) of ``reps`` calls, each on a fresh grasp (no cached
    problem; the best: the machine is shared), and the answer."""
    ts = []
    for _ in range(reps):
        g = go.Grasp(grasp.points, grasp.normals, mu=MU)
        t0 = time.perf_counter()
        d = go.distribute_forces(g, w, hand, ik, method="lp", **limits)
        ts.append(time.perf_counter() - t0)
    return min(ts), d


def _row(name, shape, items):
    """items: (time s, mesh time s or None, objective, reference or None, feasible)."""
    both = [(o, r) for _, _, o, r, f in items if f and r is not None]
    agree = sum((r is None) == (not f) for _, _, _, r, f in items)
    rel = max((abs(o - r) / max(abs(r), 1e-9) for o, r in both), default=float("nan"))
    tm = [m for _, m, *_ in items if m is not None]
    return (f"| {name} | {shape} | {statistics.median(t for t, *_ in items) * 1e3:.2f} "
            f"| {statistics.median(tm) * 1e3 if tm else float('nan'):.2f} "
            f"| {agree}/{len(items)} | {len(both)} | {rel:.1e} |")


def _mdh_items(configs, rng):
    mdh = go.MDH.thesis()
    items = []
    for _ in range(configs):
        th = rng.uniform(2.2, 2.6, 3)
        al = rng.uniform(-0.2, 0.2, 3)
        g = go.Grasp(mdh.contact_points(th, al), mdh.contact_normals(th, al), mu=MU)
        ik = go.solve_ik(mdh, g)[0]
        J = mdh.jacobians(ik.theta, ik.alpha)  # (3, 2) palm frame, finger i on labeling[i]
        T = np.zeros((3, 6))
        tang = np.c_[-g.normals[:, 1], g.normals[:, 0]]
        for i, j in enumerate(ik.labeling):
            for c, d in enumerate((g.normals[j], tang[j])):
                T[i, 2 * j + c] = J[i] @ (ik.rotation.T @ d)
        w = _about_origin(g, rng.normal(size=3) * np.r_[1.0, 1.0, 0.02] * 0.15
                          * mdh.torque_limit / np.abs(T).max())
        t, d = _one(g, w, mdh, ik, f_max=np.inf)  # the reference's limits: torques only
        ref = _reference(g, T, np.full(3, mdh.torque_limit), w)
        items.append((t, None, d.objective, ref, d.feasible))
    return items


def run(configs: int) -> str:
    out = ["# Any hand through the force calls: one-shot distribute_forces and its reference",
           "", f"python {platform.python_version()}, numpy {np.__version__}, mujoco "
           f"{mujoco.__version__}, {platform.machine()}, 2 cores shared (load average "
           f"{os.getloadavg()[0]:.1f}); {configs} configurations per hand, method 'lp', the "
           "default solver; times: the median over the configurations of each one's best of "
           "5 one-shot calls.", "",
           "| hand | fingers used x joints | distribute_forces one-shot (ms) "
           "| distribute_forces_mesh one-shot (ms) | feasibility agrees "
           "| both feasible | largest relative squeeze difference |",
           "|---|---|---|---|---|---|---|"]
    rng = np.random.default_rng(29)
    for name in BUNDLED:
        hand = go.load_hand(name)
        items = []
        for _ in range(configs):
            grasp, pl, J, R = _config(hand, rng)
            T = _torque_map(grasp, J, R)
            w = _about_origin(grasp, rng.normal(size=3) * np.r_[1.0, 1.0, 0.02] * 0.15
                              * float(hand.torque_limits.min()) / np.abs(T).max())
            go.distribute_forces(grasp, w, hand, pl, method="lp")  # warm: imports, first use
            t, d = _one(grasp, w, hand, pl)
            g3 = Grasp3D(np.c_[grasp.points, np.zeros(grasp.k)],
                         np.c_[grasp.normals, np.zeros(grasp.k)], MU)
            tm = []
            for _ in range(5):
                t0 = time.perf_counter()
                distribute_forces_mesh(g3, np.r_[w[:2], 0.0, 0.0, 0.0, w[2]], hand=hand, ik=pl)
                tm.append(time.perf_counter() - t0)
            tm = min(tm)
            items.append((t, tm, d.objective, _reference(grasp, T, hand.torque_limits, w),
                          d.feasible))
        out.append(_row(name, f"{len(pl.fingers)} x {hand.n_joints}", items))
    out.append(_row("mdh (exact IK)", "3 x 3", _mdh_items(configs, rng)))
    out += ["", "one-shot: a fresh Grasp per call (force model, the placement's check, the "
            "Jacobians, build and solve; no cached problem). The reference is the test's "
            "LP: the Jacobian by central differences of the MJCF's forward kinematics at a "
            "point fixed to each fingertip (the MDH's from its own jacobians), the grasp map "
            "about the object origin, scipy's linprog; the relative difference is of the "
            "minimum squeezes (N) where both are feasible."]
    return "\n".join(out)


if __name__ == "__main__":
    raise SystemExit(script_main(__doc__, run, [("--configs", {"type": int, "default": 8})]))
