"""Which perturbing wrenches a grasp withstands: per-wrench LPs and the whole set."""

from .queries import build_scale_problem, max_wrench_scale, withstands
from .wrench_set import WrenchSet, wrench_set

__all__ = ["WrenchSet", "build_scale_problem", "max_wrench_scale", "withstands", "wrench_set"]
