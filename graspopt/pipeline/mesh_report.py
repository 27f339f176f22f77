"""The mesh run's report: the plane, the 2-D report of its section, the true contacts, the
6-D check, the torques to command; its JSON, read back."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from functools import cached_property

import numpy as np

from ..errors import InvalidInputError
from ..forces import MeshForceDistribution, MeshTaskCheck
from ..geometry.mesh import Object3D
from ..hand import MDH, IKSolution
from .encode import encode
from .mesh_contacts import Contacts3DResult
from .mesh_pushes import LOW_MARGIN, G, PushPrediction, push_prediction, rest_axes, tip_gaps
from .mesh_torques import MeshTorques
from .report import Attempt, GraspReport

__all__ = ["MeshAttempt", "Timings", "MeshGraspReport", "MESH_REPORT_FIELDS",
           "MESH_REPORT_VERSION", "WEIGHT_FLAG", "TIP_GAP"]

#: The version of :meth:`MeshGraspReport.to_dict`'s record.
MESH_REPORT_VERSION = 3
#: The fields of the record, in order (version 3 added ``shake_predicted`` and ``pushes``).
MESH_REPORT_FIELDS = ("version", "mesh", "success", "message", "plane_index", "n_planes",
                      "stable", "require_stable", "shake_predicted", "flags", "seconds",
                      "attempts", "plane", "contacts", "stability", "torques", "pushes",
                      "report")
#: The commanded torques are flagged where they hold less than this multiple of the
#: object's weight alone (rigid contacts, :mod:`~graspopt.pipeline.mesh_pushes`): below 1
#: the weight alone makes the grasp slip, whatever the task's factor says.
WEIGHT_FLAG = 1.0
#: Fingertip spheres closer than this (m) are flagged: a slide of a few mm brings them into
#: contact (or they touch already), a contact the three-contact model does not have.
TIP_GAP = 2e-3


@dataclass(frozen=True)
class MeshAttempt(Attempt):
    """One grasp plane tried: the 2-D report's :class:`~graspopt.pipeline.Attempt` fields
    (``stage`` the 2-D run's failed stage, ``description`` the plane, ``reason`` why it
    failed) with the plane's rank ``plane`` and the time it took ``seconds`` (s)."""

    plane: int = -1
    seconds: float = 0.0


@dataclass(frozen=True)
class Timings:
    """Time spent (s): ranking the planes (``select``), grasping (``grasp``), in all."""

    select: float
    grasp: float
    total: float

    def __getitem__(self, key: str) -> float:  # the dict of earlier releases
        return getattr(self, key)

    def items(self):
        return asdict(self).items()


def _plane_part(p) -> dict:
    return encode({"source": p.source, "normal": p.normal, "origin": p.frame.origin,
                   "axes": p.frame.axes, "height": p.section.height, "mic_radius": p.mic_radius,
                   "band": p.band, "prismatic": p.prismatic, "capacity": p.capacity,
                   "palm_side": p.palm_side, "description": p.describe()})


def _torques_part(tt: MeshTorques | None) -> dict:
    if tt is None:
        return {}
    return encode({"torques": tt.torques, "safety": tt.safety, "achieved": tt.achieved,
                   "max_factor": tt.max_factor, "status": tt.status, "message": tt.message,
                   "cone_margin": tt.cone_margin, "friction_use": tt.friction_use,
                   "unloaded": tt.unloaded, "loaded": tt.loaded,
                   "squeeze": None if tt.unloaded is None else
                   float(np.linalg.norm(tt.unloaded, axis=1).sum())})


@dataclass(frozen=True, eq=False)
class MeshGraspReport:
    """What :func:`~graspopt.pipeline.mesh_run.run_pipeline_3d` found (SI units).

    ``success``: some plane gave a grasp whose true 3-D contacts hold every task wrench at
    the configuration executed. The typed results (None in a report read back with
    :meth:`from_dict`, and where the run failed): ``plane``, ``report`` (the 2-D
    :class:`~graspopt.pipeline.GraspReport` of its section, ``report.state`` the chosen
    state), ``contacts`` (the true contacts and the executed configuration ``contacts.ik``),
    ``stability`` (the 6-D task check), ``torques`` (the joint torques to command, for that
    configuration and those contacts), ``forces`` (the contact forces they give under the
    first task wrench); ``stable`` (whether the grasp holds its disturbance box,
    :func:`~graspopt.pipeline.mesh_stages.stability_wrenches`; required when
    ``require_stable``); ``pushes`` the shake's pushes (1 g along ``+-x, +-y, +-z`` with the
    weight on, mesh frame, the task's gravity as given: the object as placed) predicted
    for the commanded torques (:func:`~graspopt.pipeline.mesh_pushes.push_prediction`);
    ``rest_pushes`` the same for a stable-pose plane with gravity and the pushes along its
    resting pose (its torques are for the object resting so), and ``shake_pushes`` the one
    the shake test executes (``rest_pushes`` where there is one, else ``pushes``; the
    record's ``pushes``), ``shake_predicted`` whether it holds every push (None where not
    computed); ``attempts`` every plane tried;
    ``planes`` the ranking.
    """

    mesh_name: str
    success: bool
    message: str
    plane: object
    plane_index: int
    report: GraspReport | None
    contacts: Contacts3DResult | None
    stability: MeshTaskCheck | None
    forces: MeshForceDistribution | None
    attempts: tuple[MeshAttempt, ...]
    planes: tuple = field(repr=False, default=())
    seconds: Timings = Timings(0.0, 0.0, 0.0)
    mesh: Object3D | None = field(repr=False, default=None)
    hand: MDH | None = field(repr=False, default=None)
    torques: MeshTorques | None = None
    stable: bool | None = None
    require_stable: bool = False
    pushes: PushPrediction | None = None
    #: The record of a report read back from JSON (None: derived from the results).
    record: dict | None = field(default=None, repr=False)

    @property
    def ik(self) -> IKSolution | None:
        """The configuration executed (the one the torques are for)."""
        return None if self.contacts is None else self.contacts.ik

    @property
    def shake_predicted(self) -> bool | None:
        """Whether the commanded torques are predicted to hold every push of the shake
        test (:attr:`shake_pushes`; None where not computed)."""
        if self.record is not None:
            return self.record["shake_predicted"]
        pw = self.shake_pushes
        return None if pw is None else pw.passes

    @cached_property
    def rest_pushes(self) -> PushPrediction | None:
        """For a stable-pose plane (whose torques are computed for the object resting in
        that pose): the shake's pushes predicted with gravity and the pushes along the
        resting pose's axes (:func:`~graspopt.pipeline.mesh_pushes.rest_axes`), as
        :func:`~graspopt.sim.shake.shake_test` executes such a plane; None for any other
        plane, or without live results."""
        turn = rest_axes(self.plane)
        pw, c = self.pushes, self.contacts
        if turn is None or pw is None or c is None or self.forces is None:
            return None
        mass, com, g = self._push_load()
        return push_prediction(c.grasp, c.axes, self.forces.torques, mass, com,
                               turn @ [0.0, 0.0, -g], G, turn=turn)

    @property
    def shake_pushes(self) -> PushPrediction | None:
        """The pushes the shake test executes: :attr:`rest_pushes` for a stable-pose plane,
        :attr:`pushes` (the mesh as placed) otherwise."""
        return self.rest_pushes if self.rest_pushes is not None else self.pushes

    def _push_load(self) -> tuple[float, np.ndarray, float]:
        """The pushes' mass (kg), centre of mass (m, mesh frame) and gravity (m/s^2)."""
        pw, m = self.pushes, self.mesh
        mass = pw.force / G if pw.force > 0 else 0.2
        com = np.zeros(3) if m is None else m.center_mass(hull=not m.watertight)
        return mass, com, pw.weight / mass

    @property
    def flags(self) -> tuple[str, ...]:
        """Why physics may not follow the prediction: the 2-D state's model flags, torques
        short of the safety factor, torques that hold less than :data:`WEIGHT_FLAG` times
        the weight alone, fingertips within :data:`TIP_GAP` of each other, pushes predicted
        to slip by little (:attr:`~graspopt.pipeline.mesh_pushes.PushPrediction.marginal`),
        a grasp not stable under its disturbance box."""
        if self.record is not None:
            return tuple(self.record["flags"])
        out = []
        if self.report is not None and self.report.results is not None and \
                self.report.state is not None:
            out += self.report.state.model_flags
        if self.torques is not None and self.torques.status != "achieved":
            out.append(f"joint torques: {self.torques.message}")
        pw = self.shake_pushes
        if pw is not None and pw.weight > 0 and not pw.weight_multiple >= WEIGHT_FLAG:
            out.append(f"joint torques: the commanded torques hold {pw.weight_multiple:.3g} "
                       f"x the weight alone (rigid contacts; below {WEIGHT_FLAG:g}: the weight "
                       f"makes the grasp slip)" + (" in the resting pose" if pw.rest else ""))
        out += self._contact_flags()
        if self.success and self.stable is False:
            out.append("not stable under the disturbance box with the true contacts "
                       "(require_stable=True asks for it)")
        return tuple(out)

    def _contact_flags(self) -> list[str]:
        """The flags of crowded fingertips and of marginal pushes."""
        out, c = [], self.contacts
        if c is not None and c.centers is not None and self.hand is not None:
            gaps = tip_gaps(c.centers, self.hand.tip_radius)
            if gaps.min() < TIP_GAP:
                i, j = np.triu_indices(len(c.centers), 1)
                k = int(np.argmin(gaps))
                out.append(f"crowded fingertips: the fingertips at contacts {i[k]} and "
                           f"{j[k]} are {gaps[k] * 1e3:.1f} mm apart (under "
                           f"{TIP_GAP * 1e3:g} mm: they touch, or a slide makes them touch; "
                           f"the three-contact model does not see it)")
        pw = self.shake_pushes
        if pw is not None and pw.marginal.any():
            few = ", ".join(f"{lab} {x:.2f} x" for lab, x, m in
                            zip(pw.labels, pw.multiples, pw.marginal, strict=True) if m)
            rest = "every push predicted to slip is" if pw.marginal.sum() == len(pw.lost()) \
                else "not every push predicted to slip is"
            out.append(f"low margin: push(es) {few} held to under 1 x (at least "
                       f"{LOW_MARGIN:g} x): a slip the rigid model predicts there may catch (a "
                       f"fingertip slides a few mm and re-seats), so the shake may hold it; "
                       f"{rest} marginal")
        return out

    # -- JSON -------------------------------------------------------------------------
    @cached_property
    def _record(self) -> dict:
        if self.record is not None:
            return self.record
        c, chk = self.contacts, self.stability
        d = {"version": MESH_REPORT_VERSION, "mesh": self.mesh_name, "success": self.success,
             "message": self.message, "plane_index": self.plane_index,
             "n_planes": len(self.planes), "stable": self.stable,
             "require_stable": self.require_stable,
             "shake_predicted": self.shake_predicted, "flags": list(self.flags),
             "seconds": asdict(self.seconds), "attempts": [asdict(a) for a in self.attempts],
             "plane": {} if self.plane is None else _plane_part(self.plane),
             "contacts": {}, "stability": {}, "torques": _torques_part(self.torques),
             "pushes": {} if self.shake_pushes is None else self.shake_pushes.to_dict(),
             "report": {} if self.report is None else self.report.to_dict()}
        if c is not None and c.grasp is not None:
            d["contacts"] = {"points": c.grasp.points, "normals": c.grasp.normals,
                             "tilt": c.tilt, "offsets": c.offsets, "clearance": c.clearance,
                             "theta": c.ik.theta, "labeling": list(c.ik.labeling),
                             "mirrored": c.ik.mirrored}
        if chk is not None:
            d["stability"] = {"stable": chk.stable, "margins": chk.margins,
                              "worst": chk.worst, "message": chk.message}
        return encode(d)

    def to_dict(self) -> dict:
        """The JSON record (:data:`MESH_REPORT_FIELDS`): plain data, SI units."""
        return dict(self._record)

    def to_json(self, **kw) -> str:
        return json.dumps(self.to_dict(), **({"indent": 1} | kw))

    @classmethod
    def from_dict(cls, d: dict) -> MeshGraspReport:
        """A report from its record (:meth:`to_dict`), without live objects."""
        if not isinstance(d, dict) or set(d) != set(MESH_REPORT_FIELDS):
            got = sorted(d) if isinstance(d, dict) else type(d).__name__
            raise InvalidInputError(f"not a mesh report record: fields {got}, expected "
                                    f"{list(MESH_REPORT_FIELDS)}")
        if d["version"] != MESH_REPORT_VERSION:
            raise InvalidInputError(f"mesh report record version {d['version']}, this "
                                    f"release reads {MESH_REPORT_VERSION}")
        rep = GraspReport.from_dict(d["report"]) if d["report"] else None
        return cls(d["mesh"], d["success"], d["message"], None, d["plane_index"], rep, None,
                   None, None, tuple(MeshAttempt(**a) for a in d["attempts"]),
                   seconds=Timings(**d["seconds"]), stable=d["stable"],
                   require_stable=d["require_stable"], record=dict(d))

    # -- text -------------------------------------------------------------------------
    def summary(self) -> str:
        """A few lines (lengths mm, forces N, torques N m, angles rad), from the record."""
        d = self._record
        lines = [f"mesh {d['mesh']}: {'SUCCESS' if d['success'] else 'FAILED'}"
                 + ("" if d["success"] else f": {d['message']}"),
                 f"  planes ranked: {d['n_planes']}, tried: {len(d['attempts'])}"]
        if d["success"]:
            lines += _success_lines(d)
        for f in d["flags"]:
            lines.append(f"  WARNING: {f}")
        for a in d["attempts"]:
            lines.append(f"    [{a['plane']}] {'ok ' if a['success'] else 'no '} "
                         f"{a['description']}"
                         + (f" -- {a['stage']}: {a['reason']}" if a["reason"] else ""))
        lines.append("  time: " + ", ".join(f"{k} {v:.2f} s" for k, v in d["seconds"].items()))
        return "\n".join(lines)

    def __repr__(self) -> str:
        """The summary (a report at a prompt prints its lines, not its planes)."""
        return f"<MeshGraspReport\n{self.summary()}\n>"


def _success_lines(d: dict) -> list[str]:
    """The summary's lines of a successful run (the record ``d``)."""
    out = []
    c, t = d["contacts"], d["torques"]
    out.append(f"  plane #{d['plane_index']}: {d['plane']['description']}")
    if c:
        out.append(f"  3-D contacts: tilt {np.round(c['tilt'], 4).tolist()} rad, tip"
                   f" offsets {np.round(np.array(c['offsets']) * 1e3, 3).tolist()} "
                   f"mm, clearance {c['clearance'] * 1e3:.1f} mm")
    if d["stability"]:
        out.append(f"  task (6-D): {d['stability']['message']}")
    if d["stable"] is not None:
        out.append(f"  disturbance box: {'stable' if d['stable'] else 'NOT stable'}"
                   + (" (required)" if d["require_stable"] else ""))
    if d["pushes"]:
        out.append(_pushes_line(d["pushes"]))
    if t and t["torques"] is not None:
        out.append(f"  torques (true contacts, executed configuration): "
                   f"{np.round(t['torques'], 3).tolist()} N m, {t['status']}, "
                   f"safety {t['achieved']:.3g} (asked {t['safety']:g}); unloaded "
                   f"squeeze {t['squeeze']:.2f} N, friction use <= "
                   f"{max(t['friction_use']):.3f} of mu")
    return out


def _pushes_line(pw: dict) -> str:
    """The summary's line of the shake's predicted pushes (the record's ``pushes``)."""
    lost = [lab for lab, h in zip(pw["labels"], pw["held"], strict=True) if not h]
    multiples = ", ".join(f"{lab} {x:.2g}" for lab, x in zip(pw["labels"], pw["multiples"],
                                                             strict=True))
    pose = ", the resting pose's axes" if pw.get("frame") == "rest" else ""
    return (f"  shake (1 g pushes, weight on{pose}; fixed torques, rigid contacts): "
            + ("predicted to pass" if pw["passes"] else
               "predicted to fail: " + ", ".join(lost) + " slip")
            + f"; push multiples held {multiples}; weight alone {pw['weight_multiple']:.3g} x")
