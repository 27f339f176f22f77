"""One JSON encoder per typed result: the report and the command line both use these.

:func:`encode` turns any result graspopt returns (:class:`~graspopt.mic.InscribedCircle`,
:class:`~graspopt.contacts.Grasp`, :class:`~graspopt.closure.ClosureResult`,
:class:`~graspopt.hand.IKSolution`, :class:`~graspopt.forces.ForceDistribution`,
:class:`~graspopt.forces.TaskCheck`, :class:`~graspopt.planning.Path`, the physics
measures :class:`~graspopt.withstand.conditioning.Conditioning`,
:class:`~graspopt.hand.touch.Touch`, :class:`~graspopt.withstand.robust.RobustCapacity` and
:class:`~graspopt.withstand.sensitivity.Sensitivity`,
the chosen torques :class:`~graspopt.forces.torques.TaskTorques`),
and any nesting
of dicts, lists and numpy values around them, into plain JSON data: numbers as
numbers, enums by their value, and ``None`` (JSON ``null``) for a non-finite number (a
missing value: not computed, or unbounded). Register an encoder for a new result type
with ``@encode.register``.
"""

from __future__ import annotations

import dataclasses
import enum
from functools import singledispatch

import numpy as np

from ..closure import ClosureResult
from ..contacts import Grasp
from ..forces import ForceDistribution, Task, TaskCheck
from ..forces.torques import TaskTorques
from ..hand import IKSolution
from ..hand.touch import Touch
from ..mic import InscribedCircle
from ..planning import Path
from ..withstand.conditioning import Conditioning
from ..withstand.robust import RobustCapacity
from ..withstand.sensitivity import Sensitivity

__all__ = ["encode"]


@singledispatch
def encode(x: object) -> object:
    """Plain JSON data (dicts, lists, floats, str, bool, None) for ``x``."""
    if isinstance(x, dict):
        return {str(k): encode(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [encode(v) for v in x]
    if isinstance(x, np.ndarray):
        return encode(x.tolist())
    if isinstance(x, enum.Enum):
        return encode(x.value)
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        return v if np.isfinite(v) else None
    return x


@encode.register
def _mic(m: InscribedCircle) -> dict:
    return encode({"center": m.center, "radius": m.radius, "n_contacts": len(m.contacts),
                   "separation": m.separation, "max_gap": m.max_gap, "method": m.method,
                   "contacts": [{"point": c.point, "normal": c.normal, "kind": c.kind}
                                for c in m.contacts]})


@encode.register
def _grasp(g: Grasp) -> dict:
    return encode({"points": g.points, "normals": g.normals, "mu": float(g.mu[0]),
                   "model": g.model, "construction": g.info.get("construction", "given")})


@encode.register
def _closure(c: ClosureResult) -> dict:
    return encode({"closed": c.closed, "margin": c.margin, "rank": c.rank})


@encode.register
def _ik(s: IKSolution) -> dict:
    return encode({"theta": s.theta, "alpha": s.alpha, "labeling": list(s.labeling),
                   "palm_pose": s.palm_pose, "mirrored": s.mirrored, "in_range": s.in_range,
                   "clearance": s.clearance, "residual": s.residual})


@encode.register
def _forces(d: ForceDistribution) -> dict:
    return encode({"method": d.method, "feasible": d.feasible, "status": d.status,
                   "message": d.message, "forces": d.forces, "torques": d.torques,
                   "normal": d.normal, "tangential": d.tangential, "torsion": d.torsion,
                   "cone_margin": d.cone_margin, "objective": d.objective,
                   "squeeze": d.squeeze, "peak_torque": d.peak_torque})


@encode.register
def _task_check(c: TaskCheck) -> dict:
    return encode({"stable": c.stable, "spatial": c.spatial, "margins": c.margins,
                   "held": c.held, "limiting": list(c.limiting), "worst": c.worst,
                   "message": c.message})


@encode.register
def _path(p: Path) -> dict:
    return encode({"waypoints": p.waypoints, "length": p.length, "linf_length": p.linf_length,
                   "n_waypoints": len(p.waypoints), "method": p.method, "metric": p.metric,
                   "certified_margin": p.certified_margin})


@encode.register
def _task(t: Task) -> dict:
    return encode({f.name: getattr(t, f.name) for f in dataclasses.fields(t)})


@encode.register
def _conditioning(c: Conditioning) -> dict:
    return encode({"rcond": c.rcond, "well_conditioned": c.well_conditioned,
                   "through_axis": list(c.through_axis), "torque_per_newton": c.torque_per_newton,
                   "message": c.message})


@encode.register
def _touch(t: Touch) -> dict:
    return encode({"finger": t.finger, "point": t.point, "normal": t.normal, "gap": t.gap,
                   "intended": t.intended})


@encode.register
def _robust(r: RobustCapacity) -> dict:
    return encode({"quality": r.quality, "retained": r.retained, "nominal": r.nominal,
                   "worst": r.worst, "perturbations": list(r.labels)})


@encode.register
def _sensitivity(s: Sensitivity) -> dict:
    label, d = s.worst
    return encode({"per_mm": s.per_mm, "sensitive": s.sensitive, "threshold": s.threshold,
                   "shift": s.shift, "nominal": s.nominal, "worst": label,
                   "worst_direction": d, "message": s.message})


@encode.register
def _task_torques(t: TaskTorques) -> dict:
    return encode({"torques": t.torques, "safety": t.safety, "achieved": t.achieved,
                   "max_factor": t.max_factor, "status": t.status, "message": t.message,
                   "spatial": t.spatial, "n_wrenches": len(t.wrenches)})
