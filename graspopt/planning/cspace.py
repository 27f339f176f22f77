"""The configuration space of the three fingers: the joint cube and its obstacles.

The self-collision clearance of a configuration is the smallest fingertip
distance minus ``2 r_t``: each pairwise obstacle ``O_ij`` depends on two
angles only (a generalised cylinder along the third axis) and is symmetric
about ``theta_i + theta_j = 2 pi``. Padded obstacles: ``O'`` is clearance
``< tau_0``, ``O''`` clearance ``< tau_1``. Objects fixed in the palm frame
add obstacles per finger (its fingertip disc against the polygon), each
depending on that finger's angle only.

Lipschitz bound used by certification: fingertip ``i`` moves at ``l_f``
per radian of ``theta_i``, so along a straight segment with joint
increments ``v`` every pairwise clearance changes at most
``l_f (|v_i| + |v_j|)`` per unit of the segment parameter, and an object
clearance at most ``l_f |v_i|``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..hand import MDH

__all__ = ["self_collision_clearance", "CSpace", "PAIRS"]

PAIRS = ((0, 1), (1, 2), (2, 0))


def _pair_clearances(hand: MDH, theta: np.ndarray) -> np.ndarray:
    c = hand.fingertip_centers(theta)
    return np.stack([np.linalg.norm(c[..., i, :] - c[..., j, :], axis=-1) for i, j in PAIRS],
                    axis=-1) - 2 * hand.tip_radius


def self_collision_clearance(hand: MDH, theta: object) -> np.ndarray:
    """Smallest fingertip-to-fingertip distance minus ``2 r_t`` (m), shape ``(...)``;
    negative in collision."""
    return _pair_clearances(hand, np.asarray(theta, dtype=float)).min(axis=-1)


@dataclass(frozen=True, eq=False)
class CSpace:
    """The joint cube with the self-collision obstacle and optional object obstacles.

    Parameters
    ----------
    hand : MDH
    objects : tuple of Object2D
        Polygons fixed in the palm frame (m) that the fingertip discs must avoid.
    """

    hand: MDH
    objects: tuple = ()

    def __post_init__(self) -> None:
        from ..geometry import as_object

        objs = tuple(as_object(o) for o in self.objects)
        object.__setattr__(self, "objects", objs)

    @property
    def lower(self) -> np.ndarray:
        return np.full(3, self.hand.joint_limits[0])

    @property
    def upper(self) -> np.ndarray:
        return np.full(3, self.hand.joint_limits[1])

    def in_range(self, theta: np.ndarray) -> np.ndarray:
        return self.hand.in_range(theta)

    def object_clearance(self, theta: np.ndarray) -> np.ndarray:
        """Per finger clearance of the fingertip discs to the objects (m), ``(..., 3)``."""
        theta = np.asarray(theta, dtype=float)
        out = np.full(theta.shape, np.inf)
        if not self.objects:
            return out
        c = self.hand.fingertip_centers(theta)
        for o in self.objects:
            out = np.minimum(out, o.clearance(c) * -1.0 - self.hand.tip_radius)
        return out

    def clearance(self, theta: object) -> np.ndarray:
        """Smallest clearance over self-collision and object obstacles (m), ``(...)``."""
        theta = np.asarray(theta, dtype=float)
        d = _pair_clearances(self.hand, theta).min(axis=-1)
        if self.objects:
            d = np.minimum(d, self.object_clearance(theta).min(axis=-1))
        return d

    def lipschitz(self, v: np.ndarray) -> np.ndarray:
        """Bound on |d clearance / d s| along segments with increments ``v`` (..., 3)."""
        a = np.abs(np.asarray(v, dtype=float))
        L = np.max(np.stack([a[..., i] + a[..., j] for i, j in PAIRS], -1), axis=-1)
        if self.objects:
            L = np.maximum(L, a.max(axis=-1))
        return self.hand.crank_length * L

    def gradient(self, theta: np.ndarray, eps: float = 1e-7) -> np.ndarray:
        """Gradient of :meth:`clearance` (m/rad) by central differences, ``(..., 3)``."""
        theta = np.asarray(theta, dtype=float)
        g = np.empty(theta.shape)
        for k in range(3):
            e = np.zeros(3)
            e[k] = eps
            g[..., k] = (self.clearance(theta + e) - self.clearance(theta - e)) / (2 * eps)
        return g

    def check(self, theta: object, name: str) -> np.ndarray:
        t = np.asarray(theta, dtype=float)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise InvalidInputError(f"{name} must be 3 finite joint angles (rad), got {theta!r}")
        return t
