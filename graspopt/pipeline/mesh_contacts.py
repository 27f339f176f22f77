"""The true 3-D contacts of a section grasp on its mesh: seated fingertips, clearance.

A planar grasp of a mesh's section puts each fingertip centre a fingertip radius
from its contact, in the plane. :func:`seat_grasp` moves each centre out along the
section's normal until its sphere just touches the mesh
(:func:`~graspopt.contacts.contacts3d.seat_fingertips`) and takes the true contacts
there (:func:`~graspopt.contacts.contacts3d.fingertip_contacts`, normals averaged
over the patch a fingertip covers): this depends on the grasp only, not on the hand
configuration, so it is done once per candidate grasp, and the IK is then solved
once, for the seated fingertips (:class:`~graspopt.pipeline.mesh_stages.SeatFingertips`).
:func:`mesh_clearance` is the one check that depends on the configuration: the
fingers' tubes and the palm against the mesh.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np

from ..contacts import Grasp
from ..contacts.contacts3d import Grasp3D, patch_normals, seat_fingertips, tilt_angles
from ..errors import InvalidInputError
from ..forces import Task
from ..forces.mesh_axes import HandAxes
from ..geometry.closest3d import closest_on_triangles
from ..geometry.mesh import Object3D
from ..hand import MDH, IKSolution

__all__ = ["Seated", "Contacts3DResult", "seat_grasp", "mesh_clearance", "min_distance",
           "IndexedMesh", "lift_task", "task_dict", "GAP_TOL", "CLEAR_TOL"]

#: Largest gap (m) between a seated fingertip and the mesh.
GAP_TOL = 1e-6
#: Largest penetration (m) of a tube or the palm into the mesh.
CLEAR_TOL = 1e-6


def lift_task(mesh: Object3D, mass: float = 0.2, accel: float = 1.0) -> Task:
    """Lift ``mesh`` (mesh frame, z up): weight ``mass`` (kg) down at its centre of mass
    (of the hull when the mesh is open) and an upward acceleration ``accel`` (m/s^2)."""
    return Task(mass=mass, com=tuple(mesh.center_mass(hull=not mesh.watertight)),
                gravity=(0.0, 0.0, -1.0), accel=(0.0, 0.0, accel), name="lift")


def task_dict(t: Task) -> dict:
    """The fields of ``t`` as a task dict (tuples and lists), as a task file holds them."""
    d = {"mass": t.mass, "com": tuple(t.com), "gravity": tuple(t.gravity),
         "accel": tuple(t.accel), "ang_accel": tuple(t.ang_accel), "g": t.g, "name": t.name,
         "disturbances": tuple(tuple(x) for x in t.disturbances)}
    if t.inertia is not None:
        d["inertia"] = np.asarray(t.inertia).tolist()
    if t.box is not None:
        d["box"] = [np.asarray(c).tolist() for c in t.box]
    return d


@dataclass(frozen=True, eq=False)
class Seated:
    """A section grasp's fingertips seated on the mesh.

    The true contacts (``grasp``, ``tilt``: the normals averaged over each fingertip's
    patch, the costly part) are computed when first read, so a candidate that fails a
    2-D stage after its seating never pays for them; they are the same numbers
    :func:`~graspopt.contacts.contacts3d.fingertip_contacts` gives.

    Attributes
    ----------
    ok : bool
        Every tip seated within :data:`GAP_TOL` and within ``max_offset`` of its section
        contact.
    reason : str
        Why not (empty when ``ok``).
    grasp2d : Grasp or None
        The planar grasp the seated fingertips realise (plane coordinates, m): each
        contact moved out along its normal by its tip's offset.
    centers : ndarray (3, 3) or None
        Seated fingertip centres (m, mesh frame), rows by contact.
    offsets : ndarray (3,)
        How far each tip moved out along the section normal (m).
    gap_residual : float
        Largest ``|gap|`` of the seated tips (m).
    contact_spec : tuple or None
        What the true contacts are computed from (the indexed mesh, the tip radius (m),
        the patch depth (m), the closest points (m), their normals and gaps (m), ``mu``, the contact
        model, the torsion radius (m) and the plane's normal); None where the tips were
        not seated.
    grasp : Grasp3D or None
        The true contacts (m, mesh frame), in the planar grasp's contact order.
    tilt : ndarray (3,) or None
        Each true normal's angle out of the plane (rad).
    """

    ok: bool
    reason: str
    grasp2d: Grasp | None
    centers: np.ndarray | None
    offsets: np.ndarray
    gap_residual: float = float("nan")
    contact_spec: tuple | None = None

    @cached_property
    def _contacts(self) -> tuple[Grasp3D, np.ndarray] | None:
        if self.contact_spec is None:
            return None
        mesh, r, depth, P, n, gap, mu, model, torsion, normal = self.contact_spec
        C = self.centers
        if depth > 0:  # fingertip_contacts' patch route, on the same closest points
            n = patch_normals(mesh, C, r, depth, fallback=n)
            P = C + r * n
        g3 = Grasp3D(P, n, mu=mu, model=model, torsion_radius=torsion, info={"gap": gap})
        return g3, tilt_angles(n, normal)

    @cached_property
    def grasp(self) -> Grasp3D | None:
        c = self._contacts
        return None if c is None else c[0]

    @cached_property
    def tilt(self) -> np.ndarray | None:
        c = self._contacts
        return None if c is None else c[1]


def seat_grasp(mesh: Object3D, hand: MDH, grasp: Grasp, frame, mu: float,
               model: str = "point_friction", torsion_radius: float = 0.005,
               patch_depth: float = 1e-3, max_offset: float | None = None,
               tol: float = 1e-7) -> Seated:
    """Seat the fingertips of the planar ``grasp`` (plane coordinates of ``frame``, m) on
    ``mesh``; see the module docstring.

    ``max_offset`` (m; default the fingertip radius): a tip that must move further meets
    the mesh far from its section contact (the object is not prismatic within the
    fingertip's reach there): refused. ``model``, ``torsion_radius`` (m) and ``mu`` are
    the :class:`~graspopt.contacts.contacts3d.Grasp3D`'s; ``patch_depth`` (m) the
    indentation the normals are averaged over (0: the closest facet's normal).
    """
    if not patch_depth >= 0:
        raise InvalidInputError(f"patch_depth must be >= 0 (m), got {patch_depth}")
    im = IndexedMesh(mesh)
    r = hand.tip_radius
    c2 = grasp.points - r * grasp.normals  # fingertip centres, plane coordinates
    C0 = frame.to_mesh(c2)
    D = frame.vectors_to_mesh(np.c_[grasp.normals, np.zeros(len(c2))])
    C, t = seat_fingertips(im, C0, D, r, tol=tol / 10)
    lim = r if max_offset is None else float(max_offset)
    if np.max(np.abs(t)) > lim:
        return Seated(False, f"a fingertip meets the mesh {np.max(np.abs(t)) * 1e3:.1f} mm "
                      "from its section contact", None, None, t)
    g2 = grasp
    if np.max(np.abs(t)) > tol:
        g2 = Grasp(frame.to_plane(C)[:, :2] + r * grasp.normals, grasp.normals, mu=grasp.mu,
                   info=dict(grasp.info))
    p, d, _ = im.closest_points(C)  # fingertip_contacts' first step
    if np.any(d < 1e-12):
        raise InvalidInputError("a fingertip centre lies on the mesh surface: no normal")
    gap = d - r
    res = float(np.abs(gap).max())
    ok = res <= GAP_TOL
    return Seated(ok, "" if ok else f"fingertips not seated (gap {res:.2e} m)", g2, C, t, res,
                  (im, r, float(patch_depth), p, (p - C) / d[:, None], gap, mu, model,
                   torsion_radius, frame.normal))


def mesh_clearance(mesh: Object3D, hand: MDH, centers: np.ndarray, ik: IKSolution,
                   frame) -> float:
    """Smallest clearance (m) of the fingers' tubes (from each tip sphere at ``centers``
    (3, 3), m, mesh frame, to the palm) and of the palm's disc at ``tube_height`` to the
    mesh, for the configuration ``ik``; negative where they penetrate."""
    a = frame.normal * (-1.0 if ik.mirrored else 1.0)  # palm -> object
    s = np.linspace(hand.tip_radius, hand.tube_height, 12)
    tube = (centers[:, None, :] - s[None, :, None] * a).reshape(-1, 3)
    clear = min_distance(mesh, tube) - hand.tube_radius
    loc = _plane_vertices(mesh, frame)
    z = loc[:, 2] * (-1.0 if ik.mirrored else 1.0)  # + towards the object
    palm = ik.palm_to_object(np.zeros((1, 2)))[0]
    near = np.hypot(*(loc[:, :2] - palm).T) <= hand.axis_radius + hand.crank_length
    if near.any():
        clear = min(clear, float((z[near] + hand.tube_height).min()))
    return clear


#: Each mesh's vertices in the plane coordinates of the frames its clearances were measured
#: in (:func:`_plane_vertices`), kept while the mesh lives.
_PLANE_VERTICES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _plane_vertices(mesh: Object3D, frame) -> np.ndarray:
    """``frame.to_plane(mesh.vertices)`` (m, (V, 3)), computed once per mesh and frame (its
    origin and axes): every IK configuration of a plane's candidates measures its palm's
    clearance in the same frame. Read-only."""
    per_mesh = _PLANE_VERTICES.setdefault(mesh, {})
    key = (np.asarray(frame.origin, dtype=float).tobytes(),
           np.asarray(frame.axes, dtype=float).tobytes())
    loc = per_mesh.get(key)
    if loc is None:
        loc = per_mesh[key] = frame.to_plane(mesh.vertices)
        loc.setflags(write=False)
    return loc


#: Each mesh's triangles, face boxes and k-d trees (:func:`_broad_phase`), kept while the
#: mesh lives.
_BROAD: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class _Broad(NamedTuple):
    """A mesh's broad phase: its triangles (F, 3, 3) (m), their bounding boxes' corners
    ``lo``, ``hi`` (F, 3), a k-d tree of one corner of every face (on the surface: the
    nearest one bounds a point's distance from above), a k-d tree of the boxes' centres
    and the largest box half-diagonal ``reach`` (m): every face whose box is within ``b``
    of a point has its box centre within ``b + reach`` of it."""

    T: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    corners: object
    centres: object
    reach: float


def _broad_phase(mesh: Object3D) -> _Broad:
    """``mesh``'s :class:`_Broad`, computed once per mesh."""
    got = _BROAD.get(mesh)
    if got is None:
        from scipy.spatial import cKDTree

        T = mesh.triangles
        lo = np.minimum(np.minimum(T[:, 0], T[:, 1]), T[:, 2])
        hi = np.maximum(np.maximum(T[:, 0], T[:, 1]), T[:, 2])
        got = _BROAD[mesh] = _Broad(T, lo, hi, cKDTree(T[:, 0]), cKDTree((lo + hi) / 2),
                                    float(np.linalg.norm((hi - lo) / 2, axis=1).max()))
    return got


def _candidates(b: _Broad, Q: np.ndarray, bound: object) -> list:
    """Per point of ``Q`` (n, 3) (m), the faces (ascending) whose box centre the k-d tree
    finds within ``bound + reach`` of it (``bound`` (m), one or one per point, with a
    margin for rounding): a superset of the faces whose box is within ``bound``."""
    r = (np.asarray(bound, dtype=float) + b.reach) * (1 + 1e-9) + 1e-12
    return list(b.centres.query_ball_point(Q, r, return_sorted=True))


def _near_faces(b: _Broad, q: np.ndarray, bound: float, cand: list) -> np.ndarray:
    """The faces (ascending indices) whose bounding box is within ``bound`` (m) of the
    point ``q`` (3,), the test of a scan of every face (``sqrt(sum(gap^2)) <= bound``,
    the same arithmetic) on its :func:`_candidates` ``cand``: the same faces."""
    cand = np.asarray(cand, dtype=np.int64)
    if len(cand) == 0:
        return cand
    gap = np.maximum(0.0, np.maximum(b.lo[cand] - q, q - b.hi[cand]))
    return cand[np.sqrt((gap**2).sum(-1)) <= bound]


class IndexedMesh:
    """``mesh`` with its closest-point queries on a broad phase built once per mesh
    (:func:`_broad_phase`): what :func:`~graspopt.contacts.contacts3d.seat_fingertips` and
    :func:`~graspopt.contacts.contacts3d.patch_normals` read of a mesh (``triangles``,
    ``closest_points``), the same answers as
    :func:`graspopt.geometry.closest3d.closest_points` (every other attribute is the
    mesh's)."""

    def __init__(self, mesh: Object3D):
        self.mesh = mesh
        self._b = _broad_phase(mesh)
        self.triangles = self._b.T

    def __getattr__(self, name: str):
        return getattr(self.mesh, name)

    def closest_points(self, points: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Closest surface points (m, (n, 3)), distances (m, (n,)) and faces (n,) of the
        points (m, (n, 3)): per point, the faces whose box is within its nearest face
        corner (:func:`_near_faces`), each solved exactly (the pruning and arithmetic of
        ``closest_points``, the nearest corner from the k-d tree)."""
        b = self._b
        Q = np.asarray(points, dtype=float).reshape(-1, 3)
        bound = b.corners.query(Q)[0] * (1 + 1e-12) + 1e-15
        cands = _candidates(b, Q, bound)
        best = np.full(len(Q), np.inf)
        arg = np.zeros(len(Q), dtype=np.int64)
        pts = np.zeros_like(Q)
        for i, q in enumerate(Q):
            c = _near_faces(b, q, bound[i], cands[i])
            C = closest_on_triangles(q[None], b.T[c])[0]
            d2 = ((C - q) ** 2).sum(-1)
            j = int(np.argmin(d2))
            best[i], arg[i], pts[i] = d2[j], c[j], C[j]
        return pts, np.sqrt(best), arg


def min_distance(mesh: Object3D, points: np.ndarray) -> float:
    """The smallest distance (m) from any of ``points`` (n, 3), m, to the surface of
    ``mesh``: ``mesh.closest_points(points)[1].min()``, the same number, with one bound
    for all the points instead of one per point.

    The nearest face corner of all the points bounds the answer from above, each
    (point, face) pair's bounding-box gap from below; only the pairs whose gap is within
    that bound are solved exactly (:func:`~graspopt.geometry.closest3d.closest_on_triangles`,
    the same arithmetic per pair as ``closest_points``), so a tube far from most of the
    mesh costs a few triangles instead of every face near each of its points; the pairs
    come from a k-d tree of the faces' box centres (:func:`_near_faces`), not a scan.
    """
    b = _broad_phase(mesh)
    Q = np.asarray(points, dtype=float).reshape(-1, 3)
    ub = float(b.corners.query(Q)[0].min())  # >= the answer: a corner is on its face
    bound = ub * (1 + 1e-12) + 1e-15
    best = np.inf
    for q, cand in zip(Q, _candidates(b, Q, bound), strict=True):
        c = _near_faces(b, q, bound, cand)
        if len(c):
            C = closest_on_triangles(q[None], b.T[c])[0]
            best = min(best, float(((C - q) ** 2).sum(-1).min()))
    return float(np.sqrt(best))


@dataclass(frozen=True, eq=False)
class Contacts3DResult:
    """The true contacts of the executed configuration: ``grasp (Grasp3D)`` in the planar
    grasp's contact order, ``centers (3, 3)`` fingertip centres (m, mesh frame),
    ``offsets (3,)`` how far each tip moved out along the section normal (m), ``tilt (3,)``
    normal angle out of the plane (rad), ``ik`` the executed IK solution, ``axes`` its
    joint axes, ``clearance`` (m, tubes and palm), ``gap_residual`` (m)."""

    ok: bool
    reason: str
    grasp: Grasp3D | None = None
    centers: np.ndarray | None = None
    offsets: np.ndarray | None = None
    tilt: np.ndarray | None = None
    ik: IKSolution | None = None
    axes: HandAxes | None = None
    clearance: float = float("nan")
    gap_residual: float = float("nan")
