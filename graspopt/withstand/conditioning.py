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
crank length; moments about the contacts' centroid, over their mean
distance from it, so that the measure does not depend on the object frame):
``1`` perfectly conditioned, ``0`` a mechanism. A second
flag: the forces of the prediction against the fingertip's rated force
``tau_max / l_f`` (a force through a joint axis costs no torque, so a
prediction can rest on forces far beyond what the finger structure is
rated for), and a finger whose normal passes within ``THROUGH_AXIS l_f``
of its own joint axis is flagged as well: its normal force is not set by
its torque. :data:`WELL_CONDITIONED` and :data:`THROUGH_AXIS` are the
thresholds the physics benchmark supports (``benchmarks/results/physics.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..contacts import Grasp
from ..errors import GraspOptWarning, InvalidInputError
from ..forces.model import ForceModel
from ..forces.model_memo import cached_model
from ..hand import MDH, IKSolution

__all__ = ["Conditioning", "conditioning", "default_normal_force_limit", "WELL_CONDITIONED",
           "THROUGH_AXIS"]

#: Reciprocal condition number below which a grasp is flagged ill-conditioned.
WELL_CONDITIONED = 0.1
#: Torque per newton of squeeze over ``l_f`` below which a finger pushes (nearly) through
#: its own joint axis.
THROUGH_AXIS = 0.05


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
        ``rcond >= WELL_CONDITIONED`` and no finger through its axis.
    through_axis : tuple of int
        Fingers whose ``torque_per_newton < THROUGH_AXIS``.
    """

    rcond: float
    singular_direction: np.ndarray
    torque_per_newton: np.ndarray
    well_conditioned: bool
    through_axis: tuple = ()

    @property
    def message(self) -> str:
        if self.well_conditioned:
            return f"well conditioned (rcond {self.rcond:.3g})"
        why = []
        if self.through_axis:
            why.append(f"finger(s) {list(self.through_axis)} push through their joint axis")
        if self.rcond < WELL_CONDITIONED:
            why.append(f"rcond {self.rcond:.3g} < {WELL_CONDITIONED}")
        return ("near a mechanism under torque control (" + "; ".join(why) + "): the forces "
                "the torques produce are sensitive to the geometry; prefer another grasp or "
                "configuration")


def conditioning(grasp: Grasp, hand: MDH, ik: IKSolution,
                 threshold: float = WELL_CONDITIONED,
                 through_axis: float = THROUGH_AXIS, warn: bool = False,
                 model: ForceModel | None = None) -> Conditioning:
    """The :class:`Conditioning` of ``grasp`` held by ``hand`` at ``ik``; with ``warn``, a
    :class:`~graspopt.errors.GraspOptWarning` carrying the message when ill-conditioned.

    ``model``: a :func:`~graspopt.forces.force_model` of this very grasp, hand and
    configuration (any limits: its grasp and torque maps do not depend on them), used
    instead of building one; another grasp's, hand's or configuration's is not used.
    Without it the model is :func:`~graspopt.forces.model_memo.cached_model`'s (the one
    the rank stage built for this configuration, when it is kept)."""
    if grasp.k != 3:
        raise InvalidInputError(f"conditioning needs a three-contact grasp, got {grasp.k}")
    fm = model if (model is not None and model.grasp is grasp and model.hand is hand
                   and model.ik is ik and model.T is not None) else cached_model(grasp, hand, ik)
    # moments about the contacts' centroid, over their mean distance from it: the measure
    # does not depend on where the object frame is
    c = grasp.points.mean(0)
    scale = float(np.mean(np.hypot(*(grasp.points - c).T)))
    G = fm.G.copy()
    F = fm.F  # (k, 2, 2): Cartesian force per component
    dx = (grasp.points[:, 0] - c[0])[:, None]  # each component's moment about the centroid
    dy = (grasp.points[:, 1] - c[1])[:, None]
    G[2] = (dx * F[:, 1, :] - dy * F[:, 0, :]).reshape(-1)
    G[2] /= scale
    A = np.vstack((G, fm.T / hand.crank_length))
    _, s, Vt = np.linalg.svd(A)
    rc = float(s[-1] / s[0]) if s[0] > 0 else 0.0
    tpn = np.abs(hand.torque_per_newton(ik.theta, ik.alpha)) / hand.crank_length
    axis = tuple(int(i) for i in np.flatnonzero(tpn < through_axis))
    out = Conditioning(rcond=rc, singular_direction=Vt[-1], torque_per_newton=tpn,
                       well_conditioned=bool(rc >= threshold and not axis), through_axis=axis)
    if warn and not out.well_conditioned:
        import warnings

        warnings.warn(out.message, GraspOptWarning, stacklevel=2)
    return out
