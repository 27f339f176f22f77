"""The JSON parts of a run with any hand (:mod:`.hand_run`): the hand, its placement, its
forces and joint torques, the task check and the skipped path.

:func:`hand_parts` gives, for a report of a hand other than the MDH, the parts that differ
from the MDH's: ``hand`` (name, fingers, joints, limits, tip radii), ``ik`` (the chosen
:class:`~graspopt.hand.Placement`: joints ``q``, palm ``rotation`` and ``translation``,
``fingers``, with every placement found, ``n_solutions``, and the finger assignments
tried), ``forces`` (per-joint torques per task wrench, the capacity, the safety factor
achieved), ``stability`` and ``path`` (``{"status": "skipped", "reason": ...}``).
"""

from __future__ import annotations

import numpy as np

from ..hand import MDH, Placement
from .encode import encode
from .hand_forces import HandForces
from .hand_stages import HandState
from .stages import Context, State

__all__ = ["hand_part", "hand_parts", "is_hand_run"]


@encode.register
def _placement(p: Placement) -> dict:
    return encode({"q": p.q, "rotation": p.rotation, "translation": p.translation,
                   "fingers": list(p.fingers), "residual": p.residual,
                   "at_limit": list(p.at_limit), "self_clearance": p.self_clearance,
                   "reachable": p.reachable, "reason": p.reason})


@encode.register
def _hand_forces(f: HandForces) -> dict:
    tau = None if f.torques is None else f.torques[0]
    return encode({
        "method": f"hand: minimum-norm forces holding {f.achieved:.6g} x each task wrench, "
                  "tau = J^T f per joint", "spatial": f.spatial,
        "torques": tau, "torques_per_wrench": f.torques, "forces": f.forces,
        "peak_torque": f.peak_torque, "torque_limits": f.torque_limits,
        "capacity": f.capacity, "binding": [list(b) for b in f.binding],
        "safety": f.safety, "achieved_safety": f.achieved, "torque_status": f.status,
        "torque_message": f.message, "wrenches": f.wrenches, "contact": f.contact,
        "torsion": f.torsion})


def is_hand_run(ctx: Context) -> bool:
    """Whether the run's hand is another than the MDH."""
    return not isinstance(ctx.hand, MDH)


def hand_part(hand: object) -> dict:
    """The ``hand`` part: what the report says of the hand (SI units)."""
    return encode({"name": hand.name, "path": getattr(hand, "path", None),
                   "n_fingers": hand.n_fingers, "n_joints": hand.n_joints,
                   "joint_names": list(getattr(hand, "joint_names", ())),
                   "tip_names": list(getattr(hand, "tip_names", ())),
                   "finger_joints": [list(f) for f in hand.finger_joints],
                   "joint_range": hand.joint_range, "torque_limits": hand.torque_limits,
                   "tip_radii": hand.tip_radii,
                   "contact_model": getattr(hand, "contact_model", "point_friction"),
                   "torsion_radius": getattr(hand, "torsion_radius", None)})


def _ik_part(hs: HandState) -> dict:
    out = encode(hs.placement) if hs.placement is not None else {}
    i = next((i for i, p in enumerate(hs.placements) if p is hs.placement), None)
    head = {"object_clearance": encode(hs.clearance[i])} if i is not None else {}
    return {**out, **head,
            "n_solutions": int(sum(hs.usable)),
            "placements": [{**encode(p), "object_clearance": encode(c), "usable": bool(u),
                            "why_not": "" if u else hs.reason(k)}
                           for k, (p, c, u) in enumerate(zip(hs.placements, hs.clearance,
                                                             hs.usable, strict=True))],
            "assignments": [list(a) for a in hs.assignments]}


def hand_parts(ctx: Context, state: State | None, last: State | None = None) -> dict:
    """The parts of a hand run that differ from the MDH's (module docstring). When no
    candidate passed: ``hand``, and as ``ik`` the last analysed candidate's placements
    (each with why it is not usable; no ``q``: none was chosen) when it had any."""
    parts = {"hand": hand_part(ctx.hand)}
    if state is None or state.hand is None:
        if last is not None and last.hand is not None and last.hand.placements:
            parts["ik"] = {**_ik_part(last.hand), "contacts": encode(last.grasp)}
        return parts
    hs, f = state.hand, state.hand.forces
    parts["ik"] = _ik_part(hs)
    if f is not None:
        parts["forces"] = encode(f)
        worst = int(np.argmin(f.capacity))
        parts["stability"] = encode({"stable": f.holds, "capacity": f.capacity,
                                     "limiting": worst, "message": f.message})
    why = state.info.get("path_skipped")
    parts["path"] = {"status": "skipped", "reason": why} if why else {}
    parts["physics"] = {}
    return parts
