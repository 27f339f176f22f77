"""A yes needs a point that satisfies the problem (issue 31): ``decides_feasible`` on
results built by hand, each row's violation checked against the arithmetic here."""

from __future__ import annotations

import numpy as np

from graspopt.solvers import ConicProblem, Status
from graspopt.solvers.certify import FEAS_TOL, decides_feasible, primal_violation
from graspopt.solvers.result import finish

# x + y = 1 (eq), x >= 0, y >= 0, and |(x, 1e-3 y)| <= 2 (a cone in other units)
PROB = ConicProblem.from_blocks(
    [1.0, 1.0], eq=(np.array([[1.0, 1.0]]), [1.0]),
    ineq=(np.array([[-1.0, 0.0], [0.0, -1.0]]), [0.0, 0.0]),
    soc=[(np.array([[0.0, 0.0], [-1.0, 0.0], [0.0, -1e-3]]), np.array([2.0, 0.0, 0.0]))])


def _res(x, status=Status.OPTIMAL_INACCURATE):
    return finish(PROB, "test", status, "by hand", np.asarray(x, dtype=float))


def test_violation_in_each_rows_own_units():
    assert primal_violation(PROB, [0.25, 0.75]) == 0.0
    # y = -1e-3: the row -y <= 0 violated by 1e-3, over its entry 1, over 1 + |x|
    assert np.isclose(primal_violation(PROB, [1.001, -1e-3]), 1e-3 / 2.001)
    # the cone |(x, 1e-3 y)| <= 2 at x = 3 (y = -2 also breaks y >= 0 by more)
    assert np.isclose(primal_violation(PROB, [3.0, -2.0]), 2.0 / 4.0)
    # the equality off by 1e-4
    assert np.isclose(primal_violation(PROB, [0.5, 0.5001]), 1e-4 / 1.5001)


def test_inaccurate_point_decides_only_when_it_satisfies():
    assert decides_feasible(_res([0.25, 0.75])) is True
    assert decides_feasible(_res([0.5, 0.5 + 10 * FEAS_TOL])) is None
    assert decides_feasible(_res([1.0 + 1e-3, -1e-3])) is None
    assert decides_feasible(_res([0.25, 0.75], Status.OPTIMAL)) is True
    infeasible = finish(PROB, "test", Status.INFEASIBLE, "by hand", None)
    assert decides_feasible(infeasible) is False
    limit = finish(PROB, "test", Status.LIMIT_REACHED, "by hand", None)
    assert decides_feasible(limit) is None
