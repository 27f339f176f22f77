"""How much a grasp's capacity changes when its contacts move a little.

A real hand places its fingertips to about a millimetre, and under load the
object rolls on them by what the contact compliance allows, so a capacity is
only as useful as it is steady over such a move. The measure here is the
largest relative change of the capacity
(:func:`graspopt.withstand.robust.capacities`, the largest load along a
direction, N per unit direction) when one contact is moved ``shift``
(default 1 mm) either way along the boundary, with the hand's IK re-solved
(the solution nearest the nominal one), per millimetre of the move:

.. math::

    S = \\max_{k, \\pm, d} \\frac{|c_{k\\pm}(d) / c(d) - 1|}{\\text{shift in mm}}

over the directions ``d`` whose nominal capacity is finite and positive.
``sensitive`` marks ``S >= SENSITIVE`` (10 % per mm: the capacity moves by more
than a 10 % error over a 1 mm placement error).

It is a robustness measure, not a flag of the pipeline: in MuJoCo, with the
hand placed exactly, physics follows steep grasps as well as flat ones
(``benchmarks/results/physics.md``: fig3_2a_arcs, 0.22 per mm, and the notched
square's first candidate, 0.17, slip within 5.1 % and 2.4 % of the prediction
with noslip and the per-load slip detector; an earlier +30.6 % on the arcs was
the old detector catching a steady slide late). What a steep capacity costs is
margin against placement error, which robust quality
(:func:`graspopt.withstand.robust.robust_capacity`, contacts moved 3 mm) already
ranks on with ``run_pipeline(robust=True)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array, as_scalar
from ..contacts import Grasp
from ..geometry import Object2D
from ..hand import MDH, IKSolution
from .conditioning import default_normal_force_limit
from .robust import perturbed_capacities, perturbed_grasps

__all__ = ["Sensitivity", "contact_sensitivity", "SENSITIVE", "SENSITIVITY_SHIFT",
           "SENSITIVITY_SOLVER"]

#: Relative capacity change per millimetre of contact motion at which a grasp is flagged.
SENSITIVE = 0.10
#: How far (m) each contact is moved: a fingertip placement error of a millimetre.
SENSITIVITY_SHIFT = 1e-3
#: The backend of the capacity LPs when none is named: the dense active-set daqp (a core
#: dependency). Only the optimal value is used, which is unique, so the solver layer's
#: reason to keep LPs on clarabel (which optimal vertex) does not apply; daqp re-solves
#: these 7-variable LPs in a third less time.
SENSITIVITY_SOLVER = "daqp"


@dataclass(frozen=True)
class Sensitivity:
    """Relative capacity changes under contact moves.

    Attributes
    ----------
    per_mm : float
        The measure ``S``: the largest ``|c_moved / c - 1|`` per mm of the move
        (unitless per mm; ``inf`` when a move loses the grasp's IK or makes a finite
        capacity unbounded; 0 when no direction has a finite positive capacity).
    change : ndarray (P, m)
        ``|c_moved / c - 1|`` per perturbation (rows, ``labels``) and direction
        (``nan`` where the nominal capacity is 0 or infinite).
    labels : tuple of str
    nominal : ndarray (m,)
        The capacities (N per unit direction) of the grasp as given.
    shift : float
        The move (m).
    threshold : float
        The flag's threshold (per mm).
    """

    per_mm: float
    change: np.ndarray
    labels: tuple
    nominal: np.ndarray
    shift: float
    threshold: float = SENSITIVE

    @property
    def sensitive(self) -> bool:
        """``per_mm >= threshold``."""
        return bool(self.per_mm >= self.threshold)

    @property
    def worst(self) -> tuple[str, int]:
        """(the perturbation, the direction index) of the largest change; changes within
        1e-9 (relative) of it are ties, and the first (perturbation, then direction)
        wins, so a symmetric grasp's answer does not hang on rounding."""
        if self.change.size == 0 or np.isnan(self.change).all():
            return "", -1
        c = np.where(np.isnan(self.change), -1.0, self.change)
        top = float(c.max())
        tie = top - 1e-9 * abs(top) if np.isfinite(top) else top
        i, j = np.unravel_index(int(np.flatnonzero(c.ravel() >= tie)[0]), c.shape)
        return self.labels[i], int(j)

    @property
    def message(self) -> str:
        label, d = self.worst
        head = (f"capacity sensitive to the contact positions ({self.per_mm:.3g} per mm "
                f">= {self.threshold:g}" if self.sensitive else
                f"capacity steady in the contact positions ({self.per_mm:.3g} per mm "
                f"< {self.threshold:g}")
        where = f"; worst: {label}, direction {d}" if label else ""
        tail = ("): a placement error of a millimetre changes what the grasp holds by "
                f"more than {100 * self.threshold:g} %" if self.sensitive else ")")
        return head + where + tail


def contact_sensitivity(obj: Object2D, grasp: Grasp, hand: MDH, ik: IKSolution,
                        directions: object, shift: float = SENSITIVITY_SHIFT,
                        threshold: float = SENSITIVE, f_max: float | None = None,
                        solver: str | None = None) -> Sensitivity:
    """The :class:`Sensitivity` of ``grasp`` held at ``ik`` along ``directions``.

    Parameters
    ----------
    obj : Object2D
        The object whose boundary the contacts move along.
    grasp : Grasp
    hand : MDH
    ik : IKSolution
        The configuration; each moved grasp is held at the IK solution of the same
        labelling nearest it.
    directions : array_like, shape (m, 3)
        Load directions ``(fx, fy, mz)`` (N, N, N m per unit), as for
        :func:`~graspopt.withstand.robust.capacities`.
    shift : float
        How far (m, > 0) each contact is moved, either way (default 1 mm).
    threshold : float
        The flag's threshold (per mm, > 0; default :data:`SENSITIVE`).
    f_max : float, optional
        Normal-force limit (N); default the hand's
        (:func:`~graspopt.withstand.conditioning.default_normal_force_limit`).
    solver : str, optional
        Backend for the capacity LPs (default :data:`SENSITIVITY_SOLVER`).
    """
    D = as_array("directions (fx, fy, mz)", directions, (None, 3), allow_vector=True)
    shift = as_scalar("shift", shift, low=0.0, strict_low=True, unit="m")
    threshold = as_scalar("threshold", threshold, low=0.0, strict_low=True)
    fmax = default_normal_force_limit(hand) if f_max is None else \
        as_scalar("f_max", f_max, low=0.0, strict_low=True, unit="N")
    solver = SENSITIVITY_SOLVER if solver is None else solver
    pairs = perturbed_grasps(obj, grasp, shift, 0.0, (0.0, 0.0, 0.0))
    nominal, P = perturbed_capacities(grasp, pairs, D, hand, ik, solver, fmax)
    labels = tuple(label for label, _ in pairs)
    ok = np.isfinite(nominal) & (nominal > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(np.isfinite(P), np.abs(P / nominal - 1.0), np.inf)
    change = np.where(ok, rel, np.nan)
    worst = float(np.max(change[:, ok])) if ok.any() and len(P) else 0.0
    return Sensitivity(per_mm=worst / (shift * 1e3), change=change, labels=labels,
                       nominal=nominal, shift=shift, threshold=threshold)
