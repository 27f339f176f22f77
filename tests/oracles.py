"""Independent oracles for property tests, and the one rule that says where they decide.

A random draw can land a hair from a degenerate case (normals 1e-12 apart, a wrench set
within 1e-8 of spanning only a plane). There the package's answer and an independent
reference are both right to their own tolerances and may still disagree, so neither is a
reference. Property tests do not patch such draws one at a time: they ask the oracle here,
which returns ``None`` ("undecidable") inside one band around every degeneracy, set from
the code's documented tolerances (``graspopt.closure.CLOSURE_TOL`` = 1e-7 on the margin;
rank decided at 1e-10 to 1e-9 of the largest entry by ``force_closure`` and
``closure_batch``) with a factor of ten to spare, and an independent verdict everywhere
else. Nothing here imports the code it checks: the wrenches are written from the contact
model, the LP is scipy's HiGHS.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

#: the smallest singular value, relative to the largest, below which the rank is not
#: decided (the package decides it between 1e-10 and 1e-9 relative; HiGHS at 1e-7)
RANK_BAND = 1e-6
#: |d*| below this is "on the boundary" of closure (CLOSURE_TOL = 1e-7, HiGHS 1e-7)
MARGIN_BAND = 1e-6
#: |d*| above this needs multipliers that large: wrenches a hair from dependent, where
#: agreement to 1e-8 is luck (a random run found normals 1e-7 apart, d* = -1.8e7)
MARGIN_CAP = 1e3


def generators(points, normals, mu, model, origin, torque_scale) -> np.ndarray:
    """Primitive wrenches ``(3, g)`` written from the contact model (edges of each cone)."""
    cols = []
    for p, n, m in zip(points, normals, np.broadcast_to(mu, len(points)), strict=True):
        n = np.asarray(n, float) / np.hypot(*n)
        t = np.array([-n[1], n[0]])
        dirs = [n] if model == "frictionless" else [n + m * t, n - m * t]
        for f in dirs:
            r = np.asarray(p, float) - origin
            cols.append([f[0], f[1], (r[0] * f[1] - r[1] * f[0]) / torque_scale])
    return np.array(cols).T


def lp_margin(W: np.ndarray) -> float:
    """``d*`` of max d s.t. W lam = 0, sum lam = 1, lam_i >= d, d <= 1 (scipy HiGHS)."""
    g = W.shape[1]
    c = np.r_[np.zeros(g), -1.0]
    A_eq = np.vstack([np.c_[W, np.zeros(3)], np.r_[np.ones(g), 0.0]])
    b_eq = np.r_[np.zeros(3), 1.0]
    A_ub = np.c_[-np.eye(g), np.ones(g)]
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(g), A_eq=A_eq, b_eq=b_eq,
                  bounds=[(None, None)] * g + [(None, 1.0)], method="highs")
    if res.status == 2:
        return -np.inf
    assert res.status == 0, res.message
    return -res.fun


def closure_oracle(W: object, tol: float = 0.0) -> tuple[bool | None, float, int]:
    """An independent verdict on closure of the wrench columns of ``W`` ``(3, g)``.

    Returns
    -------
    verdict : bool or None
        ``True`` iff the columns positively span R^3 with ``d* > tol``; ``None`` inside
        the undecidable band (rank or margin within the bands above).
    d : float
        The reference LP's ``d*`` (``-inf`` where infeasible).
    rank : int
        The numerical rank at ``RANK_BAND`` relative to the largest singular value.
    """
    W = np.asarray(W, dtype=float)
    sv = np.linalg.svd(W, compute_uv=False)
    rel = sv / sv[0] if sv[0] > 0 else np.zeros_like(sv)
    rank = int((rel >= RANK_BAND).sum())
    d = lp_margin(W)
    near_rank = bool(np.any((rel > 0) & (rel < RANK_BAND)))
    near_margin = np.isfinite(d) and not (MARGIN_BAND < abs(d - tol) and abs(d) < MARGIN_CAP)
    if near_rank or near_margin:
        return None, d, rank
    return bool(rank == 3 and d > tol), d, rank
