"""graspopt: optimisation-centric grasp analysis for the Modular Dextrous Hand."""

from . import solvers
from .batch import GraspScores, score_grasps
from .closure import ClosureResult, ferrari_canny, force_closure, form_closure, select_grasp
from .closure.plane import GraspPlane, select_grasp_plane
from .contacts import Grasp
from .errors import (
    AccuracyWarning,
    GraspOptError,
    GraspOptWarning,
    InvalidInputError,
    InvalidObjectError,
    InvalidProblemError,
    KinematicsError,
    MethodError,
    PhysicsWarning,
    PlanningError,
    SolverError,
    SolverNotFoundError,
    UnboundedForcesWarning,
)
from .forces import ForceDistribution, distribute_forces
from .geometry import Object2D, as_object
from .geometry.mesh import Object3D, as_mesh
from .hand import MDH, IKSolution, solve_ik
from .mic import Contact, InscribedCircle, maximal_inscribed_circle
from .pipeline import GraspReport, run_pipeline
from .pipeline3d import MeshGraspReport, grasp_mesh, run_pipeline_3d
from .planning import Path, plan_path, self_collision_clearance
from .withstand import WrenchSet, max_wrench_scale, withstands, wrench_set

__version__ = "0.1.0"


def __getattr__(name: str):  # lazy: a plain install never imports MuJoCo
    if name in ("simulate", "SimReport"):
        from .sim import simulate as _s

        return getattr(_s, name)
    raise AttributeError(f"module 'graspopt' has no attribute {name!r}")

__all__ = [
    "GraspScores",
    "score_grasps",
    "GraspPlane",
    "MeshGraspReport",
    "Object3D",
    "as_mesh",
    "grasp_mesh",
    "run_pipeline_3d",
    "select_grasp_plane",
    "GraspReport",
    "run_pipeline",
    "Path",
    "plan_path",
    "self_collision_clearance",
    "WrenchSet",
    "max_wrench_scale",
    "withstands",
    "wrench_set",
    "ForceDistribution",
    "distribute_forces",
    "ClosureResult",
    "ferrari_canny",
    "force_closure",
    "form_closure",
    "select_grasp",
    "MDH",
    "Grasp",
    "IKSolution",
    "solve_ik",
    "Contact",
    "InscribedCircle",
    "Object2D",
    "as_object",
    "maximal_inscribed_circle",
    "AccuracyWarning",
    "GraspOptError",
    "GraspOptWarning",
    "InvalidInputError",
    "InvalidObjectError",
    "InvalidProblemError",
    "KinematicsError",
    "MethodError",
    "PhysicsWarning",
    "PlanningError",
    "SolverError",
    "SolverNotFoundError",
    "UnboundedForcesWarning",
    "solvers",
]
