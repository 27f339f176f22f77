"""A planar cut's closed loops from its segments, without trimesh's path graphs.

:func:`~graspopt.geometry.slicing.slice_mesh` cuts a mesh with trimesh's
``mesh_multiplane`` (the segments of every height in one pass) and, per height, used to
build a ``Path2D`` (``load_path``: the segment ends merged to trimesh's digits, networkx
traversals and cycle bases, each closed path discretised and made a shapely polygon) only
to read its closed loops. For the cut of a clean surface that graph is a set of disjoint
simple cycles, and then the loops are determined by it: :func:`section_rings` merges the
ends exactly as trimesh does (``grouping.unique_rows`` at ``tol_path.merge_digits``, the
first end of each group kept), walks each cycle, and returns the same coordinates in the
same cyclic order (a loop's start and direction may differ: the slicer's canonical rings
(:func:`~graspopt.geometry.slicing.canonical_rings`) fix both). Where the graph is anything
else (a vertex of another degree, a repeated segment), where a loop is not a
valid polygon (trimesh repairs it its own way) or where loops cross one another, it
returns None and the slicer takes trimesh's path.

:func:`multiplane_segments` is trimesh's ``mesh_multiplane`` with each height's
``mesh_plane`` given only the faces whose vertices' signed distances straddle it (its
``local_faces``; the faces it leaves out give no segment): the same segments in the same
order, measured bit for bit on the YCB meshes (a face's arithmetic does not depend on
which other faces are cut with it), without classifying every face at every height.
"""

from __future__ import annotations

import numpy as np

__all__ = ["section_rings", "multiplane_segments"]


def _cycles(E: np.ndarray, n: int) -> list[list[int]] | None:
    """The cycles (vertex indices, in order) of the graph of edges ``E`` (m, 2) on ``n``
    vertices when, less its self-loops (segments whose two ends merged: trimesh's path
    makes each a two-point closed path, no polygon, and leaves the loops through their
    vertex as they are), it is a disjoint union of simple cycles; None otherwise."""
    E = E[E[:, 0] != E[:, 1]]  # a segment whose ends merged: no edge of any loop
    if len(E) == 0 or np.any(np.bincount(E.ravel(), minlength=n) != 2):
        return None
    nb = E[:, ::-1].ravel()[np.argsort(E.ravel(), kind="stable")].reshape(-1, 2)
    if np.any(nb[:, 0] == nb[:, 1]):  # a repeated segment (every degree is two)
        return None
    first, second = nb[:, 0].tolist(), nb[:, 1].tolist()
    seen = [False] * n
    out = []
    for start in range(n):  # a walk around each cycle (a few hundred vertices a cut)
        if seen[start]:
            continue
        ring, prev, cur = [], -1, start
        while True:
            seen[cur] = True
            ring.append(cur)
            a = first[cur]
            prev, cur = cur, (a if a != prev else second[cur])
            if cur == start:
                break
        out.append(ring)
    return out


def section_rings(segments: np.ndarray) -> list[np.ndarray] | None:
    """The closed loops of a planar cut, from its segments (n, 2, 2) (trimesh's 2-D plane
    coordinates, m): each loop's vertices (k + 1, 2), its first repeated last, the
    coordinates trimesh's ``Path2D.polygons_closed`` gives (the module docstring); None
    where that path is not a set of valid, disjoint simple loops.

    Parameters
    ----------
    segments : ndarray (n, 2, 2)
        The cut's segments, each its two ends (m).

    Returns
    -------
    list of ndarray (k_i + 1, 2), or None
    """
    import shapely
    from shapely.geometry import LinearRing, Polygon
    from trimesh.constants import tol_path
    from trimesh.grouping import unique_rows

    pts = np.asarray(segments, dtype=np.float64).reshape(-1, 2)
    # as load_path merges: at tol_path.merge_digits (trimesh 4.0.6: unique_rows' default)
    unique, inverse = unique_rows(pts, digits=getattr(tol_path, "merge_digits", None))
    V = pts[unique]
    cyc = _cycles(np.asarray(inverse).reshape(-1, 2), len(V))
    if cyc is None:
        return None
    rings = [V[np.r_[c, c[:1]]] for c in cyc]
    polys = [Polygon(r) for r in rings]
    if not all(q.is_valid and not q.is_empty for q in polys):
        return None
    if len(rings) > 1:  # loops that touch or cross: left to trimesh's path and GEOS
        lr = np.array([LinearRing(r) for r in rings], dtype=object)
        i, j = np.triu_indices(len(rings), 1)
        if np.any(shapely.intersects(lr[i], lr[j])):
            return None
    return rings


def multiplane_segments(tm, plane_origin: object, plane_normal: object, heights: object
                        ) -> tuple[list, np.ndarray, list]:
    """trimesh's ``intersections.mesh_multiplane(tm, plane_origin, plane_normal,
    heights)``: per height, the cut's segments (n, 2, 2) in its 2-D plane coordinates (m),
    the transforms (h, 4, 4) back to 3-D and the faces cut; each height's ``mesh_plane``
    on the faces that can give a segment (the module docstring).

    Parameters
    ----------
    tm : trimesh.Trimesh
    plane_origin, plane_normal : array_like (3,)
        The plane at height 0 (m) and its normal.
    heights : array_like (h,)
        Offsets along the normal (m).
    """
    from trimesh import geometry, util
    from trimesh import transformations as tf
    from trimesh.constants import tol
    from trimesh.intersections import mesh_plane

    plane_normal = util.unitize(plane_normal)
    plane_origin = np.asanyarray(plane_origin, dtype=np.float64)
    heights = np.asanyarray(heights, dtype=np.float64)
    vertex_dots = np.dot(plane_normal, (tm.vertices - plane_origin).T)
    fd = vertex_dots[tm.faces]
    fmax, fmin = fd.max(axis=1), fd.min(axis=1)  # max(d - h) = max(d) - h: rounding is monotone
    base_transform = np.linalg.inv(geometry.plane_transform(origin=plane_origin,
                                                            normal=plane_normal))
    translation = np.eye(4)
    transforms, face_index, segments = [], [], []
    for height in heights:
        new_origin = plane_origin + (plane_normal * height)
        new_dots = vertex_dots - height
        # a face all of whose vertices are beyond tol.merge on one side gives no segment
        near = np.flatnonzero((fmax - height >= -tol.merge) & (fmin - height <= tol.merge))
        lines, index = mesh_plane(mesh=tm, plane_origin=new_origin, plane_normal=plane_normal,
                                  return_faces=True, cached_dots=new_dots, local_faces=near)
        translation[2, 3] = height
        to_3D = np.dot(base_transform, translation)
        to_2D = np.linalg.inv(to_3D)
        transforms.append(to_3D)
        lines_2D = tf.transform_points(lines.reshape((-1, 3)), to_2D)
        segments.append(lines_2D[:, :2].reshape((-1, 2, 2)))
        face_index.append(index)
    return segments, np.array(transforms, dtype=np.float64), face_index
