"""Form and force closure as LPs, quality measures, and MIC grasp synthesis."""

from .batch import closure_batch
from .closure import (
    CLOSURE_TOL,
    ClosureResult,
    build_closure_lp,
    closure_from_wrenches,
    force_closure,
    form_closure,
)
from .quality import ferrari_canny, wrench_space_points
from .select import select_grasp

__all__ = [
    "CLOSURE_TOL",
    "ClosureResult",
    "build_closure_lp",
    "closure_batch",
    "closure_from_wrenches",
    "ferrari_canny",
    "force_closure",
    "form_closure",
    "select_grasp",
    "wrench_space_points",
]
