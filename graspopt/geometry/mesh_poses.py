"""A convex hull's quasi-static stable poses on a table, trimesh's answer without its graph.

:func:`stable_poses` gives what ``trimesh.Trimesh.compute_stable_poses(center_mass=com)``
gives (its defaults: no sampling of the centre of mass, ``sigma=0``, one sample, no
threshold): the resting poses of the hull ``cvh = hull.convex_hull`` on a table and their
probabilities (Goldberg et al., "Part pose statistics", 1999: each face's probability of
landing first is its solid angle from the centre of mass over ``4 pi``; a face whose
centre-of-mass projection falls outside it topples over the first edge the projection
lies beyond, and a probability flows along the topples to a face that holds it).

The same floating-point operations in the same order (so the same bits: the poses, their
probabilities and their order are trimesh's exactly), with trimesh's networkx graphs
(face adjacency, topple digraph) replaced by index arrays, the per-face topple tests by
array operations that are the same elementwise products and sums (a sign tested near
zero is recomputed as trimesh computes it), and the per-pose hull copy that places the
pose's translation left out: only the rotations are returned. On the YCB meshes the
plane selection uses (a hull of at most 256 vertices, about 500 faces) it takes a tenth
of trimesh's time (``benchmarks/results/profiles/mesh.md``). The operations are those of
the trimesh releases that project the centre of mass with ``util.diagonal_dot`` (5.x;
4.0.6, the dependency's floor, used ``np.einsum`` there: the same poses to rounding).
"""

from __future__ import annotations

import numpy as np

__all__ = ["stable_poses", "face_landing_probability"]


def face_landing_probability(tri: np.ndarray, com: np.ndarray) -> float:
    """Probability (unitless, ``[0, 1]``) that the triangle ``tri`` (3, 3) (m) is the
    first to touch the table when the body, centre of mass ``com`` (3,) (m), is dropped in
    a uniformly random orientation: the triangle's solid angle seen from ``com`` over
    ``4 pi`` (L'Huilier's formula; trimesh's ``_compute_static_prob``, the same
    operations)."""
    sv = [(v - com) / np.linalg.norm(v - com) for v in tri]
    a = np.arccos(min(1, max(-1, np.dot(sv[0], sv[1]))))
    b = np.arccos(min(1, max(-1, np.dot(sv[1], sv[2]))))
    c = np.arccos(min(1, max(-1, np.dot(sv[2], sv[0]))))
    s = (a + b + c) / 2.0
    try:  # trimesh's guard, kept: a warning raised as an error retries a shifted s
        return 1.0 / np.pi * np.arctan(np.sqrt(np.tan(s / 2) * np.tan((s - a) / 2)
                                               * np.tan((s - b) / 2) * np.tan((s - c) / 2)))
    except BaseException:  # noqa: BLE001 (trimesh's own handling, the same answer)
        s = s + 1e-8
        return 1.0 / np.pi * np.arctan(np.sqrt(np.tan(s / 2) * np.tan((s - a) / 2)
                                               * np.tan((s - b) / 2) * np.tan((s - c) / 2)))


def _orient(pa, pb, pc, pd) -> np.ndarray:
    """trimesh's ``_orient3dfast`` of the planes ``(pa, pb, pc)`` and points ``pd``, rows
    (m, 3) each: the same products and sums elementwise (> 0: ``pd`` above the plane)."""
    adx, bdx, cdx = pa[:, 0] - pd[:, 0], pb[:, 0] - pd[:, 0], pc[:, 0] - pd[:, 0]
    ady, bdy, cdy = pa[:, 1] - pd[:, 1], pb[:, 1] - pd[:, 1], pc[:, 1] - pd[:, 1]
    adz, bdz, cdz = pa[:, 2] - pd[:, 2], pb[:, 2] - pd[:, 2], pc[:, 2] - pd[:, 2]
    return (adx * (bdy * cdz - bdz * cdy) + bdx * (cdy * adz - cdz * ady)
            + cdx * (ady * bdz - adz * bdy))


def _topples(cvh, com: np.ndarray) -> np.ndarray | None:
    """The face each face topples to (-1: it holds), (F,) int: trimesh's topple digraph.

    An unstable face (its centre-of-mass projection outside it, barycentric coordinates)
    topples to its first neighbour, in the order networkx's adjacency lists them (the
    face-adjacency rows in order), whose edge the projection lies beyond; to the last
    neighbour where none passes (as trimesh's loop leaves it). None where a pair of faces
    shares two edges or an unstable face has no neighbour (trimesh's graph then keeps one
    edge's vertices, or an earlier face's neighbour: left to trimesh)."""
    from trimesh.triangles import points_to_barycentric
    from trimesh.util import diagonal_dot

    F = len(cvh.faces)
    tri, nrm, cen = cvh.triangles, cvh.face_normals, cvh.triangles_center
    proj_dists = diagonal_dot(nrm, com - tri[:, 0])
    proj_coms = com - proj_dists[:, None] * nrm
    unstable = np.any(points_to_barycentric(tri, proj_coms) < 0, axis=1)
    fa = np.asarray(cvh.face_adjacency)
    ed = np.asarray(cvh.face_adjacency_edges)
    if len(np.unique(np.sort(fa, axis=1), axis=0)) != len(fa) or \
            np.any(unstable & (np.bincount(fa.ravel(), minlength=F) == 0)):
        return None
    rows = np.arange(len(fa))
    face = np.r_[fa[:, 0], fa[:, 1]]
    other = np.r_[fa[:, 1], fa[:, 0]]
    row = np.r_[rows, rows]
    order = np.lexsort((row, face))  # per face: its neighbours in insertion order
    face, other, row = face[order], other[order], row[order]
    keep = unstable[face]
    face, other, row = face[keep], other[keep], row[keep]
    V = np.asarray(cvh.vertices)
    v1, v2 = V[ed[row, 0]], V[ed[row, 1]]
    c, n, p = cen[face], nrm[face], proj_coms[face]
    cr = np.cross(v1 - c, v2 - c)
    d = np.einsum("ij,ij->i", cr, n)
    near = np.abs(d) <= 1e-9 * np.maximum(np.linalg.norm(cr, axis=1), 1e-300)
    for k in np.flatnonzero(near):  # a sign near zero: as trimesh computes it
        d[k] = np.dot(cr[k], n[k])
    swap = d < 0
    v1, v2 = np.where(swap[:, None], v2, v1), np.where(swap[:, None], v1, v2)
    ok = (_orient(c, v1, v1 + n, p) >= 0) & (_orient(c, v2 + n, v2, p) >= 0)
    out = np.full(F, -1)
    if len(face) == 0:
        return out
    starts = np.flatnonzero(np.r_[True, face[1:] != face[:-1]])
    ends = np.r_[starts[1:], len(face)]
    at = np.minimum.reduceat(np.where(ok, np.arange(len(face)), len(face)), starts)
    at = np.where(at < ends, at, ends - 1)  # the first that passes, else the last
    out[face[starts]] = other[at]
    return out


def _propagate(succ: np.ndarray, prob: list, n_faces: int) -> list:
    """trimesh's breadth-first flow of the landing probabilities along the topples, from
    the faces nothing topples to, at most ``n_faces + 1`` rounds; the same additions in
    the same order."""
    indeg = np.bincount(succ[succ >= 0], minlength=len(succ))
    nodes = [i for i in range(len(succ)) if indeg[i] == 0]
    n_iters = 0
    while len(nodes) > 0 and n_iters <= n_faces:
        new_nodes = []
        for node in nodes:
            s = int(succ[node])
            if s < 0:
                continue
            prob[s] += prob[node]
            prob[node] = 0.0
            new_nodes.append(s)
        nodes = new_nodes
        n_iters += 1
    return prob


def _rotation(normal: np.ndarray) -> np.ndarray:
    """The rotation (3, 3) trimesh puts a resting face of outward ``normal`` down with."""
    z = -1.0 * normal
    x = np.array([-z[1], z[0], 0])
    if np.linalg.norm(x) == 0.0:
        x = np.array([1, 0, 0])
    else:
        x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    y = y / np.linalg.norm(y)
    return np.array([x, y, z], dtype=float)


def _trimesh_poses(hull, com: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """trimesh's own call, its transforms' rotations (n, 3, 3) and the probabilities."""
    T, p = hull.compute_stable_poses(center_mass=com)
    return np.asarray(T, dtype=float).reshape(-1, 4, 4)[:, :3, :3], np.asarray(p)


def stable_poses(hull, com: object) -> tuple[np.ndarray, np.ndarray]:
    """The stable resting poses of ``hull`` (a trimesh mesh; its ``convex_hull`` is used,
    as trimesh's) with centre of mass ``com`` (3,) (m), most probable first.

    Parameters
    ----------
    hull : trimesh.Trimesh
        The body (m); its convex hull rests on the table.
    com : array_like (3,)
        Centre of mass (m), inside the hull.

    Returns
    -------
    rotations : ndarray (n, 3, 3)
        Each pose's rotation: the body's frame to the table's (``z`` up; trimesh's
        transforms' rotation part, their translation left out).
    probs : ndarray (n,)
        Each pose's probability (unitless).

    The same answer as ``hull.compute_stable_poses(center_mass=com)`` bit for bit (the
    module docstring); where ``com`` is not strictly inside the hull, that call itself.
    """
    from trimesh.util import diagonal_dot

    c = np.asarray(com, dtype=float)
    cvh = hull.convex_hull
    if not np.all(diagonal_dot(c - cvh.triangles_center, cvh.face_normals) < 0):
        return _trimesh_poses(hull, c)  # trimesh's own handling
    # trimesh draws its one sample with zero covariance: the centre of mass plus zeros
    c = c + np.zeros(3)
    tri = cvh.triangles
    prob = [face_landing_probability(t, c) for t in tri]
    succ = _topples(cvh, c)
    if succ is None:
        return _trimesh_poses(hull, c)
    prob = _propagate(succ, prob, len(hull.faces))
    merged: dict = {}
    for node, pr in enumerate(prob):
        if pr > 0.0:
            normal = cvh.face_normals[node]
            key = tuple(np.around(normal, decimals=3))
            if key in merged:
                merged[key]["prob"] += 1.0 * pr
            else:
                merged[key] = {"prob": 1.0 * pr, "normal": normal}
    rots = np.array([_rotation(v["normal"]) for v in merged.values()]).reshape(-1, 3, 3)
    probs = np.array([v["prob"] for v in merged.values()])
    inds = np.argsort(-probs)
    return rots[inds], probs[inds]
