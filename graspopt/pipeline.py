"""The grasping process of the thesis's Fig 4.1, end to end.

object (+ task) -> MIC grasp -> closure check -> IK solutions ranked by the
torques the forces need -> stability against the task -> if it fails, the
Fig 4.1 modifications (contacts moved marginally along the boundary, other
inscribed-circle candidates, other labellings), every attempt recorded ->
a certified path from the hand's current configuration to the pre-grasp
configuration -> one report.

Each stage is replaceable: ``selector`` (a callable ``(obj, mu) -> Grasp``),
``force_method``, ``planner`` (a :func:`graspopt.plan_path` method name)
and ``solver`` are chosen by name or passed in.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from .closure import force_closure, select_grasp
from .contacts import Grasp
from .errors import GraspOptError, InvalidInputError, PlanningError
from .forces import (
    Task,
    check_task,
    distribute_forces,
    distribute_forces_3d,
    planar,
    task_wrenches,
)
from .geometry import Object2D, as_object
from .hand import MDH, IKSolution, solve_ik
from .mic import maximal_inscribed_circle
from .planning import plan_path

__all__ = ["Attempt", "GraspReport", "run_pipeline", "load_task", "DEFAULT_TASK"]

#: The default task: a 0.2 kg object lifted with the palm horizontal (weight along the tubes).
DEFAULT_TASK = Task(mass=0.2, gravity=(0.0, 0.0, -1.0), accel=(0.0, 0.0, 1.0), name="lift")


@dataclass(frozen=True)
class Attempt:
    """One try of the Fig 4.1 loop."""

    stage: str
    description: str
    success: bool
    reason: str = ""


@dataclass(frozen=True, eq=False)
class GraspReport:
    """Everything the process found, serialisable to JSON (:meth:`to_dict`).

    ``success`` is True when a closed grasp, a collision-free IK solution,
    forces holding every task wrench and a certified path were found;
    otherwise ``failed_stage`` and ``message`` say where and why.
    """

    object_name: str
    success: bool
    failed_stage: str
    message: str
    task: dict
    mic: dict
    grasp: dict
    closure: dict
    ik: dict
    forces: dict
    stability: dict
    path: dict
    attempts: tuple
    # live objects for figures and further analysis (not serialised)
    objects: dict = field(default_factory=dict, repr=False, compare=False)

    def to_dict(self) -> dict:
        d = asdict(self)
        d.pop("objects")
        d["attempts"] = [asdict(a) if not isinstance(a, dict) else a for a in self.attempts]
        return _jsonable(d)

    def to_json(self, **kw) -> str:
        return json.dumps(self.to_dict(), **({"indent": 1} | kw))

    @classmethod
    def from_dict(cls, d: dict) -> GraspReport:
        d = dict(d)
        d["attempts"] = tuple(Attempt(**a) for a in d["attempts"])
        return cls(**d)

    def summary(self) -> str:
        """A few human-readable lines."""
        lines = [f"object {self.object_name}: {'SUCCESS' if self.success else 'FAILED'}"
                 + ("" if self.success else f" at {self.failed_stage}: {self.message}")]
        if self.mic:
            lines.append(f"  MIC: radius {self.mic['radius'] * 1e3:.2f} mm, "
                         f"{self.mic['n_contacts']} contacts, {self.mic['separation']}")
        if self.grasp:
            lines.append(f"  grasp: {self.grasp['construction']}, mu {self.grasp['mu']}, "
                         f"closed {self.closure.get('closed')} (margin "
                         f"{self.closure.get('margin', float('nan')):.3g})")
        if self.ik:
            lines.append(f"  IK: {self.ik['n_solutions']} solutions; chosen theta "
                         f"{np.round(self.ik['theta'], 3).tolist()} rad, labeling "
                         f"{self.ik['labeling']}")
        if self.forces:
            lines.append(f"  forces ({self.forces['method']}): squeeze "
                         f"{self.forces['squeeze']:.2f} N, peak torque "
                         f"{self.forces['peak_torque']:.3f} N m")
        if self.stability:
            lines.append(f"  task: {self.stability['message']}")
        if self.path:
            lines.append(f"  path: {self.path['n_waypoints']} waypoints, "
                         f"{self.path['length']:.3f} rad, time length "
                         f"{self.path['linf_length']:.3f} rad")
        lines.append(f"  attempts: {len(self.attempts)}")
        return "\n".join(lines)


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if np.isfinite(v) else str(v)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    return x


def load_task(x: Any) -> tuple[Task, dict]:
    """A task and its limits from a path to a JSON file, a dict, or a Task.

    The JSON holds :class:`~graspopt.forces.Task` fields and, optionally,
    ``"limits": {"mu": ..., "f_min": ..., "f_max": ..., "tau_max": ...}``.
    """
    if x is None:
        return DEFAULT_TASK, {}
    if isinstance(x, Task):
        return x, {}
    if not isinstance(x, dict):
        from pathlib import Path

        p = Path(x)
        if not p.exists():
            raise InvalidInputError(f"no such task file: {p}")
        try:
            x = json.loads(p.read_text())
        except json.JSONDecodeError as e:
            raise InvalidInputError(f"{p}: not valid JSON ({e})") from e
    d = dict(x)
    limits = d.pop("limits", {}) or {}
    bad = set(limits) - {"mu", "f_min", "f_max", "tau_max"}
    if bad:
        raise InvalidInputError(f"unknown limits {sorted(bad)}; use mu, f_min, f_max, tau_max")
    for key in ("com", "gravity", "accel", "ang_accel"):
        if key in d:
            d[key] = tuple(d[key])
    if "box" in d and d["box"] is not None:
        d["box"] = tuple(tuple(v) for v in d["box"])
    return Task.from_dict(d), limits


def _grasp_dict(g: Grasp) -> dict:
    return {"points": g.points, "normals": g.normals, "mu": float(g.mu[0]), "model": g.model,
            "construction": g.info.get("construction", "given")}


def _moved(obj: Object2D, g: Grasp, k: int, ds: float) -> Grasp:
    j, t = obj.locate(g.points[k])
    p, n = obj.walk(j, t, ds)
    P, N = g.points.copy(), g.normals.copy()
    P[k], N[k] = p, n
    return Grasp(P, N, mu=g.mu, model=g.model, origin=g.origin, torque_scale=g.torque_scale,
                 info={**g.info, "construction": g.info.get("construction", "") +
                       f" + contact {k} moved {ds * 1e3:+.1f} mm"})


def reachable(obj: Object2D, g: Grasp, tip_radius: float) -> Grasp:
    """Move each contact to where a fingertip sphere of ``tip_radius`` (m) can touch.

    A fingertip's centre must stay ``tip_radius`` away from the whole object.
    Starting from the ideal centre ``p - r_t n``, the centre is moved to the
    tip radius from its nearest boundary point until that point stops
    changing: a contact at a reflex vertex (or in a notch narrower than the
    tip) becomes the contact of the nearest admissible centre.
    """
    P, N = g.points.copy(), g.normals.copy()
    seg = obj.segments
    for k in range(g.k):
        c = g.points[k] - tip_radius * g.normals[k]
        for _ in range(50):
            d, pts, _ = seg.closest(c)
            j = int(np.argmin(d))
            p = pts[j]
            v = c - p
            dist = float(np.hypot(*v))
            inside = bool(obj.contains(c))
            if dist < 1e-12:
                v, dist = -seg.normal[j], 1.0
            out = -v / dist if inside else v / dist
            c_new = p + tip_radius * out
            if np.hypot(*(c_new - c)) < 1e-12 * obj.size:
                break
            c = c_new
        P[k], N[k] = p, -out
    return Grasp(P, N, mu=g.mu, model=g.model, origin=g.origin, torque_scale=g.torque_scale,
                 info={**g.info, "construction": g.info.get("construction", "") +
                       " + fingertip-reachable contacts"})


def _evaluate(hand, g, obj, task, limits, force_method, solver, labelings):
    """IK, ranking by torque, task check; returns (ik, forces, check, n_ik, reason)."""
    sols = solve_ik(hand, g, labelings=labelings, obj=obj)
    if not sols:
        return None, None, None, 0, "no collision-free IK solution"
    W = task_wrenches(task)
    spatial = bool(np.any(np.abs(W[0, [2, 3, 4]]) > 1e-12))
    ranked = []
    for s in sols[:8]:
        if spatial:  # the load leaves the grasp plane: the locally prismatic analysis
            d = distribute_forces_3d(g, W[0], hand=hand, ik=s, solver=solver, **limits)
            if d.feasible:
                ranked.append((float(np.max(np.abs(d.torques))), s, d))
            continue
        d = distribute_forces(g, W[0, [0, 1, 5]], hand=hand, ik=s, method=force_method,
                              solver=solver, **limits)
        if d.feasible:
            ranked.append((d.peak_torque, s, d))
    if not ranked:
        return sols[0], None, None, len(sols), "no IK configuration holds the task's load"
    ranked.sort(key=lambda r: r[0])
    _, s, d = ranked[0]
    chk = check_task(g, task, hand=hand, ik=s, solver=solver, **limits)
    if not chk.stable:
        return s, d, chk, len(sols), f"not stable for the task: {chk.message}"
    return s, d, chk, len(sols), ""


def _pregrasp(hand: MDH, g: Grasp, ik: IKSolution, opening: float) -> np.ndarray:
    """The configuration with every fingertip ``opening`` (m) back along its normal."""
    back = Grasp(g.points - opening * g.normals, g.normals, mu=g.mu)
    sols = solve_ik(hand, back, labelings=[ik.labeling])
    if not sols:
        return ik.theta
    d = [np.abs(np.mod(s.theta - ik.theta + np.pi, 2 * np.pi) - np.pi).max() for s in sols]
    return sols[int(np.argmin(d))].theta


def run_pipeline(obj: Any, task: Any = None, hand: MDH | None = None, mu: float | None = None,
                 start: object = None, selector: Callable | None = None,
                 force_method: str = "qp", planner: str | None = None,
                 path_metric: str = "time", solver: str | None = None,
                 max_attempts: int = 60, opening: float = 0.005) -> GraspReport:
    """Select, analyse, modify and reach a grasp; see the module docstring.

    Parameters
    ----------
    obj : anything :func:`graspopt.as_object` takes
    task : Task, dict or path to a task JSON, optional
        Default :data:`DEFAULT_TASK`; a task file may carry ``limits``.
    hand : MDH, optional
        Default the thesis's hand.
    mu : float, optional
        Friction coefficient (default 0.5, or the task file's ``limits.mu``).
    start : array_like (3,), optional
        The hand's current joint angles (rad); default all fingers at 1.2 rad.
    selector : callable, optional
        ``(obj, mu) -> Grasp``; default :func:`graspopt.select_grasp`.
    force_method, planner, path_metric, solver : str
        Components by name.
    max_attempts : int
        Budget of the modification loop.
    opening : float
        How far (m) the pre-grasp configuration opens each fingertip.
    """
    o = as_object(obj)
    hand = hand or MDH.thesis()
    task_, limits = load_task(task)
    mu_ = float(limits.pop("mu", 0.5) if mu is None else mu)
    limits.pop("mu", None)
    attempts: list[Attempt] = []
    empty = {}
    base = dict(object_name=o.name, task=_jsonable(asdict(task_)), attempts=())

    def fail(stage, message, **parts):
        fields = dict(mic=empty, grasp=empty, closure=empty, ik=empty, forces=empty,
                      stability=empty, path=empty)
        fields.update(parts)
        return GraspReport(**{**base, "attempts": tuple(attempts)}, success=False,
                           failed_stage=stage, message=message, **fields)

    m = maximal_inscribed_circle(o)
    mic_d = {"center": m.center, "radius": m.radius, "n_contacts": len(m.contacts),
             "separation": m.separation, "max_gap": m.max_gap}
    sel = selector or (lambda ob, mu_v: select_grasp(ob, mu=mu_v, mic=m, solver=solver))
    g0 = sel(o, mu_)
    res0 = g0.info.get("closure") or force_closure(g0, solver=solver)
    attempts.append(Attempt("select", g0.info.get("construction", "selector"), res0.closed,
                            "" if res0.closed else "not force-closed"))
    # candidate grasps in the order of Fig 4.1: the selection, marginal moves, other circles
    cands: list[tuple[str, Grasp]] = [("selected", g0),
                                      ("reachable", reachable(o, g0, hand.tip_radius))]
    # closure by couples with fingertips apart: one contact, and two either side of its
    # most nearly antipodal partner, at least a fingertip diameter from each other
    N0 = m.normals
    if len(N0) >= 2:
        dots = N0 @ N0.T
        ia, ib = np.unravel_index(np.argmin(dots), dots.shape)
        for f in (1.1, 1.5, 2.2):
            cands.append(("couples", (int(ia), int(ib), f * hand.tip_radius)))
    for frac in (0.1, 0.2, 0.35):
        for k in range(g0.k):
            for sgn in (1, -1):
                cands.append(("moved", (k, sgn * frac * m.radius)))
    # other inscribed circles: the local maxima of the clearance (one growth per piece of a
    # triangulation, the thesis's section 3.3.1), each as a grasp of its own
    from .mic.exact import local_circles

    for circ in local_circles(o):
        if np.hypot(*(circ.center - m.center)) > 1e-6 * o.size and len(circ.contacts) >= 2:
            cands.append(("local circle", circ))
    for tie in m.ties:
        from .mic import contacts_at

        cs = contacts_at(o, tie, m.radius)
        if len(cs) >= 3:
            cands.append(("other circle", Grasp(np.array([c.point for c in cs[:3]]),
                                                np.array([c.normal for c in cs[:3]]), mu=mu_,
                                                origin=tie, torque_scale=m.radius,
                                                info={"construction": "MIC slide end"})))
    chosen = None
    reason = ""
    for kind, c in cands[:max_attempts]:
        if kind == "moved":
            k, ds = c
            desc = f"move contact {k} by {ds * 1e3:+.1f} mm, fingertip-reachable"
            try:
                g = reachable(o, _moved(o, g0, k, ds), hand.tip_radius)
            except (GraspOptError, IndexError) as e:
                attempts.append(Attempt("modify", desc, False, str(e)))
                continue
        elif kind == "couples":
            ia, ib, ds = c
            desc = f"closure by couples, contacts {ds * 1e3:.1f} mm either side"
            try:
                j, t = o.locate(m.points[ib])
                p1, n1 = o.walk(j, t, ds)
                p2, n2 = o.walk(j, t, -ds)
                g = reachable(o, Grasp(np.array([m.points[ia], p1, p2]),
                                       np.array([m.normals[ia], n1, n2]), mu=mu_,
                                       origin=m.center, torque_scale=m.radius,
                                       info={"construction": "closure by couples"}),
                              hand.tip_radius)
            except (GraspOptError, IndexError) as e:
                attempts.append(Attempt("modify", desc, False, str(e)))
                continue
        elif kind == "local circle":
            desc = f"inscribed circle of radius {c.radius * 1e3:.1f} mm at " \
                   f"({c.center[0]:.4f}, {c.center[1]:.4f})"
            try:
                g = reachable(o, select_grasp(o, mu=mu_, mic=c, solver=solver),
                              hand.tip_radius)
            except (GraspOptError, IndexError) as e:
                attempts.append(Attempt("modify", desc, False, str(e)))
                continue
        else:
            g, desc = c, c.info.get("construction", kind)
        cl = force_closure(g, solver=solver)
        if not cl.closed:
            attempts.append(Attempt("closure", desc, False, "not force-closed"))
            continue
        for labelings in ("cyclic", "all"):
            ik, d, chk, n_ik, reason = _evaluate(hand, g, o, task_, limits, force_method,
                                                 solver, labelings)
            ok = not reason
            attempts.append(Attempt("analyse", f"{desc}, {labelings} labellings", ok, reason))
            if ok:
                chosen = (g, cl, ik, d, chk, n_ik)
                break
        if chosen:
            break
    parts = {"mic": mic_d, "grasp": _grasp_dict(g0), "closure": {"closed": res0.closed,
                                                                 "margin": res0.margin}}
    if chosen is None:
        stage = "closure" if all(a.stage == "closure" for a in attempts[1:]) else "analysis"
        return fail(stage, reason or "no candidate grasp closed", **parts)
    g, cl, ik, d, chk, n_ik = chosen
    grasp_d = _grasp_dict(g)
    ik_d = {"theta": ik.theta, "alpha": ik.alpha, "labeling": list(ik.labeling),
            "palm_pose": ik.palm_pose, "mirrored": ik.mirrored, "n_solutions": n_ik,
            "clearance": ik.clearance, "residual": ik.residual}
    if hasattr(d, "normal"):
        forces_d = {"method": d.method, "wrench": planar(task_wrenches(task_))[0],
                    "forces": d.forces, "torques": d.torques, "normal": d.normal,
                    "tangential": d.tangential, "cone_margin": d.cone_margin,
                    "squeeze": d.squeeze, "peak_torque": d.peak_torque}
    else:  # 3-D (locally prismatic) distribution
        forces_d = {"method": "socp (3-D, locally prismatic)", "wrench": task_wrenches(task_)[0],
                    "forces": d.forces, "torques": d.torques, "cone_margin": d.cone_margin,
                    "squeeze": d.objective, "peak_torque": float(np.max(np.abs(d.torques)))}
    stab_d = {"stable": chk.stable, "spatial": chk.spatial, "margins": chk.margins,
              "limiting": list(chk.limiting), "message": chk.message}
    parts = dict(mic=mic_d, grasp=grasp_d, closure={"closed": cl.closed, "margin": cl.margin},
                 ik=ik_d, forces=forces_d, stability=stab_d)
    th_start = np.full(3, 1.2) if start is None else np.asarray(start, dtype=float)
    try:
        pre = _pregrasp(hand, g, ik, opening)
        p = plan_path(hand, th_start, pre, method=planner, metric=path_metric)
    except PlanningError as e:
        attempts.append(Attempt("plan", "path to the pre-grasp configuration", False, str(e)))
        return fail("planning", str(e), **parts)
    attempts.append(Attempt("plan", "path to the pre-grasp configuration", True))
    path_d = {"waypoints": p.waypoints, "length": p.length, "linf_length": p.linf_length,
              "n_waypoints": len(p.waypoints), "method": p.method, "metric": p.metric,
              "certified_margin": p.certified_margin, "pregrasp": pre, "start": th_start}
    return GraspReport(**{**base, "attempts": tuple(attempts)}, success=True, failed_stage="",
                       message="", path=path_d, **parts,
                       objects={"object": o, "mic_obj": m, "grasp_obj": g, "ik_obj": ik,
                                "forces_obj": d, "path_obj": p, "hand": hand})


def report_figure(report: GraspReport):
    """Grasp with forces, the hand at its configuration, and the path in the cube."""
    import matplotlib.pyplot as plt

    from . import plot

    ob = report.objects
    fig = plt.figure(figsize=(15, 5))
    ax1 = fig.add_subplot(1, 3, 1)
    ax2 = fig.add_subplot(1, 3, 2)
    ax3 = fig.add_subplot(1, 3, 3, projection="3d")
    plot.plot_grasp(ob["object"], ob.get("grasp_obj"), ob.get("mic_obj"), ob.get("forces_obj"),
                    ax=ax1)
    ax1.set_title(f"{report.object_name}: MIC grasp and forces")
    if "ik_obj" in ob:
        plot.plot_hand(ob["hand"], ob["ik_obj"], ob["object"], ob["grasp_obj"], ax=ax2)
    if "path_obj" in ob:
        plot.plot_cspace_path(ob["hand"], {"path to pre-grasp": ob["path_obj"]}, ax=ax3,
                              obstacle_samples=20000)
    fig.tight_layout()
    return fig
