"""The mesh route's grasps in MuJoCo: the object as a mesh, 6-D slip loads.

World frame = the grasp plane's frame (``z`` along the plane normal, as the
prism model of :mod:`graspopt.sim.model`): the hand is the mesh route's hand
(the non-mirrored palm on the ``-n`` side, the joint axes along ``+n``, as
:func:`graspopt.pipeline3d.contacts_3d` checks its clearance and
:func:`graspopt.forces.mesh_axes.hand_axes` its torques: the one convention
of :func:`graspopt.sim.model.hand_mjcf`) at the same palm pose (its
``contacts.ik``, the IK re-solved for the seated fingertips), the object
is the mesh itself, mapped into the plane
frame, within the band ``|z| <= thickness / 2`` of the grasp plane (as the
prism: default ``tube_height``, so the cranks stay clear; the analysis's
contacts are the fingertip spheres', which lie in the plane).

Convex pieces (MuJoCo collides the convex hull of each mesh geom): the
band is cut into slabs ``slab`` thick (default 4 mm) along the normal; a
slab whose mid-section is convex up to a scan's noise (hull area within
``convex_tol``, default 1 %, of the area) is one piece, its hull; a
non-convex one (its outline simplified to 0.3 mm) is clipped by the
half-spaces of each convex piece of its mid-section (:func:`graspopt.sim.model.convex_pieces`,
Hertel-Mehlhorn), and each clipped part's hull is a piece. This keeps the
surface's tilt along the normal (a cone's or a bottle shoulder's slope is
piecewise linear in slabs) and its concavities in the plane; a slab's hull
does fill concavities that open only along the normal within one slab.
Slabs are exact for prismatic bands, and where the fingertips touch
:func:`contact_patches` puts the surface the analysis uses, so the simulated
contacts are the mesh route's: :func:`geometry_check_3d`. The alternative is the
field's decomposition, CoACD (``build_mesh_model(pieces="coacd")``,
:func:`band_pieces`, :mod:`graspopt.sim.decompose`): its pieces of the whole mesh
(cached) clipped to the band. On scans with non-convex sections the slabs can miss
a share of the band's volume (a section's outline simplified, a slab's parts
clipped to its mid-section's convex parts) where CoACD's pieces miss none but
fill concavities (``benchmarks/results/ycb3d_shake.md`` measures both).

Where the fingertips touch (``patches`` of :func:`build_mesh_model`): by default
(``"tangent"``) a plate tangent to each fingertip sphere at the analysis's contact,
with its normal: the mesh route averages a scan's facet normals over the patch the
fingertip covers (:func:`graspopt.contacts.contacts3d.patch_normals`) and analyses
the sphere against that tangent plane, and the simulated object has the same
surface there (the mesh's convex pieces cut back behind it). ``"mesh"``: the mesh's
own triangles there instead (the scan's facets, noise included: the fingertip
slides from facet to facet as the object moves, which the single-normal analysis
does not see); ``"none"``: the convex pieces only.

Contacts are MuJoCo's ``condim = 3`` point contacts with the contact
settings of the prism model (:data:`graspopt.sim.model.CONTACT`).

Slip tests (:func:`slip_tests_6d`): 6-D wrench directions (force at the
centre of mass plus moment, about the mesh origin, mesh frame) ramped with
:func:`graspopt.sim.slip.slip_test`, the scheduled torque law: from the
6-D max-margin squeeze (:func:`~graspopt.forces.max_margin_torques_mesh`)
towards the torques of :func:`~graspopt.forces.max_wrench_scale_mesh`'s
optimum (:func:`~graspopt.forces.wrench_scale_optimum_mesh`);
the prediction is that optimum, with the normal-force limit ``tau_max / l_f``
as the 2-D comparison. Motion is the translation plus the rotation's arc at
the half-size, in 3-D.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array
from ..errors import InvalidInputError
from ..forces import max_margin_torques_mesh, max_wrench_scale_mesh, wrench_scale_optimum_mesh
from ..geometry import Object2D
from ..pipeline.mesh_pushes import rest_axes
from .model import build_model, convex_pieces, xml_numbers
from .run import contacts, object_pose
from .slip import slip_test

__all__ = ["mesh_pieces", "band_pieces", "contact_core", "contact_patches", "build_mesh_model",
           "geometry_check_3d", "slip_tests_6d",
           "task_directions_6d", "pose_6d", "apply_wrench_6d", "GeometryCheck3D"]


def _trimesh(V: np.ndarray, F: np.ndarray):
    import trimesh

    return trimesh.Trimesh(V, F, process=False)


def _section_polygons(tm, z: float, min_area: float) -> list:
    """Shapely polygons (holes by the even-odd rule) of the section ``z`` (plane
    coordinates), those below ``min_area`` (m^2) dropped."""
    import shapely
    from trimesh.intersections import mesh_plane

    seg = mesh_plane(tm, [0.0, 0.0, 1.0], [0.0, 0.0, z])
    if len(seg) == 0:
        return []
    # the triangles sharing an edge cut it at the same point up to rounding: a 1 nm grid
    xy = np.round(np.asarray(seg)[:, :, :2] * 1e9) * 1e-9
    xy = xy[np.any(xy[:, 0] != xy[:, 1], axis=1)]
    lines = shapely.node(shapely.multilinestrings(xy))
    acc = shapely.geometry.Polygon()
    for p in shapely.get_parts(shapely.polygonize(shapely.get_parts(lines))):
        acc = acc.symmetric_difference(p)
    return [p for p in shapely.get_parts(acc.buffer(0)) if p.geom_type == "Polygon"
            and p.area > min_area]


def _hull(points: np.ndarray) -> np.ndarray | None:
    from scipy.spatial import ConvexHull, QhullError

    if len(points) < 4:
        return None
    try:
        h = ConvexHull(points)
    except QhullError:
        return None
    return points[h.vertices] if h.volume > 1e-12 else None


def _slab_edges(lo: float, hi: float, core: tuple, slab: float) -> np.ndarray:
    """Slab boundaries: one slab ``core = (z0, z1)`` about the grasp plane (no boundary
    within the fingertips' reach), ``slab`` thick ones outwards, clipped to ``[lo, hi]``."""
    up = np.arange(core[1], hi + slab, slab)
    down = np.arange(core[0], lo - slab, -slab)
    z = np.r_[down[::-1], up]
    z = np.unique(np.clip(z, lo, hi))
    return z if len(z) > 1 else np.array([lo, hi])


# size: every kind of mesh piece, one branch each
def mesh_pieces(V: np.ndarray, F: np.ndarray, half_height: float, slab: float = 4e-3,
                core: object = 0.0127, convex_tol: float = 0.01,
                simplify: float = 3e-4) -> list[np.ndarray]:
    """Convex pieces (vertex arrays ``(n, 3)``, m) of the mesh ``(V, F)`` (plane frame)
    within ``|z| <= half_height``; see the module docstring. ``core`` (m): the slab about
    the grasp plane, ``(z0, z1)`` or a half-thickness (default the thesis's fingertip
    radius: MuJoCo sees one piece where a fingertip touches). ``convex_tol``: a slab whose
    mid-section's hull exceeds its area by at most this fraction is one piece (a scan's
    section is never exactly convex: 0.1 % cut the YCB cracker box into 2,400 pieces, 1 %
    into far fewer at the same contacts, the fingertips touching the contact surface of
    :func:`contact_patches`). ``simplify`` (m): a non-convex section's outline is
    simplified to this tolerance before its convex decomposition (a scan's outline has a
    vertex every millimetre or so, each a reflex vertex splitting a piece)."""
    from ..errors import GraspOptError

    tm = _trimesh(V, F)
    lo, hi = max(-half_height, V[:, 2].min()), min(half_height, V[:, 2].max())
    if hi <= lo:
        raise InvalidInputError("the mesh does not cross the grasp plane's band")
    c = (-float(core), float(core)) if np.ndim(core) == 0 else tuple(map(float, core))
    zs = _slab_edges(lo, hi, (max(c[0], lo), min(c[1], hi)), slab)
    out = []
    for z0, z1 in zip(zs[:-1], zs[1:], strict=True):
        part = tm.slice_plane([0, 0, z0], [0, 0, 1]).slice_plane([0, 0, z1], [0, 0, -1])
        if len(part.vertices) < 4:
            continue
        polys = _section_polygons(tm, 0.5 * (z0 + z1), 1e-8)
        if len(polys) <= 1 and all(p.convex_hull.area - p.area <= convex_tol * p.area
                                   for p in polys):
            h = _hull(np.asarray(part.vertices))
            out += [] if h is None else [h]
            continue
        for p in polys:
            if simplify > 0:
                q = p.simplify(simplify, preserve_topology=True)
                p = q if q.geom_type == "Polygon" and q.is_valid and q.area > 0 else p
            try:
                ob = Object2D(np.asarray(p.exterior.coords)[:-1],
                              tuple(np.asarray(r.coords)[:-1] for r in p.interiors))
                rings = convex_pieces(ob)
            except GraspOptError:  # a sliver the 2-D validation refuses: its hull
                rings = [np.asarray(p.convex_hull.exterior.coords)[:-1]]
            for ring in rings:
                out += _clip_prism(part, ring)
    return out


def _clip_prism(part, ring: np.ndarray) -> list[np.ndarray]:
    """Hull of ``part`` clipped to the prism over the convex CCW ``ring``."""
    cut = part
    for a, b in zip(ring, np.roll(ring, -1, axis=0), strict=True):
        e = b - a
        inward = np.array([-e[1], e[0], 0.0]) / np.hypot(*e)
        cut = cut.slice_plane([a[0], a[1], 0.0], inward)
        if len(cut.vertices) < 4:
            return []
    h = _hull(np.asarray(cut.vertices))
    return [] if h is None else [h]


def _object_xml(pieces, mass, com, inertia, mu) -> tuple[str, str]:
    assets = [f'<mesh name="piece{k}" vertex="{xml_numbers(p.ravel())}"/>'
              for k, p in enumerate(pieces)]
    geoms = [f'<geom name="obj{k}" type="mesh" mesh="piece{k}" friction="{mu:.6g} 0.005 '
             f'0.0001" rgba="0.2 0.5 0.8 1"/>' for k in range(len(pieces))]
    full = xml_numbers([inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2],
               inertia[1, 2]])
    body = ('<body name="object" pos="0 0 0"><freejoint name="object_free"/>'
            f'<inertial pos="{xml_numbers(com)}" mass="{mass:.9g}" fullinertia="{full}"/>'
            + "".join(geoms) + "</body>")
    return "\n".join(assets), body


def contact_core(report, gap: float = 1e-3) -> tuple[float, float]:
    """The core slab ``(z0, z1)`` (m, plane frame): the predicted contacts' heights widened
    by the reach ``sqrt(2 r gap)`` at which a slab boundary stays ``gap`` (m) clear of a
    fingertip of radius ``r`` on a prismatic surface."""
    z = report.plane.frame.to_plane(report.contacts.grasp.points)[:, 2]
    reach = float(np.sqrt(2 * report.hand.tip_radius * gap))
    return float(z.min() - reach), float(z.max() + reach)


def _cut(piece: np.ndarray, n: np.ndarray, p: np.ndarray, delta: float) -> np.ndarray | None:
    """The convex ``piece`` without its cap ``n . (x - p) > -delta``."""
    h = _trimesh(piece, _hull_faces(piece)).slice_plane(p - delta * n, -n)
    return _hull(np.asarray(h.vertices)) if len(h.vertices) >= 4 else None


def _hull_faces(points: np.ndarray) -> np.ndarray:
    from scipy.spatial import ConvexHull

    h = ConvexHull(points)
    F = h.simplices.copy()
    c = points.mean(axis=0)
    for k, f in enumerate(F):  # outward
        a, b, d = points[f]
        if np.cross(b - a, d - a) @ (a - c) < 0:
            F[k] = f[::-1]
    return F


# size: the patch construction's steps in order
def contact_patches(V: np.ndarray, F: np.ndarray, pieces: list, centers: np.ndarray,
                    points: np.ndarray, radius: float,
                    reach: float = 3e-3, depth: float = 2e-3, delta: float = 1e-3,
                    surface: str = "mesh", half_size: float = 8e-3) -> list:
    """The analysis's surface where the fingertips touch: ``pieces`` (convex, plane frame)
    with the cap within ``delta`` (m) of each contact's tangent plane (normal
    ``centre - point``) cut off, and there

    - ``surface="mesh"``: every mesh triangle within ``radius + reach`` of a fingertip
      centre as a convex piece of its own (the triangle extruded ``depth`` away from the
      fingertip): MuJoCo touches the triangles the contact is on (scan noise included);
    - ``surface="tangent"``: a square plate ``2 half_size`` wide and ``depth`` thick in
      the tangent plane at each contact point (the sphere touches it there, with the
      analysis's normal, e.g. :func:`~graspopt.contacts.contacts3d.patch_normals`).
    """
    from trimesh.triangles import closest_point

    if surface not in ("mesh", "tangent"):
        raise InvalidInputError(f"surface must be 'mesh' or 'tangent', got {surface!r}")
    out = list(pieces)
    for c, p in zip(centers, points, strict=True):
        n = (c - p) / np.linalg.norm(c - p)  # outward at the contact
        nxt = []
        for q in out:
            if np.max((q - p) @ n) > -delta and np.min(np.linalg.norm(q - c, axis=1)) < \
                    radius + reach + np.ptp(q, axis=0).max():
                cut = _cut(q, n, p, delta)
                nxt += [] if cut is None else [cut]
            else:
                nxt.append(q)
        out = nxt
    if surface == "tangent":
        for c, p in zip(centers, points, strict=True):
            n = (p - c) / np.linalg.norm(c - p)  # into the object
            t1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
            t1 /= np.linalg.norm(t1)
            t2 = np.cross(n, t1)
            sq = np.array([p + half_size * (a * t1 + b * t2) for a in (-1, 1) for b in (-1, 1)])
            out.append(np.r_[sq, sq + depth * n])
        return out
    T = V[F]
    for c in centers:
        near = np.linalg.norm(closest_point(T, np.repeat(c[None], len(T), axis=0)) - c,
                              axis=1) < radius + reach
        if not near.any():
            continue
        # long triangles (a cylinder's sides) cut to the fingertip's height range
        sub = _trimesh(T[near].reshape(-1, 3), np.arange(3 * near.sum()).reshape(-1, 3))
        lo, hi = c[2] - radius - reach, c[2] + radius + reach
        sub = sub.slice_plane([0, 0, lo], [0, 0, 1]).slice_plane([0, 0, hi], [0, 0, -1])
        for tri in np.asarray(sub.vertices)[np.asarray(sub.faces)]:
            fn = np.cross(tri[1] - tri[0], tri[2] - tri[0])
            if np.linalg.norm(fn) < 1e-14:
                continue
            fn /= np.linalg.norm(fn)
            fn *= 1.0 if fn @ (c - tri.mean(axis=0)) > 0 else -1.0
            out.append(np.r_[tri, tri - depth * fn])
    return out


_PIECES: dict = {}


def band_pieces(V: np.ndarray, F: np.ndarray, half_height: float, kind: str = "slabs",
                slab: float = 4e-3, core: object = 0.0127,
                coacd: dict | None = None) -> list[np.ndarray]:
    """Convex pieces (vertex arrays ``(n, 3)``, m) of the mesh ``(V, F)`` (plane frame)
    within ``|z| <= half_height``: ``kind="slabs"``: :func:`mesh_pieces` (``slab``,
    ``core``); ``"coacd"``: CoACD's pieces of the whole mesh
    (:func:`graspopt.sim.decompose.coacd_pieces`; ``coacd``: its options; cached),
    each clipped to the band (a convex piece cut by two planes is convex: the hull of
    its vertices and the cut's)."""
    if kind == "slabs":
        return mesh_pieces(V, F, half_height, slab, core)
    if kind != "coacd":
        raise InvalidInputError(f"pieces must be 'slabs' or 'coacd', got {kind!r}")
    from .decompose import coacd_pieces

    lo, hi = max(-half_height, V[:, 2].min()), min(half_height, V[:, 2].max())
    if hi <= lo:
        raise InvalidInputError("the mesh does not cross the grasp plane's band")
    out = []
    for q in coacd_pieces(V, F, **(coacd or {})):
        if q[:, 2].max() <= lo or q[:, 2].min() >= hi:
            continue
        cut = _trimesh(q, _hull_faces(q))
        if q[:, 2].min() < lo:
            cut = cut.slice_plane([0, 0, lo], [0, 0, 1])
        if len(cut.vertices) >= 4 and q[:, 2].max() > hi:
            cut = cut.slice_plane([0, 0, hi], [0, 0, -1])
        h = _hull(np.asarray(cut.vertices)) if len(cut.vertices) >= 4 else None
        out += [] if h is None else [h]
    return out


def build_mesh_model(report, mu: float | None = None, mass: float = 0.2,
                     thickness: float | None = None, slab: float = 4e-3,
                     core: object = None, patches: object = "tangent",
                     settings: dict | None = None, pieces: str = "slabs",
                     coacd: dict | None = None):
    """A :class:`~graspopt.sim.model.SimModel` of a successful
    :class:`~graspopt.pipeline3d.MeshGraspReport`: its hand at the seated IK, the mesh's
    convex pieces in the plane frame (world), the centre of mass and inertia of the mesh
    (of its hull where open) for ``mass`` (kg). ``info`` holds ``frame`` and ``n_pieces``.

    ``slab`` (m) and ``core`` (``(z0, z1)``, m; default :func:`contact_core`) as in
    :func:`mesh_pieces`; ``patches`` what the fingertips touch (:func:`contact_patches`):
    ``"tangent"`` (default) the analysis's tangent plane at each contact, ``"mesh"`` (or
    True) the mesh's own triangles, ``"none"`` (or False) the convex pieces only
    (``benchmarks/results/ycb3d_sim_mesh.md``, ``ycb3d_sim_hulls.md``).

    ``pieces``: how the band is cut into convex pieces: ``"slabs"`` (default,
    :func:`mesh_pieces`) or ``"coacd"`` (:func:`graspopt.sim.decompose.coacd_pieces` of
    the whole mesh, clipped to the band, :func:`band_pieces`; ``coacd``:
    its options). The slabs are the default: with the tangent plates where the
    fingertips touch (``patches="tangent"``, the default) the fingertips meet only the
    plates, so the pieces matter only where a finger or link meets the object elsewhere,
    and the shake outcomes measured with either were the same; the slabs add almost no
    material that is not the mesh's (CoACD fills concavities up to its threshold), need
    no further dependency, and keep the committed slip results
    (``benchmarks/results/ycb3d_sim.md``) reproducible. CoACD is the more faithful where
    a scan's sections are non-convex (it misses none of the band's volume where the slabs
    miss a share: ``benchmarks/results/ycb3d_shake.md``) and is the field's
    decomposition: choose it where the hand may touch the object away from the
    contacts."""
    mode = ("mesh" if patches else "none") if isinstance(patches, bool) else patches
    if mode not in ("tangent", "mesh", "none"):
        raise InvalidInputError(f"patches must be 'tangent', 'mesh' or 'none', got {patches!r}")
    if pieces not in ("slabs", "coacd"):
        raise InvalidInputError(f"pieces must be 'slabs' or 'coacd', got {pieces!r}")
    if not getattr(report, "success", False) or report.contacts is None:
        raise InvalidInputError("report must be a successful MeshGraspReport of "
                                "grasp_mesh with its 3-D contacts (verify_3d=True)")
    m, hand, fr, c3 = report.mesh, report.hand, report.plane.frame, report.contacts
    mu_ = float(c3.grasp.mu[0]) if mu is None else float(mu)
    th = hand.tube_height if thickness is None else float(thickness)
    core_ = contact_core(report) if core is None else core
    kind = pieces
    key = (id(report), th, slab, str(core_), mode, kind, repr(sorted((coacd or {}).items())))
    hit = _PIECES.get(key)
    # the entry holds the report itself: its id cannot be reused while it is cached
    pieces = hit[1] if hit is not None and hit[0] is report else None
    sec = report.plane.section.obj
    o = np.r_[sec.centroid, 0.0]  # build_model's local origin (plane frame)
    if pieces is None:  # about the local origin: the same pieces wherever the mesh is
        V = fr.to_plane(m.vertices) - o
        pieces = band_pieces(V, np.asarray(m.faces), th / 2, kind, slab, core_, coacd)
        if mode != "none":
            pieces = contact_patches(V, np.asarray(m.faces), pieces,
                                     fr.to_plane(c3.centers) - o,
                                     fr.to_plane(c3.grasp.points) - o, hand.tip_radius,
                                     surface=mode)
        _PIECES.clear()  # one report's pieces: the geometry check and the slip ramps
        _PIECES[key] = (report, pieces)
    R = fr.axes  # mesh -> plane rotation (rows)
    com = fr.to_plane(m.center_mass(hull=not m.watertight)) - o
    I = R @ m.inertia(mass, hull=not m.watertight) @ R.T
    xml = _object_xml(pieces, mass, com, I, mu_)
    # the hand of the prism model: palm on the -n side when not mirrored, axes along +n
    sm = build_model(hand, sec, c3.ik, mu=mu_, mass=mass, thickness=th, settings=settings,
                     object_xml=xml)
    sm.info.update(frame=fr, n_pieces=len(pieces), mesh=m.name)
    return sm


def pose_6d(sm, d) -> np.ndarray:
    """Object pose: its centre of mass (3,, m, plane frame) and rotation vector (3,, rad),
    as :func:`graspopt.sim.run.object_pose`."""
    return object_pose(sm, d)


def apply_wrench_6d(sm, d, wrench: np.ndarray) -> None:
    """Put the 6-D wrench ``(f, m)`` about the plane origin (a point fixed in the world;
    plane axes) on the object, its moment carried to the centre of mass where MuJoCo
    applies it."""
    import mujoco

    b = mujoco.mj_name2id(sm.model, mujoco.mjtObj.mjOBJ_BODY, "object")
    f, mo = np.asarray(wrench[:3], float), np.asarray(wrench[3:], float)
    com = d.xipos[b] + np.asarray(sm.info.get("origin", np.zeros(3)), dtype=float)
    d.xfrc_applied[b] = np.r_[f, mo - np.cross(com, f)]


@dataclass(frozen=True)
class GeometryCheck3D:
    """Simulated fingertip contacts against the mesh route's: ``contact_error (3,)`` (m,
    ``inf`` where a finger does not touch), ``normal_error (3,)`` (rad),
    ``link_collisions`` (count), ``n_pieces``."""

    contact_error: np.ndarray
    normal_error: np.ndarray
    link_collisions: int
    n_pieces: int

    @property
    def ok(self) -> bool:
        return bool(np.all(self.contact_error < 5e-4) and self.link_collisions == 0)


def geometry_check_3d(report, margin: float = 2e-4, **model_kw) -> GeometryCheck3D:
    """MuJoCo's contacts at the seated IK against
    :func:`graspopt.pipeline3d.contacts_3d`'s points and normals (plane frame)."""
    sm = build_mesh_model(report, settings={"margin": margin / 2}, **model_kw)
    c3, fr = report.contacts, report.plane.frame
    P = fr.to_plane(c3.grasp.points)
    N = fr.vectors_to_plane(c3.grasp.normals)
    d = sm.data(c3.ik.theta)
    d.qpos[sm.object_qpos:sm.object_qpos + 7] = [0, 0, 0, 1, 0, 0, 0]
    import mujoco

    mujoco.mj_forward(sm.model, d)
    cons = contacts(sm, d)
    err, nerr = np.full(3, np.inf), np.full(3, np.inf)
    for i, j in enumerate(c3.ik.labeling):
        for c in cons:
            if c["kind"] == "tip-object" and c["finger"] == i:
                e = float(np.linalg.norm(c["pos"] - P[j]))
                if e < err[i]:
                    # MuJoCo's normal points from geom1 to geom2
                    n = c["normal"] * (1 if c["geoms"][0] == sm.tip_geoms[i] else -1)
                    err[i], nerr[i] = e, float(np.arccos(np.clip(abs(n @ N[j]), -1, 1)))
    links = sum(c["kind"] == "link-object" for c in cons)
    return GeometryCheck3D(err, nerr, links, sm.info["n_pieces"])


def task_directions_6d(report, lateral: int = 4) -> np.ndarray:
    """Unit wrench directions (about the mesh origin, mesh frame), forces at the centre of
    mass: the weight direction (the mesh's -z; for a stable-pose plane the resting pose's
    down, :func:`~graspopt.pipeline.mesh_pushes.rest_axes`, the load its torques are
    for), its opposite, and ``lateral`` pushes in the grasp plane, (2 + lateral, 6)."""
    m, fr = report.mesh, report.plane.frame
    c = m.center_mass(hull=not m.watertight)
    a = 2 * np.pi * np.arange(lateral) / max(lateral, 1)
    turn = rest_axes(report.plane)
    down = np.array([0.0, 0.0, -1.0]) if turn is None else turn @ [0.0, 0.0, -1.0]
    F = np.r_[[down, -down],
              fr.vectors_to_mesh(np.c_[np.cos(a), np.sin(a), np.zeros(lateral)])]
    return np.c_[F, np.cross(c, F)]


def slip_tests_6d(report, directions: object = None, mass: float = 0.2,
                  f_max: float | None = None, solver: str | None = None,
                  model: dict | None = None, **opts) -> list[dict]:
    """Scheduled-torque slip ramps along 6-D wrench directions (mesh frame, about the
    mesh origin; default :func:`task_directions_6d`) against
    :func:`~graspopt.forces.max_wrench_scale_mesh`. Rows: ``direction``,
    ``predicted``, ``scheduled`` (a :class:`~graspopt.sim.slip.SlipResult`).

    ``model``: options of :func:`build_mesh_model` (``patches``, ``slab``, ``core``);
    ``opts``: of :func:`graspopt.sim.slip.slip_test`. ``f_max`` (N) bounds the normal
    forces of the prediction; default none: the simulated
    hand's only limits are its motors (``tau_max``) and friction, and the scheduled
    torques run on past the optimum (clipped at ``tau_max``), so an analysis limit the
    motors do not enforce (``tau_max / l_f``, binding for loads along the plane normal
    held by friction alone) would be exceeded (measured: +16 % on a cylinder's weight).
    """
    D = task_directions_6d(report) if directions is None else \
        as_array("directions (fx, fy, fz, mx, my, mz; mesh frame)", directions, (None, 6),
                 allow_vector=True)
    c3, fr = report.contacts, report.plane.frame
    fmax = f_max
    tau_sq = max_margin_torques_mesh(c3.grasp, c3.axes, solver=solver, f_max=fmax)
    sm = build_mesh_model(report, mass=mass, **(model or {}))
    pred = max_wrench_scale_mesh(c3.grasp, D, c3.axes, solver=solver, f_max=fmax)
    rows = []
    for dvec, s_p in zip(D, pred, strict=True):
        s, tau = wrench_scale_optimum_mesh(c3.grasp, dvec, c3.axes, solver=solver, f_max=fmax)
        # the world is the plane frame: the wrench about the plane origin, plane axes
        f, mo = fr.vectors_to_plane(dvec[:3]), dvec[3:] + np.cross(-fr.origin, dvec[:3])
        w = np.r_[f, fr.vectors_to_plane(mo)]
        res = slip_test(sm, c3.ik.theta, w, s_p, tau_sq, tau, law="scheduled",
                        pose=pose_6d, load=apply_wrench_6d, **opts)
        rows.append({"direction": dvec, "predicted": float(s_p), "optimum": s,
                     "scheduled": res})
    return rows
