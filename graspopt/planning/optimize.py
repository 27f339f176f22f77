"""Path optimisation by sequential convex programming through the solver layer.

Waypoints ``W_0 = S, ..., W_N = G`` (rad) are the variables. Each step
solves, around the current waypoints, the convex problem

- ``metric="time"`` (an LP): ``min sum_s t_s`` with ``|W_{s+1,k} - W_{s,k}| <= t_s``,
- ``metric="euclidean"`` (an SOCP): ``min sum_s t_s`` with ``|W_{s+1} - W_s|_2 <= t_s``,

subject to the fingertip-pair (and object) clearances linearised at the
waypoints and at the segment midpoints, ``d + grad d . dW >= tau``, a trust
region ``|dW|_inf <= rho`` and the joint range. A step is kept when the true
clearances hold and the length drops, otherwise the trust region shrinks;
the iteration stops when the convex model predicts no decrease (or the trust
region falls below 1e-3 rad), and the best iterate whose segments are all
certified is returned.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..solvers import ConicProblem, solve
from .certify import certify_segments
from .cspace import CSpace
from .path import euclidean_length, linf_length

__all__ = ["optimize_path"]


def _cost(W, metric):
    return euclidean_length(W) if metric == "euclidean" else linf_length(W)


def _assemble(cs: CSpace, X: np.ndarray, metric: str, tau: float, rho: float):
    """The convex subproblem around waypoints X (n + 1, 3), as a ConicProblem.

    Variables: the interior waypoints (3 (n - 1), row-major) then one bound ``t_s``
    per segment; all rows are built as sparse triplets."""
    n = len(X) - 1
    m = n - 1
    nv = 3 * m + n
    lo, hi = cs.lower, cs.upper
    col = np.full((n + 1, 3), -1)
    col[1:-1] = np.arange(3 * m).reshape(m, 3)  # variable of each waypoint coordinate
    fixed = col < 0
    r, c, v, rhs = [], [], [], []
    nrow = 0

    def block(rows, cols, vals, b):
        nonlocal nrow
        keep = cols >= 0
        r.append(rows[keep] + nrow)
        c.append(cols[keep])
        v.append(vals[keep])
        rhs.append(b)
        nrow += len(b)

    seg = np.arange(n)
    socs = []
    if metric == "time":
        # sign (X_b,k - X_a,k) - t_s <= 0, fixed ends on the right-hand side
        for sign in (1.0, -1.0):
            rows = np.arange(3 * n).reshape(n, 3)
            cb, ca = col[1:], col[:-1]
            const = sign * (np.where(fixed[1:], X[1:], 0) - np.where(fixed[:-1], X[:-1], 0))
            block(np.concatenate([rows.ravel(), rows.ravel(), rows.ravel()]),
                  np.concatenate([cb.ravel(), ca.ravel(), np.repeat(3 * m + seg, 3)]),
                  np.concatenate([np.full(3 * n, sign), np.full(3 * n, -sign),
                                  np.full(3 * n, -1.0)]), -const.ravel())
    # linearised clearances d + g . dW >= tau at interior points and midpoints
    act = 4 * tau + 2 * rho * 2 * cs.hand.crank_length
    dP, gP = cs.channel_terms(X[1:-1])
    pi, qi = np.nonzero(dP < act)
    g = gP[pi, qi]  # (k, 3)
    rows = np.repeat(np.arange(len(pi)), 3)
    block(rows, col[1 + pi].ravel(), -g.ravel(),
          dP[pi, qi] - tau - (g * X[1 + pi]).sum(1))
    dM, gM = cs.channel_terms(0.5 * (X[:-1] + X[1:]))
    si, qi = np.nonzero(dM < act)
    g = 0.5 * gM[si, qi]
    rows = np.repeat(np.arange(len(si)), 3)
    free_a, free_b = ~fixed[si], ~fixed[si + 1]
    const = dM[si, qi] - tau - (g * X[si] * free_a).sum(1) - (g * X[si + 1] * free_b).sum(1)
    block(np.concatenate([rows, rows]), np.concatenate([col[si].ravel(), col[si + 1].ravel()]),
          np.concatenate([-g.ravel(), -g.ravel()]), const)
    # trust region and joint range
    idx = np.arange(3 * m)
    Xi = X[1:-1].ravel()
    block(idx, idx, np.ones(3 * m), np.minimum(np.tile(hi, m), Xi + rho))
    block(idx, idx, -np.ones(3 * m), -np.maximum(np.tile(lo, m), Xi - rho))
    G = sp.csc_matrix((np.concatenate(v), (np.concatenate(r), np.concatenate(c))),
                      shape=(nrow, nv))
    if metric == "euclidean":
        for sgm in range(n):
            A = np.zeros((4, nv))
            bb = np.zeros(4)
            A[0, 3 * m + sgm] = -1.0
            for k in range(3):
                if not fixed[sgm + 1, k]:
                    A[1 + k, col[sgm + 1, k]] -= 1.0
                else:
                    bb[1 + k] += X[sgm + 1, k]
                if not fixed[sgm, k]:
                    A[1 + k, col[sgm, k]] += 1.0
                else:
                    bb[1 + k] -= X[sgm, k]
            socs.append((A, bb))
    q_obj = np.zeros(nv)
    q_obj[3 * m:] = 1.0
    return ConicProblem.from_blocks(q_obj, ineq=(G, np.concatenate(rhs)), soc=socs,
                                    name=f"path_{metric}")


def optimize_path(cs: CSpace, W, metric: str, tau: float, margin: float, n: int = 48,
                  iters: int = 15, rho: float = 0.4, solver: str | None = None):
    """Sequential convex optimisation of a certified path; returns certified waypoints."""
    W = np.asarray(W, float)
    best = W
    best_cost = _cost(W, metric)
    # resample to n + 1 points evenly along the path
    seg = np.linalg.norm(np.diff(W, axis=0), axis=1)
    s = np.r_[0, np.cumsum(seg)]
    q = np.linspace(0, s[-1], n + 1)
    X = np.stack([np.interp(q, s, W[:, k]) for k in range(3)], 1)
    cur_cost = _cost(X, metric)
    m = n - 1
    for _ in range(iters):
        res = solve(_assemble(cs, X, metric, tau, rho), solver=solver)
        if not res.found:
            rho *= 0.5
            if rho < 1e-3:
                break
            continue
        if res.objective >= cur_cost * (1 - 1e-7):
            break  # the model predicts no decrease: converged
        Xn = X.copy()
        # the joint range holds to the solver's tolerance: clip onto it exactly
        Xn[1:-1] = np.clip(res.x[: 3 * m].reshape(m, 3), cs.lower, cs.upper)
        mids_n = 0.5 * (Xn[:-1] + Xn[1:])
        ok = cs.clearance(Xn).min() > 0.5 * tau and cs.clearance(mids_n).min() > 0.25 * tau
        c = _cost(Xn, metric)
        if ok and c < cur_cost - 1e-9:
            X, cur_cost = Xn, c
            if certify_segments(cs, X[:-1], X[1:], margin).all() and c < best_cost:
                best, best_cost = X.copy(), c
        else:
            rho *= 0.5
            if rho < 1e-3:
                break
    return best
