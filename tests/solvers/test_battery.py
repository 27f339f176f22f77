"""The known-answer battery on every installed backend that accepts each kind."""

from __future__ import annotations

import numpy as np
import pytest

from graspopt.solvers import Status, available_solvers, backend_info, prepare, solve

from .battery import CASES

PAIRS = [(c, s) for c in CASES for s in available_solvers(c.problem.kind)]

#: Known weaknesses of routes through a reformulation, as data: ECOS solves a QP as an
#: SOCP (epigraph of the cost), whose recovered equality duals are off by about 1e-5,
#: so graspopt's dual check reports OPTIMAL_INACCURATE (x itself is exact).
WEAK = {
    ("qp_eq", "cvxpy:ECOS"): "QP via SOCP epigraph: duals about 1e-5 off",
    ("qp_eq", "qpsolvers:ecos"): "QP via SOCP epigraph: duals about 1e-5 off",
}


def _param(c, s):
    marks = [pytest.mark.xfail(reason=WEAK[c.name, s], strict=True)] if (c.name, s) in WEAK else []
    return pytest.param(c, s, id=f"{c.name}-{s}", marks=marks)


@pytest.mark.parametrize(("case", "solver"), [_param(c, s) for c, s in PAIRS])
def test_known_answer(case, solver):
    res = solve(case.problem, solver=solver)
    assert res.solver == solver
    if case.status is Status.OPTIMAL:
        assert res.status is Status.OPTIMAL, res.native_status
        assert res.residuals.primal <= 1e-6
        if case.x is not None:
            np.testing.assert_allclose(res.x, case.x, atol=1e-6)
        if case.objective is not None:
            assert res.objective == pytest.approx(case.objective, abs=1e-6)
        if res.z is not None:
            assert res.residuals.dual <= 1e-6, "duals do not satisfy Px + q + A'z = 0"
    else:
        expected = {case.status}
        if not backend_info(solver).certifies:
            expected.add(Status.NOT_SOLVED)
        assert res.status in expected, (res.status, res.native_status)
        assert res.x is None and not res.found


@pytest.mark.parametrize("solver", available_solvers())
def test_resolve_matches_fresh_solve(solver):
    """Re-solving a prepared problem with new q and b equals solving anew."""
    kinds = backend_info(solver).kinds
    want = "socp_disc" if "socp" in kinds else "lp_vertex" if "lp" in kinds else "qp_active"
    case = next(c for c in CASES if c.name == want)
    prep = prepare(case.problem, solver=solver)
    first = prep.solve()
    assert first.build_time > 0
    rng = np.random.default_rng(0)
    for _ in range(3):
        q = case.problem.q + rng.normal(scale=0.3, size=case.problem.n)
        b = case.problem.b + rng.uniform(0, 0.5, size=case.problem.m)
        again = prep.solve(q=q, b=b)
        fresh = solve(case.problem.with_data(q=q, b=b), solver=solver)
        assert again.status is Status.OPTIMAL and fresh.status is Status.OPTIMAL
        np.testing.assert_allclose(again.x, fresh.x, atol=1e-6)
        assert again.build_time == 0.0


@pytest.mark.parametrize("case", [c for c in CASES if c.status is Status.OPTIMAL],
                         ids=lambda c: c.name)
def test_backends_agree(case):
    names = available_solvers(case.problem.kind)
    objs = {s: solve(case.problem, solver=s).objective for s in names}
    ref = objs["clarabel"]
    for s, v in objs.items():
        assert v == pytest.approx(ref, abs=1e-6), s
