"""From a 3-D mesh to a grasp: the 2-D run on each ranked grasp plane, plus the mesh stages.

The thesis's Fig 4.1 loop, with its "try a new grasp plane" made explicit:

1. :func:`graspopt.closure.plane.select_grasp_plane` ranks the candidate planes,
   tried round robin over their directions (best direction first);
2. for each, the 2-D run (:func:`graspopt.run_pipeline`) on its section, the task
   expressed in the plane frame, with the mesh stages
   (:func:`~graspopt.pipeline.mesh_stages.mesh_stages`): each candidate's fingertips
   seated on the mesh (true contacts, tilted normals), the IK solved once for the
   seated fingertips, the configurations whose tubes and palm hit the mesh dropped,
   the 2-D ranking and check, every task wrench checked in 6-D with the true contacts
   and the chosen configuration's joint axes, the stability under a disturbance box,
   and the joint torques to command computed for that configuration and those
   contacts with the safety factor; the 2-D search moves on to the next candidate
   when any fails, and the path is planned to the configuration chosen;

and the next plane is tried when the run fails, every plane recorded.
"""

from __future__ import annotations

import inspect
import time
from dataclasses import replace
from typing import Any, NamedTuple

import numpy as np

from .._validate import as_choice, as_count, as_flag, as_instance, as_scalar, as_solver
from ..closure.plane import (
    GraspPlane,
    check_planes,
    plane_options,
    select_grasp_plane,
    task_for_plane,
    task_in_plane,
)
from ..errors import GraspOptError, InvalidInputError, InvalidObjectError, SolverNotFoundError
from ..forces import MeshForceDistribution, Task, load_task
from ..forces.torques import DEFAULT_SAFETY, check_safety
from ..geometry.mesh import MESH_UNITS, Object3D, as_mesh
from ..hand import MDH
from .hand_mesh import grasp_mesh_hand
from .hand_run import as_hand
from .mesh_contacts import Contacts3DResult, lift_task, task_dict
from .mesh_pushes import G, PushPrediction, push_prediction
from .mesh_report import MeshAttempt, MeshGraspReport, Timings
from .mesh_stages import MeshSetting, mesh_stages
from .report import GraspReport
from .run import run_pipeline
from .stages import Stages

__all__ = ["run_pipeline_3d", "grasp_mesh", "PLANE_OPTIONS", "PLANE_DEFAULTS"]

#: select_grasp_plane's options run_pipeline_3d passes on (with their defaults).
PLANE_DEFAULTS = {"step": None, "max_heights": 40, "tol": 0.05, "n_evaluate": 16,
                  "n_capacity": 12, "distinct": True, "tolerance": 3e-4}
PLANE_OPTIONS = tuple(PLANE_DEFAULTS)
#: Planes tried first (the best of the selection's default ranking).
FIRST_PLANES = 6
#: The wider pass where the first fails: candidates evaluated, planes tried (the settings
#: of benchmarks/results/ycb3d.md).
WIDE_PASS = {"n_evaluate": 48, "max_planes": 16}
#: run_pipeline's options that build the stages (taken here, not passed on).
_STAGE_OPTIONS = ("force_method", "planner", "path_metric", "opening")


# Long by design (about 110 lines, half of them its docstring): the loop over ranked planes,
# each attempt recorded in order; its steps are the functions below and the mesh stages.
# size: every public option checked before the plane loop, one branch each
def run_pipeline_3d(mesh: Any, task: Any = None, hand: MDH | None = None,
                    mu: float | None = None, directions: Any = None, max_planes: int | None = None,
                    verify_3d: bool = True, max_ik: int = 4, soft_finger: bool = False,
                    solver: str | None = None, patch_depth: float = 1e-3,
                    planes: list[GraspPlane] | None = None,
                    safety: float | None = DEFAULT_SAFETY, robust: bool = False,
                    require_stable: bool = False, units: str = "m",
                    **pipeline_options) -> MeshGraspReport:
    """Grasp a mesh; see the module docstring.

    Parameters
    ----------
    mesh : anything :func:`graspopt.as_mesh` takes
    task : Task, dict or task JSON path (or bundled name), optional
        In the mesh frame; default :func:`~graspopt.pipeline.mesh_contacts.lift_task`. A
        task file's ``limits`` (``mu``, ``f_min``, ``f_max``, ``tau_max``) apply to both
        analyses; a ``com`` of None is the mesh's centre of mass.
    hand : MDH, Hand, str or path, optional
        Another hand than the MDH (a bundled name, an MJCF file, a ``Hand``) takes the
        route of :mod:`graspopt.pipeline.hand_mesh` and returns its ``HandMeshReport``.
    mu : float, optional
        Friction coefficient (default 0.5 or the task file's).
    directions : see :func:`graspopt.closure.plane.select_grasp_plane`
    max_planes : int, optional
        How many ranked planes to try (>= 1). Default: the first :data:`FIRST_PLANES` of
        the selection's ranking, then, when none of them gives a grasp and neither
        ``max_planes``, ``planes`` nor ``n_evaluate`` was given, a wider pass
        (:data:`WIDE_PASS`: more candidate planes evaluated, more of them tried, those
        tried already skipped): the coverage of ``benchmarks/results/ycb3d.md`` at the
        cost of the first pass only where it succeeds.
    verify_3d : bool
        Seat the fingertips on the mesh and check the task in 6-D (False: the
        2-D-section route, trusting the locally prismatic analysis).
    max_ik : int
        How many of a grasp's IK solutions beyond the first clear of the mesh the
        analysis ranks (the others of the candidate come through the 2-D search; 0:
        the first only).
    soft_finger : bool
        The 6-D checks with soft-finger contacts (torsion length 5 mm).
    solver : str, optional
    patch_depth : float
        Fingertip indentation (m) over which the true contact normals are averaged
        (default 1 mm; 0: each contact's facet normal).
    planes : list of GraspPlane, optional
        A ranking computed before (skips the selection).
    safety : float or None
        Factor (>= 1) on every task wrench for the joint torques the report commands,
        computed for the configuration executed and its true contacts (default 2, as the
        2-D route's); None: factor 1. Short of it: a flag and the status ``"reduced"`` or
        ``"insufficient"``.
    robust : bool
        Rank the 2-D configurations and candidates by robust quality (as
        :func:`graspopt.run_pipeline`).
    require_stable : bool
        Require the grasp to hold its disturbance box with the true contacts
        (:func:`~graspopt.pipeline.mesh_stages.stability_wrenches`); default False: it is
        reported (``report.stable``) and flagged when not.
    units : {"m", "cm", "mm", "in"}
        The mesh's length unit (as :func:`graspopt.as_mesh`).
    **pipeline_options
        :func:`~graspopt.closure.plane.select_grasp_plane`'s ``step``, ``max_heights``,
        ``tol``, ``n_evaluate``, ``n_capacity``, ``distinct`` and ``tolerance`` go to
        the plane selection; the others to :func:`graspopt.run_pipeline` (``planner``,
        ``force_method``, ...). Unknown names are refused before any work.
    """
    hand = as_hand(hand)
    if hand is not None and not isinstance(hand, MDH):  # any other hand: .hand_mesh
        return grasp_mesh_hand(mesh, hand, task, mu, max_planes, solver, safety, units, planes,
                               directions, {"verify_3d": not verify_3d, "max_ik": max_ik != 4,
                                            "soft_finger": soft_finger, "robust": robust,
                                            "patch_depth": patch_depth != 1e-3,
                                            "require_stable": require_stable,
                                            **dict.fromkeys(pipeline_options, True)})
    t0 = time.perf_counter()
    widen = max_planes is None and planes is None and "n_evaluate" not in pipeline_options
    max_planes = FIRST_PLANES if max_planes is None else max_planes
    hand, max_planes, max_ik, patch_depth = _options_3d(hand, mu, max_planes, verify_3d,
                                                        max_ik, soft_finger, solver,
                                                        patch_depth, pipeline_options)
    safety = None if safety is None else check_safety(safety)
    as_flag("robust", robust)
    as_flag("require_stable", require_stable)
    as_choice("units", units, tuple(MESH_UNITS))
    plane_kw = {k: pipeline_options.pop(k) for k in PLANE_OPTIONS if k in pipeline_options}
    stage_kw = {k: pipeline_options.pop(k) for k in _STAGE_OPTIONS if k in pipeline_options}
    base = Stages.default(**stage_kw, robust=robust, safety=safety)
    if planes is None:  # checked before the mesh is loaded (mu here: the resolved one)
        plane_options(hand, None, 0.5, **{**PLANE_DEFAULTS, **plane_kw}, solver=solver)
    m = as_mesh(mesh, units=units)
    task_, limits, mu_ = _task_of(task, m, mu)
    ranked = check_planes(planes, m) if planes is not None else select_grasp_plane(
        m, hand, task_, directions, mu=mu_, solver=solver, **plane_kw)
    t_sel = time.perf_counter() - t0
    attempts: list[MeshAttempt] = []
    out = dict(mesh_name=m.name or "mesh", planes=tuple(ranked), mesh=m, hand=hand,
               require_stable=require_stable)
    passes = [(ranked, max_planes)]
    if widen:
        passes.append((None, WIDE_PASS["max_planes"]))
    tried: set[str] = set()
    for ranked_, n_try in passes:
        if ranked_ is None:  # the wider pass: more candidates evaluated
            ranked_ = select_grasp_plane(m, hand, task_, directions, mu=mu_, solver=solver,
                                         **{**plane_kw, "n_evaluate": WIDE_PASS["n_evaluate"]})
            out["planes"] = tuple(ranked_)
        done = _try_planes(ranked_, n_try, tried, attempts, out, t0, t_sel, verify_3d,
                           _PlaneRun(m, task_, mu_, limits, soft_finger, patch_depth, base,
                                     safety, require_stable, max_ik, hand, solver, robust,
                                     pipeline_options))
        if done is not None:
            return done
    msg = "no usable grasp plane" if not attempts else \
        f"none of the {len(attempts)} planes tried gave a grasp that holds the task"
    return MeshGraspReport(**out, success=False, message=msg, plane=None, plane_index=-1,
                           report=None, contacts=None, stability=None, forces=None,
                           attempts=tuple(attempts), seconds=_secs(t0, t_sel))


class _PlaneRun(NamedTuple):
    """What every plane's run shares (the options of :func:`run_pipeline_3d`, resolved)."""

    mesh: Object3D
    task: Task
    mu: float
    limits: dict
    soft_finger: bool
    patch_depth: float
    stages: Stages
    safety: float | None
    require_stable: bool
    max_ik: int
    hand: MDH
    solver: str | None
    robust: bool
    pipeline_options: dict


def _try_planes(ranked: list[GraspPlane], n_try: int, tried: set, attempts: list, out: dict,
                t0: float, t_sel: float, verify_3d: bool, run: _PlaneRun
                ) -> MeshGraspReport | None:
    """Try the first ``n_try`` planes of ``ranked`` (in :func:`_try_order`) not in ``tried``
    (their descriptions, updated), each attempt appended; the report of the first that
    gives a grasp, or None."""
    (m, task_, mu_, limits, soft_finger, patch_depth, base, safety, require_stable, max_ik,
     hand, solver, robust, pipeline_options) = run
    for i, p in enumerate(_try_order(ranked)[:n_try]):
        if p.describe() in tried:
            continue
        tried.add(p.describe())
        ta = time.perf_counter()
        tp = task_for_plane(task_, p)
        setting = MeshSetting(m, p.frame, p.palm_side, tp, mu_, limits.get("f_min"),
                              limits.get("f_max"), limits.get("tau_max"),
                              "soft_finger" if soft_finger else "point_friction", patch_depth)
        stages = mesh_stages(setting, base, safety, require_stable, max_ik + 1) \
            if verify_3d else base
        try:
            rep = run_pipeline(p.section.obj, task={**task_dict(task_in_plane(tp, p.frame)),
                                                    "limits": limits | {"mu": mu_}},
                               hand=hand, solver=solver, stages=stages, robust=robust,
                               frame="given", **pipeline_options)
        except GraspOptError as e:
            if isinstance(e, (InvalidInputError, SolverNotFoundError)) and \
                    not isinstance(e, InvalidObjectError):
                raise  # a bad option of the 2-D pipeline, not this plane's failure
            attempts.append(MeshAttempt("2-D pipeline", p.describe(), False, str(e), None, i,
                                        time.perf_counter() - ta))
            continue
        attempts.append(MeshAttempt(f"2-D {rep.failed_stage}" if rep.failed_stage else "",
                                    p.describe(), rep.success, rep.message, None, i,
                                    time.perf_counter() - ta))
        if rep.success:
            return _success(out, p, i, rep, attempts, t0, t_sel, verify_3d, task_)
    return None


#: The short name.
grasp_mesh = run_pipeline_3d


def _success(out: dict, p: GraspPlane, i: int, rep: GraspReport, attempts: list,
             t0: float, t_sel: float, verify_3d: bool, task: Task) -> MeshGraspReport:
    """The report of the plane whose run succeeded: its chosen state's mesh results, and
    the shake's pushes predicted for its torques (:func:`_pushes`)."""
    ms = rep.state.mesh if verify_3d else None
    if ms is None:
        return MeshGraspReport(**out, success=True, message="", plane=p, plane_index=i,
                               report=rep, contacts=None, stability=None, forces=None,
                               attempts=tuple(attempts), seconds=_secs(t0, t_sel))
    st, tt = ms.seated, ms.torques
    c3 = Contacts3DResult(True, "", st.grasp, st.centers, st.offsets, st.tilt, rep.state.ik,
                          ms.axes, ms.clearance_of(rep.state), st.gap_residual)
    fd = MeshForceDistribution(True, tt.status, forces=tt.loaded, torques=tt.torques,
                     objective=float(np.einsum("ki,ki->", tt.loaded, st.grasp.normals)),
                     info={"law": "fixed torques for safety", "safety": tt.achieved})
    return MeshGraspReport(**out, success=True, message="", plane=p, plane_index=i,
                           report=rep, contacts=c3, stability=ms.check, forces=fd,
                           attempts=tuple(attempts), seconds=_secs(t0, t_sel), torques=tt,
                           stable=ms.stable, pushes=_pushes(st.grasp, ms.axes, tt, task))


def _pushes(grasp, axes, tt, task: Task) -> PushPrediction | None:
    """The shake's pushes (1 g along the mesh axes, the task's mass (0.2 kg where it has
    none) and gravity, at its centre of mass) under the commanded torques; None without
    torques, or where the fixed-torque model does not apply (not three point contacts
    with friction)."""
    if tt is None or tt.torques is None or grasp.model != "point_friction" or grasp.k != 3:
        return None
    return push_prediction(grasp, axes, tt.torques, task.mass if task.mass > 0 else 0.2,
                           task.com, task.g * np.asarray(task.gravity, dtype=float), G)


def _task_of(task: Any, m: Object3D, mu: float | None) -> tuple[Task, dict, float]:
    """The task (default :func:`lift_task`; a ``com`` of None: the mesh's centre of mass),
    its limits less ``mu``, and the friction coefficient (``mu``, the task's, or 0.5)."""
    if task is None:
        task_, limits = lift_task(m), {}
    else:
        task_, limits = load_task(task)
        if task_.com is None:  # the mesh's centre of mass, as the lift task's
            task_ = replace(task_, com=lift_task(m).com)
    limits = dict(limits)
    task_mu = limits.pop("mu", None)
    mu_ = as_scalar("mu (friction coefficient)", (0.5 if task_mu is None else task_mu)
                    if mu is None else mu, low=0.0)
    return task_, limits, mu_


def _options_3d(hand, mu, max_planes, verify_3d, max_ik, soft_finger, solver, patch_depth,
                pipeline_options) -> tuple[MDH, int, int, float]:
    """run_pipeline_3d's own options checked once, before the mesh is loaded: the hand
    (default the thesis's), ``max_planes``, ``max_ik`` and ``patch_depth`` (m); the
    names of the 2-D pipeline's options."""
    known = set(inspect.signature(run_pipeline).parameters) - {
        "obj", "task", "hand", "mu", "solver", "stages", "robust", "safety",
        "frame"}  # the sections are in the mesh's canonical frame: selected as given
    bad = sorted(set(pipeline_options) - known - set(PLANE_OPTIONS))
    if bad:
        raise InvalidInputError(f"unknown option(s) {', '.join(bad)} of run_pipeline_3d; the "
                                f"plane selection's are {', '.join(PLANE_OPTIONS)}, the 2-D "
                                f"pipeline's {', '.join(sorted(known))}")
    hand = as_instance("hand", hand, MDH, what="an MDH (e.g. MDH.thesis())") or MDH.thesis()
    if mu is not None:
        as_scalar("mu (friction coefficient)", mu, low=0.0)
    as_flag("verify_3d", verify_3d)
    as_flag("soft_finger", soft_finger)
    as_solver("solver", solver)
    return (hand, as_count("max_planes", max_planes, low=1), as_count("max_ik", max_ik),
            as_scalar("patch_depth", patch_depth, low=0.0, unit="m"))


def _try_order(ranked: list[GraspPlane]) -> list[GraspPlane]:
    """Usable planes in the order to try: round robin over the directions (ordered by
    their best plane), each direction's planes in rank order, so that a failure caused by
    the direction (a wall too thin, a tube against the object) moves to another one."""
    groups: dict[str, list[GraspPlane]] = {}
    for p in ranked:
        if p.usable:
            groups.setdefault(p.source.split(",")[0], []).append(p)
    out, k = [], 0
    while any(len(g) > k for g in groups.values()):
        out += [g[k] for g in groups.values() if len(g) > k]
        k += 1
    return out


def _secs(t0: float, t_sel: float) -> Timings:
    total = time.perf_counter() - t0
    return Timings(t_sel, total - t_sel, total)
