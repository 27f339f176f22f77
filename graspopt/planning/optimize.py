"""Path optimisation by sequential convex programming through the solver layer.

Waypoints ``W_0 = S, ..., W_N = G`` (rad) are the variables. Each step
solves, around the current waypoints, the convex problem

- ``metric="time"`` (an LP): ``min sum_s t_s`` with ``|W_{s+1,k} - W_{s,k}| <= t_s``,
- ``metric="euclidean"`` (an SOCP): ``min sum_s t_s`` with ``|W_{s+1} - W_s|_2 <= t_s``,

subject to the fingertip-pair (and object) clearances linearised at the
waypoints and at the segment midpoints, ``d + grad d . dW >= tau``, a trust
region ``|dW|_inf <= rho`` and the joint range. A step is kept when the true
clearances hold and the length drops, otherwise the trust region shrinks;
the best iterate whose segments are all certified is returned.
"""

from __future__ import annotations

import numpy as np

from ..solvers import ConicProblem, solve
from .certify import certify_segments
from .cspace import PAIRS, CSpace
from .path import euclidean_length, linf_length

__all__ = ["optimize_path"]


def _pair_terms(cs: CSpace, P: np.ndarray):
    """Clearance of each pair and its gradient at points P (m, 3): (m, 3), (m, 3, 3)."""
    h = cs.hand
    c = h.fingertip_centers(P)
    A = h.beta + P
    J = h.crank_length * np.stack([-np.sin(A), np.cos(A)], axis=-1)  # (m, 3, 2)
    d = np.zeros((len(P), len(PAIRS)))
    g = np.zeros((len(P), len(PAIRS), 3))
    for q, (i, j) in enumerate(PAIRS):
        diff = c[:, i] - c[:, j]
        nrm = np.maximum(np.linalg.norm(diff, axis=1), 1e-12)
        u = diff / nrm[:, None]
        d[:, q] = nrm - 2 * h.tip_radius
        g[:, q, i] = (u * J[:, i]).sum(1)
        g[:, q, j] = -(u * J[:, j]).sum(1)
    if cs.objects:
        oc = cs.object_clearance(P)
        og = np.zeros((len(P), 3, 3))
        eps = 1e-7
        for k in range(3):
            e = np.zeros(3)
            e[k] = eps
            og[:, k, k] = (cs.object_clearance(P + e)[:, k] - cs.object_clearance(P - e)[:, k]) \
                / (2 * eps)
        d = np.c_[d, oc]
        g = np.concatenate([g, og], axis=1)
    return d, g


def _cost(W, metric):
    return euclidean_length(W) if metric == "euclidean" else linf_length(W)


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
    lo, hi = cs.lower, cs.upper
    cur_cost = _cost(X, metric)
    for _ in range(iters):
        m = n - 1  # free interior points
        nv = 3 * m + n  # waypoints, then t_s per segment
        idx = lambda s_, k: 3 * (s_ - 1) + k  # noqa: E731  (s_ in 1..n-1)
        rows: list = []
        rhs: list = []

        def add(coef: dict, b: float, rows=rows, rhs=rhs, nv=nv):
            r = np.zeros(nv)
            for key, v in coef.items():
                r[key] += v
            rows.append(r)
            rhs.append(b)

        soc = []
        for sgm in range(n):
            a, b = sgm, sgm + 1
            tcol = 3 * m + sgm
            if metric == "time":
                for k in range(3):
                    for sign in (1.0, -1.0):
                        coef = {tcol: -1.0}
                        const = 0.0
                        if 1 <= b <= m:
                            coef[idx(b, k)] = coef.get(idx(b, k), 0) + sign
                        else:
                            const += sign * X[b, k]
                        if 1 <= a <= m:
                            coef[idx(a, k)] = coef.get(idx(a, k), 0) - sign
                        else:
                            const -= sign * X[a, k]
                        add(coef, -const)
            else:
                A = np.zeros((4, nv))
                bb = np.zeros(4)
                A[0, tcol] = -1.0
                for k in range(3):
                    if 1 <= b <= m:
                        A[1 + k, idx(b, k)] -= 1.0
                    else:
                        bb[1 + k] += X[b, k]
                    if 1 <= a <= m:
                        A[1 + k, idx(a, k)] += 1.0
                    else:
                        bb[1 + k] -= X[a, k]
                soc.append((A, bb))
        # linearised clearances at interior points and segment midpoints
        mids = 0.5 * (X[:-1] + X[1:])
        dP, gP = _pair_terms(cs, X[1:-1])
        dM, gM = _pair_terms(cs, mids)
        act = 4 * tau + 2 * rho * 2 * cs.hand.crank_length
        for s_ in range(1, n):
            for q_ in range(dP.shape[1]):
                if dP[s_ - 1, q_] < act:
                    g = gP[s_ - 1, q_]
                    coef = {idx(s_, k): -g[k] for k in range(3)}
                    add(coef, dP[s_ - 1, q_] - tau - g @ X[s_])
        for sgm in range(n):
            for q_ in range(dM.shape[1]):
                if dM[sgm, q_] < act:
                    g = 0.5 * gM[sgm, q_]
                    coef, const = {}, dM[sgm, q_] - tau
                    for pt in (sgm, sgm + 1):
                        if 1 <= pt <= m:
                            for k in range(3):
                                coef[idx(pt, k)] = coef.get(idx(pt, k), 0) - g[k]
                            const -= g @ X[pt]
                        else:
                            const += 0.0  # fixed end: its term is a constant of zero change
                    add(coef, const)
        # trust region and joint range
        for s_ in range(1, n):
            for k in range(3):
                add({idx(s_, k): 1.0}, min(hi[k], X[s_, k] + rho))
                add({idx(s_, k): -1.0}, -max(lo[k], X[s_, k] - rho))
        q_obj = np.zeros(nv)
        q_obj[3 * m:] = 1.0
        prob = ConicProblem.from_blocks(q_obj, ineq=(np.array(rows), np.array(rhs)), soc=soc,
                                        name=f"path_{metric}")
        res = solve(prob, solver=solver)
        if not res.found:
            rho *= 0.5
            if rho < 1e-3:
                break
            continue
        Xn = X.copy()
        Xn[1:-1] = res.x[: 3 * m].reshape(m, 3)
        mids_n = 0.5 * (Xn[:-1] + Xn[1:])
        ok = cs.clearance(Xn).min() > 0.5 * tau and cs.clearance(mids_n).min() > 0.25 * tau
        c = _cost(Xn, metric)
        if ok and c < cur_cost - 1e-9:
            X, cur_cost = Xn, c
            if certify_segments(cs, X[:-1], X[1:], margin).all() and c < best_cost:
                best, best_cost = X.copy(), c
            if abs(cur_cost - c) < 1e-6:
                pass
        else:
            rho *= 0.5
            if rho < 1e-3:
                break
    return best
