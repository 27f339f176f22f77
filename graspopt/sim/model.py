"""The MDH and a prism of an :class:`~graspopt.geometry.Object2D` as a MuJoCo model.

World frame = object frame moved to a local origin: the grasp plane is ``z = 0``,
the object's planar coordinates less its section's centroid are ``(x, y)``
(``SimModel.info["origin"]``, m; :mod:`graspopt.sim.run` reports positions, takes
wrenches and measures motion in the object frame), so the model is the same wherever
the object is placed. The hand is welded to the world at an
:class:`~graspopt.hand.IKSolution`'s palm pose. In the hand's own frame the
joint axes are vertical lines through ``b_i`` (:attr:`MDH.axes`); finger
``i`` is a body on a hinge about its axis with

- a crank: a capsule from the axis to the tube, ``tube_height`` from the
  grasp plane on the palm's side, of horizontal length ``crank_length`` along
  ``beta_i + theta_i``;
- a tube: a capsule of ``tube_radius`` from the crank's end to the grasp plane;
- a fingertip: a sphere of ``tip_radius`` centred in the grasp plane,

so the sphere's centre is ``MDH.fingertip_centers(theta)`` (tested). The
hinge's ``qpos`` is ``theta_i``; its range is the index-pin range
``[gamma / 2, 2 pi - gamma / 2]`` (the pin itself is drawn, not collided:
the range is the pin). Each joint has a torque motor limited to
``+-tau_max`` (``ctrlrange`` and ``forcerange``).

The palm side (one convention with the mesh route, ``docs/mesh.md``): the
hand approaches along ``+z`` (the grasp plane's normal ``n``, palm towards
the object), so the non-mirrored palm, cranks and tubes are on the ``-z``
side at ``z = -tube_height``, the joint axes along ``+z``; a mirrored IK
solution (palm on the other side of the grasp plane) is the hand turned by
``pi`` about its x axis, which is the reflection ``diag(1, -1)`` in the
plane. This is :func:`graspopt.pipeline3d.contacts_3d`'s clearance check
and :func:`graspopt.forces.mesh_axes.hand_axes`' torques; fingertip
positions and joint torques do not depend on the side, only where the
palm, tubes and cranks are.

Contact settings (:data:`CONTACT`, chosen by the test in
``tests/sim/test_contact_settings.py``): MuJoCo's defaults (pyramidal
cones, ``impratio = 1``, 2 ms step, ``solref = 0.02``) let friction
constraints yield, and a grasped object creeps at mm/s under no load.
Here: elliptic cones (the exact Coulomb cone of the analysis), ``impratio
= 100`` (friction as stiff as the normal constraint), the noslip post-solve
(``noslip_iterations = 10``: without it a held object still creeps under
load, 0.27 mm in a second at 90 % of triangle_345's slip load, and a slow
ramp slips early), 1 ms step, stiff
contacts (``solref = 0.004 1``, ``solimp = 0.95 0.99 0.001``), the implicit
integrator for the joint damping, and point contacts with sliding friction
only (``condim = 3``: the analysis's point contact with friction).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import as_scalar
from ..errors import InvalidInputError
from ..forces import prism_inertia
from ..geometry import Object2D
from ..hand import MDH, IKSolution

__all__ = ["xml_numbers", "CONTACT", "DEFAULT_CONTACT", "SimModel", "build_model", "convex_pieces",
           "hand_mjcf", "object_mjcf", "local_object_mjcf"]

#: The contact and solver settings graspopt uses (see the module docstring).
CONTACT = {"timestep": 0.001, "cone": "elliptic", "impratio": 100.0, "noslip_iterations": 10,
           "solref": (0.004, 1.0), "solimp": (0.95, 0.99, 0.001), "integrator": "implicitfast",
           "iterations": 200, "tolerance": 1e-10, "margin": 0.0}
#: MuJoCo's defaults, for comparison (the creep test).
DEFAULT_CONTACT = {"timestep": 0.002, "cone": "pyramidal", "impratio": 1.0,
                   "noslip_iterations": 0, "solref": (0.02, 1.0),
                   "solimp": (0.9, 0.95, 0.001), "integrator": "Euler", "iterations": 100,
                   "tolerance": 1e-8, "margin": 0.0}

#: Link masses (kg): crank, tube, fingertip; the palm is welded (mass irrelevant).
LINK_MASS = (0.040, 0.025, 0.015)


def xml_numbers(v) -> str:
    """Numbers as an MJCF attribute value: space-separated, 9 significant digits."""
    return " ".join(f"{float(x):.9g}" for x in np.atleast_1d(v))


def convex_pieces(obj: Object2D) -> list[np.ndarray]:
    """Convex polygons (each ``(n, 2)``, CCW, m) whose union is the object.

    A constrained Delaunay triangulation (shapely), merged greedily across
    its internal edges (longest first) while the union stays convex
    (Hertel-Mehlhorn): at most four times the optimal number of pieces.
    Holes are respected (no triangle covers a hole).
    """
    import shapely

    poly = obj.polygon
    if obj.is_convex and not obj.holes:
        return [np.asarray(obj.exterior, dtype=float)]
    tris = [t for t in shapely.get_parts(shapely.constrained_delaunay_triangles(poly))
            if t.area > 1e-14 * obj.area]
    pieces = {i: t for i, t in enumerate(tris)}
    owner = list(range(len(tris)))

    def find(i):
        while owner[i] != i:
            owner[i] = owner[owner[i]]
            i = owner[i]
        return i

    key = lambda p: (round(p[0], 12), round(p[1], 12))  # noqa: E731
    edges: dict = {}
    for i, t in enumerate(tris):
        c = list(t.exterior.coords)[:-1]
        for a, b in zip(c, c[1:] + c[:1], strict=True):
            edges.setdefault(tuple(sorted((key(a), key(b)))), []).append(i)
    internal = [(np.hypot(e[0][0] - e[1][0], e[0][1] - e[1][1]), v) for e, v in edges.items()
                if len(v) == 2]
    internal.sort(key=lambda r: -r[0])
    for _, (i, j) in internal:
        a, b = find(i), find(j)
        if a == b:
            continue
        u = pieces[a].union(pieces[b])
        if u.geom_type != "Polygon" or u.convex_hull.area - u.area > 1e-9 * u.area:
            continue
        pieces[a] = u.simplify(0.0)
        del pieces[b]
        owner[b] = a
    out = []
    for p in pieces.values():
        q = shapely.geometry.polygon.orient(p, 1.0)
        out.append(np.asarray(q.exterior.coords, dtype=float)[:-1])
    return out


def _quat_z(angle: float) -> np.ndarray:
    return np.array([np.cos(angle / 2), 0.0, 0.0, np.sin(angle / 2)])


def hand_mjcf(hand: MDH, palm_pose: object = (0.0, 0.0, 0.0), mirrored: bool = False,
              mu: float = 0.5) -> str:
    """MJCF ``<body>`` of the hand at ``palm_pose = (x, y, phi)`` (m, m, rad): the palm,
    cranks and tubes on the ``-z`` side of the fingertips (``+z`` when ``mirrored``), the
    hinge axes along ``+z`` (``-z``); see the module docstring."""
    sz = -1.0  # the palm side, in the palm's frame
    x, y, phi = (float(v) for v in np.asarray(palm_pose, dtype=float))
    q = _quat_z(phi)
    if mirrored:  # R_z(phi) R_x(pi)
        q = np.array([0.0, np.cos(phi / 2), np.sin(phi / 2), 0.0])
    h, lf, rtube = sz * hand.tube_height, hand.crank_length, hand.tube_radius
    rt = sz * hand.tip_radius
    lo, hi = hand.joint_limits
    mc, mt, ms = LINK_MASS
    fr = f'friction="{mu:.6g} 0.005 0.0001"'
    parts = [f'<body name="palm" pos="{x:.9g} {y:.9g} 0" quat="{xml_numbers(q)}">',
             f'<geom name="palm_plate" type="cylinder" size="{1.6 * hand.axis_radius:.6g} '
             f'{0.25 * rtube:.6g}" pos="0 0 {h + sz * 2 * rtube:.6g}" contype="0" conaffinity="0" '
             'rgba="0.35 0.35 0.4 0.35"/>']
    for i, (b, beta) in enumerate(zip(hand.axes, hand.beta, strict=True)):
        pin = np.array([np.cos(beta), np.sin(beta)]) * 0.8 * lf + b
        parts.append(f'<geom name="pin{i}" type="cylinder" size="{0.5 * rtube:.6g} '
                     f'{rtube:.6g}" pos="{pin[0]:.9g} {pin[1]:.9g} {h + sz * rtube:.6g}" '
                     'contype="0" conaffinity="0" rgba="0.8 0.2 0.2 1"/>')
        parts.append(
            f'<body name="finger{i}" pos="{b[0]:.9g} {b[1]:.9g} 0" '
            f'quat="{xml_numbers(_quat_z(beta))}">'
            f'<joint name="j{i}" type="hinge" axis="0 0 1" limited="true" '
            f'range="{lo:.9g} {hi:.9g}" damping="0.02" armature="1e-4"/>'
            f'<geom name="crank{i}" type="capsule" fromto="0 0 {h:.9g} {lf:.9g} 0 {h:.9g}" '
            f'size="{rtube:.6g}" mass="{mc}" {fr} rgba="0.6 0.6 0.65 1"/>'
            f'<geom name="tube{i}" type="capsule" fromto="{lf:.9g} 0 {h:.9g} {lf:.9g} 0 '
            f'{rt:.9g}" size="{rtube:.6g}" mass="{mt}" {fr} rgba="0.6 0.6 0.65 1"/>'
            f'<geom name="tip{i}" type="sphere" pos="{lf:.9g} 0 0" size="{hand.tip_radius:.9g}" '
            f'mass="{ms}" {fr} rgba="0.9 0.5 0.1 1"/>'
            f'<site name="tipc{i}" pos="{lf:.9g} 0 0" size="0.001"/></body>')
    parts.append("</body>")
    return "\n".join(parts)


def object_mjcf(obj: Object2D, mass: float, thickness: float, mu: float = 0.5,
                free: bool = True, com: object = None) -> tuple[str, str]:
    """MJCF ``(asset, body)`` of the prism of ``obj`` (convex pieces as meshes); the centre
    of mass at ``com`` (m, (2,) or (3,); default the centroid)."""
    assets, geoms = [], []
    for k, p in enumerate(convex_pieces(obj)):
        v = np.r_[np.c_[p, np.full(len(p), -thickness / 2)],
                  np.c_[p, np.full(len(p), thickness / 2)]]
        assets.append(f'<mesh name="piece{k}" vertex="{xml_numbers(v.ravel())}"/>')
        geoms.append(f'<geom name="obj{k}" type="mesh" mesh="piece{k}" '
                     f'friction="{mu:.6g} 0.005 0.0001" rgba="0.2 0.5 0.8 1"/>')
    c = np.asarray(obj.centroid if com is None else com, dtype=float)
    c = np.r_[c, 0.0] if c.shape == (2,) else c
    I = prism_inertia(obj, thickness, mass)
    full = xml_numbers([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])
    body = ('<body name="object" pos="0 0 0">' + ('<freejoint name="object_free"/>' if free
                                                  else "")
            + f'<inertial pos="{xml_numbers(c)}" mass="{mass:.9g}" '
              f'fullinertia="{full}"/>' + "".join(geoms) + "</body>")
    return "\n".join(assets), body


@dataclass(frozen=True, eq=False)
class SimModel:
    """A compiled MuJoCo model of the hand and the object, with its indices."""

    model: object
    xml: str
    hand: MDH
    obj: Object2D
    settings: dict
    mass: float
    thickness: float
    joint_qpos: np.ndarray  # qpos addresses of the three hinges
    object_qpos: int  # qpos address of the free joint (-1 when fixed)
    tip_geoms: np.ndarray
    link_geoms: np.ndarray  # crank and tube geoms
    object_geoms: np.ndarray
    info: dict = field(default_factory=dict)

    def data(self, theta: object | None = None):
        """A fresh ``MjData`` with the joints at ``theta`` (rad) and ``mj_forward`` run."""
        import mujoco

        d = mujoco.MjData(self.model)
        if theta is not None:
            d.qpos[self.joint_qpos] = np.asarray(theta, dtype=float)
        mujoco.mj_forward(self.model, d)
        return d


# Long by design: one MJCF document written top to bottom (options, hand, object,
# actuators, sensors), each part a few lines of XML.
def local_object_mjcf(obj: Object2D, origin: np.ndarray, mass: float, thickness: float,
                      mu: float, free: bool, com: object = None) -> tuple[str, str]:
    """:func:`object_mjcf` of ``obj`` built about the local ``origin`` (shape (2,) or
    (3,), m; its centre of mass ``com`` (m, object frame) moved with it), so a scene
    far from the object frame's origin keeps its digits."""
    c = None if com is None else np.asarray(com, dtype=float)
    c = None if c is None else c - origin[:len(c)]
    return object_mjcf(obj.transformed(translation=-origin[:2]), mass, thickness, mu, free, c)


# size: the MuJoCo model written element by element, a branch per optional part
def build_model(hand: MDH, obj: Object2D, ik: IKSolution | None = None, mu: float = 0.5,
                mass: float = 0.2, thickness: float | None = None,
                gravity: object = (0.0, 0.0, 0.0), settings: dict | None = None,
                free: bool = True, com: object = None,
                object_xml: tuple | None = None) -> SimModel:
    """Compile the hand (at ``ik``'s palm pose) and the prism of ``obj``.

    Parameters
    ----------
    hand : MDH
    obj : Object2D
        Cross-section in the object frame (m).
    ik : IKSolution, optional
        Palm pose; default the palm frame at the object origin, not mirrored.
    mu : float
        Friction coefficient of every contact (MuJoCo takes the larger of two
        geoms'; both carry ``mu``).
    mass : float
        Object mass (kg).
    thickness : float, optional
        Prism height (m), centred on the grasp plane; default ``tube_height``
        (it stays clear of the cranks).
    gravity : array_like (3,)
        Gravity in the object frame (m/s^2); default none (planar tests).
    settings : dict, optional
        Overrides of :data:`CONTACT`.
    com : array_like (2,) or (3,), optional
        Centre of mass (m, object frame); default the centroid (a uniform prism).
    free : bool
        The object on a free joint (False: part of the world). A free object
        has an equality constraint ``support`` welding it where it starts:
        inactive by default, switched on while the fingers close.
    object_xml : (str, str), optional
        MJCF ``(asset, body)`` of another object model (a body named ``object``
        with a free joint ``object_free`` when ``free``), used instead of the
        prism of ``obj`` (:mod:`graspopt.sim.mesh3d`: a mesh's convex pieces), in
        coordinates about ``obj``'s centroid (the model's local origin); ``obj`` then
        only names the model, gives its size and that origin.
    """
    import mujoco

    mu = as_scalar("mu", mu, low=0.0)
    mass = as_scalar("mass", mass, low=0.0, strict_low=True, unit="kg")
    th = hand.tube_height if thickness is None else float(thickness)
    if not (0 < th < 2 * (hand.tube_height - hand.tube_radius)):
        raise InvalidInputError(f"thickness must be in (0, {2 * hand.tube_height:.3g}) m so "
                                f"the prism stays clear of the cranks, got {thickness!r}")
    s = {**CONTACT, **(settings or {})}
    bad = set(s) - set(CONTACT)
    if bad:
        raise InvalidInputError(f"unknown settings {sorted(bad)}; known: {sorted(CONTACT)}")
    g = np.asarray(gravity, dtype=float)
    # a local origin (the section's centroid; a caller's object_xml is about it): MuJoCo's
    # world is the object frame moved by -origin, so an object 1 km out is modelled
    # where double precision and MuJoCo's checks are at home; run.py moves answers back
    origin = np.r_[obj.centroid, 0.0]
    pose = np.zeros(3) if ik is None else np.asarray(ik.palm_pose, dtype=float)
    pose = pose - np.r_[origin[:2], 0.0]
    mirrored = False if ik is None else bool(ik.mirrored)
    if object_xml is None:
        object_xml = local_object_mjcf(obj, origin, mass, th, mu, free, com)
    asset, body = object_xml
    xml = f"""<mujoco model="mdh_{obj.name or 'object'}">
<compiler angle="radian" autolimits="true"/>
<option timestep="{s['timestep']}" cone="{s['cone']}" impratio="{s['impratio']}"
 noslip_iterations="{s['noslip_iterations']}" integrator="{s['integrator']}"
 iterations="{s['iterations']}" tolerance="{s['tolerance']}" gravity="{xml_numbers(g)}"/>
<default><geom condim="3" solref="{xml_numbers(s['solref'])}" solimp="{xml_numbers(s['solimp'])}"
 margin="{s['margin']}"/></default>
<asset>{asset}</asset>
<worldbody>
<light pos="0 0 1" dir="0 0 -1" directional="true"/>
<light pos="0.3 0.3 -0.5" dir="-0.3 -0.3 0.5" directional="true" diffuse="0.4 0.4 0.4"/>
{hand_mjcf(hand, pose, mirrored, mu)}
{body}
</worldbody>
{'<equality><weld name="support" body1="object" active="false"/></equality>' if free else ''}
<actuator>
""" + "".join(f'<motor name="m{i}" joint="j{i}" gear="1" ctrlrange="{-hand.torque_limit:.9g} '
              f'{hand.torque_limit:.9g}" forcerange="{-hand.torque_limit:.9g} '
              f'{hand.torque_limit:.9g}"/>' for i in range(3)) + "\n</actuator>\n</mujoco>"
    try:
        m = mujoco.MjModel.from_xml_string(xml)
    except ValueError as e:  # MuJoCo's compiler: one line naming what it refused
        raise InvalidInputError(f"MuJoCo refused the model of {obj.name or 'the object'}: "
                                f"{str(e).splitlines()[0]}") from e
    gid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)  # noqa: E731
    jq = np.array([m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"j{i}")]
                   for i in range(3)])
    oq = (int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "object_free")])
          if free else -1)
    ob = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
    objg = np.flatnonzero(m.geom_bodyid == ob)
    return SimModel(model=m, xml=xml, hand=hand, obj=obj, settings=s, mass=float(mass),
                    thickness=th, joint_qpos=jq, object_qpos=oq,
                    tip_geoms=np.array([gid(f"tip{i}") for i in range(3)]),
                    link_geoms=np.array([gid(f"{n}{i}") for i in range(3)
                                         for n in ("crank", "tube")]),
                    object_geoms=objg, info={"n_pieces": len(objg), "origin": origin})
