"""Experiments on a grasp: geometry checks, execution of the task, slip along directions.

:func:`geometry_check` places the hand at the IK configuration (object
fixed) and lists every place a fingertip or link is within ``margin`` of
the object: the intended contacts (against the predicted points), second
touches of a fingertip, link collisions, fingertips touching each other.
:func:`execute` follows the planned path to the pre-grasp configuration
(kinematically, checking the swept configurations for contact), closes the
fingers with the chosen torques while the object rests on a support (a
weld), removes the support and applies the task (gravity in the object
frame, the planned acceleration as a d'Alembert force), and says whether
the object stays. :func:`slip_tests` ramps loads along wrench directions
(:mod:`graspopt.sim.slip`) and compares with the predictions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..contacts import Grasp
from ..forces import Task, force_model
from ..geometry import Object2D
from ..hand import MDH, IKSolution
from ..withstand import max_wrench_scale
from .model import build_model
from .predict import fixed_torque_scale, max_margin_squeeze, scale_lp
from .run import contacts, object_pose, settle
from .slip import SlipResult, _moved, slip_test

__all__ = ["GeometryCheck", "Execution", "geometry_check", "execute", "slip_tests",
           "slip_tests_touching",
           "planar_directions"]


@dataclass(frozen=True)
class GeometryCheck:
    """Where the hand touches the object at the IK configuration.

    Attributes
    ----------
    contact_error : ndarray (3,)
        Distance (m) from each finger's simulated contact to the predicted one
        (``inf`` when the fingertip does not touch).
    secondary : list of dict
        Second touches of a fingertip (``finger``, ``pos``, ``dist`` in m), more than
        ``separation`` from the intended contact.
    link_collisions : list of dict
        Cranks or tubes within ``margin`` of the object.
    hand_collisions : int
        Fingertip/link pairs of different fingers touching each other.
    """

    contact_error: np.ndarray
    secondary: list
    link_collisions: list
    hand_collisions: int

    @property
    def ok(self) -> bool:
        return (bool(np.all(self.contact_error < 1e-4)) and not self.secondary
                and not self.link_collisions and self.hand_collisions == 0)


def _same_touch(obj: Object2D, p: np.ndarray, q: np.ndarray, eps: float = 1e-6) -> bool:
    """Two contacts of one fingertip are one touch when the chord between them does not
    leave the object (by more than ``eps`` m): MuJoCo reports a touch once per convex
    piece of the prism it reaches, and a piece's corner on the same face is not a second
    feature; a dip of the boundary between them is."""
    from shapely.geometry import LineString

    if np.hypot(*(p - q)) < 1e-12:
        return True
    return LineString([p, q]).difference(obj.polygon.buffer(eps)).length < 1e-9


def _on_boundary(obj: Object2D, p: np.ndarray) -> np.ndarray:
    """The boundary point nearest to ``p`` (m)."""
    d, pts, _ = obj.segments.closest(np.asarray(p, dtype=float))
    return pts[int(np.argmin(d))]


def geometry_check(hand: MDH, obj: Object2D, grasp: Grasp, ik: IKSolution,
                   margin: float = 2e-4, separation: float = 1e-3) -> GeometryCheck:
    """Every place the hand is within ``margin`` (m) of the object at ``ik.theta``.

    MuJoCo adds the two geoms' margins, so each carries half. A fingertip contact more
    than ``separation`` (m) from the intended one counts as a second touch unless the
    chord between them stays in the object (the same touch reaching another convex
    piece of the prism).
    """
    sm = build_model(hand, obj, ik, mu=float(grasp.mu[0]), free=False,
                     settings={"margin": margin / 2})
    d = sm.data(ik.theta)
    cons = contacts(sm, d)
    err = np.full(3, np.inf)
    secondary: list[dict] = []
    for i in range(3):
        target = grasp.points[ik.labeling[i]]
        mine = [c for c in cons if c["kind"] == "tip-object" and c["finger"] == i]
        for c in mine:
            # MuJoCo's contact point is midway between the surfaces
            err[i] = min(err[i], float(np.hypot(*(c["pos"][:2] - target))))
        for c in mine:
            # midway between the surfaces, so up to margin/2 outside the object: on the
            # boundary (nearest point) before the chord test, or a convex turn between a
            # contact and a piece's corner on the same face would read as a dip
            p = _on_boundary(obj, c["pos"][:2])
            if np.hypot(*(p - target)) > separation and not _same_touch(obj, target, p):
                if all(not _same_touch(obj, s["pos"], p) for s in secondary
                       if s["finger"] == i):
                    secondary.append({"finger": i, "pos": p, "dist": c["dist"]})
    links = [{"finger": c["finger"], "pos": c["pos"], "dist": c["dist"]} for c in cons
             if c["kind"] == "link-object"]
    return GeometryCheck(err, secondary, links, sum(c["kind"] == "hand-hand" for c in cons))


@dataclass(frozen=True)
class Execution:
    """The task carried out: whether the object stayed in the hand.

    ``held``: object moved less than ``tolerance`` (m: its centre of mass's
    displacement plus the rotation's angle as the arc at the half-size, so the same
    wherever the object is placed) while the load was on; ``motion`` is that motion;
    ``path_contacts`` counts swept configurations of the path that touch the object; ``forces`` are
    the simulated normal forces at the intended contacts (N) against ``predicted``.
    """

    held: bool
    motion: float
    path_contacts: int
    closed: bool
    forces: np.ndarray
    predicted: np.ndarray
    n_contacts: int


def _sweep(sm, path: np.ndarray, samples: int) -> int:
    """Configurations along the path (piecewise linear, ``samples`` per segment) whose
    hand touches the object."""
    import mujoco

    d = sm.data()
    hits = 0
    for a, b in zip(path[:-1], path[1:], strict=True):
        for t in np.linspace(0.0, 1.0, samples, endpoint=False):
            d.qpos[sm.joint_qpos] = a + t * (b - a)
            mujoco.mj_forward(sm.model, d)
            hits += any(c["kind"] in ("tip-object", "link-object") and c["dist"] < 0
                        for c in contacts(sm, d))
    return hits


def execute(hand: MDH, obj: Object2D, grasp: Grasp, ik: IKSolution, torques: object,
            task: Task | None = None, pregrasp: object = None, path: object = None,
            thickness: float | None = None, close_time: float = 0.4, load_time: float = 0.3,
            hold_time: float = 0.7, tolerance: float = 2e-3) -> Execution:
    """Follow the path, close with ``torques`` (N m, (3,)), apply the task, report."""
    task = task or Task()
    mass = task.mass if task.mass > 0 else 0.2
    # the centre of mass where the task says (the predicted torques assume it)
    sm = build_model(hand, obj, ik, mu=float(grasp.mu[0]), mass=mass, thickness=thickness,
                     com=task.com)
    path_hits = 0 if path is None else _sweep(sm, np.asarray(path, dtype=float), 8)
    pre = ik.theta if pregrasp is None else np.asarray(pregrasp, dtype=float)
    d = sm.data(pre)
    d.eq_active[0] = 1
    d.ctrl[:] = np.asarray(torques, dtype=float)
    settle(sm, d, close_time)
    cons = [c for c in contacts(sm, d) if c["kind"] == "tip-object"]
    closed = len({c["finger"] for c in cons}) == 3
    d.eq_active[0] = 0
    p0 = object_pose(sm, d)
    g_vec = task.g * np.asarray(task.gravity, dtype=float) if task.mass > 0 else np.zeros(3)
    inertial = -mass * np.asarray(task.accel, dtype=float)
    import mujoco

    b = mujoco.mj_name2id(sm.model, mujoco.mjtObj.mjOBJ_BODY, "object")
    dt = sm.model.opt.timestep
    n_load = int(round(load_time / dt))
    worst = 0.0
    for k in range(n_load + int(round(hold_time / dt))):
        f = min(1.0, k / n_load)
        sm.model.opt.gravity[:] = f * g_vec
        d.xfrc_applied[b] = np.r_[f * inertial, 0.0, 0.0, 0.0]
        mujoco.mj_step(sm.model, d)
        worst = max(worst, _moved(object_pose(sm, d), p0, 0.5 * obj.size))
    fn = np.zeros(3)
    for c in contacts(sm, d):
        if c["kind"] == "tip-object":
            fn[c["finger"]] += c["force"]
    fm = force_model(grasp, hand, ik)
    x = np.linalg.solve(np.r_[fm.G, fm.T], np.r_[np.zeros(3), np.asarray(torques, float)])
    pred = np.array([x[2 * ik.labeling[i]] for i in range(3)])
    return Execution(held=bool(worst < tolerance), motion=worst, path_contacts=path_hits,
                     closed=closed, forces=fn, predicted=pred, n_contacts=d.ncon)


def planar_directions(n: int = 6, point: object = (0.0, 0.0)) -> np.ndarray:
    """``n`` unit forces in the plane, ``(cos a, sin a)`` at ``a = 2 pi k / n``, acting at
    ``point`` (m, e.g. the centre of mass), as wrenches about the object origin, (n, 3)."""
    a = 2 * np.pi * np.arange(n) / n
    f = np.c_[np.cos(a), np.sin(a)]
    p = np.asarray(point, dtype=float)
    return np.c_[f, p[0] * f[:, 1] - p[1] * f[:, 0]]


def slip_tests(hand: MDH, obj: Object2D, grasp: Grasp, ik: IKSolution, directions: object,
               laws: tuple = ("scheduled", "fixed"), f_max: float | None = None,
               tau_squeeze: object = None, solver: str | None = None, **opts) -> list[dict]:
    """Per direction and torque law: predicted and simulated slip loads.

    ``f_max`` (N) bounds the normal forces of the prediction (default the
    hand's fingertip force ``tau_max / l_f``); ``tau_squeeze`` the unloaded torques
    (default the max-margin squeeze). Each row: ``direction``, ``max_wrench_scale``
    (graspopt's answer), ``lp`` (scipy's, an independent check), and per law a
    :class:`~graspopt.sim.slip.SlipResult`.
    """
    fmax = hand.tip_force_limit if f_max is None else f_max
    fm = force_model(grasp, hand, ik, f_max=fmax)
    tau_sq = fm.T @ max_margin_squeeze(fm) if tau_squeeze is None else np.asarray(tau_squeeze)
    sm = build_model(hand, obj, ik, mu=float(grasp.mu[0]))
    D = np.atleast_2d(np.asarray(directions, dtype=float))
    mws = max_wrench_scale(grasp, D, hand=hand, ik=ik, solver=solver, f_max=fmax)
    rows = []
    for dvec, s_go in zip(D, mws, strict=True):
        s_lp, x = scale_lp(fm, dvec)
        row: dict = {"direction": dvec, "max_wrench_scale": float(s_go), "lp": s_lp}
        for law in laws:
            if law == "fixed":
                pred, _ = fixed_torque_scale(fm, tau_sq, dvec)
                res: SlipResult = slip_test(sm, ik.theta, dvec, pred, tau_sq, **opts)
            else:
                star = None if x is None else fm.T @ x
                res = slip_test(sm, ik.theta, dvec, s_go, tau_sq, star, law="scheduled",
                                **opts)
            row[law] = res
        rows.append(row)
    return rows


def slip_tests_touching(hand: MDH, obj: Object2D, grasp: Grasp, ik: IKSolution,
                        directions: object, tol: float = 2e-4, **opts) -> list[dict]:
    """Scheduled-torque slip tests against the prediction with every touch modelled
    (:func:`graspopt.withstand.touching.max_wrench_scale_touching`): the torques move
    towards that LP's optimum. Rows: ``direction``, ``predicted``, ``scheduled``."""
    from ..withstand.touching import max_wrench_scale_touching

    fm = force_model(grasp, hand, ik)
    tau_sq = fm.T @ max_margin_squeeze(fm)
    D = np.atleast_2d(np.asarray(directions, dtype=float))
    s, X, tm = max_wrench_scale_touching(obj, grasp, hand, ik, D, tol=tol, return_forces=True)
    sm = build_model(hand, obj, ik, mu=float(grasp.mu[0]))
    rows = []
    for dvec, s_d, x in zip(D, s, X, strict=True):
        star = None if not np.all(np.isfinite(x)) else tm.T @ x
        res = slip_test(sm, ik.theta, dvec, s_d, tau_sq, star, law="scheduled", **opts)
        rows.append({"direction": dvec, "predicted": float(s_d), "scheduled": res})
    return rows
