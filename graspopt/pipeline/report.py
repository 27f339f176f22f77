"""The pipeline's report: the typed results of one run, and their JSON.

A :class:`GraspReport` of :func:`~graspopt.run_pipeline` holds the typed results
(:attr:`~GraspReport.context`, :attr:`~GraspReport.circle`,
:attr:`~GraspReport.selected` and :attr:`~GraspReport.selected_closure`, the chosen
:attr:`~GraspReport.state`, the attempts). Its JSON parts (``mic``, ``grasp``,
``closure``, ``ik``, ``forces``, ``stability``, ``path``, ``physics``, ``task``) are
dict views derived from them, each the :func:`~graspopt.pipeline.encode` of its typed
result; :meth:`GraspReport.to_dict` gives the record of :data:`REPORT_FIELDS` and
:meth:`GraspReport.from_dict` reads one back (without live objects).
"""

from __future__ import annotations

import json
import warnings
from dataclasses import asdict, dataclass, field
from functools import cached_property

import numpy as np

from ..closure import ClosureResult
from ..contacts import Grasp
from ..errors import InvalidInputError, ReportNotLiveError
from ..forces import ForceDistribution, planar
from ..forces.torques import TaskTorques
from ..mic import InscribedCircle
from .encode import encode
from .hand_report import hand_parts, is_hand_run
from .stages import Context, State

__all__ = ["Attempt", "GraspReport", "RunResults", "ReportNotLiveError", "REPORT_FIELDS",
           "PARTS", "build_report"]

#: The JSON parts of a report, each a dict (empty when the run stopped before it).
PARTS = ("task", "mic", "grasp", "closure", "ik", "forces", "stability", "path", "physics")
#: The fields of a report's JSON record (:meth:`GraspReport.to_dict`), in order:
#: ``object_name`` (str), ``success`` (bool), ``failed_stage`` (str, ``""``,
#: ``"closure"``, ``"analysis"`` or ``"planning"``), ``message`` (str), the parts
#: ``task`` ... ``path`` (dicts of plain JSON data, SI units), ``attempts`` (a list of
#: :class:`Attempt` fields) and ``physics`` (a dict). Numbers are JSON numbers; a
#: missing or non-finite one (not computed, unbounded) is ``null`` (None), and reads back
#: as None (:meth:`GraspReport.from_dict`).
REPORT_FIELDS = ("object_name", "success", "failed_stage", "message", "task", "mic",
                 "grasp", "closure", "ik", "forces", "stability", "path", "attempts",
                 "physics")
#: A run with a hand other than the MDH (:mod:`.hand_run`) adds the part ``hand`` after
#: :data:`REPORT_FIELDS` (:func:`~graspopt.pipeline.hand_report.hand_parts`: its ``ik``
#: is the chosen placement, its ``forces`` the joint torques per task wrench, its
#: ``path`` ``{"status": "skipped", ...}``); an MDH run's record has no ``hand``.
HAND_FIELD = "hand"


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
class RunResults:
    """The typed results of one run (live objects of this session).

    Attributes
    ----------
    context : Context
        The run's fixed inputs: object, hand, task, limits, solver, start.
    circle : InscribedCircle
        The object's maximal inscribed circle (m).
    selected : Grasp
        The grasp the selector chose from it (before any modification).
    selected_closure : ClosureResult
        Its force closure.
    state : State or None
        The chosen candidate's state (None when no candidate passed the analysis).
    last : State or None
        When none passed, the last candidate analysed (a run with another hand than the
        MDH reports its placements and why each is not usable); else None.
    """

    context: Context
    circle: InscribedCircle
    selected: Grasp
    selected_closure: ClosureResult
    state: State | None = None
    last: State | None = None


@dataclass(frozen=True, eq=False)
class GraspReport:
    """Everything the process found: typed results, and their JSON (:meth:`to_dict`).

    ``success`` is True when a closed grasp, a collision-free IK solution, forces
    holding every task wrench and a certified path were found; otherwise
    ``failed_stage`` and ``message`` say where and why.

    The typed results (live objects of this session; a report read back with
    :meth:`from_dict` has none, and asking for one raises
    :class:`ReportNotLiveError`): :attr:`context`, :attr:`circle`, :attr:`selected`,
    :attr:`selected_closure` and the chosen :attr:`state` (``r.state.grasp``,
    ``r.state.ik``, ``r.state.forces``, ``r.state.torques``, ``r.state.check``,
    ``r.state.path``, ...; None when the run stopped before a candidate passed).

    The JSON parts, dict views of those results (:data:`PARTS`; empty when the process
    stopped before them): ``mic``, ``grasp`` and ``closure`` (the chosen grasp's, else
    the selected one's), ``ik`` (with ``n_solutions``), ``forces`` (the forces the
    commanded torques give, with ``torques`` in N m, ``torque_status``,
    ``achieved_safety`` and the ``baseline`` distribution), ``stability``, ``path``
    (with ``pregrasp`` and ``start``, rad), ``physics`` (the chosen configuration's
    conditioning under torque control, every place a fingertip touches the object,
    the robust quality when ranked by it, and ``flags``: the reasons physics may not
    follow the prediction, each also issued as a
    :class:`~graspopt.errors.PhysicsWarning`) and ``task``.
    """

    object_name: str
    success: bool
    failed_stage: str
    message: str
    attempts: tuple[Attempt, ...]
    #: The typed results; None in a report read back from JSON.
    results: RunResults | None = field(default=None, repr=False)
    #: The JSON parts of a report read back from JSON (None: derived from ``results``).
    record: dict | None = field(default=None, repr=False)

    # -- the typed results ------------------------------------------------------------
    def _live(self) -> RunResults:
        if self.results is None:
            raise ReportNotLiveError(
                f"this report of {self.object_name!r} was read back from JSON: it has no "
                "live objects (context, circle, selected grasp, state); use its JSON parts "
                "(r.grasp, r.ik, r.forces, ...) or run run_pipeline in this session")
        return self.results

    @property
    def context(self) -> Context:
        """The run's fixed inputs (:class:`~graspopt.pipeline.Context`)."""
        return self._live().context

    @property
    def circle(self) -> InscribedCircle:
        """The object's maximal inscribed circle (m)."""
        return self._live().circle

    @property
    def selected(self) -> Grasp:
        """The grasp the selector chose from the circle (before any modification)."""
        return self._live().selected

    @property
    def selected_closure(self) -> ClosureResult:
        """The force closure of :attr:`selected`."""
        return self._live().selected_closure

    @property
    def state(self) -> State | None:
        """The chosen candidate's :class:`~graspopt.pipeline.State` (None if none was)."""
        return self._live().state

    # -- the JSON parts ---------------------------------------------------------------
    @cached_property
    def _parts(self) -> dict:
        """Every part of :data:`PARTS`: the record's, or derived once from the results."""
        if self.record is not None:
            return self.record
        return _parts(self.results)

    @property
    def task(self) -> dict:
        """The task (JSON): mass (kg), centre of mass (m), gravity, accelerations, disturbances."""
        return self._parts["task"]

    @property
    def mic(self) -> dict:
        """The maximal inscribed circle (JSON): centre and radius (m), contacts, separation."""
        return self._parts["mic"]

    @property
    def grasp(self) -> dict:
        """The chosen grasp (JSON; else the selected one): points (m), normals, mu, construction."""
        return self._parts["grasp"]

    @property
    def closure(self) -> dict:
        """Its force closure (JSON): closed, margin, rank."""
        return self._parts["closure"]

    @property
    def ik(self) -> dict:
        """The chosen IK solution (JSON): theta (rad), alpha, labeling, palm pose; n_solutions."""
        return self._parts["ik"]

    @property
    def forces(self) -> dict:
        """The forces (JSON) under the commanded torques (N, N m), with the baseline."""
        return self._parts["forces"]

    @property
    def stability(self) -> dict:
        """The task check (JSON): stable, margins (N) per task wrench, limiting."""
        return self._parts["stability"]

    @property
    def path(self) -> dict:
        """The certified path (JSON): waypoints, lengths (rad), pregrasp and start (rad)."""
        return self._parts["path"]

    @property
    def physics(self) -> dict:
        """The physics measures (JSON): conditioning, touches, robust quality, flags."""
        return self._parts["physics"]

    @property
    def hand(self) -> dict:
        """The hand of a run with another hand than the MDH (JSON: name, fingers, joints,
        limits, tip radii); empty for the MDH."""
        return self._parts.get(HAND_FIELD, {})

    @property
    def objects(self) -> dict:
        """Deprecated: the typed results by the string keys of earlier releases
        (``"object"``, ``"hand"``, ``"mic_obj"``, ``"grasp_obj"``, ``"ik_obj"``,
        ``"forces_obj"``, ``"baseline_forces_obj"``, ``"torques_obj"``, ``"check_obj"``,
        ``"state"``, ``"path_obj"``); empty for a report read back from JSON. Use the
        attributes (``r.context.obj``, ``r.state.ik``, ...)."""
        warnings.warn("GraspReport.objects is deprecated: use the attributes (r.context.obj, "
                      "r.context.hand, r.circle, r.state.grasp, r.state.ik, "
                      "r.state.commanded_forces, r.state.path, ...)", DeprecationWarning,
                      stacklevel=2)
        return {} if self.results is None else _objects(self.results)

    # -- JSON -------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The JSON record (:data:`REPORT_FIELDS`): plain data, SI units."""
        head = {"object_name": self.object_name, "success": self.success,
                "failed_stage": self.failed_stage, "message": self.message}
        parts = self._parts
        d = {**head, **{k: parts[k] for k in PARTS if k != "physics"},
             "attempts": [asdict(a) if not isinstance(a, dict) else a for a in self.attempts],
             "physics": parts["physics"]}
        if parts.get(HAND_FIELD):  # a run with another hand than the MDH
            d[HAND_FIELD] = parts[HAND_FIELD]
        return encode(d)

    def to_json(self, **kw) -> str:
        return json.dumps(self.to_dict(), **({"indent": 1} | kw))

    @classmethod
    def from_dict(cls, d: dict) -> GraspReport:
        """A report from its JSON record (:meth:`to_dict`): the same parts, no live
        objects (:attr:`state` and the other typed results raise
        :class:`ReportNotLiveError`). ``physics`` may be missing (records before it)."""
        if not isinstance(d, dict):
            raise InvalidInputError(f"a report record is a dict, got {type(d).__name__}")
        missing = [k for k in REPORT_FIELDS if k not in d and k != "physics"]
        unknown = sorted(set(d) - set(REPORT_FIELDS) - {HAND_FIELD})
        if missing or unknown:
            raise InvalidInputError(f"not a report record: missing {missing}, unknown "
                                    f"{unknown} (the fields are {list(REPORT_FIELDS)})")
        record = {k: d.get(k, {}) for k in PARTS}
        if d.get(HAND_FIELD):
            record[HAND_FIELD] = d[HAND_FIELD]
        return cls(d["object_name"], d["success"], d["failed_stage"], d["message"],
                   tuple(Attempt(**a) for a in d["attempts"]), record=record)

    def summary(self) -> str:
        """A few human-readable lines (lengths mm, forces N, torques N m, angles rad)."""
        lines = [f"object {self.object_name}: {'SUCCESS' if self.success else 'FAILED'}"
                 + ("" if self.success else f" at {self.failed_stage}: {self.message}")]
        if self.mic:
            lines.append(f"  MIC: radius {_num(self.mic['radius'], '.2f', 1e3)} mm, "
                         f"{self.mic['n_contacts']} contacts, {self.mic['separation']}")
        if self.grasp:
            lines.append(f"  grasp: {self.grasp['construction']}, mu {self.grasp['mu']}, "
                         f"closed {self.closure.get('closed')} (margin "
                         f"{_num(self.closure.get('margin'), '.3g')})")
        if self.hand:
            lines += _hand_lines(self.hand, self.ik, self.forces)
        elif self.ik:
            lines.append(f"  IK: {self.ik['n_solutions']} solutions; chosen theta "
                         f"{np.round(self.ik['theta'], 3).tolist()} rad, labeling "
                         f"{self.ik['labeling']}")
        if not self.hand:
            lines += _forces_lines(self.forces)
        if self.stability:
            lines.append(f"  task: {self.stability['message']}")
        for f in self.physics.get("flags", ()):  # only what physics may not follow
            lines.append(f"  WARNING: {f}")
        if self.path.get("status") == "skipped":
            lines.append(f"  path: {self.path['reason']}")
        elif self.path:
            lines.append(f"  path: {self.path['n_waypoints']} waypoints, "
                         f"{_num(self.path['length'], '.3f')} rad, time length "
                         f"{_num(self.path['linf_length'], '.3f')} rad")
        lines.append(f"  attempts: {len(self.attempts)}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        """The summary (a report at a prompt prints its few lines, not its parts)."""
        return f"<GraspReport\n{self.summary()}\n>"


def _num(x, spec: str, scale: float = 1.0) -> str:
    """A JSON number formatted by ``spec`` (times ``scale``); ``n/a`` for a missing one
    (None: not computed or non-finite)."""
    if x is None or not np.isfinite(x):
        return "n/a"
    return format(x * scale, spec)


def _forces_lines(forces: dict) -> list[str]:
    """The summary's lines of the forces part (none when it is empty)."""
    if not forces:
        return []
    lines = [f"  forces ({forces['method']}): squeeze {_num(forces['squeeze'], '.2f')} N, "
             f"peak torque {_num(forces['peak_torque'], '.3f')} N m"]
    if "achieved_safety" in forces:
        lines.append(f"  torques: {forces['torque_status']}, safety factor "
                     f"{_num(forces['achieved_safety'], '.3g')} (asked "
                     f"{_num(forces['safety'], 'g')}); baseline peak torque "
                     f"{_num(forces['baseline']['peak_torque'], '.3f')} N m")
    return lines


def _hand_lines(hand: dict, ik: dict, forces: dict) -> list[str]:
    """The summary's lines of a run with another hand than the MDH."""
    lines = [f"  hand: {hand['name']}, {hand['n_fingers']} fingers x {hand['n_joints']} "
             "joints"]
    if ik and "q" in ik:
        lines.append(f"  placement: {ik['n_solutions']} usable of {len(ik['placements'])}; "
                     f"fingers {ik['fingers']}, q {np.round(ik['q'], 3).tolist()}")
    elif ik:  # no candidate passed: the last one's placements, none chosen
        lines.append(f"  placement: none chosen; the last candidate's {len(ik['placements'])} "
                     f"placements, {ik['n_solutions']} usable")
    if forces:
        lines.append(f"  torques: {forces['torque_status']}, safety factor "
                     f"{_num(forces['achieved_safety'], '.3g')} (asked "
                     f"{_num(forces['safety'], 'g')}), peak joint torque "
                     f"{_num(forces['peak_torque'], '.3f')} (N m; N for slides), capacity "
                     f"{_num(min(c for c in forces['capacity'] if c is not None), '.3g')} "
                     "x the task")
    return lines


def _forces_part(ctx: Context, d: ForceDistribution, tt: TaskTorques | None = None) -> dict:
    """The forces part: with torques chosen for a safety factor, the forces those torques
    give under the task's first wrench, the factor achieved and the baseline (the
    distribution that just balances the load); else the baseline alone."""
    w = ctx.wrenches[0]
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


def _physics_part(state: State) -> dict:
    """The chosen state's physics measures (empty when none was taken)."""
    if state.conditioning is None and not state.touches and state.robust is None \
            and not state.flags:
        return {}
    return {"conditioning": encode(state.conditioning),
            "touches": encode(list(state.touches)),
            "secondary_touches": sum(not t.intended for t in state.touches),
            "robust": encode(state.robust) if state.robust else {},
            "flags": list(state.flags)}


def _parts(res: RunResults) -> dict:
    """Every JSON part of :data:`PARTS`, each the encoding of its typed result."""
    ctx, state = res.context, res.state
    parts = {"task": encode(ctx.task), "mic": encode(res.circle), "grasp": encode(res.selected),
             "closure": encode(res.selected_closure),
             **{k: {} for k in ("ik", "forces", "stability", "path", "physics")}}
    if is_hand_run(ctx):  # another hand than the MDH: its own parts
        if state is not None:
            parts.update(grasp=encode(state.grasp), closure=encode(state.closure))
        return {**parts, **hand_parts(ctx, state, res.last)}
    if state is None:
        return parts
    parts.update(grasp=encode(state.grasp), closure=encode(state.closure),
                 ik={**encode(state.ik), "n_solutions": len(state.ik_solutions)},
                 forces=_forces_part(ctx, state.forces, state.torques),
                 stability=encode(state.check), physics=_physics_part(state))
    if state.path is not None:
        parts["path"] = {**encode(state.path), "pregrasp": encode(state.pregrasp),
                         "start": encode(ctx.start)}
    return parts


def _objects(res: RunResults) -> dict:
    """The deprecated ``objects`` dict of :class:`GraspReport`."""
    ctx, state = res.context, res.state
    out = {"object": ctx.obj, "hand": ctx.hand, "mic_obj": res.circle,
           "grasp_obj": res.selected}
    if state is not None:
        out.update(grasp_obj=state.grasp, ik_obj=state.ik, forces_obj=state.commanded_forces,
                   baseline_forces_obj=state.forces, torques_obj=state.torques,
                   check_obj=state.check, state=state)
        if state.path is not None:
            out["path_obj"] = state.path
    return out


def build_report(ctx: Context, mic: InscribedCircle, selected: Grasp,
                 selected_closure: ClosureResult, attempts: list[Attempt],
                 state: State | None, failed_stage: str = "", message: str = "",
                 last: State | None = None) -> GraspReport:
    """The report of one run: ``state`` is the chosen candidate's (None if none was),
    ``last`` the last candidate analysed when none passed."""
    return GraspReport(ctx.obj.name, not failed_stage, failed_stage, message, tuple(attempts),
                       results=RunResults(ctx, mic, selected, selected_closure, state, last))
