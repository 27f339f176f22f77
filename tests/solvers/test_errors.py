"""Bad problem data and bad solver names raise clear errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspopt as go
from graspopt.solvers import Cones, ConicProblem, available_solvers, prepare, solve

LP = ConicProblem.from_blocks([1.0, 1.0], ineq=(-np.eye(2), np.zeros(2)))


def test_available_solvers_lists_core_backends():
    names = available_solvers()
    for n in ("clarabel", "osqp", "highs", "daqp", "cvxpy"):
        assert n in names
    assert set(available_solvers("socp")) <= set(names)
    assert "osqp" not in available_solvers("socp")
    assert go.solvers.available_solvers is available_solvers


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"q": [1.0, 1.0], "A": np.eye(3), "b": [0, 0, 0], "cones": Cones(nonneg=3)}, "shape"),
        ({"q": [1.0, np.nan], "A": np.eye(2), "b": [0, 0], "cones": Cones(nonneg=2)}, "NaN"),
        ({"q": [1.0, 1.0], "A": np.eye(2), "b": [0, np.inf], "cones": Cones(nonneg=2)}, "NaN"),
        ({"q": [1.0, 1.0], "A": np.eye(2), "b": [0, 0], "cones": Cones(nonneg=3)}, "cones cover"),
        ({"q": [1.0, 1.0], "A": np.eye(2), "b": [0, 0], "cones": Cones(soc=(3,))}, "cones cover"),
        ({"q": [1.0, 1.0], "A": np.eye(2), "b": [0, 0], "cones": Cones(nonneg=2),
          "P": [[1, 1], [0, 1]]}, "symmetric"),
        ({"q": [1.0, 1.0], "A": np.eye(2), "b": [0, 0], "cones": Cones(nonneg=2),
          "P": np.eye(3)}, "shape"),
        ({"q": [], "A": np.zeros((0, 0)), "b": [], "cones": Cones()}, "no variables"),
    ],
)
def test_bad_problem_data(kwargs, match):
    with pytest.raises(go.InvalidProblemError, match=match):
        ConicProblem(**kwargs)


def test_bad_cones():
    with pytest.raises(go.InvalidProblemError, match="dimension"):
        Cones(soc=(0,))
    with pytest.raises(go.InvalidProblemError, match="non-negative"):
        Cones(nonneg=-1)


def test_unknown_solver_lists_known_ones():
    with pytest.raises(go.SolverNotFoundError, match="known solvers: .*clarabel"):
        solve(LP, solver="gurobi-please")


def test_solver_without_the_kind_names_those_with_it():
    socp = ConicProblem.from_blocks([1.0, 0.0], soc=[(-np.eye(2), [1.0, 0.0])])
    with pytest.raises(go.SolverNotFoundError, match="cannot solve SOCP.*clarabel"):
        solve(socp, solver="osqp")


def test_uninstalled_solver_says_how_to_install():
    missing = [n for n, b in go.solvers.BACKENDS.items() if not b.installed and "lp" in b.kinds]
    if not missing:
        pytest.skip("every known backend is installed here")
    with pytest.raises(go.SolverNotFoundError, match="pip install"):
        solve(LP, solver=missing[0])


def test_resolve_checks_shapes():
    prep = prepare(LP, solver="clarabel")
    with pytest.raises(go.InvalidProblemError, match="shape"):
        prep.solve(b=[1.0, 2.0, 3.0])
    with pytest.raises(go.InvalidProblemError, match="NaN"):
        prep.solve(q=[np.nan, 1.0])


def test_bad_setting_is_an_error():
    with pytest.raises(go.InvalidProblemError, match="setting"):
        solve(LP, solver="clarabel", not_a_setting=3)


def test_default_solver_per_kind_is_installed():
    for kind in ("lp", "qp", "socp"):
        assert go.solvers.default_solver(kind) in available_solvers(kind)
    assert solve(LP).solver == go.solvers.default_solver("lp")


def test_optimal_is_checked_not_trusted():
    """A backend's 'solved' with a bad x is downgraded by graspopt's check."""
    from graspopt.solvers.result import Status, finish

    r = finish(LP, "fake", Status.OPTIMAL, "solved", np.array([-1.0, 0.0]))
    assert r.status is Status.OPTIMAL_INACCURATE
    r = finish(LP, "fake", Status.OPTIMAL, "solved", np.array([np.nan, 0.0]))
    assert r.status is Status.NUMERICAL_ERROR and r.x is None


def test_exception_hierarchy():
    for cls in (go.InvalidObjectError, go.SolverNotFoundError, go.PlanningError,
                go.SolverError, go.InvalidProblemError, go.KinematicsError):
        assert issubclass(cls, go.GraspOptError)
    assert issubclass(go.AccuracyWarning, go.GraspOptWarning)


_GARBAGE = st.one_of(
    st.text(max_size=3),
    st.just([[1.0, 2.0], [3.0]]),
    st.just([1.0, float("nan")]),
    st.just([1.0, float("inf")]),
    st.just([1j, 1.0]),
    st.just(None),
    st.just({"a": 1}),
    st.lists(st.floats(allow_nan=False, allow_infinity=False, width=32), min_size=3,
             max_size=4),
    st.just(np.zeros((2, 2, 2))),
)


@settings(max_examples=60, deadline=None)
@given(field=st.sampled_from(["q", "G", "h", "A", "b", "P"]), value=_GARBAGE)
def test_garbage_problem_data_is_an_invalid_problem_error(field, value):
    """Random bad data in any argument: an InvalidProblemError, never another exception."""
    data = {"q": [1.0, 1.0], "G": -np.eye(2), "h": [0.0, 0.0], "A": [[1.0, 1.0]], "b": [1.0],
            "P": np.eye(2)}
    data[field] = value
    try:
        p = ConicProblem.from_blocks(data["q"], P=data["P"], eq=(data["A"], data["b"]),
                                     ineq=(data["G"], data["h"]))
    except go.InvalidProblemError:
        return
    # only a well-formed value may get through, and then the problem solves
    assert solve(p).status in tuple(go.solvers.Status)


def test_large_qps_leave_the_dense_default():
    from graspopt.solvers.registry import DENSE_DEFAULT_LIMIT, LARGE_DEFAULT

    small = ConicProblem.from_blocks([1.0, 1.0], P=np.eye(2), ineq=(-np.eye(2), [-1.0, -1.0]))
    assert solve(small).solver == go.solvers.default_solver("qp")
    n = 40
    m = DENSE_DEFAULT_LIMIT // n + 1
    rng = np.random.default_rng(0)
    G = rng.normal(size=(m, n))
    big = ConicProblem.from_blocks(np.ones(n), P=np.eye(n), ineq=(G, np.ones(m)))
    r = solve(big)
    assert r.solver == LARGE_DEFAULT and r.status is go.solvers.Status.OPTIMAL


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), z=st.integers(0, 2), ln=st.integers(0, 3),
       soc=st.lists(st.integers(1, 4), max_size=3), quad=st.booleans())
def test_fused_check_equals_plain_check(seed, z, ln, soc, quad):
    """The fused residual check (re-solves) gives the plain check's numbers."""
    from graspopt.solvers.result import _Checker

    rng = np.random.default_rng(seed)
    n = 3
    m = z + ln + sum(soc)
    if m == 0:
        return
    P = None
    if quad:
        F = rng.normal(size=(n, n))
        P = F @ F.T
    p = ConicProblem(q=rng.normal(size=n), A=rng.normal(size=(m, n)), b=rng.normal(size=m),
                     cones=Cones(z, ln, tuple(soc)), P=P)
    ch = _Checker(p)
    x, y = rng.normal(size=n), rng.normal(size=m)
    plain = ch.check(x, y, p.b, p.q)  # first check: plain
    assert ch._layout is None
    fused = ch.check(x, y, p.b, p.q)  # second: laid out and fused
    assert ch._layout is not None
    np.testing.assert_allclose(fused, plain, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(ch._plain(x, y, p.b, p.q), plain, rtol=1e-12)
