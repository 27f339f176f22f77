"""Grasp-plane selection: slice a mesh, score each section by what the hand needs.

The thesis grasps a 3-D object in a plane where successive slices have
nearly the same maximal inscribed circle (the object is locally prismatic
there, section 3.3.2) and, when the analysis fails, tries another plane.
Here that rule is made quantitative:

1. Candidate approach directions ``n`` (the plane normal, pointing from the
   palm to the object): the mesh's stable resting poses on a table (the palm
   must then come from above: ``n`` points down; computed on the hull of at
   most 256 hull vertices), its z axis as placed, its principal axes, or the
   caller's.
2. Along each, planes every ``step`` (default half a fingertip radius) at
   heights the hand reaches: the fingertip sphere inside the object's extent
   (``r_t`` from either end, or from the table) and the object's extent
   towards the palm shorter than the tube (``tube_height``), on the side the
   palm may take.
3. Each section (the largest region of the cut) is scored by
   - **reach**: the MIC radius with the fingertip, ``r + r_t``, within the
     fingertips' reach ``R_b + l_f``;
   - **prismatic band**: how far above and below the plane the MIC radius
     and centre stay within ``tol`` (5%) of the plane's, ``band_below`` and
     ``band_above`` (m); the plane is *prismatic* when both reach a fingertip
     radius (the band covers the fingertip's diameter, centred on it);
   - **closure**: the MIC grasp's force-closure margin (for the ``n_evaluate``
     geometrically best planes: the MIC grasp is the costly step);
   - **task capacity**: the largest multiple of the task's wrench the MIC
     grasp holds in the locally prismatic 3-D model with the fingertip force
     limit ``tau_max / l_f`` (one SOCP; for the best candidates only).
4. Ranking: reachable and closed first, then prismatic, then holding the
   task (capacity >= 1), then the centred band height, then the capacity;
   planes closer than a fingertip radius to a better one with the same normal
   are dropped (the next plane to try should differ).

Sections with holes (a cup's wall, a box open below) also give "outside" planes:
the section with its holes filled, grasped on its outer boundary.

The same answer however the mesh is placed: everything above is computed in the
mesh's canonical frame (:func:`~graspopt.geometry.canonical.canonical_frame`:
centre of mass, principal axes with signs fixed by the geometry), the "mesh z"
direction is the task's up (``-gravity``), and the planes are turned back into
the mesh frame. Under any rigid motion of the mesh and the task together, and a
change of units, the ranking is the same to rounding: measured
(``benchmarks/results/mesh_rotation.md``) and tested (``tests/mesh/test_rotation.py``)
within 0.01 mm (contacts and MIC centres), 0.01 deg (normals) and 0.01 % (capacity)
on objects without symmetry; on an exactly symmetric solid the answer is the same up
to its symmetry.

:func:`library_sections` is the fixed-height slicing that builds
``problems/ycb/sections.json`` (horizontal planes at given fractions of the
height, single-region sections, neighbours flagging near-prismatic ones).
"""

from __future__ import annotations

import dataclasses
import weakref
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..contacts import Grasp
from ..errors import GraspOptError, InvalidInputError
from ..forces.mesh_queries import max_wrench_scale_mesh
from ..forces.task import Task, task_wrenches
from ..geometry.canonical import canonical_direction, canonical_frame, canonical_mesh
from ..geometry.mesh import Object3D, as_mesh
from ..geometry.mesh_poses import stable_poses
from ..geometry.slicing import PlaneFrame, Section, flip_section, slice_mesh
from ..hand import MDH
from ..mic import maximal_inscribed_circle
from .select import select_grasp

__all__ = ["GraspPlane", "candidate_directions", "select_grasp_plane", "prismatic_bands",
           "library_sections", "task_in_plane", "task_for_plane", "mesh_key", "check_planes",
           "plane_options"]


@dataclass(frozen=True, eq=False)
class GraspPlane:
    """One candidate grasp plane and its scores (SI).

    Attributes
    ----------
    section : Section
        The plane (``section.frame``) and its section (``section.obj``, plane coordinates).
    source : str
        Where its direction came from ("stable pose 0 (p 0.41)", "principal axis 2", "given 0").
    palm_side : {"minus", "plus", "both"}
        Where the palm may be: ``"minus"`` the ``-n`` side (the non-mirrored hand),
        ``"plus"`` the other (mirrored), ``"both"``.
    mic_radius : float
        MIC radius (m); ``mic_center`` (3,) in the mesh frame.
    reach : float
        ``(r + r_t) / (R_b + l_f)``; reachable when <= 1.
    band_below, band_above : float
        Extent of the prismatic band below and above the plane (m).
    prismatic : bool
        Both at least a fingertip radius.
    closed : bool
        closure_margin : float.
    capacity : float
        Largest multiple of the task wrench held (nan when not evaluated).
    grasp : Grasp or None
        The MIC grasp in plane coordinates.
    """

    section: Section
    source: str
    palm_side: str
    mic_radius: float
    mic_center: np.ndarray
    reach: float
    band_below: float
    band_above: float
    prismatic: bool
    closed: bool
    closure_margin: float
    capacity: float = float("nan")
    grasp: Grasp | None = None
    info: dict = field(default_factory=dict)

    @property
    def frame(self):
        return self.section.frame

    @property
    def normal(self) -> np.ndarray:
        return self.section.frame.normal

    @property
    def band(self) -> float:
        """Centred band height: twice the smaller side (m)."""
        return 2.0 * min(self.band_below, self.band_above)

    @property
    def usable(self) -> bool:
        return self.reach <= 1.0 and self.closed

    def key(self) -> tuple:
        cap = self.capacity if np.isfinite(self.capacity) else -1.0
        return (self.usable, self.prismatic, cap >= 1.0, round(self.band, 9), cap)

    def describe(self) -> str:
        n = np.round(self.normal, 3).tolist()
        return (f"{self.source}: n {n}, height {self.section.height * 1e3:+.1f} mm, MIC "
                f"{self.mic_radius * 1e3:.1f} mm, band {self.band * 1e3:.1f} mm"
                f"{' (prismatic)' if self.prismatic else ''}, capacity {self.capacity:.3g} "
                "x the task")


def _lines_dedup(dirs: list[tuple], cos_tol: float) -> list[tuple]:
    """``dirs`` less those along (within ``cos_tol``) an earlier one that allows their palm
    sides: a direction with the palm either side is kept after a stable pose's along the
    same line (from above only, the table respected)."""
    out: list[tuple] = []
    for d in dirs:
        if all(abs(d[0] @ e[0]) < cos_tol or (e[2] != "both" and d[2] == "both")
               for e in out):
            out.append(d)
    return out


def candidate_directions(mesh: Object3D, directions: Any = None, stable: int = 4,
                         min_probability: float = 0.05, principal: bool = True,
                         angle_tol: float = 10.0, up: Any = None) -> list[tuple]:
    """``(n, source, palm_side, pose)`` per candidate approach direction (``pose``: the
    rotation (3, 3) putting the mesh in its resting pose, or None); see the module docstring.

    ``directions``: ``None`` (stable poses, the vertical ``up`` as placed (default the
    mesh's z axis; :func:`select_grasp_plane` takes it from the task's gravity), principal
    axes), ``"stable"``, ``"principal"``, or an array (d, 3) of given directions (palm
    either side). Directions within ``angle_tol`` degrees of an earlier one are dropped.
    Computed in the mesh's canonical frame
    (:func:`~graspopt.geometry.canonical.canonical_frame`): the principal axes' signs, the
    stable poses and the order are the same however the mesh is turned.
    """
    cf = canonical_frame(mesh, _up_vector(up))
    R = cf.axes
    up_c = canonical_direction(cf, _up_vector(up))
    out = _candidates(_canonical_mesh(mesh, cf), directions, R, up_c, stable,
                      min_probability, principal, angle_tol)
    return [(n @ R, src, side, None if pose is None else pose @ R)
            for n, src, side, pose in out]


def _up_vector(up: Any) -> np.ndarray:
    if up is None:
        return np.array([0.0, 0.0, 1.0])
    from .._validate import as_array

    u = as_array("up", up, (3,), finite=True)
    if np.linalg.norm(u) < 1e-12:
        raise InvalidInputError("up must be a nonzero finite 3-vector")
    return u / np.linalg.norm(u)


def _canonical_mesh(mesh: Object3D, cf: PlaneFrame) -> Object3D:
    """``mesh`` in its canonical frame (coordinates ``cf.to_plane``, rounded to 1 nm:
    :func:`~graspopt.geometry.canonical.canonical_mesh`)."""
    return canonical_mesh(mesh, cf)


def _candidates(mesh: Object3D, directions: Any, rot: np.ndarray, up: np.ndarray,
                stable: int, min_probability: float, principal: bool,
                angle_tol: float) -> list[tuple]:
    """:func:`candidate_directions` of ``mesh`` already in its canonical frame; given
    directions are in the caller's frame and turned by ``rot`` (3, 3), ``up`` is turned."""
    out: list[tuple] = []
    if directions is not None and not isinstance(directions, str):
        from .._validate import as_array

        D = as_array("directions", directions, (None, 3), finite=True, allow_vector=True)
        if np.any(
                np.linalg.norm(D, axis=1) < 1e-12):
            raise InvalidInputError("directions must be nonzero finite 3-vectors, shape (d, 3)")
        D = np.array([canonical_direction(PlaneFrame(np.zeros(3), rot), d) for d in D])
        out = [(d / np.linalg.norm(d), f"given {i}", "both", None) for i, d in enumerate(D)]
        return _lines_dedup(out, np.cos(np.radians(angle_tol)))
    if directions not in (None, "stable", "principal"):
        raise InvalidInputError(f"directions must be None, 'stable', 'principal' or an array "
                                f"(d, 3), got {directions!r}")
    if directions in (None, "stable") and stable > 0:
        com = np.zeros(3)  # the canonical origin is the centre of mass
        T, p = _stable_poses(mesh, com)
        for i, (Ti, pi) in enumerate(zip(T[:stable], p[:stable], strict=False)):
            if pi < min_probability:
                break
            tz = np.asarray(Ti)[2, :3]  # R^T e_z: the table normal in the mesh frame
            out.append((-tz / np.linalg.norm(tz), f"stable pose {i} (p {pi:.2f})", "minus",
                        np.asarray(Ti)[:3, :3]))
    if directions is None:  # the mesh as placed: its vertical, the palm either side
        out.append((np.asarray(up, dtype=float), "mesh z", "both", None))
    if directions in (None, "principal") and principal:
        for i, a in enumerate(np.eye(3)):  # the canonical axes are the principal axes
            out.append((a, f"principal axis {i}", "both", None))
    return _lines_dedup(out, np.cos(np.radians(angle_tol)))


def _stable_poses(mesh: Object3D, com: np.ndarray, max_points: int = 256):
    """trimesh's stable poses (quasi-static toppling over the convex hull) of the hull of
    at most ``max_points`` of the hull's vertices (a seeded subsample of them sorted by
    their coordinates, so that it does not depend on their order; ``mesh`` in its canonical
    frame): the poses belong to the hull, and its topple graph grows with the hull's
    facets (seconds for a scanned fruit). Computed by
    :func:`~graspopt.geometry.mesh_poses.stable_poses` (trimesh's answer bit for bit
    without its networkx graphs): the rotations (n, 3, 3) and the probabilities (n,).
    """
    import trimesh

    hull = mesh.trimesh.convex_hull
    V = np.asarray(hull.vertices)
    if len(V) > max_points:  # sorted by their (canonical) coordinates: not by their order
        q = np.round(V / max(float(np.ptp(V, axis=0).max()), 1e-300), 6)
        V = V[np.lexsort(q.T[::-1])]
        idx = np.random.default_rng(0).choice(len(V), max_points, replace=False)
        hull = trimesh.convex.convex_hull(V[np.sort(idx)])
    return stable_poses(hull, com)


def prismatic_bands(heights: np.ndarray, radii: np.ndarray, centers: np.ndarray,
                    tol: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """Extent (m) below and above each slice over which the MIC stays within ``tol``.

    Parameters
    ----------
    heights : (h,) ndarray
        Increasing slice heights (m).
    radii : (h,) ndarray
        MIC radii (m, nan where the slice has no section).
    centers : (h, 3) ndarray
        MIC centres projected on the plane (m).
    tol : float
        A neighbour ``j`` continues the band of ``i`` while ``|r_j - r_i| <= tol r_i``
        and ``|c_j - c_i| <= tol r_i``, contiguously.
    """
    h = len(heights)
    below, above = np.zeros(h), np.zeros(h)
    for i in range(h):
        if not np.isfinite(radii[i]):
            continue
        for sgn, out in ((-1, below), (1, above)):
            j = i
            while 0 <= j + sgn < h and np.isfinite(radii[j + sgn]) and \
                    abs(radii[j + sgn] - radii[i]) <= tol * radii[i] and \
                    np.linalg.norm(centers[j + sgn] - centers[i]) <= tol * radii[i]:
                j += sgn
            out[i] = abs(heights[j] - heights[i])
    return below, above


def task_in_plane(task: Task, frame) -> Task:
    """The mesh-frame ``task`` expressed in the plane frame (rotated, about its origin)."""
    R = frame.axes  # rows: mesh -> plane directions
    I = None if task.inertia is None else R @ np.asarray(task.inertia) @ R.T
    # a wrench (f, m) about the mesh origin -> about the plane origin o, in plane axes
    o = frame.origin

    def w(x):
        x = np.asarray(x, dtype=float)
        f, m = x[:3], x[3:] - np.cross(o, x[:3])
        return np.r_[R @ f, R @ m]

    return Task(task.mass, tuple(frame.to_plane(task.com)), tuple(R @ task.gravity),
                tuple(R @ task.accel), tuple(R @ task.ang_accel), I,
                tuple(w(d) for d in _all_disturbances(task)), None, task.g, task.name,
                dict(task.info))


def _all_disturbances(task: Task) -> tuple:
    """The explicit disturbances, then the disturbance box's corners as explicit ones.

    A box does not rotate into a box, but its corners rotate exactly and the
    withstandable set is convex, so checking the rotated corners checks the rotated box;
    :func:`~graspopt.forces.task.task_wrenches` lists the same wrenches in the same order
    for the task and for its rotated copy (one row per corner, 64 for a 6-D box).
    """
    d = [np.asarray(x, dtype=float) for x in task.disturbances]
    if task.box is not None:
        W = task_wrenches(dataclasses.replace(task, disturbances=(), com=(0.0, 0.0, 0.0)))
        d += list(W[1:] - W[0])
    return tuple(d)


def _heights(mesh: Object3D, n: np.ndarray, side: str, hand: MDH, step: float, max_h: int):
    proj = mesh.vertices @ n
    lo, hi = float(proj.min()), float(proj.max())
    r = hand.tip_radius
    start, stop = lo + r, hi - r + 1e-12
    count = max(0, int(np.ceil((stop - start) / step)))  # np.arange's length
    if count <= max(max_h, 10_000):
        hs = np.arange(start, stop, step)
    else:  # never the whole arange of a tiny step: its first and last as np.arange has them
        hs = np.array([start, start + (count - 1) * ((start + step) - start)])
    if len(hs) == 0:
        hs = np.array([(lo + hi) / 2])
    if count > max_h:
        hs = np.linspace(hs[0], hs[-1], max_h)
    minus = hs - lo < hand.tube_height  # palm on the -n side: object below the plane
    plus = hi - hs < hand.tube_height
    ok = {"minus": minus, "plus": plus, "both": minus | plus}[side]
    return hs, ok, minus, plus


def task_for_plane(task: Task, plane: GraspPlane) -> Task:
    """The task of ``plane`` in the mesh frame: for a stable-pose plane the task's
    gravity, accelerations and disturbances are read in the resting pose (the table's
    frame, its up ``-gravity`` turned to the table's normal: the identity for gravity along
    -z) and turned into the mesh frame; otherwise the task as given."""
    R = plane.info.get("pose")
    if R is None:
        return task
    # the task's frame -> the table's (its up, -gravity, to the table's z) -> mesh frame
    Rt = np.asarray(R).T @ _up_to_z(-np.asarray(task.gravity, dtype=float))

    def w(d):
        return np.r_[Rt @ d[:3], Rt @ d[3:]]

    return Task(task.mass, task.com, tuple(Rt @ task.gravity), tuple(Rt @ task.accel),
                tuple(Rt @ task.ang_accel), None if task.inertia is None else
                Rt @ np.asarray(task.inertia) @ Rt.T,
                tuple(w(d) for d in _all_disturbances(task)), None, task.g, task.name,
                dict(task.info))


def _up_to_z(up: np.ndarray) -> np.ndarray:
    """The smallest rotation (3, 3) taking ``up`` to +z (the identity for +z or zero; a
    half turn about x for -z)."""
    n = float(np.linalg.norm(up))
    if n < 1e-12:
        return np.eye(3)
    u, z = up / n, np.array([0.0, 0.0, 1.0])
    c, ax = float(u @ z), np.cross(u, z)
    s = float(np.linalg.norm(ax))
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = ax / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


def _direction_planes(mesh, n, src, side, pose, hand, step, max_heights, tol, tolerance,
                      key=""):
    """The candidate planes along ``n``: each section as cut, and, where sections have
    holes (a cup, a tube, a box open below), the same sections with their holes filled
    (``", outside"``): a grasp on the outer boundary only, the fingertips outside the
    walls (a hole's wall is no contact for a palm that is not inside it)."""
    hs, ok, minus, plus = _heights(mesh, n, side, hand, step, max_heights)
    secs = slice_mesh(mesh, n, hs, origin=np.zeros(3), tolerance=tolerance)
    mics = [_mic(s) for s in secs]
    out = _section_planes(secs, mics, hs, ok, minus, plus, n, src, side, pose, hand, tol,
                          key)
    if any(s.obj is not None and s.obj.holes for s in secs):
        filled = [_filled(s) for s in secs]
        fm = [_mic(f) if f is not s else m for f, s, m in zip(filled, secs, mics,
                                                                 strict=True)]
        out += [p for p in _section_planes(filled, fm, hs, ok, minus, plus, n,
                                           src + ", outside", side, pose, hand, tol, key)
                if p.section.info.get("filled")]
    return out


def _mic(s: Section):
    if s.obj is None:
        return None
    try:
        return maximal_inscribed_circle(s.obj)
    except GraspOptError:
        return None


def _filled(s: Section) -> Section:
    """``s`` with its kept region's holes filled (``s`` itself when it has none)."""
    if s.obj is None or not s.obj.holes:
        return s
    from ..geometry import Object2D

    return Section(s.frame, s.height, Object2D(s.obj.exterior, (), s.obj.name + " outside"),
                   s.n_regions, s.area_fraction, {**s.info, "filled": True})


def _section_planes(secs, mics, hs, ok, minus, plus, n, src, side, pose, hand, tol, key):
    radii = np.array([np.nan if m is None else m.radius for m in mics])
    cents = np.zeros((len(hs), 3))
    for i, (s, m) in enumerate(zip(secs, mics, strict=True)):
        if m is not None:  # a sliding MIC (a rectangle's): its slide's midpoint, which
            # rounding does not move from one end to the other between slices
            c3 = s.frame.to_mesh(np.mean([m.center, *m.ties], axis=0))
            cents[i] = c3 - (c3 @ n) * n
    below, above = prismatic_bands(hs, radii, cents, tol)
    out = []
    reach_max = hand.axis_radius + hand.crank_length
    for i, s in enumerate(secs):
        if mics[i] is None or not ok[i]:
            continue
        m = mics[i]
        pside = side if side != "both" else ("both" if minus[i] and plus[i] else
                                             "minus" if minus[i] else "plus")
        sec, srci = s, src
        if pside == "plus":  # palm on the far side: flip the frame, the hand stays unmirrored
            sec, pside, srci = flip_section(s), "minus", src + ", flipped"
            m = maximal_inscribed_circle(sec.obj)
        out.append(GraspPlane(sec, srci, pside, m.radius, sec.frame.to_mesh(m.center),
                              (m.radius + hand.tip_radius) / reach_max, below[i], above[i],
                              bool(min(below[i], above[i]) >= hand.tip_radius * (1 - 1e-9)),
                              False, float("nan"), info={"pose": pose, "mic": m,
                                                         "evaluated": False, "mesh_key": key}))
    return out


def _with_closure(p: GraspPlane, mu: float, solver) -> GraspPlane:
    """The MIC grasp of the plane's section and its closure margin."""
    try:
        g = select_grasp(p.section.obj, mu=mu, mic=p.info["mic"], solver=solver)
        cl = g.info.get("closure")
        closed, margin = bool(cl.closed), float(cl.margin)
    except GraspOptError:
        g, closed, margin = None, False, float("nan")
    return replace(p, closed=closed, closure_margin=margin, grasp=g,
                   info={**p.info, "evaluated": True})


def _geometric_key(p: GraspPlane) -> tuple:
    return (p.reach <= 1.0, p.prismatic, round(p.band, 9), -p.reach)


def _with_capacity(p: GraspPlane, task: Task, hand: MDH, solver) -> GraspPlane:
    from ..contacts.contacts3d import Grasp3D

    g = p.grasp
    g3 = Grasp3D(np.c_[g.points, np.zeros(g.k)], np.c_[g.normals, np.zeros(g.k)], mu=g.mu)
    w = task_wrenches(task_in_plane(task_for_plane(task, p), p.frame))[0]
    if not np.any(w):
        cap = np.inf
    else:
        cap = float(max_wrench_scale_mesh(g3, w[None], solver=solver,
                                          f_max=hand.tip_force_limit)[0])
    return replace(p, capacity=cap)


def mesh_key(mesh: Object3D) -> str:
    """A fingerprint of a mesh's vertices and faces (which mesh a ranking belongs to)."""
    import hashlib

    h = hashlib.sha1(np.ascontiguousarray(mesh.vertices, dtype=float).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    return h.hexdigest()


def check_planes(planes: object, mesh: Object3D) -> list[GraspPlane]:
    """``planes`` as a list of :class:`GraspPlane` ranked for ``mesh`` by
    :func:`select_grasp_plane` (another mesh's ranking, or anything else, refused)."""
    if isinstance(planes, (str, bytes, GraspPlane)) or not hasattr(planes, "__iter__"):
        raise InvalidInputError(f"planes must be a list of GraspPlane from "
                                f"select_grasp_plane(mesh), got {type(planes).__name__}")
    out = list(planes)
    key = mesh_key(mesh)
    for i, p in enumerate(out):
        if not isinstance(p, GraspPlane):
            raise InvalidInputError(f"planes[{i}] must be a GraspPlane, got "
                                    f"{type(p).__name__}")
        if p.info.get("mesh_key") != key:
            raise InvalidInputError(f"planes[{i}] was not ranked for this mesh "
                                    f"({mesh.name or 'unnamed'}): pass "
                                    "planes=select_grasp_plane(mesh) of the same mesh")
    return out


def plane_options(hand, task, mu, step, max_heights, tol, n_evaluate, n_capacity, distinct,
                  tolerance, solver) -> tuple:
    """select_grasp_plane's options checked once, before any slicing: ``(hand, mu, step,
    max_heights, tol, n_evaluate, n_capacity, tolerance)`` with the defaults resolved."""
    from .._validate import as_count, as_flag, as_instance, as_scalar, as_solver

    hand = as_instance("hand", hand, MDH, what="an MDH (e.g. MDH.thesis())") or MDH.thesis()
    as_instance("task", task, Task, what="a graspopt.forces.Task in the mesh frame (for a "
                "task file or name: graspopt.forces.load_task(...)[0])")
    mu = as_scalar("mu (friction coefficient)", mu, low=0.0)
    stp = hand.tip_radius / 2 if step is None else as_scalar("step", step, low=0.0,
                                                               strict_low=True, unit="m")
    out = (hand, mu, stp, as_count("max_heights", max_heights, low=1),
           as_scalar("tol (relative MIC change)", tol, low=0.0),
           as_count("n_evaluate", n_evaluate), as_count("n_capacity", n_capacity),
           as_scalar("tolerance", tolerance, low=0.0, unit="m"))
    as_flag("distinct", distinct)
    as_solver("solver", solver)
    return out


# size: the canonical frame in and out, each candidate direction's planes, then the ranking
def select_grasp_plane(mesh: Any, hand: MDH | None = None, task: Task | None = None,
                       directions: Any = None, mu: float = 0.5, step: float | None = None,
                       max_heights: int = 40, tol: float = 0.05, n_evaluate: int = 16,
                       n_capacity: int = 12, distinct: bool = True, tolerance: float = 3e-4,
                       solver: str | None = None) -> list[GraspPlane]:
    """Ranked grasp planes of ``mesh`` for ``hand`` (best first); see the module docstring.

    Parameters
    ----------
    mesh : anything :func:`graspopt.as_mesh` takes
    hand : MDH, optional
        Default the thesis's hand.
    task : Task, optional
        In the mesh frame (gravity, centre of mass about the mesh origin; ``com=None``:
        the mesh's centre of mass); scores capacity.
    directions : None, "stable", "principal" or array (d, 3)
        Candidate approach directions (:func:`candidate_directions`).
    mu : float
        Friction coefficient for closure and capacity.
    step : float, optional
        Slice spacing (m, > 0); default half the fingertip radius.
    max_heights : int
        At most this many slices per direction.
    tol : float
        Relative MIC change allowed within a prismatic band.
    n_evaluate : int
        How many of the geometrically best candidates (reach, prismatic band) get
        the MIC grasp and its closure test; the others stay unevaluated (not usable).
    n_capacity : int
        How many of the best evaluated candidates get the capacity SOCP.
    distinct : bool
        Drop planes within a fingertip radius of a better one along the same direction
        (the same normal: a plane with the palm on the other side is another grasp).
    tolerance : float
        Simplification of the sections (m; :func:`~graspopt.geometry.slicing.slice_mesh`).
    """
    hand, mu, stp, max_heights, tol, n_evaluate, n_capacity, tolerance = plane_options(
        hand, task, mu, step, max_heights, tol, n_evaluate, n_capacity, distinct, tolerance,
        solver)
    mesh = as_mesh(mesh)
    if task is not None and task.com is None:  # the mesh's centre of mass (DEFAULT_TASK's)
        task = replace(task, com=tuple(mesh.center_mass(hull=not mesh.watertight)))
    up = _up_vector(None) if task is None or not np.any(task.gravity) else \
        -np.asarray(task.gravity, dtype=float) / np.linalg.norm(task.gravity)
    memo = _geometry(mesh, up, directions, hand, stp, max_heights, tol, tolerance)
    cf = memo["frame"]
    task = None if task is None else task_in_plane(task, cf)
    # closure (the MIC grasp) for the geometrically best n_evaluate, then the task capacity
    closed = memo.setdefault(("closure", mu, solver), {})
    planes = [p if not (i < n_evaluate and p.reach <= 1.0) else closed[i] if i in closed
              else closed.setdefault(i, _with_closure(p, mu, solver))
              for i, p in enumerate(memo["planes"])]
    planes.sort(key=lambda p: p.key(), reverse=True)
    if task is not None:
        best = [_with_capacity(p, task, hand, solver) if p.usable and i < n_capacity else p
                for i, p in enumerate(planes)]
        planes = sorted(best, key=lambda p: p.key(), reverse=True)
    if distinct:
        kept: list[GraspPlane] = []
        for p in planes:
            if not any(_repeats(p, q, hand.tip_radius) for q in kept):
                kept.append(p)
        planes = kept
    return [_to_mesh_frame(p, cf) for p in planes]


#: Each mesh's candidate planes by the options that make them (:func:`_geometry`), kept
#: while the mesh lives: a second selection on the same mesh (the mesh route's wider
#: pass) slices, cuts and evaluates nothing twice.
_GEOMETRY: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _geometry(mesh: Object3D, up: np.ndarray, directions: Any, hand: MDH, stp: float,
              max_heights: int, tol: float, tolerance: float) -> dict:
    """The canonical frame (``"frame"``) and the candidate planes of every candidate
    direction in it, in their geometric order (``"planes"``), of ``mesh`` (checked
    options; ``up`` the unit vertical, m); computed once per mesh and options, the
    closure evaluations of later calls kept beside them (``("closure", mu, solver)``:
    by the plane's place in that order)."""
    if directions is None or isinstance(directions, str):
        dkey: Any = directions
    else:  # checked before it keys anything (the message names ``directions``)
        from .._validate import as_array

        d = as_array("directions", directions, (None, 3), finite=True, allow_vector=True)
        dkey = (d.shape, d.tobytes())
    k = (tuple(np.asarray(up, dtype=float)), dkey, hand, stp, max_heights, tol, tolerance)
    per_mesh = _GEOMETRY.setdefault(mesh, {})
    if k in per_mesh:
        return per_mesh[k]
    key = mesh_key(mesh)
    # everything in the mesh's canonical frame: the same slices however it is turned
    cf = canonical_frame(mesh, up)
    cm = _canonical_mesh(mesh, cf)
    planes: list[GraspPlane] = []
    for n, src, side, pose in _candidates(cm, directions, cf.axes,
                                          canonical_direction(cf, up), 4, 0.05, True, 10.0):
        planes += _direction_planes(cm, n, src, side, pose, hand, stp, max_heights, tol,
                                    tolerance, key)
    planes.sort(key=_geometric_key, reverse=True)
    per_mesh[k] = {"frame": cf, "planes": tuple(planes)}
    return per_mesh[k]


_FLIP = {"minus": "plus", "plus": "minus", "both": "both"}


def _repeats(p: GraspPlane, q: GraspPlane, tip_radius: float) -> bool:
    """Whether ``p`` repeats the better plane ``q``: the same plane (normals along one
    line, heights within a fingertip radius (m)) with the same palm sides (``q``'s read
    along ``p``'s normal). Decided by the line, not the normal's sign, and by equal sides,
    not covered ones (an equivalence: which planes are kept does not depend on their
    order): on a symmetric solid the principal axes' signs and the ties' order are the
    rounding's, and the planes kept must not depend on them."""
    c = float(p.normal @ q.normal)
    if abs(c) < 0.999:
        return False
    sign = 1.0 if c > 0 else -1.0
    if abs(p.section.height - sign * q.section.height) >= tip_radius:
        return False
    q_side = q.palm_side if sign > 0 else _FLIP.get(q.palm_side, q.palm_side)
    return q_side == p.palm_side


def _to_mesh_frame(p: GraspPlane, cf: PlaneFrame) -> GraspPlane:
    """A plane found in the canonical frame ``cf``, in the mesh frame (the section's
    polygon and grasp are in plane coordinates: unchanged)."""
    R, c = cf.axes, cf.origin
    fr = PlaneFrame(c + p.frame.origin @ R, p.frame.axes @ R)
    s = p.section
    sec = Section(fr, float(s.height + c @ fr.normal), s.obj, s.n_regions, s.area_fraction,
                  s.info)
    pose = p.info.get("pose")
    return replace(p, section=sec, mic_center=c + p.mic_center @ R,
                   info={**p.info, "pose": None if pose is None else pose @ R})


def library_sections(mesh: Any, name: str, fractions: object, source: str,
                     licence: str) -> list[dict]:
    """Horizontal sections at ``fractions`` of the mesh's height, as library records.

    A section is kept when the cut is one clean region (holes allowed) of at
    least 1 cm^2 (simplified to 0.3 mm); ``prismatic`` flags sections whose
    neighbour slices have MICs within 5% in radius and centre.
    """
    m = as_mesh(mesh, name=name, watertight="ignore")
    fr = np.asarray(fractions, dtype=float)
    z0, z1 = m.bounds[0, 2], m.bounds[1, 2]
    zs = z0 + fr * (z1 - z0)
    # the committed library was simplified from trimesh's loop starts: kept reproducible
    secs = slice_mesh(m, [0, 0, 1], zs, origin=np.zeros(3), x_axis=[1, 0, 0], min_area=0.0,
                      canonical_start=False)
    out = []
    for f, z, s in zip(fr, zs, secs, strict=True):
        if s.obj is None or s.n_regions != 1 or s.obj.area < 1e-4:
            continue
        try:
            obj = _renamed(s.obj, f"{name}@{f:.3f}")
            c = maximal_inscribed_circle(obj)
        except GraspOptError:
            continue
        out.append({"name": obj.name, "mesh": name, "height_fraction": round(float(f), 3),
                    "z": float(z), "units": "m", "exterior": obj.exterior.tolist(),
                    "holes": [h.tolist() for h in obj.holes], "source": source,
                    "licence": licence,
                    "mic": {"radius": c.radius, "center": c.center.tolist()}})
    step = fr[1] - fr[0] if len(fr) > 1 else 1.0
    for i, s in enumerate(out):
        flags = []
        for j in (i - 1, i + 1):
            if 0 <= j < len(out) and \
                    abs(out[j]["height_fraction"] - s["height_fraction"]) < 1.2 * step:
                a, b = s["mic"], out[j]["mic"]
                dr = abs(a["radius"] - b["radius"]) / a["radius"]
                dc = np.hypot(*(np.array(a["center"]) - b["center"])) / a["radius"]
                flags.append(dr < 0.05 and dc < 0.05)
        s["prismatic"] = bool(flags) and all(flags)
    return out


def _renamed(obj, name: str):
    from ..geometry import Object2D

    return Object2D(obj.exterior, obj.holes, name)
