"""The force distributions the rank stage compares, one per hand configuration
(:class:`~graspopt.pipeline.stages.RankByForces`), and the ones it need not solve.

The rank stage asks every collision-free configuration of a candidate for the forces
that hold the task's first wrench and ranks them by their peak joint torque (N m). For
the locally prismatic (3-D) load with the MDH, every configuration's problem is the same
but for its ``torque`` rows (:func:`~graspopt.forces.problem.refill`): the equilibrium,
friction and force limits depend on the grasp and the limits alone. When the forces
``x0`` of the first configuration solved leave its torque rows slack (every joint at most
``1 - TORQUE_SLACK`` of ``tau_max``), ``x0`` is also the optimum of the problem without
torque rows; another configuration whose torque rows ``x0`` satisfies with the same slack
then has ``x0`` as its optimum too, and its peak torque is that of ``x0`` at its torque
map: a :class:`Deferred` stands for its forces, not solved. The stage solves the
configuration it chooses itself (:func:`settle`), so the forces it reports are the
solver's; the choice is kept only when no deferred torque lies within ``EDGE_MARGIN``
(relative) of the edge of the tie window the choice drew (torques within 1e-6 of the least
are tied) and a probe's own torque (the chosen one's, or one deferred) agrees with its
deferred one to half that: otherwise every configuration is solved (the answer of solving
them all). The deferred torques are the solver's answers up to its accuracy at a sharp
optimum (1e-11 relative on the bundled objects); at a flat one (where the interior
point's limit moves with the inactive rows: 6e-7 relative on star_5) the probe refuses.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..contacts import Grasp
from ..forces import ForceDistribution, distribute_forces
from ..forces.model import mdh_torque_map
from ..forces.model_memo import cached_model
from ..forces.problem import build, refill
from ..forces.spatial import METHODS_3D, build_prismatic_problem
from ..forces.task import is_spatial
from ..hand import MDH, IKSolution
from ..solvers import Status

if TYPE_CHECKING:  # annotations only (stages imports this module)
    from ..forces.model import ForceModel
    from .stages import Context

__all__ = ["Deferred", "RankMemo", "configuration_forces", "prismatic", "settle",
           "DECIDE_WITHOUT_SOLVE", "TORQUE_SLACK", "EDGE_MARGIN", "TIE"]

#: Whether the rank stage defers the configurations whose forces the first one's decide
#: (False: every configuration solved, as before).
DECIDE_WITHOUT_SOLVE = True
#: The slack (fraction of ``tau_max``) every joint keeps under ``x0`` for a deferral.
TORQUE_SLACK = 1e-3
#: How near (relative to the least torque, at least 1e-3 N m) to the tie window's edge a
#: deferred torque may lie before every configuration is solved.
EDGE_MARGIN = 1e-8
#: Peak torques within this fraction of the least (at least 1e-3 N m) are tied.
TIE = 1e-6


@dataclass(frozen=True, eq=False)
class Deferred:
    """A configuration's forces, not solved: the solved configuration's optimum ``x``
    (planar components ``(f_n, f_t)`` per contact, (2k,), N) is its optimum too.

    Attributes
    ----------
    torques : ndarray, shape (3,)
        The joint torques (N m) of ``x`` at this configuration.
    feasible : bool
        Always True (``x`` satisfies every row of its problem).
    """

    torques: np.ndarray
    feasible: bool = True


@dataclass
class RankMemo:
    """What one candidate's ranking found, kept for a second pass (every configuration
    solved, when a deferral is refused): each configuration's measures and solved forces
    (by the solution's ``id``) and the prismatic problems built (by labelling; any of them
    re-fills to the same problem)."""

    measures: dict = field(default_factory=dict)
    solved: dict = field(default_factory=dict)
    built: dict = field(default_factory=dict)


def prismatic(ctx: Context, g: Grasp, w: np.ndarray, s: IKSolution, built: dict,
              limits: dict) -> ForceDistribution:
    """:func:`~graspopt.forces.distribute_forces_prismatic` of ``g`` under the load ``w``
    (6,) (N, N m) at the configuration ``s``. The first configuration's problem is built;
    every other one re-fills the torque rows of one already built
    (:func:`~graspopt.forces.problem.refill`: the same problem as a fresh build), of its
    own labelling when there is one (``built``, by labelling, updated: the same sparse
    pattern, so the rows are written in place). The configuration's force model is
    :func:`~graspopt.forces.model_memo.cached_model`'s: kept for its conditioning and
    task check."""
    if not isinstance(ctx.hand, MDH):
        fp = build_prismatic_problem(g, w, ctx.hand, s, **limits)
    else:
        model = cached_model(g, ctx.hand, s, **limits)
        fp = (refill(built.get(s.labeling, next(iter(built.values()))), model) if built else
              build(model, w, dim=6, objective="squeeze", cone="soc",
                    method=METHODS_3D["squeeze"]))  # build_prismatic_problem's problem
    built.setdefault(s.labeling, fp)
    return fp.read(fp.prepare(ctx.solver).solve())


def _slack(model: ForceModel, tau: np.ndarray) -> bool:
    """Whether the torques ``tau`` (N m) leave every joint ``TORQUE_SLACK`` of the model's
    (finite, scalar) ``tau_max``."""
    t = model.limits.tau_max
    return bool(np.ndim(t) == 0 and np.isfinite(t) and t > 0
                and t - float(np.max(np.abs(tau))) >= TORQUE_SLACK * t)


def _free_optimum(ctx: Context, g: Grasp, s: IKSolution, d: ForceDistribution,
                  limits: dict) -> np.ndarray | None:
    """The planar components (2k,) of the solved ``d`` when its torque rows are slack (it
    is then the optimum without them), else None."""
    if type(ctx.hand) is not MDH or not d.feasible or d.status is not Status.OPTIMAL \
            or d.torques is None or not _slack(cached_model(g, ctx.hand, s, **limits),
                                               d.torques):
        return None
    x = np.asarray(d.solver_result.x, dtype=float)
    return x[: 3 * g.k].reshape(g.k, 3)[:, :2].reshape(-1)  # read_components' planar x


def configuration_forces(ctx: Context, g: Grasp, w: np.ndarray, sols: Sequence[IKSolution],
                         method: str, limits: dict, shortcut: bool, memo: RankMemo) -> list:
    """``(solution, forces, peak torque in N m)`` of every configuration of ``sols`` that
    holds the load ``w`` (6,), in their order. With ``shortcut`` a configuration the first
    slack one decides is a :class:`Deferred` (see the module docstring); the prismatic
    problems and the forces solved are kept in ``memo`` (a second pass solves only the
    others)."""
    spatial = is_spatial(w)
    items: list = []
    x0 = model0 = None
    for s in sols:
        d = None
        if x0 is not None:  # the torque map force_model derives (its configuration's
            # own model is derived only where it is measured or solved)
            tau = x0 @ mdh_torque_map(ctx.hand, s, model0.F).T  # ForceModel.torques
            d = Deferred(tau) if _slack(model0, tau) else None
        if d is None and spatial:  # the load leaves the grasp plane: locally prismatic
            d = memo.solved.get(id(s))
            if d is None:
                d = memo.solved[id(s)] = prismatic(ctx, g, w, s, memo.built, limits)
            if shortcut and x0 is None:
                x0 = _free_optimum(ctx, g, s, d, limits)
                model0 = cached_model(g, ctx.hand, s, **limits)
        elif d is None:
            d = distribute_forces(g, w[[0, 1, 5]], hand=ctx.hand, ik=s, method=method,
                                  solver=ctx.solver, **limits)
        if d.feasible:
            items.append((s, d, float(np.max(np.abs(d.torques)))))
    return items


def settle(ctx: Context, g: Grasp, w: np.ndarray, ranked: list, best: tuple, memo: RankMemo,
           limits: dict) -> ForceDistribution | None:
    """The chosen configuration's own forces (solved when deferred), or None when a
    deferral may have changed the choice (then every configuration is to be solved).

    ``ranked``: the rank stage's ``(key, solution, forces, peak torque, measures)`` with
    ``key = (flagged, -quality, peak torque)``; ``best``: the one it chose; the probe's
    forces are kept in ``memo`` (a second pass does not solve it again). A deferred
    torque within ``EDGE_MARGIN`` of the tie window's edge refuses the choice; so does a
    probe whose own torque differs from its deferred one by more than half that: the
    chosen configuration when deferred, else the deferred one nearest the least torque
    (one solve: a flat optimum, whose point the torque rows' barrier moves, shows there)."""
    deferred = [r for r in ranked if isinstance(r[2], Deferred)]
    if not deferred:
        return best[2]
    head = min(r[0][:2] for r in ranked)
    low = min(r[0][2] for r in ranked if r[0][:2] == head)
    edge, margin = low + TIE * max(low, 1e-3), EDGE_MARGIN * max(low, 1e-3)
    if any(abs(r[3] - edge) <= margin for r in deferred):
        return None
    probe = best if isinstance(best[2], Deferred) else min(deferred,
                                                           key=lambda r: abs(r[3] - low))
    d = memo.solved[id(probe[1])] = prismatic(ctx, g, w, probe[1], memo.built, limits)
    if not d.feasible or abs(float(np.max(np.abs(d.torques))) - probe[3]) > margin / 2:
        return None
    return d if probe is best else best[2]
