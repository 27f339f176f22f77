"""The planners' settings: one frozen, validated object, every schedule named.

:class:`PlannerSettings` is what :func:`graspopt.plan_path` builds from its
keyword arguments and hands to a planner strategy (:mod:`.planners`); a
caller may build one and reuse it. Nothing here is mutable and nothing is
module state.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .._validate import as_choice, as_count, as_flag, as_scalar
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
        optimum, ``>= 0`` (0: never stop early, every round of the schedule is run);
        None is :data:`DEFAULT_TOL` of the metric.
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
        as_choice("metric", self.metric, METRICS)
        for name in ("tau0", "tau1"):
            object.__setattr__(self, name, as_scalar(name, getattr(self, name), unit="m"))
        object.__setattr__(self, "margin", as_scalar("margin", self.margin, low=0.0, unit="m"))
        if not self.margin < self.tau0 < self.tau1:
            raise InvalidInputError(f"need 0 <= margin < tau0 < tau1 (m), got margin="
                                    f"{self.margin!r}, tau0={self.tau0!r}, tau1={self.tau1!r}")
        tol = DEFAULT_TOL[self.metric] if self.tol is None else as_scalar("tol", self.tol,
                                                                           low=0.0)
        object.__setattr__(self, "tol", tol)
        object.__setattr__(self, "optimize", as_flag("optimize", self.optimize))
        for name in ("polish_rounds", "seed_lattice", "neighbours"):
            object.__setattr__(self, name, as_count(name, getattr(self, name), 1))
