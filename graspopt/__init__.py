"""graspopt: optimisation-centric grasp analysis for the Modular Dextrous Hand."""

from . import solvers
from .errors import (
    AccuracyWarning,
    GraspOptError,
    GraspOptWarning,
    InvalidInputError,
    InvalidObjectError,
    InvalidProblemError,
    KinematicsError,
    PlanningError,
    SolverError,
    SolverNotFoundError,
)

__version__ = "0.1.0"

__all__ = [
    "AccuracyWarning",
    "GraspOptError",
    "GraspOptWarning",
    "InvalidInputError",
    "InvalidObjectError",
    "InvalidProblemError",
    "KinematicsError",
    "PlanningError",
    "SolverError",
    "SolverNotFoundError",
    "solvers",
]
