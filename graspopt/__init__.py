"""graspopt: optimisation-centric grasp analysis for the Modular Dextrous Hand.

The public names (``__all__``) are imported on first use (PEP 562): ``import
graspopt`` itself imports neither numba nor the kernels, so the ``graspopt``
command can choose how to run them (:mod:`graspopt._jit`) before any is
imported, and a plain install never imports MuJoCo. ``go.X``, ``from graspopt
import X``, ``dir(graspopt)`` and the subpackages (``go.mic``, ...) work as with
eager imports.
"""

from __future__ import annotations

import importlib
import importlib.util

__version__ = "0.1.0"

#: public name -> the module it lives in
_LAZY = {
    "GraspScores": ".batch",
    "score_grasps": ".batch",
    "ClosureResult": ".closure",
    "ferrari_canny": ".closure",
    "force_closure": ".closure",
    "form_closure": ".closure",
    "select_grasp": ".closure",
    "GraspPlane": ".closure.plane",
    "select_grasp_plane": ".closure.plane",
    "Grasp": ".contacts",
    "AccuracyWarning": ".errors",
    "GraspOptError": ".errors",
    "GraspOptWarning": ".errors",
    "InvalidInputError": ".errors",
    "InvalidObjectError": ".errors",
    "InvalidProblemError": ".errors",
    "KinematicsError": ".errors",
    "MethodError": ".errors",
    "PhysicsWarning": ".errors",
    "PlanningError": ".errors",
    "SolverError": ".errors",
    "SolverNotFoundError": ".errors",
    "UnboundedForcesWarning": ".errors",
    "ForceDistribution": ".forces",
    "distribute_forces": ".forces",
    "Object2D": ".geometry",
    "as_object": ".geometry",
    "Object3D": ".geometry.mesh",
    "as_mesh": ".geometry.mesh",
    "MDH": ".hand",
    "Hand": ".hand",
    "load_hand": ".hand",
    "IKSolution": ".hand",
    "solve_ik": ".hand",
    "Contact": ".mic",
    "InscribedCircle": ".mic",
    "maximal_inscribed_circle": ".mic",
    "maximal_inscribed_circles": ".mic",
    "GraspReport": ".pipeline",
    "run_pipeline": ".pipeline",
    "MeshGraspReport": ".pipeline",
    "grasp_mesh": ".pipeline",
    "run_pipeline_3d": ".pipeline",
    "Path": ".planning",
    "plan_path": ".planning",
    "plan_paths": ".planning",
    "self_collision_clearance": ".planning",
    "WrenchSet": ".withstand",
    "max_wrench_scale": ".withstand",
    "withstands": ".withstand",
    "wrench_set": ".withstand",
    "simulate": ".sim.simulate",
    "SimReport": ".sim.simulate",
    "simulate_hand": ".sim.hand_run",
    "HandSimReport": ".sim.hand_run",
}


def __getattr__(name: str):
    mod = _LAZY.get(name)
    if mod is not None:
        value = getattr(importlib.import_module(mod, __name__), name)
        globals()[name] = value
        return value
    if not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
        return importlib.import_module(f"{__name__}.{name}")  # a subpackage: go.mic, ...
    raise AttributeError(f"module 'graspopt' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY) | set(__all__))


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
    "plan_paths",
    "self_collision_clearance",
    "WrenchSet",
    "max_wrench_scale",
    "withstands",
    "wrench_set",
    "simulate",
    "SimReport",
    "simulate_hand",
    "HandSimReport",
    "ForceDistribution",
    "distribute_forces",
    "ClosureResult",
    "ferrari_canny",
    "force_closure",
    "form_closure",
    "select_grasp",
    "MDH",
    "Hand",
    "load_hand",
    "Grasp",
    "IKSolution",
    "solve_ik",
    "Contact",
    "InscribedCircle",
    "Object2D",
    "as_object",
    "maximal_inscribed_circle",
    "maximal_inscribed_circles",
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
