"""The pipeline's report, built from the typed results of the stages."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

import numpy as np

from ..closure import ClosureResult
from ..contacts import Grasp
from ..forces import ForceDistribution, planar, task_wrenches
from ..forces.torques import TaskTorques
from ..mic import InscribedCircle
from .encode import encode
from .stages import Context, State

__all__ = ["Attempt", "GraspReport", "build_report"]


@dataclass(frozen=True)
class Attempt:
    """One try of the Fig 4.1 loop."""

    stage: str
    description: str
    success: bool
    reason: str = ""
    #: The robust quality (N per unit direction) of a candidate that passed, when the
    #: run ranked by it (``run_pipeline(robust=True)``); else None.
    quality: float | None = None


@dataclass(frozen=True, eq=False)
class GraspReport:
    """Everything the process found, serialisable to JSON (:meth:`to_dict`).

    ``success`` is True when a closed grasp, a collision-free IK solution,
    forces holding every task wrench and a certified path were found;
    otherwise ``failed_stage`` and ``message`` say where and why. ``physics``
    holds the chosen configuration's conditioning under torque control, every
    place a fingertip touches the object, the robust quality when it was
    ranked by it, and ``flags``: the reasons physics may not follow the
    prediction (empty for none; each also issued as a
    :class:`~graspopt.errors.PhysicsWarning`). Each part
    is the :func:`~graspopt.pipeline.encode` of its typed result (empty when
    the process stopped before it); the typed results themselves are in
    ``objects`` (not serialised).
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
    physics: dict = field(default_factory=dict)
    # live objects for figures and further analysis (not serialised)
    objects: dict = field(default_factory=dict, repr=False, compare=False)

    def to_dict(self) -> dict:
        d = asdict(self)
        d.pop("objects")
        d["attempts"] = [asdict(a) if not isinstance(a, dict) else a for a in self.attempts]
        return encode(d)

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
            if "achieved_safety" in self.forces:
                lines.append(f"  torques: {self.forces['torque_status']}, safety factor "
                             f"{self.forces['achieved_safety']:.3g} (asked "
                             f"{self.forces['safety']:g}); baseline peak torque "
                             f"{self.forces['baseline']['peak_torque']:.3f} N m")
        if self.stability:
            lines.append(f"  task: {self.stability['message']}")
        for f in self.physics.get("flags", ()):  # only what physics may not follow
            lines.append(f"  WARNING: {f}")
        if self.path:
            lines.append(f"  path: {self.path['n_waypoints']} waypoints, "
                         f"{self.path['length']:.3f} rad, time length "
                         f"{self.path['linf_length']:.3f} rad")
        lines.append(f"  attempts: {len(self.attempts)}")
        return "\n".join(lines)


def _forces_part(ctx: Context, d: ForceDistribution, tt: TaskTorques | None = None) -> dict:
    """The forces part: with torques chosen for a safety factor, the forces those torques
    give under the task's first wrench, the factor achieved and the baseline (the
    distribution that just balances the load); else the baseline alone."""
    w = task_wrenches(ctx.task)[0]
    wrench = encode(w if d.dim == 6 else planar(w))
    if tt is None or tt.forces is None:
        return {**encode(d), "wrench": wrench}
    # the method names both: the baseline that ranked the configurations, then the torques
    return {**encode(tt.forces), "method": f"{d.method} + fixed torques for safety "
            f"{tt.safety:g}", "wrench": wrench, "safety": tt.safety,
            "achieved_safety": tt.achieved, "max_safety": tt.max_factor,
            "torque_status": tt.status, "torque_message": tt.message,
            "baseline": {"method": d.method, "torques": encode(d.torques),
                         "peak_torque": d.peak_torque, "squeeze": d.squeeze}}


def build_report(ctx: Context, mic: InscribedCircle, selected: Grasp,
                 selected_closure: ClosureResult, attempts: list[Attempt],
                 state: State | None, failed_stage: str = "", message: str = "") -> GraspReport:
    """The report of one run: ``state`` is the chosen candidate's (None if none was)."""
    parts = {"mic": encode(mic), "grasp": encode(selected),
             "closure": encode(selected_closure)}
    objects = {"object": ctx.obj, "hand": ctx.hand, "mic_obj": mic, "grasp_obj": selected}
    if state is not None:
        ik = {**encode(state.ik), "n_solutions": len(state.ik_solutions)}
        parts.update(grasp=encode(state.grasp), closure=encode(state.closure), ik=ik,
                     forces=_forces_part(ctx, state.forces, state.torques),
                     stability=encode(state.check))
        tt = state.torques
        objects.update(grasp_obj=state.grasp, ik_obj=state.ik,
                       forces_obj=tt.forces if tt is not None and tt.forces is not None
                       else state.forces, baseline_forces_obj=state.forces,
                       torques_obj=tt, check_obj=state.check, state=state)
        if state.conditioning is not None or state.touches or state.robust is not None \
                or state.flags:
            parts["physics"] = {"conditioning": encode(state.conditioning),
                                "touches": encode(list(state.touches)),
                                "secondary_touches": sum(not t.intended for t in state.touches),
                                "robust": encode(state.robust) if state.robust else {},
                                "flags": list(state.flags)}
        if state.path is not None:
            parts["path"] = {**encode(state.path), "pregrasp": encode(state.pregrasp),
                             "start": encode(ctx.start)}
            objects["path_obj"] = state.path
    empty = {k: {} for k in ("ik", "forces", "stability", "path")}
    return GraspReport(object_name=ctx.obj.name, success=not failed_stage,
                       failed_stage=failed_stage, message=message, task=encode(ctx.task),
                       **(empty | parts), attempts=tuple(attempts), objects=objects)
