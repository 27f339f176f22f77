"""Planar sections of a mesh: the slice plane's frame and the section as an Object2D.

A slice plane is a :class:`PlaneFrame`: an origin ``o`` (m) and orthonormal
axes, rows ``(u, v, n)`` with ``n`` the plane normal (the approach
direction). Plane coordinates ``(x, y, z)`` map to the mesh frame by
``p = o + x u + y v + z n``; a section lies at ``z = 0`` and its polygon is
in ``(x, y)``. The frame is right-handed (``u x v = n``), so the 2-D
pipeline's conventions (moments ``m_z`` about ``n``, the palm on the
``-n`` side for the non-mirrored hand) carry over unchanged.

trimesh cuts the mesh (``mesh_multiplane``'s segments, all heights in one pass, each
height on the faces that straddle it:
:func:`~graspopt.geometry.mesh_sections.multiplane_segments`); each cut's closed loops
come from :func:`~graspopt.geometry.mesh_sections.section_rings` where they are disjoint
simple loops, from trimesh's ``Path2D`` otherwise (the same loops); they are assembled
into polygons with holes by the even-odd rule (shapely), simplified (Douglas-Peucker
from a canonical start vertex: see :func:`canonical_rings`), and the region kept is the
largest one.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from .._validate import as_array
from ..errors import InvalidInputError, InvalidObjectError
from .io import as_object
from .mesh import Object3D
from .mesh_sections import multiplane_segments, section_rings
from .objects import Object2D

__all__ = ["PlaneFrame", "Section", "canonical_rings", "flip_section", "plane_frame",
           "slice_mesh"]


@dataclass(frozen=True)
class PlaneFrame:
    """A plane in the mesh frame: ``origin`` (3,) (m) and ``axes`` (3, 3), rows u, v, n."""

    origin: np.ndarray
    axes: np.ndarray

    @property
    def normal(self) -> np.ndarray:
        return self.axes[2]

    @property
    def rotation(self) -> np.ndarray:
        """Columns ``(u, v, n)``: plane coordinates to mesh-frame directions."""
        return self.axes.T

    def to_mesh(self, local: object) -> np.ndarray:
        """Plane coordinates ``(..., 2)`` (z = 0) or ``(..., 3)`` to mesh-frame points (m)."""
        a = np.asarray(local, dtype=float)
        if a.shape[-1] == 2:
            a = np.concatenate([a, np.zeros(a.shape[:-1] + (1,))], axis=-1)
        return self.origin + a @ self.axes

    def to_plane(self, points: object) -> np.ndarray:
        """Mesh-frame points ``(..., 3)`` to plane coordinates ``(..., 3)``."""
        return (np.asarray(points, dtype=float) - self.origin) @ self.axes.T

    def vectors_to_plane(self, v: object) -> np.ndarray:
        return np.asarray(v, dtype=float) @ self.axes.T

    def vectors_to_mesh(self, v: object) -> np.ndarray:
        return np.asarray(v, dtype=float) @ self.axes

    def shifted(self, dz: float) -> PlaneFrame:
        return PlaneFrame(self.origin + dz * self.normal, self.axes)


def plane_frame(normal: object, origin: object = (0.0, 0.0, 0.0),
                x_axis: object = None) -> PlaneFrame:
    """A right-handed :class:`PlaneFrame` with normal ``n``; ``u`` along ``x_axis``
    projected into the plane (default: the mesh axis least aligned with ``n``)."""
    n = as_array("normal (a plane normal)", normal, (3,))
    if np.linalg.norm(n) < 1e-12:
        raise InvalidInputError(f"a plane normal must be 3 finite numbers, not zero: {normal!r}")
    n = n / np.linalg.norm(n)
    if x_axis is None:
        e = np.eye(3)[int(np.argmin(np.abs(n)))]
    else:
        e = np.asarray(x_axis, dtype=float)
    u = e - (e @ n) * n
    if np.linalg.norm(u) < 1e-9:
        raise InvalidInputError("x_axis is parallel to the plane normal")
    u /= np.linalg.norm(u)
    o = as_array("origin (a plane origin, m)", origin, (3,))
    return PlaneFrame(o, np.array([u, np.cross(n, u), n]))


@dataclass(frozen=True, eq=False)
class Section:
    """One planar section of a mesh.

    Attributes
    ----------
    frame : PlaneFrame
        The slice plane (the section at plane ``z = 0``).
    height : float
        Signed distance of the plane along the normal from the slicing origin (m).
    obj : Object2D or None
        The region kept (the largest), in plane coordinates; None when the plane
        misses the mesh or the cut does not close.
    n_regions : int
        Number of separate regions in the cut.
    area_fraction : float
        The kept region's share of the cut's area.
    """

    frame: PlaneFrame
    height: float
    obj: Object2D | None
    n_regions: int = 0
    area_fraction: float = 0.0
    info: dict = field(default_factory=dict)


def _path_rings(path) -> list[np.ndarray]:
    """The closed loops of trimesh's ``Path2D`` (its ``polygons_closed``' exteriors, (k + 1,
    2), m), the unusable ones left out."""
    return [np.asarray(P.exterior.coords)[:, :2] for P in path.polygons_closed
            if P is not None and not P.is_empty]


def _regions(rings: list, to3d: np.ndarray, frame: PlaneFrame, tolerance: float,
             canonical: bool = True):
    """The cut's regions (shapely polygons, plane coordinates of ``frame``, m), largest
    first: the loops ``rings`` (trimesh's 2-D coordinates, mapped by ``to3d`` (4, 4)) by the
    even-odd rule, simplified to ``tolerance`` (m)."""
    import shapely
    from shapely.geometry import Polygon

    loops = []
    for xy in rings:
        h = np.c_[xy, np.zeros(len(xy)), np.ones(len(xy))] @ to3d.T
        loc = frame.to_plane(h[:, :3])[:, :2]
        q = Polygon(loc)
        if not q.is_valid:
            q = q.buffer(0)
        if not q.is_empty:
            loops.append(q)
    if not loops:
        return []
    whole = functools.reduce(lambda a, b: a.symmetric_difference(b), loops)
    geoms = [g for g in getattr(whole, "geoms", [whole]) if g.geom_type == "Polygon"]
    if tolerance > 0:
        geoms = [shapely.simplify(canonical_rings(g) if canonical else g, tolerance,
                                  preserve_topology=True) for g in geoms]
    return sorted((g for g in geoms if g.is_valid and not g.is_empty and g.area > 0),
                  key=lambda g: -g.area)


def _ties(regs: list) -> bool:
    """Whether two regions, or two holes of one, have the same area: their order is then
    the overlay's, which may follow the loops' order (:func:`_cut_regions` takes trimesh's
    path there)."""
    from shapely.geometry import Polygon

    a = [g.area for g in regs]
    if len(set(a)) != len(a):
        return True
    for g in regs:
        h = [Polygon(r).area for r in g.interiors]
        if len(set(h)) != len(h):
            return True
    return False


def _cut_regions(segments: np.ndarray, to3d: np.ndarray, faces: np.ndarray,
                 frame: PlaneFrame, tolerance: float, canonical: bool) -> list:
    """:func:`_regions` of one height's cut (trimesh's segments (n, 2, 2) and ``to_3D``):
    its loops from :func:`~graspopt.geometry.mesh_sections.section_rings` where they are
    clean disjoint loops and the rings are canonical (``tolerance > 0`` and ``canonical``:
    the loops' starts and directions do not matter), else from trimesh's ``Path2D``;
    the same regions either way."""
    from trimesh.path.exchange.load import load_path

    if tolerance > 0 and canonical:
        rings = section_rings(segments)
        if rings is not None:
            regs = _regions(rings, to3d, frame, tolerance, canonical)
            if len(rings) == 1 or not _ties(regs):
                return regs
    p = load_path(segments, metadata={"to_3D": to3d, "face_index": faces})
    return _regions(_path_rings(p), to3d, frame, tolerance, canonical)


def _ring_from_far(xy: np.ndarray) -> np.ndarray:
    """The closed ring ``xy`` (n, 2), last point repeating the first, restarted at its
    vertex farthest from the vertices' mean (of those within 1e-9 of the farthest, on a
    symmetric outline, the one of largest x, then y, to 1e-9 of the size: not the first
    in the ring's order)."""
    P = xy[:-1]
    d = np.linalg.norm(P - P.mean(0), axis=1)
    far = np.flatnonzero(d >= d.max() * (1 - 1e-9))
    q = np.round(P[far] / max(float(d.max()), 1e-300), 9)
    k = int(far[np.lexsort((q[:, 1], q[:, 0]))[-1]])
    Q = np.roll(P, -k, axis=0)
    return np.vstack([Q, Q[:1]])


def canonical_rings(g):
    """The shapely polygon ``g`` with its exterior counter-clockwise, its holes clockwise
    and largest first, and each ring starting at its vertex farthest from the ring's
    vertex mean: Douglas-Peucker simplification (which keeps a ring's first vertex and
    splits from it) then depends on the outline, not on where the cut's loop began,
    which way it ran or in which frame it was written.

    Parameters
    ----------
    g : shapely.geometry.Polygon
        A section region (plane coordinates, m).

    Returns
    -------
    shapely.geometry.Polygon
        The same region, its rings reordered as above.
    """
    from shapely.geometry import Polygon
    from shapely.geometry.polygon import orient

    g = orient(g, 1.0)
    holes = sorted(g.interiors, key=lambda r: -Polygon(r).area)
    return Polygon(_ring_from_far(np.asarray(g.exterior.coords)[:, :2]),
                   [_ring_from_far(np.asarray(h.coords)[:, :2]) for h in holes])


def slice_mesh(mesh: Object3D, normal: object, heights: object, origin: object = None,
               x_axis: object = None, tolerance: float = 3e-4, min_area: float = 1e-6,
               largest: bool = True, canonical_start: bool = True) -> list[Section]:
    """Sections of ``mesh`` by the planes ``origin + h n`` for each height ``h`` (m).

    Parameters
    ----------
    mesh : Object3D
    normal : array_like (3,)
        Plane normal (approach direction), normalised here.
    heights : array_like (h,)
        Offsets along the normal from ``origin`` (m).
    origin : array_like (3,), optional
        Default: the mesh's bounding-box centre.
    x_axis : array_like (3,), optional
        In-plane x direction (see :func:`plane_frame`).
    tolerance : float
        Simplification tolerance of the section polygons (m); 0 for none.
    min_area : float
        Regions smaller than this (m^2) are dropped.
    largest : bool
        Keep only the largest region (the others counted in ``n_regions``).
    canonical_start : bool
        Simplify each ring from its canonical start vertex (:func:`canonical_rings`), so
        that the outline does not depend on the vertex order or the frame; False: from
        where trimesh's loop starts (how ``problems/ycb/sections.json`` was built).

    Returns
    -------
    list of Section
        One per height, ``obj=None`` where the plane misses the mesh.
    """
    if not isinstance(mesh, Object3D):
        raise InvalidInputError("slice_mesh needs an Object3D (graspopt.as_mesh)")
    hs = np.atleast_1d(as_array("heights (offsets, m)", heights))
    if hs.ndim != 1:
        raise InvalidInputError("heights must be a 1-D array of finite offsets (m)")
    o = mesh.bounds.mean(0) if origin is None else np.asarray(origin, dtype=float)
    base = plane_frame(normal, o, x_axis)
    # trimesh's section_multiplane without its Path2D per height (:func:`_cut_regions`)
    lines, transforms, faces = multiplane_segments(mesh.trimesh, base.origin, base.normal, hs)
    out = []
    for h, seg, T, f in zip(hs, lines, transforms, faces, strict=True):
        fr = base.shifted(float(h))
        if len(seg) == 0:
            out.append(Section(fr, float(h), None))
            continue
        to3d = np.asarray(T, dtype=float)
        regs = [g for g in _cut_regions(seg, to3d, f, fr, tolerance, canonical_start)
                if g.area >= min_area]
        if not regs:
            out.append(Section(fr, float(h), None))
            continue
        total = float(sum(g.area for g in regs))
        try:
            obj = as_object(regs[0], name=f"{mesh.name}@{h * 1e3:+.1f}mm")
        except InvalidObjectError as e:
            out.append(Section(fr, float(h), None, len(regs), 0.0, {"error": str(e)}))
            continue
        out.append(Section(fr, float(h), obj, len(regs), regs[0].area / total))
    return out


def flip_section(s: Section) -> Section:
    """The same section seen from the other side: axes ``(u, -v, -n)`` (right-handed),
    the polygon reflected ``y -> -y``."""
    fr = PlaneFrame(s.frame.origin, s.frame.axes * np.array([[1.0], [-1.0], [-1.0]]))
    obj = None
    if s.obj is not None:
        M = np.array([1.0, -1.0])
        obj = Object2D(s.obj.exterior * M, tuple(h * M for h in s.obj.holes), s.obj.name)
    return Section(fr, -s.height, obj, s.n_regions, s.area_fraction,
                   {**s.info, "flipped": True})
