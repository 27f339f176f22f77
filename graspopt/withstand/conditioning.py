"""How close a hand-object configuration is to a mechanism under torque control.

With torque-controlled joints, the six contact-force components ``x`` of a
three-finger planar grasp solve ``[G; T] x = [-w; tau]`` (equilibrium and
joint torques). When the 6x6 matrix is singular there is a force
distribution that needs no torque and balances nothing (an internal force
through the joint axes), and dually a motion of object and fingers that
keeps every contact: the grasp is a mechanism, and the forces the torques
produce are undetermined. Near that, small errors in geometry or torque
change the forces a lot, and the slip load with them.

The measure is the reciprocal condition number of the matrix made
dimensionless (moments over the grasp's torque scale, torques over the
crank length): ``1`` perfectly conditioned, ``0`` a mechanism. A second
flag: the forces of the prediction against the fingertip's rated force
``tau_max / l_f`` (a force through a joint axis costs no torque, so a
prediction can rest on forces far beyond what the finger structure is
rated for). :data:`WELL_CONDITIONED` is the threshold the physics
benchmark supports (``benchmarks/results/physics.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..contacts import Grasp
from ..errors import InvalidInputError
from ..forces import force_model
from ..hand import MDH, IKSolution

__all__ = ["Conditioning", "conditioning", "default_normal_force_limit", "WELL_CONDITIONED"]

#: Reciprocal condition number below which a grasp is flagged ill-conditioned.
WELL_CONDITIONED = 0.05


def default_normal_force_limit(hand: MDH) -> float:
    """The hand's normal-force limit (N): the force its motor produces at the crank,
    ``tau_max / l_f`` (45.9 N for the thesis's hand). Forces through a joint axis are
    carried by the bearing at no torque; bounding them by the rated fingertip force keeps
    predictions off forces the torque limit does not bound."""
    return float(hand.tip_force_limit)


@dataclass(frozen=True)
class Conditioning:
    """Conditioning of a grasp under torque control.

    Attributes
    ----------
    rcond : float
        ``sigma_min / sigma_max`` of the dimensionless ``[G; T]`` (1 best, 0 a mechanism).
    singular_direction : ndarray (6,)
        The force distribution nearest to needing no torque and balancing nothing (N, unit).
    torque_per_newton : ndarray (3,)
        ``|joint torque|`` per newton of squeeze at each finger over ``l_f`` (1: the
        crank perpendicular to the normal; 0: the normal through the joint axis).
    well_conditioned : bool
        ``rcond >= WELL_CONDITIONED``.
    """

    rcond: float
    singular_direction: np.ndarray
    torque_per_newton: np.ndarray
    well_conditioned: bool

    @property
    def message(self) -> str:
        if self.well_conditioned:
            return f"well conditioned (rcond {self.rcond:.3g})"
        return (f"near a mechanism under torque control (rcond {self.rcond:.3g} < "
                f"{WELL_CONDITIONED}): the forces the torques produce are sensitive to the "
                "geometry; prefer another grasp or configuration")


def conditioning(grasp: Grasp, hand: MDH, ik: IKSolution,
                 threshold: float = WELL_CONDITIONED) -> Conditioning:
    """The :class:`Conditioning` of ``grasp`` held by ``hand`` at ``ik``."""
    if grasp.k != 3:
        raise InvalidInputError(f"conditioning needs a three-contact grasp, got {grasp.k}")
    fm = force_model(grasp, hand, ik)
    scale = float(grasp.torque_scale) if np.isfinite(grasp.torque_scale) and \
        grasp.torque_scale > 0 else float(hand.crank_length)
    G = fm.G.copy()
    G[2] /= scale
    A = np.r_[G, fm.T / hand.crank_length]
    _, s, Vt = np.linalg.svd(A)
    rc = float(s[-1] / s[0]) if s[0] > 0 else 0.0
    tpn = np.abs(hand.torque_per_newton(ik.theta, ik.alpha)) / hand.crank_length
    return Conditioning(rcond=rc, singular_direction=Vt[-1], torque_per_newton=tpn,
                        well_conditioned=bool(rc >= threshold))
