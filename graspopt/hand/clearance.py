"""Self-collision clearance of the MDH's fingertips: the one home of the formula.

Fingertip ``i`` is a disc of radius ``r_t`` centred at
``c_i = b_i + l_f (cos(beta_i + theta_i), sin(beta_i + theta_i))``; the
self-collision clearance is ``min_ij |c_i - c_j| - 2 r_t`` over the three
pairs ``(0, 1), (1, 2), (2, 0)``. :class:`TipKernel` holds the hand's
constants once, for the planners' hot loops; :func:`self_collision_clearance`
is the one-call form (inverse kinematics, plots, users).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from .angles import as_angles

if TYPE_CHECKING:  # annotations only: the hand model imports this module, not the reverse
    from .mdh import MDH

__all__ = ["PAIRS", "TipKernel", "self_collision_clearance"]

PAIRS = ((0, 1), (1, 2), (2, 0))
_NEXT = np.array([1, 2, 0])  # PAIRS as (k, _NEXT[k])


@dataclass(frozen=True, eq=False)
class TipKernel:
    """Fingertip-pair distances of one hand and their gradients.

    Attributes
    ----------
    ax, ay : ndarray, shape (3,)
        Joint axis positions (m).
    beta : ndarray, shape (3,)
        Axis directions (rad).
    lf : float
        Crank length ``l_f`` (m).
    contact : float
        ``2 r_t`` (m): the pair distance at contact.
    dmax : ndarray, shape (3,)
        Largest possible distance of each pair, ``|b_i - b_j| + 2 l_f`` (m).
    """

    ax: np.ndarray
    ay: np.ndarray
    beta: np.ndarray
    lf: float
    contact: float
    dmax: np.ndarray

    @classmethod
    def of(cls, hand: MDH) -> TipKernel:
        """The kernel of ``hand`` (memoised by the hand's parameters; read-only)."""
        return _kernel_of(hand)

    def _diffs(self, theta: np.ndarray):
        phi = np.asarray(theta, dtype=float) + self.beta
        c, s = np.cos(phi), np.sin(phi)
        x = self.ax + self.lf * c
        y = self.ay + self.lf * s
        return c, s, x - x[..., _NEXT], y - y[..., _NEXT]

    def distances(self, theta: np.ndarray) -> np.ndarray:
        """Fingertip centre distances ``D_01, D_12, D_20`` (m), shape ``(..., 3)``."""
        _, _, dx, dy = self._diffs(theta)
        return np.hypot(dx, dy)

    def clearance(self, theta: np.ndarray) -> np.ndarray:
        """Self-collision clearance (m), shape ``(...)``; negative in collision."""
        return self.distances(theta).min(axis=-1) - self.contact

    def gradients(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pair distances ``(..., 3)`` (m) and their gradients ``(..., 3, 3)`` (m/rad):
        ``g[..., q, k] = d D_q / d theta_k``."""
        theta = np.asarray(theta, dtype=float)
        c, s, dx, dy = self._diffs(theta)
        D = np.sqrt(dx * dx + dy * dy)
        Dn = np.maximum(D, 1e-12)
        ux, uy = dx / Dn, dy / Dn  # unit vector from c_j to c_i, j = _NEXT[i]
        # d c_i / d theta_i = l_f (-sin, cos)
        gi = ux * (-self.lf * s) + uy * (self.lf * c)
        gj = -(ux * (-self.lf * s[..., _NEXT]) + uy * (self.lf * c[..., _NEXT]))
        g = np.zeros(theta.shape + (3,))
        q = np.arange(3)
        g[..., q, q] = gi
        g[..., q, _NEXT] = gj
        return D, g


@lru_cache(maxsize=16)
def _kernel_of(hand: MDH) -> TipKernel:
    a = hand.axes
    arrays = (a[:, 0].copy(), a[:, 1].copy(), hand.beta.copy())
    dmax = np.linalg.norm(a - a[_NEXT], axis=1) + 2 * hand.crank_length
    for x in arrays + (dmax,):
        x.setflags(write=False)
    return TipKernel(*arrays, float(hand.crank_length), 2.0 * float(hand.tip_radius), dmax)


def self_collision_clearance(hand: MDH, theta: object) -> np.ndarray:
    """Smallest fingertip-to-fingertip distance minus ``2 r_t`` (m), shape ``(...)``;
    negative in collision.

    Parameters
    ----------
    hand : MDH
    theta : array_like, shape (..., 3)
        Joint angles (rad).
    """
    return TipKernel.of(hand).clearance(as_angles(theta))
