"""The result of every force-distribution method, planar and 3-D."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..solvers import Status

__all__ = ["ForceDistribution", "SpatialDistribution"]


@dataclass(frozen=True, eq=False)
class ForceDistribution:
    """Contact forces balancing a wrench, and what they need of the hand.

    Attributes
    ----------
    feasible : bool
        Whether forces exist within every limit (for ``"thesis"``: whether
        its M iteration found such forces).
    status : Status
        ``OPTIMAL``; ``INFEASIBLE``; ``UNBOUNDED`` (a formulation with no
        finite optimum: no limit binds, ``message`` says which to add);
        ``NOT_SOLVED`` (thesis: no M works); or the solver's status.
    forces : ndarray, shape (k, 2) or (k, 3), or None
        Cartesian force each finger applies to the object (N, object frame);
        three components in the locally prismatic 3-D analysis (``dim == 6``).
    torques : ndarray, shape (n_joints,) or None
        Joint torques (N m; N for a slide joint), with a hand configuration: the MDH's
        three in finger order, any other hand's in its joint order.
    normal, tangential : ndarray, shape (k,) or None
        Components along the inward normal and the in-plane tangent ``rot90(n)`` (N).
    cone_margin : ndarray, shape (k,) or None
        ``mu f_n - |f_t|`` (N; 3-D: ``mu f_n - |(f_t, f_z[, m_n / rho])|``):
        >= 0 inside the friction cone.
    angle : ndarray, shape (k,) or None
        Angle of each force to its normal (rad), to compare with ``atan(mu)``.
    torque_margin : ndarray, shape (n_joints,) or None
        ``tau_max - |tau_i|`` (N m; ``inf`` for an unlimited joint).
    objective : float
        The formulation's optimal value (N, N^2 or margin), ``nan`` if none.
    method : str
    message : str
        Why, when not feasible or not optimal (limiting contact or joint).
    solver_result : object
        The solver's result, or the thesis's iteration record.
    info : dict
    torsion : ndarray, shape (k,) or None
        Soft fingers' torsional moments about the normals (N m).
    dim : {3, 6}
        Dimension of the wrench balanced.
    """

    feasible: bool
    status: Status
    forces: np.ndarray | None
    torques: np.ndarray | None
    normal: np.ndarray | None
    tangential: np.ndarray | None
    cone_margin: np.ndarray | None
    angle: np.ndarray | None
    torque_margin: np.ndarray | None
    objective: float
    method: str
    message: str = ""
    solver_result: object = None
    info: dict = field(default_factory=dict)
    torsion: np.ndarray | None = None
    dim: int = 3

    @property
    def squeeze(self) -> float:
        """Total normal force (N)."""
        return float(np.sum(self.normal)) if self.normal is not None else float("nan")

    @property
    def peak_torque(self) -> float:
        """Largest |joint torque| (N m)."""
        return float(np.max(np.abs(self.torques))) if self.torques is not None else float("nan")


#: The 3-D analysis returns the same type (the name of wave 1 kept for imports).
SpatialDistribution = ForceDistribution


def describe(model, x, feasible, status, objective, method, message="", solver_result=None,
             info=None, dim=3, parts=None) -> ForceDistribution:
    """Fill a :class:`ForceDistribution` from planar components ``x`` (2k,) or None.

    ``parts`` (from the 3-D reader) overrides the Cartesian forces, the
    tangential magnitudes of the cone margins and the torsions.
    """
    if x is None:
        return ForceDistribution(feasible, status, None, None, None, None, None, None, None,
                                 objective, method, message, solver_result, dict(info or {}),
                                 None, dim)
    x = np.asarray(x, dtype=float)
    c = x.reshape(model.k, 2)
    fn, ft = c[:, 0], c[:, 1]
    lim = model.limits
    if parts is not None:
        forces, tang, torsion = parts["forces"], parts["tang"], parts["torsion"]
    else:
        forces, tang, torsion = model.forces(x), np.abs(ft), None
    tau = model.torques(x)
    tm = None if tau is None else lim.tau_max - np.abs(tau)
    ang = np.arctan2(tang, fn)
    return ForceDistribution(feasible, status, forces, tau, fn, ft, lim.mu * fn - tang, ang, tm,
                             objective, method, message, solver_result, dict(info or {}),
                             torsion, dim)
