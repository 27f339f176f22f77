"""Issue 16's solver-layer reproducers: no false certificate, no silent wrong answer.

The independent references here are closed forms (the problems are 1-2 variable LPs
whose optimum, infeasibility or unboundedness is evident by hand), and scipy's
``linprog`` for the scaling sweep; none shares code with graspopt's checks.
"""

from __future__ import annotations

import threading

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import graspopt as go
from graspopt.solvers import Cones, ConicProblem, Status, available_solvers, prepare, solve
from graspopt.solvers.certify import farkas_ok, ray_ok

LP_SOLVERS = available_solvers("lp")
QP_SOLVERS = available_solvers("qp")


def _lower_bound(scale):
    # x >= 1 with rows scaled by `scale`: optimum 2 at (1, 1)
    return ConicProblem.from_blocks([1.0, 1.0], ineq=(-scale * np.eye(2), [-scale, -scale]))


@pytest.mark.parametrize("solver", LP_SOLVERS)
@pytest.mark.parametrize("scale", [1e-6, 1e-9, 1e6])
def test_badly_scaled_rows_are_optimal(solver, scale):
    r = solve(_lower_bound(scale), solver=solver)
    assert r.status is Status.OPTIMAL, (r.status, r.native_status)
    np.testing.assert_allclose(r.x, [1.0, 1.0], atol=1e-6)


@pytest.mark.parametrize("solver", LP_SOLVERS)
def test_infeasible_and_dual_infeasible_is_not_unbounded(solver):
    # x0 >= 1, x0 <= 0, min -x1: infeasible (and has an improving ray): never UNBOUNDED
    p = ConicProblem.from_blocks([0.0, -1.0], ineq=([[-1.0, 0.0], [1.0, 0.0]], [-1.0, 0.0]))
    r = solve(p, solver=solver)
    assert r.status in (Status.INFEASIBLE, Status.NOT_SOLVED), (r.status, r.native_status)
    if r.status is Status.INFEASIBLE:
        assert farkas_ok(p, r.certificate)
        y = r.certificate  # independent check by hand: A'y = 0, y >= 0, b'y < 0
        assert abs(y[0] - y[1]) <= 1e-6 * abs(y).max() and (y >= -1e-9).all()
        assert float(p.b @ y) < 0


@pytest.mark.parametrize("solver", LP_SOLVERS)
def test_unconstrained_unbounded_lp_is_a_checked_result(solver):
    p = ConicProblem.from_blocks([1.0, -1.0])  # no rows: min x0 - x1
    r = solve(p, solver=solver)
    assert r.status is Status.UNBOUNDED, (r.status, r.native_status)
    d = r.certificate
    assert float(p.q @ d) < 0 and r.feasible_point is not None


@pytest.mark.parametrize("solver", LP_SOLVERS)
def test_unbounded_carries_a_point_and_ray(solver):
    # min -x0 s.t. x >= 0, x1 <= 1: ray (1, 0), any feasible point
    p = ConicProblem.from_blocks([-1.0, 0.0], ineq=([[-1, 0], [0, -1], [0, 1]], [0, 0, 1]))
    r = solve(p, solver=solver)
    assert r.status is Status.UNBOUNDED, (r.status, r.native_status)
    d, x0 = r.certificate, r.feasible_point
    assert d[0] > 0 and abs(d[1]) <= 1e-6 * abs(d).max()
    assert x0[0] >= -1e-6 and -1e-6 <= x0[1] <= 1 + 1e-6


def test_a_false_certificate_is_refused():
    p = _lower_bound(1e-9)
    # the "certificate" osqp used to return: y >= 0 with A'y ~ 1e-9 y, b'y < 0
    assert not farkas_ok(p, np.array([1.0, 1.0]))
    assert not ray_ok(p, np.array([-1.0, -1.0]))  # improving, but leaves the feasible set
    good = ConicProblem.from_blocks([1.0], ineq=([[1.0], [-1.0]], [-1.0, 0.0]))
    assert farkas_ok(good, np.array([1.0, 1.0]))
    assert not farkas_ok(good, np.array([1.0, 0.5]))


def test_non_psd_P_is_refused():
    with pytest.raises(go.InvalidProblemError, match="positive semidefinite"):
        ConicProblem.from_blocks([0.0, 0.0], P=np.diag([-2.0, 2.0]),
                                 ineq=(np.vstack([np.eye(2), -np.eye(2)]), np.ones(4)))
    with pytest.raises(go.InvalidProblemError, match="eigenvalue"):
        ConicProblem.from_blocks([0.0, 0.0], P=[[1.0, 2.0], [2.0, 1.0]])
    ConicProblem.from_blocks([0.0, 0.0], P=[[1.0, 1.0], [1.0, 1.0]])  # PSD, singular: fine


def test_in_place_change_of_b_is_not_missed():
    b = np.array([-1.0, -1.0])
    p = ConicProblem.from_blocks([1.0, 1.0], ineq=(-np.eye(2), b))
    b[:] = 5.0  # copied on the way in: the problem keeps x >= 1
    assert p.b.tolist() == [-1.0, -1.0]
    prep = prepare(p, solver="clarabel")
    nb = np.array([-2.0, -2.0])
    r1 = prep.solve(b=nb)
    nb[:] = -3.0
    r2 = prep.solve(b=nb)  # the changed array is a new right-hand side, checked as such
    np.testing.assert_allclose(r1.x, [2, 2], atol=1e-6)
    np.testing.assert_allclose(r2.x, [3, 3], atol=1e-6)
    assert r2.status is Status.OPTIMAL
    # graspopt's residual against the b it was handed: x = (2, 2) violates x >= 3 by 1
    res = go.solvers.residuals(p, np.array([2.0, 2.0]), b=nb)
    assert res.primal == pytest.approx(1.0 / 3.0)


@pytest.mark.parametrize("solver", [s for s in ("clarabel", "osqp", "daqp", "qoco")
                                    if s in QP_SOLVERS])  # those installed
def test_two_threads_get_their_own_answers(solver):
    def work(shift, out):
        p = ConicProblem.from_blocks([1.0, 1.0], P=np.eye(2), ineq=(-np.eye(2), [-shift] * 2))
        prep = prepare(p, solver=solver)
        for k in range(60):
            r = prep.solve(b=np.array([-(shift + k), -(shift + k)]))
            out.append((shift + k, r.status, r.x.copy()))

    outs = [[], []]
    threads = [threading.Thread(target=work, args=(s, o))
               for s, o in zip((1.0, 500.0), outs, strict=True)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for out in outs:
        assert len(out) == 60
        for lo, status, x in out:
            assert status is Status.OPTIMAL
            np.testing.assert_allclose(x, [lo, lo], rtol=1e-7)


@pytest.mark.parametrize("tol", [-1.0, 0.0, float("nan"), float("inf"), 1.5, "x"])
def test_bad_tol_is_refused(tol):
    with pytest.raises(go.InvalidProblemError, match="tol"):
        solve(_lower_bound(1.0), tol=tol)


def test_fractional_cone_size_is_refused():
    with pytest.raises(go.InvalidProblemError, match="integer"):
        Cones(soc=(2.7,))
    with pytest.raises(go.InvalidProblemError, match="integer"):
        Cones(nonneg=1.5)
    assert Cones(soc=(3.0,)).soc == (3,)


@pytest.mark.parametrize(("solver", "setting"), [
    ("daqp", {"not_a_setting": 1}),
    ("clarabel", {"max_iter": -5}),
    ("clarabel", {"nope": 1}),
    ("osqp", {"nope": 1}),
    ("osqp", {"max_iter": -5}),  # OSQPException from the C library
    ("osqp", {"eps_abs": "x"}),
    ("qoco", {"nope": 1}),
    ("qoco", {"max_iters": -5}),
    ("highs", {"nope": 1}),
])
def test_bad_settings_name_the_setting(solver, setting):
    if solver not in available_solvers():
        pytest.skip(f"{solver} is not installed here")
    name = next(iter(setting))
    with pytest.raises(go.InvalidProblemError, match=name):
        solve(_lower_bound(1.0), solver=solver, **setting)


@pytest.mark.parametrize("data", [
    {"q": [1.0, "a"]},
    {"q": ["1", "2"]},
    {"q": [[1.0, 2.0], [3.0]]},
    {"q": [1.0 + 1j, 2.0]},
    {"ineq": ([[1.0, 0.0], [0.0]], [1.0, 1.0])},
    {"ineq": (np.eye(2), ["a", "b"])},
])
def test_ragged_or_string_data_is_refused(data):
    kw = {"q": [1.0, 1.0], "ineq": (-np.eye(2), [0.0, 0.0]), **data}
    with pytest.raises(go.InvalidProblemError):
        ConicProblem.from_blocks(kw.pop("q"), **kw)


def _sweep_case(seed, exps):
    rng = np.random.default_rng(seed)
    n, m = 3, 5
    A = rng.normal(size=(m, n))
    x_feas = rng.normal(size=n)
    b = A @ x_feas + rng.uniform(0.0, 1.0, size=m) * rng.choice([1.0, -3.0], size=m)
    q = rng.normal(size=n)
    D = 10.0 ** np.asarray(exps, dtype=float)
    return A, b, q, D


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), base=st.integers(-9, 9),
       spread=st.lists(st.integers(-4, 4), min_size=5, max_size=5))
def test_scaling_sweep_gives_no_false_certificate(seed, base, spread):
    """Random LPs (feasible, infeasible or unbounded) with rows scaled by 1e-13..1e13 (at
    most 1e8 apart); every installed LP backend agrees with scipy's HiGHS on the unscaled problem
    or says NOT_SOLVED / NUMERICAL_ERROR / LIMIT_REACHED, never a wrong certificate."""
    A, b, q, D = _sweep_case(seed, [base + e for e in spread])
    free = [(None, None)] * 3
    # the reference decides feasibility first (HiGHS's presolve may call an unbounded LP
    # "infeasible"), then optimality
    feas = linprog(np.zeros(3), A_ub=A, b_ub=b, bounds=free, method="highs")
    ref = linprog(q, A_ub=A, b_ub=b, bounds=free, method="highs")
    if feas.status == 2:
        truth = Status.INFEASIBLE
    elif feas.status == 0:
        truth = Status.OPTIMAL if ref.status == 0 else Status.UNBOUNDED
    else:
        return
    p = ConicProblem.from_blocks(q, ineq=(D[:, None] * A, D * b))
    for s in LP_SOLVERS:
        r = solve(p, solver=s)
        if r.status in (Status.OPTIMAL, Status.INFEASIBLE, Status.UNBOUNDED):
            assert r.status is truth, (s, r.status, truth, r.native_status)
        if r.status is Status.OPTIMAL:
            assert r.objective == pytest.approx(ref.fun, abs=1e-5, rel=1e-5), s
        if r.status is Status.INFEASIBLE:
            assert farkas_ok(p, r.certificate)


def test_closure_lp_with_repeated_rows_is_certified_infeasible():
    """The closure LP of a grasp whose generators repeat a row (seen in the pipeline on
    square_with_hole): rows 1 and 3 both say sum(lambda) but ask 0 and 1. Infeasible by
    hand; the certificate's last column is only the noise of near-zero duals."""
    A = np.array([[-0.5, 0.5, -0.5, 0.5, -0.5, 0.5, 0.0],
                  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0],
                  [-0.5, 0.5, 1.6513, 0.2614, 1.6513, 0.2614, 0.0],
                  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0]])
    G = np.vstack([np.c_[-np.eye(6), np.ones(6)], np.r_[np.zeros(6), 1.0]])
    p = ConicProblem.from_blocks(np.r_[np.zeros(6), -1.0], eq=(A, [0, 0, 0, 1.0]),
                                 ineq=(G, np.r_[np.zeros(6), 1.0]))
    for s in ("clarabel", "highs"):
        r = solve(p, solver=s)
        assert r.status is Status.INFEASIBLE, (s, r.native_status)
        y = r.certificate / np.abs(r.certificate).max()
        assert float(p.b @ y) < -0.5 and np.abs(p.A.T @ y).max() < 1e-6
    for s in LP_SOLVERS:
        assert solve(p, solver=s).status in (Status.INFEASIBLE, Status.NOT_SOLVED,
                                             Status.NUMERICAL_ERROR), s


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), base=st.integers(-9, 9),
       spread=st.lists(st.integers(-4, 4), min_size=5, max_size=5))
def test_qp_scaling_sweep_gives_no_false_certificate(seed, base, spread):
    """The sweep's problems with a definite quadratic cost (never unbounded) on every QP
    backend: INFEASIBLE exactly when scipy finds no feasible point, and every OPTIMAL
    point feasible by scipy-free arithmetic on the unscaled rows."""
    A, b, q, D = _sweep_case(seed, [base + e for e in spread])
    feas = linprog(np.zeros(3), A_ub=A, b_ub=b, bounds=[(None, None)] * 3, method="highs")
    if feas.status not in (0, 2):
        return
    p = ConicProblem.from_blocks(q, P=0.1 * np.eye(3), ineq=(D[:, None] * A, D * b))
    for s in QP_SOLVERS:
        r = solve(p, solver=s)
        if r.status is Status.INFEASIBLE:
            assert feas.status == 2, (s, r.native_status)
        if r.status is Status.OPTIMAL:
            assert feas.status == 0, s
            viol = float((A @ r.x - b).max())
            assert viol <= 1e-5 * (1 + np.abs(A).max() * np.abs(r.x).max()), (s, viol)
        assert r.status is not Status.UNBOUNDED, s


SOCP_SOLVERS = available_solvers("socp")


@settings(max_examples=15, deadline=None)
@given(exp_cone=st.integers(-8, 8), exp_half=st.integers(-8, 8),
       center=st.lists(st.floats(-5, 5), min_size=3, max_size=3),
       radius=st.floats(0.1, 3.0), c=st.lists(st.floats(-2, 2), min_size=3, max_size=3),
       infeasible=st.booleans())
def test_socp_scaling_sweep_against_closed_form(exp_cone, exp_half, center, radius, c,
                                                infeasible):
    """min c'x over a ball |x - x0| <= r (its cone rows scaled by 10^k), optionally cut by
    a halfspace beyond the ball (scaled by 10^j): the optimum c'x0 - r|c| in closed form, or
    infeasible. Every SOCP backend agrees or says it did not solve; none is UNBOUNDED."""
    x0, c = np.array(center), np.array(c)
    if np.linalg.norm(c) < 1e-3:
        return
    # a row below ZERO_ROW (1e-10) of the largest is numerically zero by contract
    # (certify.row_scale): at 10^-8 against 10^2 the cut (or the cone) is no constraint
    assume(abs(exp_half - exp_cone) <= 9)
    s, t = 10.0 ** exp_cone, 10.0 ** exp_half
    # b - A x = s (r, x - x0): A = s [0; -I], b = s (r, -x0)
    A = s * np.vstack([np.zeros(3), -np.eye(3)])
    b = s * np.r_[radius, -x0]
    ineq = None
    if infeasible:  # x_0 >= x0_0 + r + 1, written -t x_0 <= -t (x0_0 + r + 1)
        ineq = (t * np.array([[-1.0, 0.0, 0.0]]), [-t * (x0[0] + radius + 1.0)])
    p = ConicProblem.from_blocks(c, ineq=ineq, soc=[(A, b)])
    best = float(c @ x0) - radius * float(np.linalg.norm(c))
    for name in SOCP_SOLVERS:
        r = solve(p, solver=name)
        assert r.status is not Status.UNBOUNDED, name
        if infeasible:
            assert r.status is not Status.OPTIMAL, (name, r.native_status)
        elif r.status is Status.OPTIMAL:
            assert r.objective == pytest.approx(best, abs=1e-5 * (1 + abs(best))), name
        if r.status is Status.INFEASIBLE:
            assert infeasible, (name, r.native_status)
