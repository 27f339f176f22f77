"""Closure decisions and the L1 Ferrari-Canny epsilon for batches of grasps, exactly.

For ``g`` generators in R^3 the origin is interior to their convex hull
(equivalently: they positively span R^3) iff every supporting plane through
three generators leaves the origin strictly on the inner side. All
``C(g, 3)`` planes of all grasps are tested at once in numpy; the smallest
origin-to-facet distance is the L1 Ferrari-Canny epsilon (0 when not
closed). This is the fast route for thousands of candidate grasps; the LP
of :mod:`.closure` is the reference it is tested against.
"""

from __future__ import annotations

import itertools

import numpy as np

from .._validate import as_array, as_scalar
from ..errors import InvalidInputError

__all__ = ["closure_batch"]


def closure_batch(W: object, tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Closure and L1 epsilon of a batch of generator sets.

    Parameters
    ----------
    W : array_like, shape (B, 3, g)
        Primitive wrenches per grasp (moments scaled), g >= 4 for closure.
    tol : float
        Relative tolerance on facet sides.

    Returns
    -------
    closed : ndarray of bool, shape (B,)
    epsilon : ndarray, shape (B,)
        Distance from the origin to the nearest facet of the hull of the
        generators (0 for grasps that are not closed).
    """
    W = as_array("W (primitive wrenches per grasp)", W)
    if W.ndim != 3 or W.shape[1] != 3:
        raise InvalidInputError(f"W must have shape (B, 3, g), got {W.shape}")
    if not (type(tol) is float and 0.0 <= tol < np.inf):  # fast path: a plain float
        tol = as_scalar("tol (relative facet tolerance)", tol, low=0.0)
    B, _, g = W.shape
    if g < 4:
        return np.zeros(B, bool), np.zeros(B)
    T = np.array(list(itertools.combinations(range(g), 3)))
    P = np.transpose(W, (0, 2, 1))  # (B, g, 3)
    a, b, c = P[:, T[:, 0]], P[:, T[:, 1]], P[:, T[:, 2]]  # (B, t, 3)
    n = np.cross(b - a, c - a)
    nn = np.linalg.norm(n, axis=-1)
    scale = np.abs(P).max(axis=(1, 2))[:, None]
    good = nn > 1e-12 * scale**2
    nu = n / np.where(good, nn, 1.0)[..., None]
    side = np.einsum("btk,bgk->btg", nu, P) - np.einsum("btk,btk->bt", nu, a)[..., None]
    eps = tol * scale[..., None]
    pos = (side >= -eps).all(-1)
    neg = (side <= eps).all(-1)
    facet = good & (pos | neg) & ~(pos & neg)
    # origin offset: signed distance of the origin from each plane, oriented inward
    off = -np.einsum("btk,btk->bt", nu, a)  # nu . (0 - a)
    inward = np.where(pos, off, -off)  # positive when the origin is on the hull's side
    dist = np.where(facet, inward, np.inf)
    epsilon = dist.min(axis=1)
    full = facet.any(axis=1)
    closed = full & (epsilon > tol * scale[:, 0])
    return closed, np.where(closed, epsilon, 0.0)
