"""An inaccurate solver answer is never a yes (issue 31): a yes/no query certifies its
point against the problem itself, or says it could not decide.

The capacities here come from scipy's HiGHS on the problem written out in the test
(Cartesian contact forces, friction as |f . t| <= mu f . n, moments about the origin
in exact rational-free arithmetic), not from graspopt's force model.
"""

from __future__ import annotations

import functools
import warnings

import numpy as np
import pytest
from scipy.optimize import linprog

import graspopt as go
from graspopt.errors import AccuracyWarning
from graspopt.forces import check_task

F_MAX = 10.0
MU = 0.5


@functools.cache
def _grasp():
    return go.select_grasp(go.as_object("problems/objects/triangle_345.json"), mu=MU)


def _capacity(g, d) -> float:
    """max s: sum f_j = -s d_f, sum p_j x f_j = -s d_m, |f.t| <= mu f.n <= mu F_MAX."""
    k = g.k
    n, t, p = g.normals, np.c_[-g.normals[:, 1], g.normals[:, 0]], g.points
    A_ub, b_ub = [], []
    for j in range(k):
        for row in (t[j] - MU * n[j], -t[j] - MU * n[j], n[j], -n[j]):
            r = np.zeros(2 * k + 1)
            r[2 * j:2 * j + 2] = row
            A_ub.append(r)
        b_ub += [0.0, 0.0, F_MAX, 0.0]
    A_eq = np.zeros((3, 2 * k + 1))
    for j in range(k):
        A_eq[0, 2 * j] = A_eq[1, 2 * j + 1] = 1.0
        A_eq[2, 2 * j], A_eq[2, 2 * j + 1] = -p[j, 1], p[j, 0]
    A_eq[:, -1] = d
    r = linprog(np.r_[np.zeros(2 * k), -1.0], A_ub=A_ub, b_ub=b_ub, A_eq=A_eq,
                b_eq=np.zeros(3), bounds=[(None, None)] * (2 * k) + [(0, None)],
                method="highs")
    assert r.status == 0
    return float(r.x[-1])


DIRS = np.random.default_rng(0).standard_normal((24, 3)) * [1.0, 1.0, 0.03]


@functools.cache
def _capacities():
    g = _grasp()
    return np.array([_capacity(g, d) for d in DIRS])


@pytest.mark.parametrize("factor", [1.0008, 1.001])
def test_osqp_inaccurate_is_no_yes(factor):
    """osqp's OPTIMAL_INACCURATE counted as held: wrenches 0.08 % outside the set and
    1.001 times the capacity were "withstood" (every other backend says no)."""
    g, s = _grasp(), _capacities()
    W = factor * s[:, None] * DIRS
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AccuracyWarning)
        got = go.withstands(g, W, method="lp", solver="osqp", f_max=F_MAX)
    assert not got.any()
    for w in W:
        d = go.distribute_forces(g, w, solver="osqp", f_max=F_MAX)
        assert not d.feasible
        if d.status is not go.solvers.Status.INFEASIBLE:
            assert d.message.startswith("undecided") and d.info["undecided"]


def test_osqp_inside_still_yes():
    g, s = _grasp(), _capacities()
    W = 0.999 * s[:, None] * DIRS
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AccuracyWarning)
        assert go.withstands(g, W, method="lp", solver="osqp", f_max=F_MAX).all()
    assert all(go.distribute_forces(g, w, solver="osqp", f_max=F_MAX).feasible for w in W)
    sc = go.max_wrench_scale(g, DIRS, solver="osqp", f_max=F_MAX)
    np.testing.assert_allclose(sc, s, rtol=1e-6)


def test_undecided_task_wrench_is_not_held(monkeypatch):
    """An answer that violates the problem makes check_task's margin nan and the task not
    stable, whatever margin the point carries."""
    from graspopt.solvers import result as R

    g = _grasp()
    task = go.forces.Task(mass=0.2, com=(0.01, 0.01, 0.0), gravity=(0.0, -1.0, 0.0))
    ok = check_task(g, task, f_max=F_MAX)
    assert ok.stable

    orig = R.finish

    def inaccurate(problem, solver, status, native, x, *a, **kw):
        if x is not None:  # a point that breaks the equilibrium by 1 N, called inaccurate
            x = np.asarray(x, dtype=float).copy()
            x[0] += 1.0
            status = go.solvers.Status.OPTIMAL_INACCURATE
        return orig(problem, solver, status, native, x, *a, **kw)

    monkeypatch.setattr(R, "finish", inaccurate)
    import graspopt.solvers.backends.base as B

    monkeypatch.setattr(B, "finish", inaccurate, raising=False)
    bad = check_task(g, task, f_max=F_MAX)
    assert not bad.stable and np.isnan(bad.margins).all()
    assert bad.limiting[0].startswith("undecided")
