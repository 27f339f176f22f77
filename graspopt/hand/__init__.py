"""The Modular Dextrous Hand: model, kinematics, inverse kinematics, clearance."""

from .ik import IKSolution, fingertip_targets, solve_ik
from .mdh import INCH, MDH
from .triangle import TriangleSolutions, solve_triangles

__all__ = ["INCH", "MDH", "IKSolution", "TriangleSolutions", "fingertip_targets", "solve_ik",
           "solve_triangles"]
