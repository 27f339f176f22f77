"""Contact models, wrench bases and the grasp matrix."""

from .grasp import MODELS, Grasp

__all__ = ["MODELS", "Grasp"]
