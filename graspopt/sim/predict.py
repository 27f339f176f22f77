"""Predictions the simulation checks, from the grasp's linear maps (no MuJoCo needed).

With the joints torque-controlled at fixed torques ``tau``, the six
contact-force components ``x`` of a three-finger planar grasp are fixed by
the six equations ``G x = -s d`` (equilibrium with the load ``s d``) and
``T x = tau`` (joint torques), so ``x(s) = x_0 + s x_1`` is a line and the
grasp slips at the first ``s`` where a contact leaves its friction cone
(``|f_t| <= mu f_n``, exact in the plane): :func:`fixed_torque_scale`.

:func:`scale_lp` is the largest load with torques chosen for it (the LP
of :func:`graspopt.max_wrench_scale`, posed here with scipy's HiGHS so it
is an independent check) and returns the forces at the optimum, which the
scheduled-torque experiment applies. :func:`max_margin_squeeze` is the
internal force with the largest friction margin within the torque limits.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from ..errors import InvalidInputError

__all__ = ["cone_rows", "fixed_torque_scale", "max_margin_squeeze", "scale_lp"]


def cone_rows(mu: np.ndarray) -> np.ndarray:
    """``C x <= 0`` for every planar cone: rows ``-mu f_n +- f_t``, shape (2k, 2k)."""
    k = len(mu)
    C = np.zeros((2 * k, 2 * k))
    for j in range(k):
        C[2 * j, 2 * j], C[2 * j, 2 * j + 1] = -mu[j], 1.0
        C[2 * j + 1, 2 * j], C[2 * j + 1, 2 * j + 1] = -mu[j], -1.0
    return C


def fixed_torque_scale(model, tau: object, direction: object) -> tuple[float, np.ndarray]:
    """Largest load scale along ``direction`` (3,) held with the joint torques fixed.

    Returns ``(s, x0)``: ``s`` (``inf`` when never; 0 when even the unloaded
    forces ``x0`` leave a cone) and the forces at zero load (N), shape (6,).
    Needs a three-contact model with a hand (``model.T``).
    """
    if model.T is None or model.k != 3:
        raise InvalidInputError("the fixed-torque prediction needs a 3-contact grasp with "
                                "hand= and ik=")
    A = np.r_[model.G, model.T]
    d = np.asarray(direction, dtype=float)
    x0 = np.linalg.solve(A, np.r_[np.zeros(3), np.asarray(tau, dtype=float)])
    x1 = np.linalg.solve(A, np.r_[-d, np.zeros(3)])
    C = cone_rows(model.limits.mu)
    a, b = C @ x0, C @ x1  # a + s b <= 0
    if np.any(a > 1e-9 * max(1.0, np.abs(x0).max())):
        return 0.0, x0
    with np.errstate(divide="ignore"):
        cand = np.where(b > 0, -a / np.where(b > 0, b, 1.0), np.inf)
    return float(max(0.0, cand.min())), x0


def scale_lp(model, direction: object) -> tuple[float, np.ndarray | None]:
    """``max s`` with ``G x + s d = 0``, cones, normal bounds and ``|T x| <= tau_max``.

    Returns ``(s, x)`` (``(inf, None)`` when unbounded).
    """
    lim = model.limits
    n = 2 * model.k
    d = np.asarray(direction, dtype=float)
    A_eq = np.c_[model.G, d]
    rows, rhs = [np.c_[cone_rows(lim.mu), np.zeros(n)]], [np.zeros(n)]
    sel = np.zeros((model.k, n + 1))
    sel[np.arange(model.k), 2 * np.arange(model.k)] = 1.0
    rows.append(-sel)
    rhs.append(-np.full(model.k, lim.f_min))
    if np.isfinite(lim.f_max):
        rows.append(sel)
        rhs.append(np.full(model.k, lim.f_max))
    if model.T is not None and np.isfinite(lim.tau_max):
        Tz = np.c_[model.T, np.zeros(3)]
        rows += [Tz, -Tz]
        rhs += [np.full(3, lim.tau_max)] * 2
    c = np.zeros(n + 1)
    c[-1] = -1.0
    r = linprog(c, A_ub=np.vstack(rows), b_ub=np.concatenate(rhs), A_eq=A_eq,
                b_eq=np.zeros(3), bounds=[(None, None)] * n + [(0, None)], method="highs")
    if r.status == 3:
        return np.inf, None
    if r.status != 0:
        return 0.0, None
    return float(r.x[-1]), r.x[:n]


def max_margin_squeeze(model) -> np.ndarray:
    """Internal forces (``G x = 0``) maximising the smallest friction margin
    ``mu f_n - |f_t|`` within ``|T x| <= tau_max``, shape (6,) (N)."""
    lim = model.limits
    n = 2 * model.k
    C = np.c_[cone_rows(lim.mu), np.ones(n)]  # C x + m <= 0
    Tz = np.c_[model.T, np.zeros(3)]
    c = np.zeros(n + 1)
    c[-1] = -1.0
    r = linprog(c, A_ub=np.vstack([C, Tz, -Tz]),
                b_ub=np.r_[np.zeros(n), np.full(6, lim.tau_max)],
                A_eq=np.c_[model.G, np.zeros(3)], b_eq=np.zeros(3),
                bounds=[(None, None)] * n + [(None, None)], method="highs")
    if r.status != 0:
        raise InvalidInputError("no internal force within the torque limits: the grasp "
                                "cannot squeeze")
    return r.x[:n]
