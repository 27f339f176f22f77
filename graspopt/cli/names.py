"""The choices of the command's options, read from the layers' registries.

The parser is built after the command chose how its kernels run
(:func:`graspopt.cli.warm.choose`), so reading a registry here may import its
layer. Each function returns the names in the order ``--help`` lists them.
"""

from __future__ import annotations

__all__ = ["force_methods", "mic_methods", "planners", "metrics", "grasp_safety",
           "DEFAULT_METRIC", "FORCE_KINDS"]

#: the problem kind each planar force method solves (``thesis``: none, a closed form);
#: tests/test_cli_solvers.py checks it against the problems the force layer builds
FORCE_KINDS = {"qp": "qp", "lp": "lp", "socp": "socp", "margin": "lp", "thesis": None}

#: the command's path metric (the library's :func:`graspopt.plan_path` defaults to
#: ``"euclidean"``; the command plans for time)
DEFAULT_METRIC = "time"


def force_methods() -> tuple[str, ...]:
    """``--method`` of ``grasp`` and ``forces``: :data:`graspopt.forces.optimal.METHODS`."""
    from ..forces.optimal import METHODS

    return tuple(METHODS)


def mic_methods() -> tuple[str, ...]:
    """``mic --method``: :data:`graspopt.mic.METHODS`."""
    from ..mic import METHODS

    return tuple(METHODS)


def planners() -> tuple[str, ...]:
    """``--planner``: :data:`graspopt.planning.PLANNERS` (``"best"`` is ``method=None``)."""
    from ..planning import PLANNERS

    return tuple(PLANNERS)


def metrics() -> tuple[str, ...]:
    """``--metric``: :data:`graspopt.planning.settings.METRICS`, the command's default first."""
    from ..planning.settings import METRICS

    return (DEFAULT_METRIC, *(m for m in METRICS if m != DEFAULT_METRIC))


def grasp_safety() -> float:
    """``grasp --safety``'s default: :data:`graspopt.forces.torques.DEFAULT_SAFETY`."""
    from ..forces.torques import DEFAULT_SAFETY

    return DEFAULT_SAFETY
