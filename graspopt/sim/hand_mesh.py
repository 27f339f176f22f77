"""Any hand on a mesh in MuJoCo: the mesh as convex pieces, torques for 3-D contacts, the
shake (:func:`simulate_hand_mesh`).

The scene is :func:`graspopt.sim.hand_scene.build_hand_scene`'s (the hand's own MJCF, the
servo law) with the mesh as its convex pieces (:func:`mesh_object_xml`: CoACD's pieces of
the whole mesh, :func:`graspopt.sim.decompose.coacd_pieces`, or its convex hull), about
the centre of its bounding box. The commanded torques (:func:`mesh_hand_torques`) are the
minimum-squeeze contact forces that hold ``safety`` times the task wrench at the 3-D
contacts (:func:`graspopt.forces.distribute_forces_mesh`, every fingertip pressing at
least ``f_min``) mapped to joint torques at the physical contact points
(:func:`graspopt.forces.hand_torques.contact_torque_map`); a joint beyond its limit is a
result, not an exception. A placement that puts a link or the palm inside the pieces
(:func:`placement_contacts`) is not simulated: the grasp MuJoCo would run is not the
analysed one, and the report says so. The run settles the grasp with the object welded
while the torques ramp in and its weight on (the mesh frame's ``-z``); a finger off the
object or a link on it after settling is reported the same way; then it shakes it
(:func:`graspopt.sim.hand_run.hand_shake`, gravity on); each push is predicted by the
servo law's rigid-contact model (:mod:`graspopt.sim.hand_servo`, :func:`predict_pushes`,
through :func:`simulate_hand_mesh_report`), not by the torque-limited capacity (which
asks whether *some* torques within the limits hold the push, :func:`capacity_pushes`:
on ``benchmarks/results/hands_ycb.md``'s barrett grasps under the report's torques it
called 18 of 18 pushes held where 10 were, the servo model 14 of 18 right). With
``ramp=True`` it also ramps the load along the weight until slip under the same torques
(:mod:`graspopt.sim.hand_mesh_ramp`), against the servo model's multiple.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .._validate import as_array, as_choice, as_scalar
from ..errors import InvalidInputError
from ..forces.hand_torques import contact_torque_map
from ..forces.mesh import distribute_forces_mesh
from .hand_run import HandSimReport, hand_shake, settle_grasp, torques_choice
from .hand_scene import build_hand_scene, check_placement
from .model import xml_numbers
from .shake import G

__all__ = ["mesh_object_xml", "mesh_hand_torques", "MeshHandTorques", "simulate_hand_mesh",
           "placement_contacts",
           "hand_mesh_report_fields", "predict_pushes", "capacity_pushes",
           "simulate_hand_mesh_report"]


def mesh_object_xml(mesh, origin: np.ndarray, mass: float, mu: float,
                    pieces: str = "coacd") -> tuple[str, str]:
    """MJCF ``(asset, body)`` of the mesh about ``origin`` (m, (3,), mesh frame): its convex
    pieces (``"coacd"``) or its convex hull (``"hull"``), the mass ``mass`` (kg) at the
    centre of mass with the solid's inertia (the hull's where the mesh is open)."""
    kind = as_choice("pieces", pieces, ("coacd", "hull"))
    V = np.asarray(mesh.vertices, dtype=float) - origin
    tm = mesh.trimesh if mesh.watertight else mesh.trimesh.convex_hull
    if kind == "coacd":
        from .decompose import coacd_pieces

        P = coacd_pieces(V, np.asarray(mesh.faces))
    else:
        P = [np.asarray(tm.convex_hull.vertices, dtype=float) - origin]
    com = mesh.center_mass(hull=not mesh.watertight) - origin
    I = mesh.inertia(mass, hull=not mesh.watertight)
    assets = [f'<mesh name="piece{k}" vertex="{xml_numbers(p.ravel())}"/>'
              for k, p in enumerate(P)]
    geoms = [f'<geom name="obj{k}" type="mesh" mesh="piece{k}" friction="{mu:.6g} 0.005 '
             f'0.0001" rgba="0.2 0.5 0.8 1"/>' for k in range(len(P))]
    full = xml_numbers([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])
    body = ('<body name="object" pos="0 0 0"><freejoint name="object_free"/>'
            f'<inertial pos="{xml_numbers(com)}" mass="{mass:.9g}" fullinertia="{full}"/>'
            + "".join(geoms) + "</body>")
    return "\n".join(assets), body


@dataclass(frozen=True, eq=False)
class MeshHandTorques:
    """Commanded torques of a hand at 3-D contacts (:func:`mesh_hand_torques`).

    ``feasible``: forces found and every joint within its limit; ``torques``
    ``(n_joints,)`` (N m; N for slides); ``forces`` ``(k, 3)`` (N, mesh frame);
    ``use`` ``(n_joints,)``: ``|tau| / tau_max``; ``reason`` when not feasible."""

    feasible: bool
    torques: np.ndarray | None
    forces: np.ndarray | None
    use: np.ndarray | None
    reason: str = ""


def mesh_hand_torques(hand, placement, grasp, wrench: object, safety: float = 2.0,
                      f_min: float = 0.5, solver: str | None = None) -> MeshHandTorques:
    """Joint torques for ``safety`` times the task ``wrench`` (6,) (N, N m about the mesh
    origin) at the 3-D contacts of ``grasp`` (``Grasp3D``), module docstring."""
    sf = as_scalar("safety", safety, 0.0, strict_low=True)
    fm = as_scalar("f_min", f_min, 0.0, unit="N")
    r = distribute_forces_mesh(grasp, sf * np.asarray(wrench, dtype=float), f_min=fm,
                               solver=solver)
    if not r.feasible:
        return MeshHandTorques(False, None, None, None, f"no contact forces hold {sf} times "
                               f"the task ({r.status})")
    k = len(grasp.points)
    T = contact_torque_map(hand, grasp.points, np.repeat(np.eye(3)[None], k, axis=0),
                           placement)
    tau = T @ np.asarray(r.forces, dtype=float).ravel()
    use = np.abs(tau) / np.asarray(hand.torque_limits, dtype=float)
    over = np.flatnonzero(use > 1.0)
    why = (f"joints {[hand.joint_names[j] for j in over]} beyond their limits "
           f"({np.round(use[over], 2).tolist()} of them)" if len(over) else "")
    return MeshHandTorques(not len(over), tau, r.forces, use, why)


def placement_contacts(scene) -> dict:
    """What meets the object in ``scene`` at its placement, before any step:
    ``links`` (geom names of hand links or the palm inside or on the object's pieces),
    ``link_depth`` (m, the deepest of them; 0 when none) and ``tip_depth`` ``(n_fingers,)``
    (m, each fingertip's depth into the pieces, 0 when not touching: the pieces' excess
    over the mesh where the fingertips are seated)."""
    import mujoco

    from .run import contacts

    d = scene.data()
    cons = contacts(scene, d)
    link_set = set(scene.link_geoms.tolist())
    nm = lambda g: mujoco.mj_id2name(scene.model, mujoco.mjtObj.mjOBJ_GEOM, int(g))  # noqa: E731
    bad = [c for c in cons if c["kind"] != "tip-object" and set(c["geoms"]) & link_set
           and c["dist"] < 0]
    tip = np.zeros(scene.hand.n_fingers)
    for c in cons:
        if c["kind"] == "tip-object":
            tip[c["finger"]] = max(tip[c["finger"]], -c["dist"])
    return {"links": sorted({nm(g) for c in bad for g in c["geoms"] if g in link_set}),
            "link_depth": max([-c["dist"] for c in bad], default=0.0), "tip_depth": tip}


def simulate_hand_mesh(hand, placement, mesh, grasp, torques: object, mass: float = 0.2,
                       mu: float | None = None, shake: bool = True, pieces: str = "coacd",
                       **scene_kw) -> HandSimReport:
    """Any hand's grasp of a mesh in MuJoCo: settle under the weight, then the shake.

    Parameters
    ----------
    hand : MJCFHand
    placement : Placement
        This hand on the ``grasp``'s contacts (mesh frame).
    mesh : Object3D
    grasp : Grasp3D
        The 3-D contacts (m, mesh frame) with inward normals and friction.
    torques : array_like (n_joints,)
        Commanded torques (N m; N for slides), e.g. :func:`mesh_hand_torques`'.
    mass : float
        Object mass (kg; the weight along the mesh frame's ``-z``).
    mu : float, optional
        Friction (default the grasp's first contact's).
    shake : bool
    pieces : str
        ``"coacd"`` or ``"hull"`` (:func:`mesh_object_xml`).
    **scene_kw
        :func:`~graspopt.sim.hand_scene.build_hand_scene`'s ``settings``.

    Returns
    -------
    HandSimReport
        ``slip`` empty; ``shake`` with gravity on.
    """
    if not hasattr(hand, "tip_names"):
        raise InvalidInputError(f"hand must be a hand loaded from an MJCF file "
                                f"(go.load_hand), got {type(hand).__name__}")
    check_placement(hand, placement, grasp)
    m_ = as_scalar("mass", mass, 0.0, strict_low=True, unit="kg")
    mu_ = float(np.atleast_1d(grasp.mu)[0]) if mu is None else as_scalar("mu", mu, 0.0)
    lo, hi = np.asarray(mesh.vertices).min(axis=0), np.asarray(mesh.vertices).max(axis=0)
    origin = 0.5 * (lo + hi)
    xml = mesh_object_xml(mesh, origin, m_, mu_, pieces)
    scene = build_hand_scene(hand, placement, mesh, mu=mu_, mass=m_, object_xml=xml,
                             origin=origin, **scene_kw)
    tau = np.asarray(torques, dtype=float)
    name = mesh.name or "mesh"
    start = placement_contacts(scene)
    if start["links"]:
        return HandSimReport(hand.name, name, False, "the simulated grasp is not the analysed "
                             f"one: at the placement links {start['links']} are inside the "
                             f"mesh's pieces (up to {start['link_depth'] * 1e3:.3g} mm)",
                             start, [], None, tau, {"scene": scene})
    _, geom = settle_grasp(scene, grasp, tau, weld=True, weight=[0.0, 0.0, -m_ * G])
    geom = {**geom, "tip_depth": start["tip_depth"]}
    if geom["link_contacts"] or not np.all(geom["touching"]):
        why = (f"links {geom['link_contacts']} on the object" if geom["link_contacts"] else
               f"fingers {np.flatnonzero(~geom['touching']).tolist()} off the object")
        return HandSimReport(hand.name, name, False, f"the settled grasp is not the analysed "
                             f"one ({why} after settling)", geom, [], None, tau,
                             {"scene": scene})
    sh = hand_shake(scene, grasp, tau, gravity=True) if shake else None
    return HandSimReport(hand.name, name, True, "", geom, [], sh, tau, {"scene": scene})


def hand_mesh_report_fields(report, mesh=None) -> dict:
    """What :func:`simulate_hand_mesh_report` reads of a
    :class:`~graspopt.pipeline.hand_mesh.HandMeshReport` (``grasp_mesh(mesh, hand=...)``):
    ``hand`` (the live hand of its 2-D run, ``report.report.context.hand``), ``placement``
    (``report.placement``, mesh frame), ``torques`` (row 0 of ``report.forces.torques``,
    the task load's; N m per joint, N for slides), ``grasp`` (a ``Grasp3D`` of
    ``report.points`` / ``report.normals`` (m, (k, 3)) with the 2-D run's friction),
    ``mass`` (the task's, kg) and ``mesh`` (``mesh``, else ``report.mesh``).

    Raises
    ------
    InvalidInputError
        A failed report, one read back from JSON (no live parts), no mesh, or a mesh the
        report's contacts are not on (farther than 1 mm).
    """
    from ..contacts.contacts3d import Grasp3D
    from ..geometry.mesh import as_mesh

    if not getattr(report, "success", False):
        raise InvalidInputError(f"report found no grasp of the mesh "
                                f"({getattr(report, 'message', '')}): nothing to simulate")
    rep, f = getattr(report, "report", None), getattr(report, "forces", None)
    if rep is None or f is None or getattr(rep, "context", None) is None:
        raise InvalidInputError("report must be a live HandMeshReport from grasp_mesh(mesh, "
                                "hand=...) in this session (one read back from JSON has no "
                                "hand, placement or torques)")
    m = mesh if mesh is not None else getattr(report, "mesh", None)
    if m is None:
        raise InvalidInputError("a HandMeshReport holds no mesh: pass it, "
                                "go.simulate(mesh, report=r)")
    m = as_mesh(m)
    pts = np.asarray(report.points, dtype=float)
    _, d, _ = m.closest_points(pts)
    if float(np.max(d)) > 1e-3:
        raise InvalidInputError(f"report is of another mesh than {m.name!r}: its contacts "
                                f"are up to {float(np.max(d)) * 1e3:.3g} mm off it")
    mu = float(np.atleast_1d(rep.state.grasp.mu)[0])
    return {"hand": rep.context.hand, "placement": report.placement,
            "torques": np.asarray(f.torques, dtype=float)[0],
            "grasp": Grasp3D(points=pts, normals=np.asarray(report.normals, dtype=float),
                             mu=mu),
            "mass": float(rep.context.task.mass), "mesh": m}


def predict_pushes(fields: dict, torques: object = None, solver: str | None = None):
    """The servo model's prediction of the shake's pushes
    (:func:`graspopt.sim.hand_servo.servo_pushes`: the weight, then the weight plus
    ``mass`` times 1 g along each of :func:`graspopt.sim.shake.shake_directions`, at the
    mesh's centre of mass) under the commanded ``torques`` (default the report's,
    ``fields["torques"]``; N m per joint): rigid sticking contacts, a contact sliding where
    its force leaves its cone, the servo's joint springs. ``fields``:
    :func:`hand_mesh_report_fields`'.

    Returns
    -------
    ServoForces
        Row 0 the weight, rows 1..6 the pushes; ``held[1:]`` the prediction.
    """
    from .hand_servo import servo_pushes
    from .shake import SHAKE_DEFAULTS

    m_, g, msh = fields["mass"], fields["grasp"], fields["mesh"]
    com = msh.center_mass(hull=not msh.watertight)
    tau = fields["torques"] if torques is None else torques
    return servo_pushes(fields["hand"], fields["placement"], g, tau, m_, com,
                        SHAKE_DEFAULTS["accel"], m_ * G)


def capacity_pushes(fields: dict, solver: str | None = None) -> np.ndarray:
    """Whether each push is held by *some* torques within the hand's joint limits at the
    report's contacts (:func:`graspopt.pipeline.hand_forces.contact_forces`, capacity >= 1,
    no safety); (6,) bool. Not the executed law's prediction (the servo holds the
    commanded torques, :func:`predict_pushes`): an upper bound, kept for comparison."""
    from ..pipeline.hand_forces import contact_forces
    from .shake import SHAKE_DEFAULTS, shake_directions

    m_, g, msh = fields["mass"], fields["grasp"], fields["mesh"]
    com = msh.center_mass(hull=not msh.watertight)
    F = np.array([0.0, 0.0, -m_ * G]) + m_ * SHAKE_DEFAULTS["accel"] * shake_directions()
    W = np.c_[F, np.cross(com, F)]
    hf = contact_forces(g.points, g.normals, g.mu, W, fields["hand"], fields["placement"],
                        safety=1.0, solver=solver)
    return np.asarray(hf.capacity, dtype=float) >= 1.0


# size: the torques chosen, the run, then its prediction and flags
def simulate_hand_mesh_report(report, mesh=None, shake: bool = True, pieces: str = "coacd",
                              predict: bool = True, torques: str = "report",
                              ramp: object = False, ramp_protocol: object = "cone",
                              **scene_kw) -> HandSimReport:
    """:func:`simulate_hand_mesh` of a ``grasp_mesh(mesh, hand=...)`` report: its hand,
    placement, contacts and mass (:func:`hand_mesh_report_fields`) and the commanded
    ``torques`` (:data:`graspopt.sim.hand_run.TORQUES`, the polygon route's vocabulary):
    ``"report"`` (the task load's, row 0 of ``report.forces.torques``) or ``"squeeze"``
    (also ``"shake"``, its older name: :func:`graspopt.sim.hand_servo.shake_torques`, the
    least squeeze under which the servo model holds the weight and every push; the
    report's, with a flag saying so, where none holds the weight within the joint
    limits). With ``predict`` the shake's
    ``predicted`` are :func:`predict_pushes`' for those torques (``friction_use`` its
    sticking friction use), ``geometry["capacity_predicted"]`` :func:`capacity_pushes`',
    and ``flags`` say why each wrong prediction is wrong
    (:func:`graspopt.sim.hand_servo.push_flags`). ``ramp``: ``True`` adds the weight ramp
    (:func:`graspopt.sim.hand_mesh_ramp.hand_mesh_ramp`: the load along the weight ramped
    under the same torques until slip, against the servo model's multiple), an array
    ``(m, 3)`` a ramp per force direction (mesh frame), each from a fresh settle, in
    ``HandSimReport.ramp``; default off; ``ramp_protocol`` ``"cone"`` (default),
    ``"motion"`` or both, a ramp per direction and protocol
    (:func:`~graspopt.sim.hand_mesh_ramp.hand_mesh_ramp`'s ``protocol``).
    ``go.simulate(mesh, report=r)`` calls this."""
    from .hand_servo import push_flags, shake_torques
    from .shake import SHAKE_DEFAULTS

    kind = torques_choice(torques, mesh=True)
    dirs = _ramp_directions(ramp)
    protos = (ramp_protocol,) if isinstance(ramp_protocol, str) else tuple(ramp_protocol)
    for pr in protos:
        as_choice("ramp_protocol", pr, ("cone", "motion"))
    f = hand_mesh_report_fields(report, mesh)
    notes: tuple = ()
    if kind == "squeeze":
        com = f["mesh"].center_mass(hull=not f["mesh"].watertight)
        st = shake_torques(f["hand"], f["placement"], f["grasp"], f["mass"], com,
                           SHAKE_DEFAULTS["accel"], f["mass"] * G)
        if st.feasible:
            f = {**f, "torques": st.torques}
        else:
            notes = (f"shake torques: {st.reason}; the report's torques commanded",)
    out = simulate_hand_mesh(f["hand"], f["placement"], f["mesh"], f["grasp"], f["torques"],
                             mass=f["mass"], shake=shake, pieces=pieces, **scene_kw)
    if predict and out.shake is not None:
        sv = predict_pushes(f)
        sh = replace(out.shake, predicted=np.asarray(sv.held[1:], bool),
                     friction_use=np.asarray(sv.friction_use[1:], float))
        geom = {**out.geometry, "capacity_predicted": capacity_pushes(f),
                "servo_sliding": sv.sliding[1:], "servo_condition": sv.condition}
        out = replace(out, shake=sh, geometry=geom, flags=notes + push_flags(sv, sh))
    elif notes:
        out = replace(out, flags=notes)
    if out.success and len(dirs):
        from .hand_mesh_ramp import hand_mesh_ramp

        out = replace(out, ramp=tuple(hand_mesh_ramp(
            out.objects["scene"], f["grasp"], f["torques"], d,
            tip_depth=out.geometry.get("tip_depth"), protocol=pr)
            for d in dirs for pr in protos))
    return out


def _ramp_directions(ramp: object) -> np.ndarray:
    """``simulate_hand_mesh_report``'s ``ramp`` as directions ``(m, 3)``: ``False`` none,
    ``True`` the weight's (``-z``), else the array given (each non-zero)."""
    from .hand_mesh_ramp import WEIGHT_DOWN

    if isinstance(ramp, (bool, np.bool_)):
        return WEIGHT_DOWN[None] if ramp else np.zeros((0, 3))
    D = as_array("ramp (force directions)", ramp, (None, 3), allow_vector=True)
    if np.any(np.linalg.norm(D, axis=1) <= 0):
        raise InvalidInputError("ramp: every force direction must be non-zero")
    return D
