"""The result of every force-distribution method."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["ForceDistribution"]


@dataclass(frozen=True, eq=False)
class ForceDistribution:
    """Contact forces balancing a wrench, and what they need of the hand.

    Attributes
    ----------
    feasible : bool
        Whether forces exist within every limit (for ``"thesis"``: whether
        its M iteration found such forces).
    status : str
        ``"optimal"``, ``"infeasible"``, ``"unbounded"`` (a formulation
        with no finite optimum: no limit binds, say which in ``message``),
        ``"failed"`` (thesis: no M works) or the solver's status.
    forces : ndarray, shape (k, 2) or None
        Cartesian force each finger applies to the object (N, object frame).
    torques : ndarray, shape (3,) or None
        Joint torques (N m, finger order), with a hand configuration.
    normal, tangential : ndarray, shape (k,) or None
        Components along the inward normal and the tangent ``rot90(n)`` (N).
    cone_margin : ndarray, shape (k,) or None
        ``mu f_n - |f_t|`` (N): >= 0 inside the friction cone.
    angle : ndarray, shape (k,) or None
        Angle of each force to its normal (rad), to compare with ``atan(mu)``.
    torque_margin : ndarray, shape (3,) or None
        ``tau_max - |tau_i|`` (N m).
    objective : float
        The formulation's optimal value (N, N^2 or margin), ``nan`` if none.
    method : str
    message : str
        Why, when not feasible or not optimal (limiting contact or joint).
    solver_result : object
        The solver's result, or the thesis's iteration record.
    """

    feasible: bool
    status: str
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

    @property
    def squeeze(self) -> float:
        """Total normal force (N)."""
        return float(np.sum(self.normal)) if self.normal is not None else float("nan")

    @property
    def peak_torque(self) -> float:
        """Largest |joint torque| (N m)."""
        return float(np.max(np.abs(self.torques))) if self.torques is not None else float("nan")


def describe(model, x, feasible, status, objective, method, message="", solver_result=None,
             info=None) -> ForceDistribution:
    """Fill a :class:`ForceDistribution` from components ``x`` (2k,) or None."""
    if x is None:
        return ForceDistribution(feasible, status, None, None, None, None, None, None, None,
                                 objective, method, message, solver_result, dict(info or {}))
    x = np.asarray(x, dtype=float)
    c = x.reshape(model.k, 2)
    fn, ft = c[:, 0], c[:, 1]
    forces = model.forces(x)
    tau = model.torques(x)
    lim = model.limits
    tm = None if tau is None else lim.tau_max - np.abs(tau)
    ang = np.arctan2(np.abs(ft), fn)
    return ForceDistribution(feasible, status, forces, tau, fn, ft, lim.mu * fn - np.abs(ft),
                             ang, tm, objective, method, message, solver_result,
                             dict(info or {}))
