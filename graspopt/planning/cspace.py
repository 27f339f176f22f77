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
from functools import cached_property

import numpy as np

from .._validate import as_array, as_instance
from ..errors import InvalidInputError, PlanningError
from ..hand import MDH
from ..hand.clearance import PAIRS, TipKernel
from ..hand.clearance import self_collision_clearance as _tip_clearance
from ._kernels import in_range

__all__ = ["self_collision_clearance", "CSpace", "PAIRS", "RANGE_EPS"]

RANGE_EPS = 1e-12  # joint-range slack (rad), as :meth:`MDH.in_range`
_TWO_PI = 2 * np.pi


def self_collision_clearance(hand: MDH, theta: object) -> np.ndarray:
    """Smallest fingertip-to-fingertip distance minus ``2 r_t`` (m), shape ``(...)``;
    negative in collision.

    Parameters
    ----------
    hand : MDH
        Anything else is refused (``InvalidInputError`` naming ``hand``).
    theta : array_like, shape (..., 3)
        Joint angles (rad).
    """
    as_instance("hand", hand, MDH, allow_none=False, what="an MDH hand")
    return _tip_clearance(hand, theta)


@dataclass(frozen=True, eq=False)
class CSpace:
    """The joint cube with the self-collision obstacle and optional object obstacles.

    The cube is ``[gamma / 2, 2 pi - gamma / 2]^3`` (:attr:`MDH.joint_limits`): the
    joint range, cut at the index pin. Angles outside it are taken modulo ``2 pi``
    (:meth:`wrap`); a segment is a motion of the joints from one end to the other
    and crosses the pin when some joint passes ``theta = 0`` (mod ``2 pi``)
    (:meth:`segments_in_range`).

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

        if not isinstance(self.hand, MDH):
            raise InvalidInputError(f"hand must be an MDH (graspopt.MDH.thesis()), got "
                                    f"{type(self.hand).__name__}")
        objs = self.objects
        if objs is None or isinstance(objs, (str, bytes)) or not hasattr(objs, "__iter__"):
            raise InvalidInputError(f"objects must be a sequence of polygons (m) in the palm "
                                    f"frame, () for none; got {objs!r:.60}")
        object.__setattr__(self, "objects", tuple(as_object(o) for o in objs))

    @cached_property
    def kernel(self) -> TipKernel:
        """The compiled fingertip-distance kernel of the hand."""
        return TipKernel.of(self.hand)

    @cached_property
    def _lim(self) -> tuple[float, float]:
        """The joint range ``(lo, hi)`` (rad)."""
        lo, hi = self.hand.joint_limits
        return float(lo), float(hi)

    @cached_property
    def _off(self) -> np.ndarray:
        """The contact distances (m) the clearances are measured from: the fingertips'
        (3,), then zeros for the object obstacles (6,) when there are any."""
        off = np.full(3, self.kernel.contact)
        return np.concatenate([off, np.zeros(3)]) if self.objects else off

    def tip_distances(self, theta: np.ndarray) -> np.ndarray:
        """Fingertip centre distances ``D_01, D_12, D_20`` (m), shape ``(..., 3)``."""
        return self.kernel.distances(theta)

    @property
    def offsets(self) -> np.ndarray:
        """What each channel of :meth:`channels` must exceed (m): ``2 r_t`` for the
        fingertip pairs, 0 for the object clearances; shape ``(C,)``."""
        return self._off

    def channels(self, theta: np.ndarray) -> np.ndarray:
        """Certification channels at ``theta (..., 3)``, shape ``(..., C)`` (m): the
        3 fingertip distances, then with objects the 3 fingertips' object clearances;
        clearance = channel - :attr:`offsets`."""
        D = self.kernel.distances(theta)
        if not self.objects:
            return D
        return np.concatenate([D, self.object_clearance(theta)], axis=-1)

    def bounds(self, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per channel bounds along segments with joint increments ``v (n, 3)``: the
        Lipschitz constant of the value and ``M`` with ``(value^2)'' >= -M`` (``inf``
        for object channels), both ``(n, C)``, per unit segment parameter."""
        a = np.abs(np.asarray(v, dtype=float))
        lf, dmax = self.kernel.lf, self.kernel.dmax
        an = a[..., [1, 2, 0]]
        L = lf * (a + an)
        M = 2 * dmax * lf * (a * a + an * an)
        if not self.objects:
            return L, M
        return np.concatenate([L, lf * a], -1), np.concatenate([M, np.full(a.shape, np.inf)], -1)

    @property
    def lower(self) -> np.ndarray:
        return np.full(3, self._lim[0])

    @property
    def upper(self) -> np.ndarray:
        return np.full(3, self._lim[1])

    def in_range(self, theta: np.ndarray) -> np.ndarray:
        return self.hand.in_range(theta)

    def segments_in_range(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        """Whether the motions ``A[k] -> B[k]`` (n, 3) keep every joint in its range,
        i.e. never cross the index pin, shape ``(n,)``.

        Each joint's motion is shifted by the multiple of ``2 pi`` that brings its start
        into ``[gamma / 2, gamma / 2 + 2 pi)``; it then stays in range iff both ends lie
        in ``[gamma / 2, 2 pi - gamma / 2]`` (the range is an interval shorter than
        ``2 pi``, and a straight motion covers the interval between its ends).
        """
        A = np.ascontiguousarray(A, dtype=float)
        B = np.ascontiguousarray(B, dtype=float)
        shape = A.shape[:-1]
        A2, B2 = A.reshape(-1, 3), B.reshape(-1, 3)
        out = np.empty(len(A2), dtype=bool)
        in_range(A2, B2, self._lim[0], self._lim[1], RANGE_EPS, out)
        return out.reshape(shape)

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
        d = self.kernel.clearance(theta)
        if self.objects:
            d = np.minimum(d, self.object_clearance(theta).min(axis=-1))
        return d

    def channel_terms(self, P: np.ndarray, eps: float = 1e-7):
        """Clearance of each channel and its gradient at points ``P (m, 3)``: ``(m, C)``
        (m) and ``(m, C, 3)`` (m/rad). Fingertip pairs analytic
        (:meth:`TipKernel.gradients`); object channels (each depending on its own
        finger's angle) by central differences of step ``eps`` (rad)."""
        P = np.asarray(P, dtype=float)
        D, g = self.kernel.gradients(P)
        d = D - self.kernel.contact
        if not self.objects:
            return d, g
        oc = self.object_clearance(P)
        og = np.zeros(P.shape + (3,))
        for k in range(3):
            e = np.zeros(3)
            e[k] = eps
            og[..., k, k] = (self.object_clearance(P + e)[..., k]
                             - self.object_clearance(P - e)[..., k]) / (2 * eps)
        return np.concatenate([d, oc], axis=-1), np.concatenate([g, og], axis=-2)

    def gradient(self, theta: np.ndarray, eps: float = 1e-7) -> np.ndarray:
        """Gradient of :meth:`clearance` (m/rad), ``(..., 3)``: analytic (the closest
        fingertip pair's) without objects, central differences with them."""
        theta = np.asarray(theta, dtype=float)
        if not self.objects:
            D, g = self.kernel.gradients(theta)
            k = np.argmin(D, axis=-1)[..., None, None]
            return np.take_along_axis(g, k, -2)[..., 0, :]
        g = np.empty(theta.shape)
        for k in range(3):
            e = np.zeros(3)
            e[k] = eps
            g[..., k] = (self.clearance(theta + e) - self.clearance(theta - e)) / (2 * eps)
        return g

    def check(self, theta: object, name: str) -> np.ndarray:
        """``theta`` as 3 finite joint angles (rad), or InvalidInputError naming ``name``."""
        return as_array(f"{name} (3 finite real joint angles, rad)", theta, (3,))

    def wrap(self, theta: object, name: str) -> np.ndarray:
        """``theta`` (3,) taken modulo ``2 pi`` into the joint range
        ``[gamma / 2, 2 pi - gamma / 2]`` (rad).

        Raises
        ------
        InvalidInputError
            Not 3 finite real angles.
        PlanningError
            A joint is behind the index pin (in ``(-gamma / 2, gamma / 2)`` mod ``2 pi``).
        """
        t = self.check(theta, name)
        lo, hi = self._lim
        w = (lo - RANGE_EPS) + np.mod(t - (lo - RANGE_EPS), _TWO_PI)
        if np.any(w > hi + RANGE_EPS):
            raise PlanningError(f"{name} {np.round(t, 4)} is outside the joint range "
                                f"[{lo:.4f}, {hi:.4f}] rad (mod 2 pi; behind the index pin)")
        return np.clip(w, lo, hi)
