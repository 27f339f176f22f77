"""The planners' settings: one frozen, validated object, every schedule named.

:class:`PlannerSettings` is what :func:`graspopt.plan_path` builds from its
keyword arguments and hands to a planner strategy (:mod:`.planners`); a
caller may build one and reuse it. Nothing here is mutable and nothing is
module state.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidInputError

__all__ = ["METRICS", "Schedule", "PlannerSettings", "DEFAULT_TOL"]

METRICS = ("euclidean", "time")
#: Default ``tol`` per metric: the proven length ratio the default planner stops at.
DEFAULT_TOL = {"euclidean": 0.05, "time": 0.02}


@dataclass(frozen=True)
class Schedule:
    """One run of sequential convex programming (:func:`.optimize.optimize_path`).

    Attributes
    ----------
    n : int
        Segments of the resampled waypoint chain.
    iters : int
        Largest number of convex steps.
    rho : float
        Initial trust region (rad, L-infinity).
    """

    n: int
    iters: int
    rho: float


def _number(name: str, v: object) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"{name} must be a real number, got {v!r:.60}")
    v = float(v)
    if not np.isfinite(v):
        raise InvalidInputError(f"{name} must be finite, got {v!r}")
    return v


@dataclass(frozen=True)
class PlannerSettings:
    """What a planner may do, and how hard it tries.

    Parameters
    ----------
    metric : {"euclidean", "time"}
        What the planner shortens.
    tau0, tau1 : float
        Paddings of the obstacles ``O'`` and ``O''`` (m), ``margin < tau0 < tau1``.
    margin : float
        Clearance (m) every returned segment is proven to keep, ``>= 0``.
    tol : float or None
        The default planner stops once the length is proven within ``1 + tol`` of the
        optimum; None is :data:`DEFAULT_TOL` of the metric.
    optimize : bool
        ``"shortcut"`` planner: polish by sequential convex programming.
    polish_rounds : int
        Default planner: most rounds of bisection, coordinate descent and shortcuts.
    polish_min_gain : float
        ... stopping when a round shortens the path by less than this fraction.
    polish_scp : Schedule
        Default planner, time metric, not proven within ``tol``: the SCP run.
    seed_lattice : int
        Side of the 26-neighbour lattice roadmap that seeds that SCP.
    shortcut_scp : tuple of Schedule
        ``"shortcut"`` planner: the SCP runs (the better certified result is kept).
    neighbours : int
        Roadmap nodes each of start and goal tries to connect to.
    """

    metric: str = "euclidean"
    tau0: float = 1e-3
    tau1: float = 2e-3
    margin: float = 1e-4
    tol: float | None = None
    optimize: bool = True
    polish_rounds: int = 3
    polish_min_gain: float = 0.01
    polish_scp: Schedule = field(default_factory=lambda: Schedule(64, 40, 0.3))
    seed_lattice: int = 24
    shortcut_scp: tuple = (Schedule(64, 60, 0.3), Schedule(96, 40, 0.5))
    neighbours: int = 16

    def __post_init__(self) -> None:
        if not isinstance(self.metric, str) or self.metric not in METRICS:
            raise InvalidInputError(f"metric must be one of {METRICS}, got {self.metric!r:.60}")
        for name in ("tau0", "tau1", "margin"):
            object.__setattr__(self, name, _number(name, getattr(self, name)))
        if self.margin < 0:
            raise InvalidInputError(f"margin must be >= 0 (m), got {self.margin!r}")
        if not self.margin < self.tau0 < self.tau1:
            raise InvalidInputError(f"need 0 <= margin < tau0 < tau1 (m), got margin="
                                    f"{self.margin!r}, tau0={self.tau0!r}, tau1={self.tau1!r}")
        tol = DEFAULT_TOL[self.metric] if self.tol is None else _number("tol", self.tol)
        if tol < 0:
            raise InvalidInputError(f"tol must be >= 0, got {tol!r}")
        object.__setattr__(self, "tol", tol)
        if not isinstance(self.optimize, (bool, np.bool_)):
            raise InvalidInputError(f"optimize must be True or False, got {self.optimize!r:.60}")
        for name in ("polish_rounds", "seed_lattice", "neighbours"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise InvalidInputError(f"{name} must be a positive integer, got {v!r:.60}")
