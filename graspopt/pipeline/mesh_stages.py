"""The mesh wing's stages: the 2-D run on a mesh's section, plus the checks of the mesh.

Each is a :class:`~graspopt.pipeline.stages.Stage` (``stage(ctx, state) -> (state,
reason)``) run by the 2-D loop (:func:`~graspopt.pipeline.run_pipeline`) on the
section of one grasp plane; what they find is in ``state.mesh``
(:class:`MeshState`). :func:`mesh_stages` puts them into the default stages:

- closure: :class:`SeatFingertips` (the candidate's fingertips seated on the mesh,
  the planar grasp replaced by the one the seated tips realise; refused where two
  fingertip spheres end under :data:`TIP_CLEARANCE` apart, :func:`crowded_tips`),
  then the 2-D closure check of that grasp;
- analysis: the 2-D IK (once, for the seated fingertips), :class:`ClearMesh`
  (the configurations whose tubes and palm clear the mesh, the palm on the
  plane's allowed side), the 2-D ranking and task check, :class:`CheckTask6D`
  (every task wrench with the true contacts and the chosen configuration's joint
  axes), :class:`CheckStable` (the grasp under a disturbance box, see
  :func:`stability_wrenches`; a flag, or a requirement) and :class:`ChooseTorques6D`
  (the torques to command, for this configuration and these contacts:
  :func:`~graspopt.pipeline.mesh_torques.mesh_task_torques`);
- plan: the 2-D path to the pre-grasp configuration of the configuration chosen.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..forces import MeshTaskCheck, Task, check_task_mesh, task_wrenches, withstands_mesh
from ..forces.mesh_axes import HandAxes, hand_axes
from ..forces.torques import DEFAULT_SAFETY
from ..geometry.mesh import Object3D
from .mesh_contacts import CLEAR_TOL, Seated, mesh_clearance, seat_grasp
from .mesh_pushes import tip_gaps
from .mesh_torques import CONE_MARGIN, MeshTorques, mesh_task_torques
from .stages import PRESS_MIN, CheckClosure, Context, Stage, Stages, State

__all__ = ["MeshSetting", "MeshState", "Chain", "SeatFingertips", "ClearMesh", "CheckTask6D",
           "CheckStable", "ChooseTorques6D", "mesh_stages", "stability_wrenches",
           "STABILITY_FRACTION", "TIP_CLEARANCE", "crowded_tips"]

#: The disturbance box of a task that gives none (:func:`stability_wrenches`): forces up to
#: this fraction of the task's weight along every axis, moments up to that force times
#: the grasp's radius about every axis.
STABILITY_FRACTION = 0.1
#: The smallest gap (m) between two seated fingertip spheres the route returns: closer
#: tips touch, or touch after a slide of a fraction of a millimetre, a contact (and a
#: force between the fingers) the three-contact model does not have. Between this and
#: :data:`~graspopt.pipeline.mesh_report.TIP_GAP` the report flags them instead.
TIP_CLEARANCE = 1e-3


def crowded_tips(centers: np.ndarray, radius: float, gap: float = TIP_CLEARANCE) -> str:
    """Why fingertip spheres of ``radius`` (m) at ``centers`` (m, (k, 3)) are too close:
    the closest pair and their gap where it is under ``gap`` (m), else ``""``."""
    gaps = tip_gaps(centers, radius)
    k = int(np.argmin(gaps))
    if gaps[k] >= gap:
        return ""
    i, j = np.triu_indices(len(centers), 1)
    return (f"fingertips {i[k]} and {j[k]} seated {gaps[k] * 1e3:.2f} mm apart (under "
            f"{gap * 1e3:g} mm: the tips would touch)")


@dataclass(frozen=True, eq=False)
class MeshSetting:
    """What the mesh stages of one grasp plane share (SI units).

    Attributes
    ----------
    mesh : Object3D
    frame : PlaneFrame
        The grasp plane's frame (:class:`~graspopt.geometry.slicing.PlaneFrame`).
    palm_side : str
        ``"minus"``, ``"plus"`` or ``"both"`` (:class:`~graspopt.closure.plane.GraspPlane`).
    task : Task
        The task in the mesh frame, turned with the plane's pose.
    mu : float
        Friction coefficient of the true contacts.
    f_min, f_max, tau_max : float or None
        The task's limits (N, N, N m); None: each analysis's default.
    model : str
        ``"point_friction"`` or ``"soft_finger"``.
    patch_depth : float
        Fingertip indentation the true normals are averaged over (m).
    """

    mesh: Object3D
    frame: object
    palm_side: str
    task: Task
    mu: float
    f_min: float | None = None
    f_max: float | None = None
    tau_max: float | None = None
    model: str = "point_friction"
    patch_depth: float = 1e-3

    def limits(self) -> dict:
        """The force limits the 6-D checks take (``f_min``, ``f_max``; the ones set)."""
        return {k: v for k, v in (("f_min", self.f_min), ("f_max", self.f_max))
                if v is not None}


@dataclass(frozen=True, eq=False)
class MeshState:
    """What the mesh stages found for one candidate.

    Attributes
    ----------
    seated : Seated
        The seated fingertips and their true contacts.
    clearances : tuple of float
        Tube and palm clearance (m) of each configuration kept (``state.ik_solutions``).
    axes : HandAxes or None
        The chosen configuration's joint axes (mesh frame).
    check : MeshTaskCheck or None
        Every task wrench with the true contacts and those axes.
    stable : bool or None
        Whether the grasp holds its disturbance box (:func:`stability_wrenches`).
    box_held : ndarray (m,) of bool or None
        Which of those wrenches it holds.
    torques : MeshTorques or None
        The joint torques to command.
    """

    seated: Seated
    clearances: tuple[float, ...] = ()
    axes: HandAxes | None = None
    check: MeshTaskCheck | None = None
    stable: bool | None = None
    box_held: np.ndarray | None = None
    torques: MeshTorques | None = None

    def with_(self, **changes) -> MeshState:
        return dataclasses.replace(self, **changes)

    def clearance_of(self, state: State) -> float:
        """The clearance (m) of the state's chosen configuration."""
        i = next(i for i, s in enumerate(state.ik_solutions) if s is state.ik)
        return self.clearances[i]


@dataclass(frozen=True)
class Chain:
    """Stages run in order as one (the first reason stops it)."""

    stages: tuple[Stage, ...]

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        for stage in self.stages:
            state, reason = stage(ctx, state)
            if reason:
                return state, reason
        return state, ""


@dataclass(frozen=True)
class SeatFingertips:
    """The candidate's fingertips seated on the mesh (:func:`seat_grasp`): ``state.grasp``
    becomes the planar grasp the seated tips realise, ``state.mesh`` holds them; refused
    where two seated tip spheres are under ``min_gap`` (m, :func:`crowded_tips`) apart."""

    setting: MeshSetting
    min_gap: float = TIP_CLEARANCE

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        s = self.setting
        st = seat_grasp(s.mesh, ctx.hand, state.grasp, s.frame, s.mu, model=s.model,
                        patch_depth=s.patch_depth)
        if not st.ok:
            return state, f"3-D contacts: {st.reason}"
        crowded = crowded_tips(st.centers, ctx.hand.tip_radius, self.min_gap)
        if crowded:
            return state, f"3-D contacts: {crowded}"
        return state.with_(grasp=st.grasp2d, mesh=MeshState(st)), ""


@dataclass(frozen=True)
class ClearMesh:
    """The IK solutions whose tubes and palm clear the mesh, the palm on the plane's
    allowed side (``"minus"``: not mirrored); at most ``keep`` of them, in IK order, and
    the relabellings of those kept (the same joint angles up to the fingers' order: the
    hand's symmetry), so the 2-D ranking decides their ties as it does without a mesh."""

    setting: MeshSetting
    keep: int = 8

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        s, ms = self.setting, state.mesh
        side = [ik for ik in state.ik_solutions if not (s.palm_side == "minus" and ik.mirrored)]
        if not side:
            return state, "3-D contacts: no IK solution with the palm on the allowed side"
        kept, clear = [], []
        for ik in side:
            if len(kept) >= self.keep and not any(_relabelled(ik, k) for k in kept):
                continue
            c = mesh_clearance(s.mesh, ctx.hand, ms.seated.centers, ik, s.frame)
            if c >= -CLEAR_TOL:
                kept.append(ik)
                clear.append(c)
        if not kept:
            return state, "3-D contacts: a finger's tube or the palm hits the mesh"
        return state.with_(ik_solutions=tuple(kept), ik=kept[0],
                           mesh=ms.with_(clearances=tuple(clear))), ""


def _relabelled(a, b) -> bool:
    """Whether IK solutions ``a`` and ``b`` have the same joint angles up to the fingers'
    order (to 1e-9 rad) and the same mirroring."""
    return a.mirrored == b.mirrored and bool(np.allclose(
        np.sort(np.asarray(a.theta, float)), np.sort(np.asarray(b.theta, float)), atol=1e-9))


@dataclass(frozen=True)
class CheckTask6D:
    """Every task wrench held with the true contacts and the chosen configuration's joint
    axes (:func:`~graspopt.forces.check_task_mesh`)."""

    setting: MeshSetting

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        s, ms = self.setting, state.mesh
        ax = hand_axes(ctx.hand, state.ik, s.frame, s.tau_max)
        chk = check_task_mesh(ms.seated.grasp, s.task, ax, solver=ctx.solver, **s.limits())
        state = state.with_(mesh=ms.with_(axes=ax, check=chk))
        return state, "" if chk.stable else f"3-D stability: {chk.message}"


def stability_wrenches(task: Task, points: np.ndarray) -> np.ndarray:
    """The wrenches (m, 6) (N, N m, about the mesh origin) a stable grasp holds: the task's
    own when it gives a disturbance box (its corners are task wrenches), else the task's
    load plus each corner of the box of forces up to :data:`STABILITY_FRACTION` of its
    weight (N) along every axis and moments up to that force times the grasp's radius
    (the largest distance of a contact ``points (k, 3)`` from their centroid, m)."""
    W = task_wrenches(task)
    if task.box is not None:
        return W
    f = STABILITY_FRACTION * task.mass * task.g
    radius = float(np.linalg.norm(points - points.mean(axis=0), axis=1).max())
    half = np.r_[np.full(3, f), np.full(3, f * radius)]
    corners = np.array(np.meshgrid(*[[-1.0, 1.0]] * 6, indexing="ij")).reshape(6, -1).T
    return np.vstack([W, W[0] + corners * half])


@dataclass(frozen=True)
class CheckStable:
    """Whether the grasp holds its disturbance box (:func:`stability_wrenches`) with the
    true contacts and the chosen axes: a requirement when ``required``, else a flag
    (``state.mesh.stable``)."""

    setting: MeshSetting
    required: bool = False

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        s, ms = self.setting, state.mesh
        g = ms.seated.grasp
        if s.task.box is not None:  # its corners are task wrenches: checked already
            held = np.asarray(ms.check.held, dtype=bool)
        else:
            held = withstands_mesh(g, stability_wrenches(s.task, g.points), ms.axes,
                                 solver=ctx.solver, **s.limits())
        stable = bool(held.all())
        state = state.with_(mesh=ms.with_(stable=stable, box_held=held))
        if self.required and not stable:
            return state, (f"not stable: {int((~held).sum())} of {len(held)} wrenches of the "
                           "disturbance box not held with the true contacts")
        return state, ""


@dataclass(frozen=True)
class ChooseTorques6D:
    """The joint torques to command for the chosen configuration and the true contacts:
    the minimum-norm torques holding ``safety`` times every task wrench, every fingertip
    pressing at least ``f_min`` (N, default :data:`~graspopt.pipeline.stages.PRESS_MIN`
    unless the task sets it), the unloaded squeeze ``margin`` inside every friction cone
    (:func:`~graspopt.pipeline.mesh_torques.mesh_task_torques`). ``safety=None``: the
    factor 1 (the torques that just hold the task, with the squeeze's margin)."""

    setting: MeshSetting
    safety: float | None = DEFAULT_SAFETY
    f_min: float = PRESS_MIN
    margin: float = CONE_MARGIN

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        s, ms = self.setting, state.mesh
        ax = ms.axes
        tt = mesh_task_torques(ms.seated.grasp, ms.check.wrenches, ax.points, ax.direction,
                               ax.labeling, ax.tau_max, 1.0 if self.safety is None
                               else self.safety, solver=ctx.solver,
                               f_min=self.f_min if s.f_min is None else s.f_min,
                               f_max=s.f_max, margin=self.margin)
        state = state.with_(mesh=ms.with_(torques=tt))
        return state, "" if tt.torques is not None else f"no joint torques: {tt.message}"


def mesh_stages(setting: MeshSetting, base: Stages, safety: float | None = DEFAULT_SAFETY,
                require_stable: bool = False, keep: int = 8) -> Stages:
    """The stages of a mesh run on one plane: ``base`` (the 2-D default stages with the
    run's options, :meth:`~graspopt.pipeline.stages.Stages.default`) with the mesh stages
    of the module docstring; its 2-D ranking, task check and plan are kept, its 2-D torque
    stage replaced by :class:`ChooseTorques6D`."""
    solve, rank, check = base.analysis[:3]  # SolveIK, RankByForces, CheckTask
    return Stages(closure=Chain((SeatFingertips(setting), CheckClosure())),
                  analysis=(solve, ClearMesh(setting, keep), rank, check,
                            CheckTask6D(setting), CheckStable(setting, require_stable),
                            ChooseTorques6D(setting, safety)),
                  plan=base.plan)
