"""The mesh route for any hand: ``grasp_mesh(mesh, hand=NAME | FILE | Hand)``.

The MDH's mesh route (:mod:`.mesh_run`) with the hand stages of :mod:`.hand_stages`:

1. the grasp planes ranked by :func:`~graspopt.closure.plane.select_grasp_plane`, whose
   reach and tube scores are the thesis MDH's (the ranking asks the MDH's geometry; for
   another hand they only order the planes, the hand's own placement decides);
2. for each usable plane in rank order (at most ``max_planes``), the 2-D run with the hand
   on its section (:func:`~graspopt.pipeline.hand_run.run_hand_pipeline`, the task in the
   plane frame);
3. the chosen placement taken into the mesh frame and its fingertips **seated** on the
   mesh: each contact becomes the mesh's closest point to its fingertip sphere's centre,
   the inward normal the direction from the centre to it (the true, tilted normal), and
   the hand is placed again on those contacts (:func:`~graspopt.hand.place_contacts`, the
   reachable placement nearest the last), until every sphere touches the mesh within
   :data:`SEAT_TOL` (at most :data:`SEAT_ROUNDS` rounds);
4. the fingertips not on a contact must clear the mesh, the hand's links and palm clear it
   by more than :data:`~graspopt.pipeline.hand_links.LINK_CLEAR` (the simulated convex
   pieces stand out of the mesh; :func:`~graspopt.pipeline.hand_links.link_clearance`:
   the 2-D run checks the section only, and a link through the mesh away from the plane
   throws the object out in MuJoCo; a placement that fails this is first steered clear
   along its fingertips' null space, :func:`~graspopt.hand.place.clear_placement`, the
   fingertips kept on the contacts), and the task (in the mesh frame) must be held with
   the true contacts: the capacity and per-joint torques of
   :func:`~graspopt.pipeline.hand_forces.contact_forces` (6-D, Coulomb cones, the hand's
   joint limits, the safety factor). The 2-D run's chosen placement is tried first, then
   its other usable placements (at most :data:`MAX_PLACEMENTS` in all).

The first plane that passes is the answer, every plane tried recorded with its reason.
There is no path.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from .._validate import as_choice, as_count, as_instance, as_scalar
from ..closure.plane import GraspPlane, select_grasp_plane, task_for_plane, task_in_plane
from ..errors import GraspOptError, InvalidInputError
from ..forces import load_task, task_wrenches
from ..forces.torques import DEFAULT_SAFETY
from ..geometry.mesh import MESH_UNITS, Object3D, as_mesh
from ..hand import Hand, Placement, place_contacts
from .encode import encode
from .hand_forces import HandForces, contact_forces
from .hand_links import LINK_CLEAR, clear_links
from .hand_report import hand_part
from .hand_run import run_hand_pipeline
from .hand_stages import PLACE_SEEDS
from .mesh_contacts import lift_task, task_dict
from .mesh_report import MeshAttempt
from .report import GraspReport
from .stages import PRESS_MIN

__all__ = ["grasp_mesh_hand", "HandMeshReport", "HandMeshAttempt", "HAND_MESH_REPORT_VERSION",
           "SEAT_TOL", "SEAT_ROUNDS",
           "MAX_PLANES", "MAX_PLACEMENTS", "LINK_MARGIN", "LINK_ROUNDS", "LINK_STEER_DEPTH"]

#: A fingertip sphere is seated when its centre is its radius from the mesh within this (m).
SEAT_TOL = 1e-4
#: Rounds of seating (closest points, then the hand placed again) at most.
SEAT_ROUNDS = 4
#: Planes tried by default.
MAX_PLANES = 6
#: Placements of a plane's 2-D run tried in 3-D at most (its chosen one first).
MAX_PLACEMENTS = 4
#: A placement whose links, palm or unused fingertips meet the mesh, none deeper than
#: ``LINK_STEER_DEPTH`` (m), is steered along its fingertips' null space
#: (:func:`~graspopt.hand.place.clear_placement`, the fingers kept clear of each other)
#: towards ``LINK_MARGIN`` (m) of clearance, for at most ``LINK_ROUNDS`` rounds, before it
#: is refused (deeper ones are refused at once: on the YCB boxes barrett's 12-30 mm deep
#: proximal links came out only half way in 8 rounds, at 100 s a placement).
LINK_MARGIN = 2e-3
LINK_ROUNDS = 8
LINK_STEER_DEPTH = 1e-2


#: The version of :meth:`HandMeshReport.to_dict`'s record: 2 adds ``version`` and each
#: attempt's :class:`~graspopt.pipeline.mesh_report.MeshAttempt` keys (``stage``,
#: ``quality``); version 1 (no ``version`` key) records read back the same.
HAND_MESH_REPORT_VERSION = 2


@dataclass(frozen=True)
class HandMeshAttempt(MeshAttempt):
    """One plane tried: a :class:`~graspopt.pipeline.mesh_report.MeshAttempt` (the MDH
    mesh route's: ``stage`` the 2-D run's failed stage, or ``"verify"`` for the 3-D checks,
    ``""`` where the 2-D run raised; ``description`` the plane; ``success``; ``reason``;
    ``plane`` its rank; ``seconds``), so the two routes' attempts are one type."""


@dataclass(frozen=True, eq=False)
class HandMeshReport:
    """A mesh grasped with any hand (module docstring); SI units, the mesh frame.

    Attributes
    ----------
    mesh_name, hand : str, dict
        The mesh's name; the hand (the 2-D report's ``hand`` part).
    success : bool
    message : str
        Why not, when it failed.
    plane : GraspPlane or None
        The plane that gave the grasp; ``plane_index`` its rank (-1: none).
    report : GraspReport or None
        That plane's 2-D run.
    points, normals : ndarray (k, 3) or None
        The seated contacts (m) and their inward normals.
    placement : Placement or None
        The hand on them (mesh frame).
    forces : HandForces or None
        Capacity, forces and per-joint torques with the true contacts.
    seat_residual : float
        Largest ``|distance - radius|`` of a contact fingertip from the mesh (m).
    attempts : tuple of HandMeshAttempt
    seconds : float
    mesh : Object3D or None
        The mesh grasped (a live object: not in the record), so that
        ``go.simulate(None, report=r)`` needs no mesh passed again.
    """

    mesh_name: str
    hand: dict
    success: bool
    message: str
    plane: GraspPlane | None = None
    plane_index: int = -1
    report: GraspReport | None = None
    points: np.ndarray | None = None
    normals: np.ndarray | None = None
    placement: Placement | None = None
    forces: HandForces | None = None
    seat_residual: float = float("nan")
    attempts: tuple = ()
    seconds: float = 0.0
    record: dict | None = field(default=None, repr=False)
    mesh: Any = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """The JSON record (plain data, SI units, the mesh frame)."""
        if self.record is not None:
            return self.record
        return encode({
            "mesh_name": self.mesh_name, "hand": self.hand, "success": self.success,
            "message": self.message, "plane_index": self.plane_index,
            "plane": self.plane.describe() if self.plane is not None else None,
            "contacts": {"points": self.points, "normals": self.normals,
                         "seat_residual": self.seat_residual} if self.points is not None
            else {},
            "placement": self.placement if self.placement is not None else {},
            "forces": self.forces if self.forces is not None else {},
            "section": self.report.to_dict() if self.report is not None else {},
            "attempts": [asdict(a) for a in self.attempts], "seconds": self.seconds,
            "version": HAND_MESH_REPORT_VERSION})

    @classmethod
    def from_dict(cls, d: dict) -> HandMeshReport:
        """A report from its record (the record's parts only; no live objects)."""
        return cls(d["mesh_name"], d["hand"], d["success"], d["message"],
                   plane_index=d["plane_index"],
                   attempts=tuple(HandMeshAttempt(**{"stage": "", **a})
                                  for a in d["attempts"]),
                   seconds=d["seconds"], record=d)

    def summary(self) -> str:
        """A few lines (mm, N m)."""
        d = self.to_dict()
        head = f"mesh {d['mesh_name']} with {d['hand']['name']}: " + (
            "SUCCESS" if d["success"] else f"FAILED: {d['message']}")
        lines = [head]
        if d["success"]:
            f = d["forces"]
            lines += [f"  plane {d['plane_index']}: {d['plane']}",
                      f"  contacts seated within {d['contacts']['seat_residual'] * 1e3:.3g} mm; "
                      f"fingers {d['placement']['fingers']}",
                      f"  torques: {f['torque_status']}, safety factor "
                      f"{f['achieved_safety']:.3g}, capacity {min(f['capacity']):.3g} x the "
                      f"task, peak joint torque {f['peak_torque']:.3g}"]
        lines.append(f"  planes tried: {len(d['attempts'])}; {d['seconds']:.1f} s")
        return "\n".join(lines)


def _to_mesh(p: Placement, plane: GraspPlane) -> Placement:
    """A plane-frame placement in the mesh frame (``x_mesh = o + A^T x_plane``)."""
    A, o = plane.frame.axes, plane.frame.origin
    return Placement(p.q, A.T @ p.rotation, o + A.T @ p.translation, p.fingers, p.residual,
                     p.at_limit, p.self_clearance, p.reachable, p.reason, p.info)


def _seat(m: Object3D, hand: Hand, p: Placement) -> tuple[Placement, np.ndarray, np.ndarray,
                                                          float, str]:
    """Seat the contact fingertips on the mesh (module docstring): the placement, contact
    points and inward normals (k, 3), the residual (m), and why it failed ("")."""
    r = np.asarray(hand.tip_radii, dtype=float)[list(p.fingers)]
    for _ in range(SEAT_ROUNDS + 1):
        c = p.to_object(hand.fingertips(p.q)[list(p.fingers)])
        q, d, _f = m.closest_points(c)
        res = float(np.max(np.abs(d - r)))
        n = (q - c) / np.maximum(d, 1e-12)[:, None]
        if res <= SEAT_TOL:
            return p, q, n, res, ""
        found = [x for x in place_contacts(hand, (q, n), fingers=p.fingers, seeds=PLACE_SEEDS)
                 if x.reachable]
        if not found:
            return p, q, n, res, (f"the fingertips cannot be seated on the mesh ({res * 1e3:.3g}"
                                  " mm off, no reachable placement on the true contacts)")
        p = min(found, key=lambda x: float(np.max(np.abs(x.q - p.q)))
                + float(np.max(np.abs(x.translation - p.translation))))
    return p, q, n, res, f"the fingertips stay {res * 1e3:.3g} mm off the mesh"


def _free_clearance(m: Object3D, hand: Hand, p: Placement) -> float:
    """Smallest distance (m) between the mesh and a fingertip sphere not on a contact
    (``inf`` when none is free)."""
    free = [f for f in range(hand.n_fingers) if f not in p.fingers]
    if not free:
        return float("inf")
    _, d, _ = m.closest_points(p.to_object(hand.fingertips(p.q)[free]))
    inside = m.contains(p.to_object(hand.fingertips(p.q)[free])) if m.watertight else False
    d = np.where(inside, -d, d)
    return float(np.min(d - np.asarray(hand.tip_radii, dtype=float)[free]))


def _verify_one(m: Object3D, hand: Hand, p0: Placement, W: np.ndarray, mu: float,
                safety: float, solver: str | None, seen: set | None = None
                ) -> tuple[dict, str]:
    """One placement (mesh frame) in 3-D: seated, its free fingertips and its links clear of
    the mesh, holding the task (module docstring)."""
    p, q, n, res, why = _seat(m, hand, p0)
    out = {"placement": p, "points": q, "normals": n, "seat_residual": res}
    if why:
        return out, why
    # other approaches, then steered clear along the fingertips' null space
    p, clear, link, geom, _ = clear_links(m, hand, p, (q, n), lambda x: _free_clearance(
        m, hand, x), LINK_MARGIN, LINK_ROUNDS, LINK_STEER_DEPTH, seen)
    out["placement"] = p
    if not clear > 0:
        return out, f"an unused fingertip meets the mesh ({clear * 1e3:.3g} mm)"
    if not link > 0:
        return out, f"a link or the palm meets the mesh ({geom}: {link * 1e3:.3g} mm)"
    if not link > LINK_CLEAR:  # the simulated pieces stand out of the mesh (hand_links)
        return out, (f"a link or the palm is within {LINK_CLEAR * 1e3:.3g} mm of the mesh "
                     f"({geom}: {link * 1e3:.3g} mm)")
    f = contact_forces(q, n, mu, W, hand, p, safety=safety, f_min=PRESS_MIN, solver=solver)
    out["forces"] = f
    return out, "" if f.holds else f"not stable for the task with the true contacts: {f.message}"


def _verify(m: Object3D, hand: Hand, rep: GraspReport, plane: GraspPlane, W: np.ndarray,
            mu: float, safety: float, solver: str | None) -> tuple[dict, str]:
    """The plane's 2-D grasp in 3-D (:func:`_verify_one`): the 2-D run's chosen placement,
    then its other usable ones in their order (at most :data:`MAX_PLACEMENTS` in all),
    the first that passes; else the chosen one's outcome, with how many were tried."""
    hs = rep.state.hand
    others = [x for x, ok in zip(hs.placements, hs.usable, strict=True)
              if ok and x is not hs.placement]
    tried = [hs.placement, *others][:MAX_PLACEMENTS]
    first, seen = None, set()
    for p in tried:
        out, why = _verify_one(m, hand, _to_mesh(p, plane), W, mu, safety, solver, seen)
        if not why:
            return out, ""
        first = first or (out, why)
    out, why = first
    n = len(tried) - 1
    return out, why + (f" (and {n} other placements of the 2-D run failed)" if n else "")


# size: the options checked, then the loop over planes, each attempt recorded in order
def grasp_mesh_hand(mesh: Any, hand: Hand, task: Any = None, mu: float | None = None,
                    max_planes: int | None = MAX_PLANES, solver: str | None = None,
                    safety: float | None = DEFAULT_SAFETY, units: str = "m",
                    planes: list[GraspPlane] | None = None, directions: Any = None,
                    mdh_options: dict | None = None) -> HandMeshReport:
    """Grasp a mesh with any hand other than the MDH (module docstring).

    Parameters
    ----------
    mesh : anything :func:`graspopt.as_mesh` takes
    hand : Hand
    task : Task, dict or task file, optional
        In the mesh frame; default :func:`~graspopt.pipeline.mesh_contacts.lift_task`.
    mu : float, optional
        Friction (default 0.5, or the task file's ``limits.mu``).
    max_planes : int or None
        Usable planes tried, in rank order (>= 1; None: :data:`MAX_PLANES`).
    solver : str, optional
    safety : float or None
        Factor (>= 1) on every task wrench (None: 1).
    units : {"m", "cm", "mm", "in"}
    planes : list of GraspPlane, optional
        A ranking computed before (skips the selection).
    directions : optional
        The plane selection's approach directions
        (:func:`~graspopt.closure.plane.select_grasp_plane`).
    mdh_options : dict, optional
        ``grasp_mesh``'s options of the MDH's route only, name -> whether given (each that
        is refused, naming it).
    """
    t0 = time.perf_counter()
    as_instance("hand", hand, Hand, allow_none=False, what="a graspopt Hand")
    given = sorted(k for k, v in (mdh_options or {}).items() if v)
    if given:
        raise InvalidInputError(f"{', '.join(given)}: an option of the MDH's mesh route only; "
                                f"with the {hand.name} hand leave it at its default")
    n_try = as_count("max_planes", MAX_PLANES if max_planes is None else max_planes, 1)
    as_choice("units", units, tuple(MESH_UNITS))
    m = as_mesh(mesh, units=units)
    task_, limits = (lift_task(m), {}) if task is None else load_task(task)
    if task_.com is None:  # the mesh's centre of mass, as the lift task's
        task_ = replace(task_, com=lift_task(m).com)
    mu_ = as_scalar("mu (friction coefficient)", limits.get("mu", 0.5) if mu is None else mu,
                    low=0.0)
    s = 1.0 if safety is None else safety
    ranked = planes if planes is not None else select_grasp_plane(m, None, task_, directions,
                                                                  mu=mu_, solver=solver)
    head = {"mesh_name": m.name or "mesh", "hand": hand_part(hand), "mesh": m}
    attempts: list[HandMeshAttempt] = []
    for i, p in [(i, p) for i, p in enumerate(ranked) if p.usable][:n_try]:
        ta = time.perf_counter()
        tp = task_for_plane(task_, p)
        lim = {k: v for k, v in limits.items() if k != "mu"} | {"mu": mu_}
        try:
            rep = run_hand_pipeline(p.section.obj, hand, task={**task_dict(task_in_plane(
                tp, p.frame)), "limits": lim}, mu=mu_, solver=solver, safety=safety,
                frame="given")  # the section is in the mesh's canonical frame already
        except GraspOptError as e:
            attempts.append(HandMeshAttempt("", p.describe(), False, str(e), plane=i,
                                            seconds=time.perf_counter() - ta))
            continue
        if not rep.success:
            stage = rep.attempts[-1].stage if rep.attempts else ""
            attempts.append(HandMeshAttempt(stage, p.describe(), False, f"2-D: {rep.message}",
                                            plane=i, seconds=time.perf_counter() - ta))
            continue
        out, why = _verify(m, hand, rep, p, task_wrenches(tp), mu_, s, solver)
        attempts.append(HandMeshAttempt("verify", p.describe(), not why, why, plane=i,
                                        seconds=time.perf_counter() - ta))
        if not why:
            return HandMeshReport(**head, success=True, message="", plane=p, plane_index=i,
                                  report=rep, **out, attempts=tuple(attempts),
                                  seconds=time.perf_counter() - t0)
    msg = "no usable grasp plane" if not attempts else \
        f"none of the {len(attempts)} planes tried gave a grasp that holds the task"
    return HandMeshReport(**head, success=False, message=msg, attempts=tuple(attempts),
                          seconds=time.perf_counter() - t0)
