"""Contact models, wrench bases and the grasp matrix (planar and 3-D)."""

from .grasp import MODELS, Grasp
from .spatial import (
    MODELS_3D,
    contact_frames,
    grasp_matrix_3d,
    pyramid_edges,
    wrench_generators_3d,
)

__all__ = ["MODELS", "MODELS_3D", "Grasp", "contact_frames", "grasp_matrix_3d",
           "pyramid_edges", "wrench_generators_3d"]
