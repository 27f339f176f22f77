"""Closest points on a triangle mesh: exact, vectorised, no spatial index needed.

For each query point, the faces whose bounding box is nearer than the
nearest face corner (a lower and an upper bound on the distance) are kept, and
on each the exact closest point of the triangle (Ericson, *Real-Time
Collision Detection*, 5.1.5: the Voronoi region of a vertex, an edge or the
face); the nearest over them is the answer. About a millisecond per point
against the 16,384 faces of a YCB mesh, no spatial index needed.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError

__all__ = ["closest_points", "closest_on_triangles"]


def closest_on_triangles(p: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Closest point of each triangle to each point.

    Parameters
    ----------
    p : ndarray, shape (m, 3)
        Query points (m).
    T : ndarray, shape (f, 3, 3)
        Triangle corners (m).

    Returns
    -------
    ndarray, shape (m, f, 3)
    """
    a, b, c = T[None, :, 0], T[None, :, 1], T[None, :, 2]
    P = p[:, None, :]
    ab, ac, ap = b - a, c - a, P - a
    d1, d2 = (ab * ap).sum(-1), (ac * ap).sum(-1)
    bp = P - b
    d3, d4 = (ab * bp).sum(-1), (ac * bp).sum(-1)
    cp = P - c
    d5, d6 = (ab * cp).sum(-1), (ac * cp).sum(-1)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        den = va + vb + vc
        v = np.where(den != 0, vb / den, 0.0)
        w = np.where(den != 0, vc / den, 0.0)
        out = a + ab * v[..., None] + ac * w[..., None]  # interior of the face
        # edges
        t_ab = np.where(d1 - d3 != 0, d1 / (d1 - d3), 0.0)
        t_ac = np.where(d2 - d6 != 0, d2 / (d2 - d6), 0.0)
        t_bc = np.where((d4 - d3) + (d5 - d6) != 0, (d4 - d3) / ((d4 - d3) + (d5 - d6)), 0.0)
    e_bc = (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0)
    out = np.where(e_bc[..., None], b + (c - b) * t_bc[..., None], out)
    e_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
    out = np.where(e_ac[..., None], a + ac * t_ac[..., None], out)
    e_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
    out = np.where(e_ab[..., None], a + ab * t_ab[..., None], out)
    # vertices
    out = np.where(((d6 >= 0) & (d5 <= d6))[..., None], c, out)
    out = np.where(((d3 >= 0) & (d4 <= d3))[..., None], b, out)
    out = np.where(((d1 <= 0) & (d2 <= 0))[..., None], a, out)
    return out


def closest_points(mesh, points: object, chunk: int = 50_000
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The closest surface point of ``mesh`` to each point.

    Parameters
    ----------
    mesh : Object3D
    points : array_like, shape (..., 3)
        Query points (m).
    chunk : int
        Largest number of candidate faces evaluated at once.

    Returns
    -------
    closest : ndarray, shape (..., 3)
        Closest surface points (m).
    distance : ndarray, shape (...)
        Euclidean distances (m).
    face : ndarray of int, shape (...)
        Index of the face the closest point lies on.
    """
    p = np.asarray(points, dtype=float)
    if p.shape[-1:] != (3,) or not np.all(np.isfinite(p)):
        raise InvalidInputError(f"points must be finite with shape (..., 3), got {p.shape}")
    flat = p.reshape(-1, 3)
    T = mesh.triangles
    lo, hi = T.min(axis=1), T.max(axis=1)  # face bounding boxes
    V = T[:, 0]  # a corner of every face: on the surface (unreferenced vertices are not)
    best = np.full(flat.shape[0], np.inf)
    arg = np.zeros(flat.shape[0], dtype=np.int64)
    pts = np.zeros_like(flat)
    rows = max(1, 300_000 // len(T))
    for i0 in range(0, len(flat), rows):
        Q = flat[i0 : i0 + rows]
        # prune: the nearest corner bounds the distance from above, each face's box below
        ub = np.sqrt(np.min(((V[None] - Q[:, None]) ** 2).sum(-1), axis=1))
        gap = np.maximum(0.0, np.maximum(lo[None] - Q[:, None], Q[:, None] - hi[None]))
        lb = np.sqrt((gap**2).sum(-1))
        for r, q in enumerate(Q):
            i = i0 + r
            cand = np.flatnonzero(lb[r] <= ub[r] * (1 + 1e-12) + 1e-15)
            for k in range(0, len(cand), max(1, chunk)):
                c = cand[k : k + chunk]
                C = closest_on_triangles(q[None], T[c])[0]
                d2 = ((C - q) ** 2).sum(-1)
                j = int(np.argmin(d2))
                if d2[j] < best[i]:
                    best[i], arg[i], pts[i] = d2[j], c[j], C[j]
    shp = p.shape[:-1]
    return pts.reshape(*shp, 3), np.sqrt(best).reshape(shp), arg.reshape(shp)
