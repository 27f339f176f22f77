"""The configuration space of the three fingers: the joint cube and its obstacles.

The self-collision clearance of a configuration is the smallest fingertip
distance minus ``2 r_t``: each pairwise obstacle ``O_ij`` depends on two
angles only (a generalised cylinder along the third axis) and is symmetric
about ``theta_i + theta_j = 2 pi``. Padded obstacles: ``O'`` is clearance
``< tau_0``, ``O''`` clearance ``< tau_1``. Objects fixed in the palm frame
add obstacles per finger (its fingertip disc against the polygon), each
depending on that finger's angle only.

Bounds used by certification (:meth:`CSpace.bounds`), per *channel*: the
three fingertip distances ``D_ij`` (centre to centre) and, with objects,
each fingertip's clearance to them. Fingertip ``i`` moves at ``l_f`` per
radian of ``theta_i``, so along a straight segment with joint increments
``v`` a distance ``D_ij`` changes at most ``L = l_f (|v_i| + |v_j|)`` per
unit of the segment parameter (an object clearance at most ``l_f |v_i|``),
and its square ``Q = D_ij^2``, a trigonometric polynomial of the
parameter, has ``Q'' = 2 |D'|^2 + 2 Delta . Delta'' >= -M`` with
``M = 2 D_max l_f (v_i^2 + v_j^2)`` and ``D_max = |b_i - b_j| + 2 l_f``
(``Delta = c_i - c_j``), which bounds it below between samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..hand import MDH

__all__ = ["self_collision_clearance", "CSpace", "PAIRS"]

PAIRS = ((0, 1), (1, 2), (2, 0))


def self_collision_clearance(hand: MDH, theta: object) -> np.ndarray:
    """Smallest fingertip-to-fingertip distance minus ``2 r_t`` (m), shape ``(...)``;
    negative in collision."""
    return CSpace(hand).clearance(theta)


_NEXT = np.array([1, 2, 0])  # PAIRS as (k, _NEXT[k])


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
        h = self.hand
        ax = h.axes
        d_axes = np.linalg.norm(ax - ax[_NEXT], axis=1)
        object.__setattr__(self, "_k", (ax[:, 0].copy(), ax[:, 1].copy(), h.beta.copy(),
                                        float(h.crank_length), 2.0 * float(h.tip_radius),
                                        d_axes + 2 * h.crank_length))
        off = np.full(3, 2.0 * float(h.tip_radius))
        object.__setattr__(self, "_off", np.concatenate([off, np.zeros(3)]) if objs else off)

    def tip_distances(self, theta: np.ndarray) -> np.ndarray:
        """Fingertip centre distances ``D_01, D_12, D_20`` (m), shape ``(..., 3)``."""
        ax, ay, beta, lf, _, _ = self._k
        phi = np.asarray(theta, dtype=float) + beta
        x = ax + lf * np.cos(phi)
        y = ay + lf * np.sin(phi)
        return np.hypot(x - x[..., _NEXT], y - y[..., _NEXT])

    @property
    def offsets(self) -> np.ndarray:
        """What each channel of :meth:`channels` must exceed (m): ``2 r_t`` for the
        fingertip pairs, 0 for the object clearances; shape ``(C,)``."""
        return self._off

    def channels(self, theta: np.ndarray) -> np.ndarray:
        """Certification channels at ``theta (..., 3)``, shape ``(..., C)`` (m): the
        3 fingertip distances, then with objects the 3 fingertips' object clearances;
        clearance = channel - :attr:`offsets`."""
        D = self.tip_distances(theta)
        if not self.objects:
            return D
        return np.concatenate([D, self.object_clearance(theta)], axis=-1)

    def bounds(self, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per channel bounds along segments with joint increments ``v (n, 3)``: the
        Lipschitz constant of the value and ``M`` with ``(value^2)'' >= -M`` (``inf``
        for object channels), both ``(n, C)``, per unit segment parameter."""
        a = np.abs(np.asarray(v, dtype=float))
        _, _, _, lf, _, dmax = self._k
        an = a[..., _NEXT]
        L = lf * (a + an)
        M = 2 * dmax * lf * (a * a + an * an)
        if not self.objects:
            return L, M
        return np.concatenate([L, lf * a], -1), np.concatenate([M, np.full(a.shape, np.inf)], -1)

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
        d = self.tip_distances(theta).min(axis=-1) - self._k[4]
        if self.objects:
            d = np.minimum(d, self.object_clearance(theta).min(axis=-1))
        return d

    def gradient(self, theta: np.ndarray, eps: float = 1e-7) -> np.ndarray:
        """Gradient of :meth:`clearance` (m/rad), ``(..., 3)``: analytic (the closest
        fingertip pair's) without objects, central differences with them."""
        theta = np.asarray(theta, dtype=float)
        if not self.objects:
            ax, ay, beta, lf, _, _ = self._k
            phi = theta + beta
            c, s_ = np.cos(phi), np.sin(phi)
            x, y = ax + lf * c, ay + lf * s_
            dx, dy = x - x[..., _NEXT], y - y[..., _NEXT]
            D = np.hypot(dx, dy)
            k = np.argmin(D, axis=-1)[..., None]
            j = _NEXT[k]
            pick = lambda a, i: np.take_along_axis(a, i, -1)[..., 0]  # noqa: E731
            ddx, ddy, Dk = pick(dx, k), pick(dy, k), np.maximum(pick(D, k), 1e-300)
            gi = lf * (-ddx * pick(s_, k) + ddy * pick(c, k)) / Dk
            gj = -lf * (-ddx * pick(s_, j) + ddy * pick(c, j)) / Dk
            g = np.zeros(theta.shape)
            np.put_along_axis(g, k, gi[..., None], -1)
            np.put_along_axis(g, j, gj[..., None], -1)
            return g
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
