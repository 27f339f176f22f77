"""The thesis's grasp-force solve (section 4.1.3.3): the reference baseline.

Six unknowns, the Cartesian forces ``f_1, f_2, f_3`` the fingers apply,
and six linear equations for an external wrench ``w = (f_p, n_p)``:

1. ``sum f_i = -f_p`` (2 rows) and ``sum p_i x f_i = -n_p`` (1 row):
   the contact forces balance the wrench (moments about the object origin);
2. ``sum (f_i . t_i) t_i = 0`` (2 rows): tangential components exert no net
   force;
3. ``sum f_i . n_i = M`` (1 row): the total normal force is prescribed.

``M`` starts at ``3 |f_p| + |n_c| / (mu r)`` (eq. 4.24, from the bound of
eq. 4.25: friction resists at most ``mu r M`` of torque; ``n_c`` the moment
about the grasp's centre, ``r`` the contacts' mean distance to it) and is
iterated: lowered when a joint torque exceeds ``tau_max``, raised when a
force leaves its friction cone or a normal component is not positive; the
iteration gives up, with the reason, when the two demands cross or after
``max_iter`` steps. The solution is affine in M, so a batch of wrenches and
M values is one matrix product.
"""

from __future__ import annotations

import numpy as np

from .._validate import as_count, as_scalar
from ..contacts import Grasp
from ..errors import InvalidInputError
from ..hand import MDH, IKSolution
from ..solvers import Status
from .model import force_model
from .problem import check_wrench
from .result import ForceDistribution, describe

__all__ = ["thesis_matrix", "thesis_solve_batch", "thesis_forces", "initial_squeeze"]

#: The 6x6 system counts as singular below this relative determinant.
SINGULAR_TOL = 1e-12
#: The squeeze starts at least this far (N) above three times f_min.
M_FLOOR = 1e-9


def thesis_matrix(grasp: Grasp, center: object = (0.0, 0.0)) -> np.ndarray:
    """The 6x6 matrix of the three-contact system (rows as in the module docstring), its
    moment row about ``center`` (m; default the object origin)."""
    if grasp.k != 3:
        raise InvalidInputError(f"the thesis's solve is for three contacts, got {grasp.k}")
    p, n, t = grasp.points - np.asarray(center, dtype=float), grasp.normals, grasp.tangents
    A = np.zeros((6, 6))
    for i in range(3):
        c = slice(2 * i, 2 * i + 2)
        A[0:2, c] = np.eye(2)
        A[2, c] = [-p[i, 1], p[i, 0]]
        A[3:5, c] = np.outer(t[i], t[i])
        A[5, c] = n[i]
    return A


def thesis_solve_batch(A: np.ndarray, wrenches: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Cartesian forces (..., 3, 2) for wrenches (..., 3) and squeezes M (...).

    ``A`` is (6, 6) or batched (..., 6, 6).
    """
    w = np.asarray(wrenches, dtype=float)
    b = np.zeros(w.shape[:-1] + (6,))
    b[..., :3] = -w
    b[..., 5] = M
    f = np.linalg.solve(A, b[..., None])[..., 0]
    return f.reshape(*f.shape[:-1], 3, 2)


def initial_squeeze(grasp: Grasp, wrench: np.ndarray, mu: float,
                    about: object = (0.0, 0.0)) -> float:
    """Eq. 4.24: ``M0 = 3 |f_p| + |n_c| / (mu r)`` (N), for ``wrench`` (N, N, N m) about
    the point ``about`` (m; default the object origin)."""
    c = grasp.origin
    w = np.asarray(wrench, dtype=float)
    d = c - np.asarray(about, dtype=float)  # small when the wrench is about a nearby point
    n_c = w[2] - (d[0] * w[1] - d[1] * w[0])
    r = float(np.mean(np.linalg.norm(grasp.points - c, axis=1)))
    return 3.0 * float(np.hypot(w[0], w[1])) + abs(n_c) / (mu * r)


# size: the thesis's algorithm transcribed step by step (the baseline)
def thesis_forces(grasp: Grasp, wrench: object, hand: MDH | None = None,
                  ik: IKSolution | None = None, mu: object = None, f_min: float = 0.0,
                  f_max: float | None = None, tau_max: float | None = None,
                  M0: float | None = None, max_iter: int = 100, step: float = 1.25
                  ) -> ForceDistribution:
    """The thesis's 6x6 solve with its M iteration; see the module docstring."""
    # one loop with the three exits of the published iteration (held, crossed demands,
    # reversal): kept together so it reads as the thesis's section 4.1.3.3
    w = check_wrench(wrench, 3)
    M0 = None if M0 is None else as_scalar("M0", M0, low=0.0, strict_low=True, unit="N")
    step = as_scalar("step", step, low=1.0, strict_low=True)
    max_iter = as_count("max_iter", max_iter, low=1)
    model = force_model(grasp, hand, ik, mu=mu, f_min=f_min, f_max=f_max, tau_max=tau_max)
    lim = model.limits
    mu_min = float(lim.mu.min())
    if mu_min <= 0:
        raise InvalidInputError("the thesis's solve needs friction (mu > 0)")
    # moments about the contacts' centroid: the same equations, well scaled anywhere
    A = thesis_matrix(grasp, model.center)
    w_local = model.to_local(w)
    if abs(np.linalg.det(A)) < SINGULAR_TOL * np.abs(A).max() ** 6:
        return describe(model, None, False, Status.NOT_SOLVED, float("nan"), "thesis",
                        "the 6x6 system is singular for this grasp")
    M = initial_squeeze(grasp, w_local, mu_min, model.center) if M0 is None else float(M0)
    M = max(M, 3 * lim.f_min + M_FLOOR)
    n, t = grasp.normals, grasp.tangents
    history = []
    last = 0
    x = None
    for _ in range(max_iter):
        f = thesis_solve_batch(A, w_local, M)
        x = np.stack([(f * n).sum(1), (f * t).sum(1)], axis=1).reshape(-1)
        fn, ft = x[0::2], x[1::2]
        tau = model.torques(x)
        over_t = tau is not None and bool(np.any(np.abs(tau) > lim.tau_max))
        over_f = bool(np.any(fn > lim.f_max))
        cone = bool(np.any(np.abs(ft) > lim.mu * fn)) or bool(np.any(fn <= lim.f_min))
        history.append((M, over_t or over_f, cone))
        if not (over_t or over_f or cone):
            return describe(model, x, True, Status.OPTIMAL, M, "thesis", f"M = {M:.4g} N",
                            history, {"M": M, "iterations": len(history)})
        if (over_t or over_f) and cone:
            why = "a force leaves its friction cone while a joint torque or force limit is "
            why += "exceeded: no M satisfies both"
            break
        direction = -1 if (over_t or over_f) else 1
        if last and direction != last:
            why = ("the M iteration reversed: the squeeze that keeps the forces in their "
                   "cones exceeds the torque limits")
            break
        last = direction
        M = M * step if direction > 0 else M / step
    else:
        why = f"no admissible M within {max_iter} steps"
    return describe(model, x, False, Status.NOT_SOLVED, M, "thesis", why, history,
                    {"M": M, "iterations": len(history)})
