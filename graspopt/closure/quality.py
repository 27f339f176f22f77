"""The Ferrari-Canny quality epsilon, exactly, from one convex hull's facet offsets.

``L1``: the grasp wrench space is the hull of the primitive wrenches (sum of
normal forces at most 1). ``Linf``: each contact's normal force at most 1:
the Minkowski sum of the contacts' hulls ``conv({0} u edges_k)``, whose
points are the sums of one choice per contact, built one contact at a time
and pruned to the hull's vertices after each (a few hundred points for 20
contacts, where the full enumeration has 3^20). epsilon is the distance from
the origin to the nearest facet (Qhull's equations give it directly), 0 when
the origin is not interior. No per-facet optimisation is needed.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from ..contacts import Grasp
from ..errors import InvalidInputError

__all__ = ["ferrari_canny", "wrench_space_points"]


def wrench_space_points(grasp: Grasp, norm: str = "l1") -> np.ndarray:
    """Points whose hull is the grasp wrench space, shape (m, 3) (moments scaled); for
    ``"linf"`` the vertices of the Minkowski sum (and for a flat sum, its extreme points)."""
    if not isinstance(grasp, Grasp):
        raise InvalidInputError(f"grasp must be a Grasp, got {type(grasp).__name__}")
    W = grasp.primitive_wrenches(scaled=True).T  # (g, 3)
    if norm == "l1":
        return W
    if norm != "linf":
        raise InvalidInputError(f"norm must be 'l1' or 'linf', got {norm!r}")
    per = len(W) // grasp.k
    pts = np.zeros((1, 3))
    for k in range(grasp.k):  # Minkowski sum, one contact at a time, pruned to its hull
        choice = np.vstack([np.zeros(3), W[k * per : (k + 1) * per]])
        pts = _extreme_points((pts[:, None, :] + choice[None]).reshape(-1, 3))
    return pts


def _extreme_points(pts: np.ndarray) -> np.ndarray:
    """The points of ``pts`` (m, 3) that can be vertices of their hull (a superset of the
    vertices: all of them when Qhull finds no volume and the set is flat)."""
    if len(pts) <= 4:
        return pts
    try:
        return pts[ConvexHull(pts).vertices]
    except QhullError:
        pass
    c = pts - pts.mean(0)
    _, sv, Vt = np.linalg.svd(c, full_matrices=False)
    r = int(np.sum(sv > 1e-12 * max(sv[0], 1e-300)))
    if r == 0:
        return pts[:1]
    if r == 1:
        t = c @ Vt[0]
        return pts[[int(np.argmin(t)), int(np.argmax(t))]]
    try:  # a plane: the polygon's vertices
        return pts[ConvexHull(c @ Vt[:2].T).vertices]
    except QhullError:
        return np.unique(pts, axis=0)


def ferrari_canny(grasp: Grasp, norm: str = "l1") -> float:
    """epsilon of ``grasp`` in the L1 or Linf grasp wrench space (scaled wrench units)."""
    pts = wrench_space_points(grasp, norm)
    try:
        hull = ConvexHull(pts)
    except QhullError:  # flat: the wrench space has no interior
        return 0.0
    offsets = -hull.equations[:, -1]  # n . x + c <= 0 inside, |n| = 1: distance = -c
    e = float(offsets.min())
    return max(e, 0.0)
