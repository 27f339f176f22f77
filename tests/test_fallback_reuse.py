"""Phase 1 kept for a prepared problem's re-solves (``fallback.Phase1``) gives what a fresh
phase 1 gives, and the certificates it yields are Farkas rays (issue 30 item 5).

The family: planar grasp feasibility LPs written out here (k contacts on a circle,
friction pyramids, normal-force bounds, equilibrium with an external wrench), turned
and moved by random rigid motions and scaled, re-solved over random wrenches (feasible
and infeasible). References that share no code with the solver layer: scipy's
``linprog`` (HiGHS) for the feasibility of each wrench, and a Farkas check by hand
(``A'y = 0``, ``y >= 0`` on the inequality rows, ``b'y < 0``).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from graspopt.solvers import BACKENDS, ConicProblem, Status, available_solvers, fallback, prepare

MU, F_MAX = 0.5, 10.0


def _grasp_lp(rng: np.random.Generator, k: int = 3) -> tuple[np.ndarray, np.ndarray,
                                                               np.ndarray, np.ndarray]:
    """``(Aeq, G, h, arm_scale)``: the rows of a random planar grasp's feasibility LP
    (forces ``(f_n, f_t)`` per contact; ``Aeq f = -w``, ``G f <= h``), its contacts
    turned, moved and scaled by a random rigid motion and scale."""
    s = 10.0 ** rng.uniform(-2, 0)  # the object's size, m
    th = rng.uniform(0, 2 * np.pi)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    t = rng.uniform(-1, 1, 2)
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    pts = s * np.c_[np.cos(ang), np.sin(ang)] @ R.T + t
    nrm = -np.c_[np.cos(ang), np.sin(ang)] @ R.T  # inward
    tan = np.c_[-nrm[:, 1], nrm[:, 0]]
    Aeq = np.zeros((3, 2 * k))
    G = np.zeros((4 * k, 2 * k))
    h = np.zeros(4 * k)
    c = pts.mean(axis=0)  # moments about the contacts' centroid
    for i in range(k):
        for j, d in enumerate((nrm[i], tan[i])):
            r = pts[i] - c
            Aeq[:, 2 * i + j] = [d[0], d[1], r[0] * d[1] - r[1] * d[0]]
        G[4 * i, 2 * i : 2 * i + 2] = [-MU, 1.0]  # f_t <= mu f_n
        G[4 * i + 1, 2 * i : 2 * i + 2] = [-MU, -1.0]  # -f_t <= mu f_n
        G[4 * i + 2, 2 * i] = -1.0  # f_n >= 0
        G[4 * i + 3, 2 * i] = 1.0  # f_n <= F_MAX
        h[4 * i + 3] = F_MAX
    return Aeq, G, h, s


def _cases(seed: int, n_wrench: int = 16):
    rng = np.random.default_rng(seed)
    Aeq, G, h, s = _grasp_lp(rng)
    p = ConicProblem.from_blocks(np.zeros(Aeq.shape[1]), eq=(Aeq, np.zeros(3)), ineq=(G, h))
    W = rng.uniform(-1, 1, (n_wrench, 3)) * [F_MAX, F_MAX, F_MAX * s]
    return p, Aeq, G, h, W


def _b(Aeq, h, w):
    return np.r_[-w, h]


def _farkas_by_hand(Aeq, G, h, w, y, tol=1e-6) -> bool:
    """``y`` proves ``Aeq f = -w, G f <= h`` infeasible (scaled to ``|y|_inf = 1``)."""
    A = np.r_[Aeq, G]
    b = np.r_[-w, h]
    y = y / np.abs(y).max()
    ineq = y[len(Aeq):]
    return bool((ineq >= -tol).all() and np.abs(A.T @ y).max() <= tol * (np.abs(A).T
                                                                          @ np.abs(y)).max()
                and b @ y < 0)


def _feasible_by_linprog(Aeq, G, h, w) -> bool:
    r = linprog(np.zeros(Aeq.shape[1]), A_ub=G, b_ub=h, A_eq=Aeq, b_eq=-w,
                bounds=[(None, None)] * Aeq.shape[1], method="highs")
    assert r.status in (0, 2), r.message
    return r.status == 0


def _same(a, b) -> bool:
    return (a is None and b is None) or (a is not None and b is not None
                                         and np.array_equal(a, b))


#: the backends whose re-solve the registry calls fresh, and two that keep state
REUSED = [s for s in ("daqp", "qpsolvers:daqp") if s in available_solvers("lp")]
REBUILT = [s for s in ("clarabel", "qoco") if s in available_solvers("lp")]


@pytest.mark.parametrize("solver", REUSED + REBUILT)
@pytest.mark.parametrize("seed", [0, 1])
def test_kept_phase1_equals_a_fresh_one(solver, seed):
    """Re-solved over many right-hand sides, the kept phase 1 gives a fresh phase 1's
    point and ray, bit for bit (kept workspace where the backend's re-solve is fresh,
    the kept problem on a fresh backend instance otherwise)."""
    p, Aeq, G, h, W = _cases(seed)
    prep = prepare(p, solver=solver)
    kept = fallback.Phase1(reuse=BACKENDS[solver].fresh_resolve)
    assert kept.reuse == (solver in REUSED)
    n_ray = 0
    for w in W:
        prep.solve(b=_b(Aeq, h, w))
        x0, y = fallback.phase1(prep)
        x1, y1 = kept(prep)
        assert _same(x0, x1) and _same(y, y1), (solver, w)
        n_ray += y1 is not None and _farkas_by_hand(Aeq, G, h, w, y1)
    assert n_ray > 0  # the family has infeasible wrenches whose rays phase 1 finds


@pytest.mark.parametrize("solver", REUSED + ["clarabel"])
@pytest.mark.parametrize("seed", [3, 4])
def test_resolved_statuses_match_linprog_and_rays_check_by_hand(solver, seed):
    """Through the prepared re-solve (phase 1 kept): every wrench's status is what
    linprog decides, and every INFEASIBLE certificate is a Farkas ray checked by hand."""
    p, Aeq, G, h, W = _cases(seed, 16)
    prep = prepare(p, solver=solver)
    seen = set()
    for w in W:
        r = prep.solve(b=_b(Aeq, h, w))
        feas = _feasible_by_linprog(Aeq, G, h, w)
        seen.add(feas)
        assert r.status is (Status.OPTIMAL if feas else Status.INFEASIBLE), (solver, w)
        if not feas:
            assert _farkas_by_hand(Aeq, G, h, w, r.certificate), (solver, w)
    assert seen == {True, False}


@pytest.mark.parametrize("solver", [s for s, i in BACKENDS.items() if i.fresh_resolve
                                    and i.installed and "lp" in i.kinds])
def test_fresh_resolve_claim_holds(solver):
    """What ``BackendInfo.fresh_resolve`` claims: a prepared re-solve with a new ``b``
    returns a fresh solve's point and duals, bit for bit (certificates off: the raw
    backend)."""
    p, Aeq, G, h, W = _cases(5, 6)
    prep = prepare(p, solver=solver)
    prep.certify = False
    for w in W:
        b = _b(Aeq, h, w)
        r = prep.solve(b=b)
        one = prepare(p.with_data(b=b), solver=solver)
        one.certify = False
        f = one.solve()
        assert r.status is f.status and _same(r.x, f.x) and _same(r.z, f.z), (solver, w)


@pytest.mark.parametrize("solver", REUSED + ["clarabel"])
@pytest.mark.parametrize("seed", [6, 7])
def test_kept_rays_give_the_statuses_of_phase1(solver, seed):
    """A prepared problem keeping its Farkas rays (``keep_rays``, as ``withstands`` does)
    reports every wrench's status as the one that keeps none does, and as linprog decides;
    its certificates (kept rays among them) check by hand; a kept ray certifies no
    feasible wrench (``KeptRays.find`` asked directly)."""
    p, Aeq, G, h, W = _cases(seed, 24)
    kept, plain = prepare(p, solver=solver), prepare(p, solver=solver)
    kept.keep_rays()
    used = 0
    for w in W:
        b = _b(Aeq, h, w)
        r, f = kept.solve(b=b), plain.solve(b=b)
        feas = _feasible_by_linprog(Aeq, G, h, w)
        assert r.status is f.status is (Status.OPTIMAL if feas else Status.INFEASIBLE), w
        if feas:
            assert kept.kept_rays.find(p, b) is None, (solver, w)
        else:
            assert _farkas_by_hand(Aeq, G, h, w, r.certificate), (solver, w)
            used += "kept ray" in r.native_status
    # daqp claims infeasibility without a ray that checks: kept rays certify its claims
    # (qpsolvers says "not found", clarabel's own rays mostly check)
    assert used > 0 or solver != "daqp"
