"""The exact (vertex-enumeration) closure path against the LP, and issue 16.5's margins."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspopt as go
from graspopt.closure import force_closure
from graspopt.closure._exact import closure_lp_vertices

LP = go.solvers.available_solvers("lp")


@st.composite
def grasps(draw):
    k = draw(st.integers(2, 5))
    model = draw(st.sampled_from(["frictionless", "point_friction", "soft_finger"]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    ang = rng.uniform(0, 2 * np.pi, k)
    p = np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.01, 2.0) + rng.normal(size=2)
    n = (p.mean(0) - p) + rng.normal(scale=draw(st.sampled_from([0.05, 0.4, 1.5])), size=(k, 2))
    n[np.linalg.norm(n, axis=1) < 1e-6] = [1.0, 0.0]
    degenerate = draw(st.sampled_from([None, None, "parallel", "collinear", "repeated"]))
    if degenerate == "parallel":  # every normal the same: rank-deficient equalities
        n[:] = n[0]
    elif degenerate == "collinear":  # contacts on one line, normals across it
        p = p[0] + np.outer(rng.uniform(-1, 1, k), rng.normal(size=2))
        n[:] = [[-p[1, 1] + p[0, 1], p[1, 0] - p[0, 0]]] * np.sign(rng.normal(size=(k, 1)))
    elif degenerate == "repeated" and k >= 2:
        p[1], n[1] = p[0], n[0]
    c = p.mean(0)
    mu = rng.uniform(0.02, 1.0, k) if draw(st.booleans()) else float(rng.uniform(0.02, 1.0))
    return go.Grasp(p, n, mu=mu, model=model, origin=c)


@settings(max_examples=80, deadline=None)
@given(grasps())
def test_fast_path_equals_the_lp(g):
    fast = force_closure(g)
    for solver in ("clarabel", "highs"):
        lp = force_closure(g, solver=solver)
        assert lp.solver_result is not None
        assert fast.closed == lp.closed
        assert fast.rank == lp.rank
        if np.isinf(lp.margin):
            assert fast.margin == lp.margin
        else:
            assert fast.margin == pytest.approx(lp.margin, abs=2e-7, rel=1e-6)
    assert (fast.margin > 0) == fast.closed


def test_vertex_enumeration_is_used_and_matches_a_dense_lp():
    """The kernel answers full-rank cases; scipy's simplex (shares no code) agrees."""
    from scipy.optimize import linprog

    rng = np.random.default_rng(5)
    for _ in range(60):
        g_ = int(rng.integers(4, 11))
        W = rng.normal(size=(3, g_))
        status, d, rank = closure_lp_vertices(W)
        assert status == 1 and rank == 3
        A_eq = np.r_[np.c_[W, np.zeros(3)], [np.r_[np.ones(g_), 0.0]]]
        A_ub = np.r_[np.c_[-np.eye(g_), np.ones(g_)], [np.r_[np.zeros(g_), 1.0]]]
        r = linprog(np.r_[np.zeros(g_), -1.0], A_ub=A_ub, b_ub=np.r_[np.zeros(g_), 1.0],
                    A_eq=A_eq, b_eq=np.r_[0, 0, 0, 1.0], bounds=(None, None), method="highs")
        assert r.status == 0
        assert d == pytest.approx(-r.fun, abs=1e-9)


def _rank_deficient_grasps():
    m = go.maximal_inscribed_circle([[0, 0], [0.08, 0], [0, 0.06]])
    inc = go.Grasp(m.points, m.normals, model="frictionless", origin=m.center)
    anti = go.Grasp([[0, -1.0], [0, 1.0]], [[0, 1.0], [0, -1.0]], model="frictionless")
    rect = go.Grasp([[1, 0], [0, 0.5], [-1, 0], [0, -0.5]],
                    [[-1, 0], [0, -1], [1, 0], [0, 1]], model="frictionless")
    doubled = go.Grasp([[0, -1], [0, 1], [0, -1], [0, 1]], [[0, 1], [0, -1], [0, 1], [0, -1]],
                       model="frictionless")
    square3 = go.Grasp([[1, 0], [-1, 0], [0, 1]], [[-1, 0], [1, 0], [0, -1]],
                       model="frictionless")
    return {"incircle": inc, "antipodal": anti, "rectangle_midpoints": rect,
            "doubled_pair": doubled, "three_midpoints": square3}


@pytest.mark.parametrize("name", list(_rank_deficient_grasps()))
@pytest.mark.parametrize("solver", [None, "clarabel", "highs", "daqp"])
def test_frictionless_rank_deficient_margin_is_not_positive(name, solver):
    """Issue 16.5: closed=False came with margin 0.17 to 0.5; margin > 0 iff closed."""
    if solver is not None and solver not in LP:
        pytest.skip(f"{solver} not installed")
    r = force_closure(_rank_deficient_grasps()[name], solver=solver)
    assert not r.closed
    assert r.rank < 3
    assert r.margin <= 0.0


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(3, 8), st.floats(-14, 1))
def test_rank_equals_matrix_rank_near_the_threshold(seed, g, log_smin):
    """The Gram-determinant shortcut never changes the rank numpy would report with the
    documented threshold: ``1e-10 max(1, m)`` for ``m = max |W|``, and ``1e-10 m`` below
    0.5 (relative there, so the rank does not depend on the generators' unit)."""
    rng = np.random.default_rng(seed)
    U, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    V, _ = np.linalg.qr(rng.normal(size=(g, 3)))
    s = np.array([rng.uniform(0.5, 3.0), rng.uniform(0.01, 1.0), 10.0**log_smin])
    W = (U * s) @ V.T
    _, _, rank = closure_lp_vertices(np.array(W, order="C"))
    m = np.abs(W).max()
    assert rank == np.linalg.matrix_rank(W, tol=1e-10 * (m if m < 0.5 else max(1.0, m)))


@settings(max_examples=100, deadline=None)
@given(grasps())
def test_compiled_wrenches_are_the_grasps_own(g):
    """The compiled generators are bit for bit Grasp.primitive_wrenches(scaled=True)."""
    from graspopt.closure._exact import contact_wrenches

    W = contact_wrenches(g.points, g.normals, g.mu, g.origin, g.torque_scale, g.d == 1)
    np.testing.assert_array_equal(W, g.primitive_wrenches(scaled=True))


def test_bad_arguments_name_themselves():
    g = _rank_deficient_grasps()["antipodal"]
    with pytest.raises(go.InvalidInputError, match="grasp"):
        force_closure(None)
    with pytest.raises(go.InvalidInputError, match="grasp"):
        go.ferrari_canny(g.points)
    for bad in (np.nan, -1.0, "x"):
        with pytest.raises(go.InvalidInputError, match="tol"):
            force_closure(g, tol=bad)


def test_exact_answer_carries_the_lp_on_demand():
    g = go.select_grasp("problems/objects/triangle_345.json")
    r = force_closure(g)
    assert r.exact and r._solver_result is None  # the decision needed no solver
    res = r.solver_result  # solved on first access, the solver layer's default
    assert res is not None and res.found
    assert float(res.x[-1]) == pytest.approx(r.margin, abs=1e-7)
    assert r.solver_result is res
    lp = force_closure(g, solver="highs")
    assert not lp.exact and lp.solver_result.solver == "highs"
