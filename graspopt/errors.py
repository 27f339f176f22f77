"""Exceptions and warnings of graspopt.

One root, :class:`GraspOptError`, with small leaves. "Not force-closed",
"cannot withstand" and "infeasible" are *results*, never exceptions; the
exceptions here are for bad input, a missing solver, a solver that failed,
and kinematic or planning requests that cannot be met.
"""

from __future__ import annotations

__all__ = [
    "GraspOptError",
    "InvalidInputError",
    "InvalidObjectError",
    "InvalidProblemError",
    "SolverNotFoundError",
    "SolverError",
    "KinematicsError",
    "MethodError",
    "PlanningError",
    "ReportNotLiveError",
    "GraspOptWarning",
    "AccuracyWarning",
    "UnboundedForcesWarning",
    "PhysicsWarning",
]


class GraspOptError(Exception):
    """Root of every exception raised by graspopt."""


class InvalidInputError(GraspOptError, ValueError):
    """An argument has the wrong shape, type, value or unit."""


class InvalidObjectError(InvalidInputError):
    """An object (polygon, mesh) is not valid: the message names the defect."""


class InvalidProblemError(InvalidInputError):
    """An optimisation problem's data are inconsistent (shapes, NaN, cone sizes)."""


class SolverNotFoundError(GraspOptError, LookupError):
    """The requested solver is unknown, not installed, or cannot solve this problem kind.

    The message lists the solvers that can, and how to install the missing one.
    """


class SolverError(GraspOptError, RuntimeError):
    """A solver crashed or returned something that is not a usable answer.

    Attributes
    ----------
    problem : object or None
        The problem that was being solved, for diagnosis.
    result : object or None
        The partial result, when the backend returned one.
    """

    def __init__(self, message: str, problem: object = None, result: object = None) -> None:
        super().__init__(message)
        self.problem = problem
        self.result = result


class MethodError(GraspOptError):
    """A method cannot handle this input (the message names one that can)."""


class KinematicsError(GraspOptError):
    """A kinematic request cannot be met (for example no IK solution exists)."""


class PlanningError(GraspOptError):
    """No certified collision-free path was found, or the request is invalid."""


class ReportNotLiveError(InvalidInputError, AttributeError):
    """A typed result (the context, the state, ...) was asked of a report read back from
    JSON, which holds none: use its JSON parts, or a report of this session."""


class GraspOptWarning(UserWarning):
    """Root of every warning issued by graspopt."""


class AccuracyWarning(GraspOptWarning):
    """A result is usable but less accurate than requested."""


class UnboundedForcesWarning(GraspOptWarning):
    """The limits do not bound the contact forces (no hand and no ``f_max``, or
    ``f_max=inf`` with a finger pushing through its joint axis): an answer rests on
    forces that can grow without reaching any limit."""


class PhysicsWarning(GraspOptWarning):
    """The chosen grasp configuration is one physics may not follow: near a mechanism
    under torque control, a finger pushing through its joint axis, or a fingertip
    touching the object at a second place (issue 18)."""
