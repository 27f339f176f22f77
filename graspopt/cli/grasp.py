"""``graspopt grasp OBJECT``: the whole process (select, analyse, modify, reach) on a
section, or on a mesh (:mod:`graspopt.cli.mesh`); its summary, JSON and figure."""

from __future__ import annotations

import sys

import numpy as np

from ..errors import InvalidInputError
from . import names
from .inputs import (
    add_hand_arguments,
    check_solver,
    fingertip_names,
    given,
    load_object,
    load_task_file,
    nonneg_float,
    safety_factor,
    units_hint,
)
from .mesh import mesh_units
from .output import FIGURE_TYPES, check_out, emit

__all__ = ["GRASP_HELP", "fill_grasp", "grasp_kinds", "hand_kinds", "run_grasp"]

#: ``grasp``'s line in ``--help``
GRASP_HELP = "the whole process: select, analyse, modify, reach"


def _planar(task: dict | None) -> bool:
    """Whether a task's load stays in the grasp plane (the default task's does not)."""
    from ..forces.task import Task, task_wrenches

    t = Task.from_dict({k: v for k, v in (task or {}).items() if k != "limits"}) \
        if task else Task(mass=0.2, gravity=(0.0, 0.0, -1.0))
    return not np.any(np.abs(task_wrenches(t)[0, 2:5]) > 1e-12)


def grasp_kinds(task: dict | None, method: str | None, safety: float | str | None = "default"
                ) -> list[str]:
    """The problem kinds the whole process solves: the closure's LP (and the robust
    quality's LPs), the forces' SOCP (a load leaving the plane) or the kind of the planar
    ``method`` (default qp), and with a ``safety`` factor the torque choice's problem (a
    QP of the torques' norm in the plane, an SOCP out of it; ``"default"``: the pipeline's
    default factor, ``None``: no torque choice)."""
    if safety == "default":
        safety = names.grasp_safety()
    planar = _planar(task)
    kinds = ["lp", names.FORCE_KINDS[method or "qp"] if planar else "socp"]
    if safety is not None and planar and "qp" not in kinds:
        kinds.append("qp")
    return kinds


def hand_kinds(task: dict | None) -> list[str]:
    """The problem kinds another hand's run on a polygon solves: the closure's LP and its
    forces' QP (a load in the grasp plane) or SOCP (one leaving it)."""
    return ["lp", "qp" if _planar(task) else "socp"]


def _check_method(args, task: dict | None) -> None:
    """``--method`` applies to loads in the grasp plane only."""
    if not _planar(task):
        raise InvalidInputError(
            "--method applies to loads in the grasp plane only; this task's load leaves "
            "the plane (the default task lifts along the tubes) and is analysed in 3-D "
            "by the SOCP: drop --method, or give a task with gravity in the plane")


def _hand(args):
    """The ``--hand`` (None: the MDH), its MDH-only options refused by their flags."""
    from ..hand import MDH
    from ..pipeline.hand_run import as_hand

    if not getattr(args, "hand", None):
        fingertip_names(args)
        return None
    hand = as_hand(args.hand, fingertip_names(args))
    if isinstance(hand, MDH):  # --hand mdh: the MDH's own route and options
        return hand
    for flag in ("--method", "--planner", "--metric", "--robust", "--plot"):
        if given(args, flag[2:]):  # given, whatever its value (its default too)
            raise InvalidInputError(f"{flag} applies to the MDH only, not to --hand "
                                    f"{args.hand}")
    return hand


def _refuse_mesh_flags(args) -> None:
    """``--units`` and ``--require-stable`` on a polygon (any hand): refused, not ignored."""
    for flag, dest in (("--units", "units"), ("--require-stable", "require_stable")):
        if given(args, dest):  # a polygon gives its units in its file; stability: the mesh's
            raise InvalidInputError(f"{flag} applies to meshes only; a polygon file gives "
                                    'its length unit in its "units" field' if flag == "--units"
                                    else f"{flag} applies to meshes only (the 6-D check of "
                                    "the true contacts)")


def _run_hand(args, hand) -> int:
    """``graspopt grasp POLYGON --hand NAME|FILE``: the loop with that hand; exit code."""
    from ..pipeline import run_pipeline

    _refuse_mesh_flags(args)
    obj = load_object(args.object)
    task = load_task_file(args.task) if args.task else None
    check_solver(args.solver, hand_kinds(task), f"grasp --hand {args.hand}")
    r = run_pipeline(obj, task=task, hand=hand, mu=args.mu, solver=args.solver,
                     safety=args.safety)
    emit(args, r.summary(), r.to_dict())
    return 0 if r.success else 1


def _run_hand_mesh(args, hand) -> int:
    """``graspopt grasp MESH --hand NAME|FILE``: the mesh route with that hand."""
    from ..geometry.mesh import as_mesh
    from ..pipeline.hand_mesh import grasp_mesh_hand
    from .mesh import mesh_task

    if given(args, "require_stable"):
        raise InvalidInputError(f"--require-stable applies to the MDH only, not to --hand "
                                f"{args.hand}")
    check_solver(args.solver, ["lp", "socp"], f"grasp MESH --hand {args.hand} (6-D forces)")
    m = as_mesh(args.object, units=args.units or "m")
    r = grasp_mesh_hand(m, hand, task=mesh_task(args.task, m), mu=args.mu, solver=args.solver,
                        safety=args.safety)
    emit(args, r.summary(), r.to_dict())
    return 0 if r.success else 1


def _by_hand(args) -> int | None:
    """The exit code of a run with ``--hand`` another hand than the MDH (a polygon or a
    mesh); None for the MDH's route (no ``--hand``, or ``--hand mdh``)."""
    from ..hand import MDH
    from .mesh import is_mesh_argument

    hand = _hand(args)
    if hand is None or isinstance(hand, MDH):
        return None
    return _run_hand_mesh(args, hand) if is_mesh_argument(args.object) else _run_hand(args, hand)


def _check_task_given(task: str | None) -> None:
    """``--task ''`` (or blanks) is no file, not "no task": refused (exit 2), not run with
    the default task."""
    if task is not None and not task.strip():
        raise InvalidInputError("--task: empty; give a task file or a bundled task's name, "
                                "or leave --task out for the default task")


def run_grasp(args) -> int:
    from ..hand import MDH
    from ..pipeline import run_pipeline
    from ..plot import report_figure
    from .mesh import is_mesh_argument, run_grasp_mesh

    _check_task_given(args.task)
    code = _by_hand(args)
    if code is not None:  # --hand NAME|FILE: another hand than the MDH
        return code
    if is_mesh_argument(args.object):  # a mesh (.stl, .obj, .ply, .glb, a YCB name): 3-D
        return run_grasp_mesh(args)

    _refuse_mesh_flags(args)
    check_out(args.plot, "--plot", FIGURE_TYPES)
    obj = load_object(args.object)
    task = load_task_file(args.task) if args.task else None
    if given(args, "method"):
        _check_method(args, task)
    check_solver(args.solver, grasp_kinds(task, args.method, args.safety),
                 "grasp" + ("" if _planar(task) else " (its task leaves the grasp plane)"))
    r = run_pipeline(obj, task=task, mu=args.mu, solver=args.solver,
                     force_method=args.method or "qp",
                     planner=None if args.planner == "best" else args.planner,
                     path_metric=args.metric, safety=args.safety, robust=args.robust)
    emit(args, r.summary(), r.to_dict())
    if not r.success:
        hint = units_hint(obj, MDH.thesis())
        if hint:
            print(f"graspopt: hint: {hint}", file=sys.stderr)
    if args.plot:
        if r.success:
            report_figure(r).savefig(args.plot, dpi=110)
            print(f"figure written to {args.plot}")
        else:
            print("graspopt: no figure: the process did not complete", file=sys.stderr)
    return 0 if r.success else 1


def fill_grasp(p, common) -> None:
    """``grasp``'s arguments (``common`` as in :data:`.parts.PARTS`)."""
    safety = names.grasp_safety()
    common(p)
    p.add_argument("--task", default=None,
                   help="task JSON file or bundled task name (mass, com, gravity, accel, "
                        "ang_accel, inertia, disturbances, box, limits); default: lift 0.2 kg "
                        "with the palm horizontal at 1 m/s^2")
    p.add_argument("--mu", type=nonneg_float, default=None,
                   help="friction coefficient (default the task's limits.mu, else 0.5)")
    p.add_argument("--method", default=None, choices=names.force_methods(),
                   help="force method for loads in the grasp plane (default qp); loads "
                        "leaving the plane (the default task) use the 3-D SOCP")
    p.add_argument("--planner", default="best", choices=names.planners(),
                   help="path planner (default best: straight line or roadmap, shortened)")
    p.add_argument("--metric", default=names.DEFAULT_METRIC, choices=names.metrics(),
                   help="path metric (default time)")
    p.add_argument("--safety", type=safety_factor, default=safety, metavar="FACTOR",
                   help="joint torques that hold FACTOR (>= 1) times every task wrench "
                        f"(default {safety:g}; 'none': the torques that just balance "
                        "the load)")
    p.add_argument("--robust", action="store_true",
                   help="rank configurations and candidates by robust quality (slower)")
    p.add_argument("--units", default=None, choices=mesh_units(),
                   help="a mesh's length unit (default m); a polygon file gives its own")
    p.add_argument("--require-stable", action="store_true", dest="require_stable",
                   help="a mesh: require the grasp to hold a disturbance box in every "
                        "direction with the true contacts (default: reported, flagged)")
    p.add_argument("--plot", default=None, metavar="OUT.png",
                   help="write the report figure (.png, .pdf or .svg)")
    add_hand_arguments(p, "its path stage is skipped")
    p.set_defaults(fn=run_grasp)
