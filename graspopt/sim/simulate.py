"""``graspopt.simulate``: run the pipeline (or take its report) and check it in physics."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validate import as_array, as_count, as_instance
from ..errors import InvalidInputError, SolverNotFoundError
from ..hand.touch import secondary_touches
from ..withstand.conditioning import conditioning, default_normal_force_limit

__all__ = ["SimReport", "simulate", "require_mujoco", "hand_report_fields"]


def require_mujoco():
    """Import MuJoCo or raise :class:`~graspopt.errors.SolverNotFoundError` saying how."""
    try:
        import mujoco
    except ImportError as e:
        raise SolverNotFoundError("graspopt.sim needs MuJoCo: pip install 'graspopt[sim]' "
                                  "(or pip install 'mujoco>=4.0,<5')") from e
    return mujoco


@dataclass(frozen=True, eq=False)
class SimReport:
    """What physics says about a grasp (see :func:`simulate`)."""

    object_name: str
    success: bool
    message: str
    geometry: dict
    conditioning: dict
    execution: dict
    slip: list
    objects: dict = field(default_factory=dict, repr=False)

    def to_dict(self) -> dict:
        from ..pipeline import encode

        return encode({k: getattr(self, k) for k in ("object_name", "success", "message",
                                                          "geometry", "conditioning",
                                                          "execution", "slip")})

    def summary(self) -> str:
        if not self.success:
            return f"object {self.object_name}: not simulated: {self.message}"
        g, e, c = self.geometry, self.execution, self.conditioning
        lines = [f"object {self.object_name}: task {'HELD' if e['held'] else 'DROPPED'} "
                 f"(object moved {e['motion'] * 1e3:.3f} mm)",
                 f"  geometry: contacts within {max(g['contact_error']) * 1e3:.2g} mm of the "
                 f"prediction, {len(g['secondary'])} second touches, "
                 f"{len(g['link_collisions'])} link collisions",
                 f"  conditioning: {c['message']}",
                 f"  squeeze forces: simulated {np.round(e['forces'], 2).tolist()} N, "
                 f"predicted {np.round(e['predicted'], 2).tolist()} N"]
        for r in self.slip:
            d = np.asarray(r["direction"], dtype=float)
            # a unit force (the default directions): the slip load in N; else a multiple
            unit = " N" if abs(np.linalg.norm(d[:2]) - 1.0) < 1e-9 else " x the wrench"
            parts = [f"{law} {r[law]['simulated']:.3g}{unit} / {r[law]['predicted']:.3g}{unit}"
                     for law in ("scheduled", "fixed") if law in r]
            lines.append(f"  slip along {np.round(d, 3).tolist()} (N, N, N m): "
                         + ", ".join(parts) + " (simulated / predicted slip load)")
        return "\n".join(lines)


def _slip_dict(rows) -> list:
    out = []
    for r in rows:
        d = {k: v for k, v in r.items() if k not in ("scheduled", "fixed")}
        for law in ("scheduled", "fixed"):
            if law in r:
                s = r[law]
                d[law] = {"predicted": s.predicted, "simulated": s.simulated,
                          "error": s.error, "trigger": s.trigger}
        out.append(d)
    return out


def simulate(obj: Any, task: Any = None, report: Any = None, directions: Any = 6,
             laws: tuple = ("scheduled", "fixed"), mu: float | None = None,
             hand: Any = None, image: str | None = None, **pipeline_kw) -> SimReport:
    """Execute graspopt's grasp of ``obj`` in MuJoCo and check its predictions.

    Parameters
    ----------
    obj : anything :func:`graspopt.as_object` takes
    task : Task, dict or task file, optional
        The task (default the pipeline's lift).
    report : GraspReport, optional
        A pipeline report to check (default: run :func:`graspopt.run_pipeline`).
    directions : int or array_like (m, 3)
        Planar wrench directions of the slip tests (an int: that many force
        directions around the plane, acting at the centroid; 0 for none).
    laws : tuple of str
        Torque laws of the slip tests (at least one): ``"scheduled"`` (against
        :func:`graspopt.max_wrench_scale`) and/or ``"fixed"`` (fixed squeeze torques).
    image : str, optional
        Write a picture of the held grasp there (PNG; needs an offscreen GL backend);
        its folder must exist (checked before the simulation).

    With a hand that is not the MDH (``hand=go.load_hand(...)``, or a ``report`` of such
    a hand), the grasp runs in the hand's own MJCF (:func:`graspopt.sim.hand_run.simulate_hand`:
    scheduled slip ramps against ``hand_load_factor``, the shake) and the answer is a
    :class:`~graspopt.sim.hand_run.HandSimReport`; ``laws`` and ``image`` do not apply,
    ``shake=False`` skips the shake, the object's mass is the report's task's (0.2 kg
    where it has none), and the commanded torques are ``torques``
    (:data:`graspopt.sim.hand_run.TORQUES`, the same two names on both routes):
    ``"squeeze"`` (default: :func:`~graspopt.sim.hand_run.squeeze_torques`, contact forces
    with no net wrench, the start the scheduled ramps' prediction holds from) or
    ``"report"`` (the report's own, the task load's: they hold a load the planar scene
    does not apply, so the object moves as the ramps start and the ramps miss the
    prediction). A ``report`` of ``grasp_mesh(mesh, hand=...)`` (a
    :class:`~graspopt.pipeline.hand_mesh.HandMeshReport`; ``obj`` its mesh, or None for the
    mesh the live report keeps) runs
    :func:`graspopt.sim.hand_mesh.simulate_hand_mesh_report`: settled under the weight,
    the shake, each push predicted by the servo model
    (:func:`graspopt.sim.hand_mesh.predict_pushes`; the torque-limited capacity is kept in
    the report's ``geometry["capacity_predicted"]``); ``torques`` (``"report"``, the
    default there, or ``"squeeze"``: the least squeeze the servo model holds the weight and
    the pushes with; ``"shake"``, its older name, still taken), ``ramp`` (weight ramps),
    ``shake`` and ``pieces`` (``"coacd"`` or ``"hull"``) pass through.
    The report's fields read are :func:`hand_report_fields`'.

    Every option is checked before the pipeline or the simulation runs; a ``report``
    must be a live :class:`~graspopt.GraspReport` of ``obj`` (when both are given).
    """
    require_mujoco()
    from ..pipeline import load_task, run_pipeline
    from .experiments import execute, geometry_check, planar_directions, slip_tests

    if _is_hand_mesh_report(report):  # grasp_mesh(mesh, hand=...): the mesh in MuJoCo
        from .hand_mesh import simulate_hand_mesh_report

        return simulate_hand_mesh_report(report, mesh=obj, **pipeline_kw)
    if _any_hand(hand, report):
        return _simulate_any_hand(obj, task, report, directions, mu, hand, **pipeline_kw)
    _check_options(obj, report, directions, laws, hand, image)
    r = report if report is not None else run_pipeline(obj, task=task, mu=mu, hand=hand,
                                                       **pipeline_kw)
    if not r.success:
        return SimReport(r.object_name, False, f"the pipeline failed at {r.failed_stage}: "
                         f"{r.message}", {}, {}, {}, [], {"report": r})
    if getattr(r, "results", None) is None or r.state is None:
        raise InvalidInputError("report must be a GraspReport from run_pipeline in this "
                                "session (one read back from JSON has no live objects); or "
                                "pass the object and let simulate run the pipeline")
    o, g, ik, hnd = r.context.obj, r.state.grasp, r.state.ik, r.context.hand
    task_, _ = load_task(task)
    if isinstance(directions, (int, np.integer)):
        D = (planar_directions(int(directions), o.centroid) if directions > 0
             else np.zeros((0, 3)))
    else:
        D = as_array("directions (fx, fy, mz)", directions, (None, 3), allow_vector=True)
    gc = geometry_check(hnd, o, g, ik)
    sec = secondary_touches(hnd, o, g, ik)
    near = secondary_touches(hnd, o, g, ik, tol=1e-3)
    cond = conditioning(g, hnd, ik)
    ex = execute(hnd, o, g, ik, r.forces["torques"], task_, r.path.get("pregrasp"),
                 r.path.get("waypoints"))
    rows = slip_tests(hnd, o, g, ik, D, laws=laws) if len(D) else []
    geom = {"contact_error": gc.contact_error, "secondary": gc.secondary,
            "secondary_geometric": [{"finger": t.finger, "point": t.point, "gap": t.gap}
                                    for t in sec],
            "near_secondary": [{"finger": t.finger, "point": t.point, "gap": t.gap}
                               for t in near],
            "link_collisions": gc.link_collisions, "hand_collisions": gc.hand_collisions,
            "ok": gc.ok}
    cd = {"rcond": cond.rcond, "well_conditioned": cond.well_conditioned,
          "torque_per_newton": cond.torque_per_newton, "message": cond.message,
          "through_axis": list(cond.through_axis),
          "normal_force_limit": default_normal_force_limit(hnd)}
    exd = {"held": ex.held, "motion": ex.motion, "closed": ex.closed, "forces": ex.forces,
           "predicted": ex.predicted, "path_contacts": ex.path_contacts}
    out = SimReport(r.object_name, True, "", geom, cd, exd, _slip_dict(rows), {"report": r})
    if image:
        _picture(hnd, o, g, ik, r.forces["torques"], image)
    return out


def _check_suffix(image: object) -> None:
    """``image``'s suffix is one matplotlib writes (png, jpg, pdf, svg ...), or
    InvalidInputError naming ``image``."""
    from pathlib import Path

    from matplotlib.backend_bases import FigureCanvasBase

    kinds = FigureCanvasBase.get_supported_filetypes()
    suffix = Path(image).suffix.lower().lstrip(".")
    if suffix not in kinds:
        raise InvalidInputError(f"image must end in one of {', '.join('.' + k for k in kinds)} "
                                f"(the picture's format), got {str(image)!r:.80}")


# size: every simulation option checked once, a message each
def _check_options(obj, report, directions, laws, hand, image) -> None:
    """simulate's options checked once, before the pipeline and the simulation."""
    from pathlib import Path

    from ..geometry import as_object
    from ..hand import MDH

    if isinstance(laws, str) or not isinstance(laws, (tuple, list)) or not laws:
        raise InvalidInputError(f"laws must name at least one torque law ('scheduled' "
                                f"and/or 'fixed'), got {laws!r}")
    bad = set(laws) - {"scheduled", "fixed"}
    if bad:
        raise InvalidInputError(f"unknown laws {sorted(map(str, bad))}; use 'scheduled' "
                                "and/or 'fixed'")
    if isinstance(directions, (bool, np.bool_)):
        raise InvalidInputError(f"directions must be a whole number >= 0 or an (m, 3) array "
                                f"of planar wrenches, got {directions!r}")
    if isinstance(directions, (int, np.integer)):
        as_count("directions (how many slip directions)", directions)
    elif directions is not None:
        as_array("directions (fx, fy, mz)", directions, (None, 3), allow_vector=True)
    as_instance("hand", hand, MDH, what="an MDH (e.g. MDH.thesis())")
    if image is not None:
        if not isinstance(image, (str, Path)):
            raise InvalidInputError(f"image must be a file path, got {image!r}")
        folder = Path(image).expanduser().resolve().parent
        if not folder.is_dir():
            raise InvalidInputError(f"image: no folder {folder} to write {image} in")
        _check_suffix(image)
    if report is None:
        return
    ctx = getattr(report, "context", None)
    if isinstance(report, dict) or ctx is None:
        raise InvalidInputError("report must be a GraspReport from run_pipeline in this "
                                "session (one read back from JSON has no live objects); or "
                                "pass the object and let simulate run the pipeline")
    rh = ctx.hand
    if hand is not None and rh is not None and hand != rh:
        raise InvalidInputError("hand differs from the report's hand: the report's grasp "
                                "and torques are for its own hand; pass hand=None")
    ro = ctx.obj
    if obj is not None and ro is not None:
        o = as_object(obj)
        diff = o.polygon.symmetric_difference(ro.polygon).area
        if diff > 1e-9 * max(o.area, ro.area):
            raise InvalidInputError(
                f"report is of another object ({report.object_name!r}, area "
                f"{ro.area:.4g} m^2) than obj ({o.name!r}, area {o.area:.4g} m^2; they "
                f"differ by {diff:.3g} m^2): pass the report's object, or obj=None")


def _picture(hand, o, g, ik, torques, path: str) -> None:
    import matplotlib.pyplot as plt

    from .model import build_model
    from .render import render
    from .run import settle

    sm = build_model(hand, o, ik, mu=float(g.mu[0]))
    d = sm.data(ik.theta)
    d.ctrl[:] = torques
    settle(sm, d, 0.2)
    plt.imsave(path, render(sm, d))


def _is_hand_mesh_report(report: Any) -> bool:
    """Whether ``report`` is a mesh route report of any hand (``grasp_mesh(mesh,
    hand=...)``'s ``HandMeshReport``)."""
    from ..pipeline.hand_mesh import HandMeshReport

    return isinstance(report, HandMeshReport)


def _any_hand(hand: Any, report: Any) -> bool:
    """Whether the grasp is of a hand other than the MDH (given, or the report's)."""
    from ..hand import MDH, Hand

    if hand is not None:
        return isinstance(hand, Hand) and not isinstance(hand, MDH)
    h = _report_hand(report)
    return h is not None and not isinstance(h, MDH)


def _report_hand(report: Any) -> Any:
    """The live hand of a report (``report.context.hand``, else ``report.hand`` where it is
    a hand: a pipeline report's ``hand`` is its JSON part), else None."""
    from ..hand import Hand

    for h in (_first(report, ("context.hand",)), getattr(report, "hand", None)):
        if isinstance(h, Hand):
            return h
    return None


def _first(obj: Any, paths: tuple) -> Any:
    """The first of dotted attribute (or key) paths that ``obj`` has, else None."""
    for path in paths:
        v = obj
        for part in path.split("."):
            v = v.get(part) if isinstance(v, dict) else getattr(v, part, None)
            if v is None:
                break
        if v is not None:
            return v
    return None


def hand_report_fields(report: Any) -> dict:
    """What :func:`simulate` reads of a pipeline report of any hand: ``hand``
    (``report.context.hand``, or ``report.hand`` where it is a hand), ``placement``
    (``report.state.hand.placement``, the chosen one of
    :func:`~graspopt.run_pipeline`'s hand stages, else ``report.placement`` or
    ``report.state.placement``), ``torques`` (row 0 of
    ``report.state.hand.forces.torques``, the task load's, else ``report.torques`` or
    ``report.forces["torques"]``; N m per joint), ``grasp`` (``report.state.grasp``, else
    ``report.grasp``), ``obj`` (``report.context.obj`` or ``report.obj``) and ``mass``
    (kg: ``report.context.task.mass``, 0.2 where the report has no task or a massless
    one).

    Raises
    ------
    InvalidInputError
        Naming the fields the report lacks.
    """
    hs = _first(report, ("state.hand",))  # a pipeline report's hand stages (HandState)
    placement = getattr(hs, "placement", None)
    torques = getattr(getattr(hs, "forces", None), "torques", None)
    f = {"hand": _report_hand(report),
         "placement": placement if placement is not None
         else _first(report, ("placement", "state.placement")),
         # the pipeline's torques are per task wrench: row 0 is the one to command
         "torques": torques[0] if torques is not None
         else _first(report, ("torques", "forces.torques")),
         "grasp": _first(report, ("state.grasp", "grasp")),
         "obj": _first(report, ("context.obj", "obj"))}
    missing = [k for k, v in f.items() if v is None]
    if missing:
        raise InvalidInputError(f"report has no {missing}: simulate needs a live pipeline "
                                "report of the hand (hand, placement, torques, grasp, obj)")
    m = float(getattr(_first(report, ("context.task",)), "mass", 0.0) or 0.0)
    f["mass"] = m if m > 0 else 0.2  # the task's object mass (kg); 0.2 where it has none
    return f


def _simulate_any_hand(obj, task, report, directions, mu, hand, **pipeline_kw):
    """:func:`simulate` for a hand other than the MDH (a report's fields, or the pipeline
    run with ``hand=``)."""
    from .hand_run import simulate_hand, torques_choice

    shake = pipeline_kw.pop("shake", True)
    kind = torques_choice(pipeline_kw.pop("torques", "squeeze"), mesh=False)
    if report is None:
        from ..pipeline import run_pipeline

        report = run_pipeline(obj, task=task, mu=mu, hand=hand, **pipeline_kw)
    if not getattr(report, "success", True):
        raise InvalidInputError(f"the pipeline found no grasp of {obj!r} for this hand: "
                                f"{getattr(report, 'message', '')}")
    f = hand_report_fields(report)
    if hand is not None and f["hand"] is not hand:
        raise InvalidInputError("hand differs from the report's hand: the report's grasp "
                                "and torques are for its own hand; pass hand=None")
    # the ramps' prediction holds from a squeeze (no net wrench): the report's task-load
    # torques hold a load the planar scene does not apply, so they are commanded only
    # when asked for (torques="report")
    return simulate_hand(f["hand"], f["placement"], f["obj"], f["grasp"],
                         torques=f["torques"] if kind == "report" else None,
                         directions=directions, mu=mu, shake=shake,
                         mass=f["mass"], solver=pipeline_kw.get("solver"))
