"""Grasp forces: the thesis's 6x6 solve (baseline), optimal distributions and the joint
torques to command with a safety factor."""

from .model import ForceModel, Limits, force_model
from .optimal import METHODS, ForceProblem, build_force_problem, distribute_forces
from .result import ForceDistribution
from .spatial import SpatialDistribution, build_spatial_problem, distribute_forces_3d
from .stability import TaskCheck, check_task
from .task import DEFAULT_TASK, Task, load_task, planar, prism_inertia, task_wrenches
from .thesis import initial_squeeze, thesis_forces, thesis_matrix, thesis_solve_batch
from .torques import DEFAULT_SAFETY, TaskTorques, task_torques

__all__ = [
    "DEFAULT_SAFETY",
    "DEFAULT_TASK",
    "TaskTorques",
    "task_torques",
    "load_task",
    "SpatialDistribution",
    "Task",
    "TaskCheck",
    "build_spatial_problem",
    "check_task",
    "distribute_forces_3d",
    "planar",
    "prism_inertia",
    "task_wrenches",
    "METHODS",
    "ForceDistribution",
    "ForceModel",
    "ForceProblem",
    "Limits",
    "build_force_problem",
    "distribute_forces",
    "force_model",
    "initial_squeeze",
    "thesis_forces",
    "thesis_matrix",
    "thesis_solve_batch",
]
