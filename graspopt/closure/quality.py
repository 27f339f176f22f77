"""The Ferrari-Canny quality epsilon, exactly, from one convex hull's facet offsets.

``L1``: the grasp wrench space is the hull of the primitive wrenches (sum of
normal forces at most 1). ``Linf``: each contact's normal force at most 1:
the Minkowski sum of the contacts' hulls ``conv({0} u edges_k)``, whose
points are the sums of one choice per contact. epsilon is the distance from
the origin to the nearest facet (Qhull's equations give it directly), 0 when
the origin is not interior. No per-facet optimisation is needed.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from ..contacts import Grasp
from ..errors import InvalidInputError

__all__ = ["ferrari_canny", "wrench_space_points"]


def wrench_space_points(grasp: Grasp, norm: str = "l1") -> np.ndarray:
    """Points whose hull is the grasp wrench space, shape (m, 3) (moments scaled)."""
    W = grasp.primitive_wrenches(scaled=True).T  # (g, 3)
    if norm == "l1":
        return W
    if norm != "linf":
        raise InvalidInputError(f"norm must be 'l1' or 'linf', got {norm!r}")
    per = len(W) // grasp.k
    choices = [np.vstack([np.zeros(3), W[k * per : (k + 1) * per]]) for k in range(grasp.k)]
    return np.array([np.sum(c, axis=0) for c in itertools.product(*choices)])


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
