"""OSQP on graspopt's nearly degenerate YCB LPs: the staged solve (docs/solvers.md).

A single osqp solve at ``eps = 1e-9`` stopped at its 200,000-iteration limit on 94
YCB Chebyshev (MIC) LPs and 66 force LPs, since the first library benchmark (it
polishes only once it converges; on a few force LPs its adaptive rho stalls). The
sections below are some of them. The
independent references are the exact MIC method (graspopt's geometric route, no
LP) and scipy's ``linprog`` (HiGHS, through scipy, on the problem's arrays).
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from scipy.optimize import linprog

import graspopt as go
from graspopt.bench.sets import load_set
from graspopt.forces import build_force_problem, force_model
from graspopt.mic.chebyshev import build_chebyshev_lp
from graspopt.solvers import Status, prepare, solve

WEIGHT = np.array([0.0, -0.3 * 9.81, 0.0])  # the library benchmark's wrench (N, N, N m)
MIC_SECTIONS = ["002_master_chef_can@0.275", "003_cracker_box@0.095",
                "004_sugar_box@0.050", "005_tomato_soup_can@0.185"]
FORCE_SECTIONS = ["013_apple@0.140", "015_peach@0.770", "024_bowl@0.095",
                  "007_tuna_fish_can@0.050"]  # the last: adaptive rho stalls at eps 1e-3


@cache
def _sections() -> dict:
    return {p.name: p for p in load_set("ycb")}


def _obj(name: str):
    return _sections()[name].obj()


def _force_lp(name: str):
    obj = _obj(name)
    g = go.select_grasp(obj, mic=go.maximal_inscribed_circle(obj))
    return g, build_force_problem(force_model(g, f_max=45.9), WEIGHT, "lp").problem


def _force_lp_about_origin(name: str):
    """The force LP as it was built before moments were taken about the contacts'
    centroid (issue 31): its equilibrium's moment row about the object origin, the YCB
    section's coordinates as they are (the formulation on which osqp's adaptive rho
    stalls)."""
    from graspopt.solvers import ConicProblem

    obj = _obj(name)
    g = go.select_grasp(obj, mic=go.maximal_inscribed_circle(obj))
    model = force_model(g, f_max=45.9)
    p = build_force_problem(model, WEIGHT, "lp").problem
    A = p.A.toarray()
    A[:3, :model.G.shape[1]] = model.G
    b = p.b.copy()
    b[:3] = -WEIGHT
    return ConicProblem(q=p.q, A=A, b=b, cones=p.cones, P=p.P, name=p.name, blocks=p.blocks)


def _linprog(prob) -> float:
    """The optimum by scipy's HiGHS on ``A x + s = b``, ``s`` zero then non-negative."""
    A, b, z = prob.A.toarray(), prob.b, prob.cones.zero
    r = linprog(prob.q, A_ub=A[z:], b_ub=b[z:], A_eq=A[:z] if z else None,
                b_eq=b[:z] if z else None, bounds=[(None, None)] * prob.n, method="highs")
    assert r.status == 0, r.message
    return float(r.fun)


@pytest.mark.parametrize("name", MIC_SECTIONS)
def test_mic_lp_by_osqp_is_certified(name):
    obj = _obj(name)
    c = go.maximal_inscribed_circle(obj, method="lp", solver="osqp")
    res = c.solver_result
    assert res.status is Status.OPTIMAL, res.native_status
    assert res.residuals.ok(1e-6)
    exact = go.maximal_inscribed_circle(obj)
    assert abs(c.radius - exact.radius) <= 1e-6 * exact.radius


@pytest.mark.parametrize("name", FORCE_SECTIONS)
def test_force_lp_by_osqp_is_certified(name):
    g, prob = _force_lp(name)
    d = go.distribute_forces(g, WEIGHT, method="lp", solver="osqp", f_max=45.9)
    assert d.solver_result.status is Status.OPTIMAL, d.solver_result.native_status
    ref = _linprog(prob)
    assert abs(d.solver_result.objective - ref) <= 1e-6 * (1 + abs(ref))


def test_every_optimal_answer_is_accurate():
    """Over 60 convex YCB sections: whatever osqp calls OPTIMAL has the reference's
    optimum to 1e-6 of the radius (a loose stage counts only through a polish)."""
    names = [n for n in list(_sections())[:120] if _obj(n).is_convex][:60]
    assert len(names) == 60
    n_opt = 0
    for n in names:
        prob = build_chebyshev_lp(_obj(n))
        r = solve(prob, solver="osqp")
        assert r.status in (Status.OPTIMAL, Status.OPTIMAL_INACCURATE, Status.LIMIT_REACHED), \
            (n, r.status)
        if r.status is Status.OPTIMAL:
            n_opt += 1
            ref = _linprog(prob)
            assert abs(r.objective - ref) <= 1e-6 * abs(ref), (n, r.native_status)
        elif r.status is Status.OPTIMAL_INACCURATE:  # failed the check, or a loose iterate
            assert not r.residuals.ok(1e-6) or "unpolished" in r.native_status
    assert n_opt >= 55  # staged: 59; a single 1e-9 solve: 27 (33 at its iteration limit)


def test_stages_share_the_iteration_budget():
    prob = build_chebyshev_lp(_obj("002_master_chef_can@0.275"))
    r = solve(prob, solver="osqp", max_iter=150)
    assert 0 < r.iterations <= 2 * 150  # two passes (adaptive, then fixed rho) of 150
    assert r.status is not Status.OPTIMAL or r.residuals.ok(1e-6)


def test_fixed_rho_pass_after_a_stalled_adaptive_one():
    prob = _force_lp_about_origin("007_tuna_fish_can@0.050")
    r = solve(prob, solver="osqp")
    assert r.status is Status.OPTIMAL and "fixed rho" in r.native_status
    ref = _linprog(prob)
    assert abs(r.objective - ref) <= 1e-6 * (1 + abs(ref))
    # asked for adaptive rho explicitly: one pass, which stalls
    one = solve(prob, solver="osqp", adaptive_rho=True)
    assert one.status is Status.LIMIT_REACHED and "fixed rho" not in one.native_status


def test_resolves_keep_the_pass_that_worked():
    """Re-solves with new wrenches: answers from the updated data, and the fixed-rho
    pass that solved the first goes first (no second 200,000-iteration stall)."""
    prob = _force_lp_about_origin("007_tuna_fish_can@0.050")
    prep = prepare(prob, solver="osqp")
    assert prep.solve().status is Status.OPTIMAL
    for f in (1.2, 0.7, 1.0):
        b = prob.b.copy()
        b[:3] = -f * WEIGHT
        r = prep.solve(b=b)
        ref = _linprog(prob.with_data(b=b))
        assert r.status is Status.OPTIMAL and abs(r.objective - ref) <= 1e-6 * (1 + abs(ref))
        assert r.iterations < 100000, r.native_status


def test_given_tolerances_solve_once():
    prob = build_chebyshev_lp(_obj("003_cracker_box@0.095"))
    r = solve(prob, solver="osqp", eps_abs=1e-4, eps_rel=1e-4)
    assert "stage" not in r.native_status
    unpolished = solve(prob, solver="osqp", polishing=False, max_iter=2000)
    assert "stage" not in unpolished.native_status and unpolished.iterations <= 2000
    staged = solve(prob, solver="osqp")
    assert "stage eps" in staged.native_status
