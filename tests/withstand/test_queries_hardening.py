"""Withstand queries on bad and edge-case inputs (issue 16, items 9-11), and the routing of
large batches through the wrench set (same answers as one LP per wrench)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import graspopt as go
from graspopt.withstand.queries import SET_ROUTE_MIN

H = go.MDH.thesis()


@pytest.fixture(scope="module")
def configured():
    obj = go.as_object("problems/objects/triangle_345.json")
    g = go.select_grasp(obj)
    return g, go.solve_ik(H, g, obj=obj)[0]


@pytest.fixture(scope="module")
def wset(configured):
    g, ik = configured
    return go.wrench_set(g, hand=H, ik=ik)


@pytest.mark.parametrize("bad", [[[np.nan, 0, 0]], [[np.inf, 0, 0]], 5.0, [1.0, 2.0],
                                 "abc", [[1, 2, 3], [4, 5]], [[1 + 2j, 0, 0]]])
def test_set_queries_refuse_bad_wrenches(wset, bad):
    for q in (wset.contains, wset.margin, wset.max_scale):
        with pytest.raises(go.GraspOptError):
            q(bad)


def test_set_queries_on_empty_batches(wset):
    assert wset.contains(np.zeros((0, 3))).shape == (0,)
    assert wset.max_scale(np.zeros((0, 3))).shape == (0,)


def test_zero_direction_is_refused(configured, wset):
    g, ik = configured
    with pytest.raises(go.InvalidInputError, match="nonzero"):
        go.max_wrench_scale(g, [0, 0, 0])
    with pytest.raises(go.InvalidInputError, match="nonzero"):
        wset.max_scale([[0.0, 0.0, 0.0]])


@pytest.mark.parametrize("bad", [[[np.nan, 0, 0]], 5.0, "abc", [[1, 2, 3], [4, 5]]])
def test_withstands_refuses_bad_wrenches(configured, bad):
    g, _ = configured
    with pytest.raises(go.GraspOptError, match="wrenches"):
        go.withstands(g, bad)


def test_withstands_on_no_wrenches(configured):
    g, ik = configured
    assert go.withstands(g, np.zeros((0, 3))).shape == (0,)
    assert go.withstands(g, np.zeros((0, 3)), hand=H, ik=ik, method="set").shape == (0,)


@pytest.mark.parametrize("limits", [{"tau_max": -1.0}, {"tau_max": np.nan}, {"f_max": -1.0},
                                    {"mu": "0.5"}, {"mu": [0.5, 0.5]}, {"f_min": np.nan}])
def test_invalid_limits_are_refused(configured, limits):
    g, ik = configured
    for call in (lambda: go.withstands(g, [0, -1.0, 0], hand=H, ik=ik, **limits),
                 lambda: go.wrench_set(g, hand=H, ik=ik, **limits),
                 lambda: go.max_wrench_scale(g, [0, -1.0, 0], hand=H, ik=ik, **limits)):
        with pytest.raises(go.InvalidInputError):
            call()


@pytest.mark.parametrize("length", [-1.0, 0.0, np.nan, "1"])
def test_wrench_set_length_must_be_positive(configured, length):
    g, ik = configured
    with pytest.raises(go.InvalidInputError, match="length"):
        go.wrench_set(g, hand=H, ik=ik, length=length)


def test_ik_of_another_grasp_is_refused(configured):
    g, ik = configured
    other = go.select_grasp(go.as_object("problems/objects/square.json"))
    with pytest.raises(go.InvalidInputError, match="not a solution of this grasp"):
        go.withstands(other, [0, -1.0, 0], hand=H, ik=ik)


def test_large_batches_route_through_the_set_with_the_same_answers(configured, wset):
    g, ik = configured
    rng = np.random.default_rng(11)
    W = rng.uniform(-1, 1, (SET_ROUTE_MIN + 44, 3)) * [60, 60, 1.5]
    # and some exactly on the boundary, where the LP decides
    D = rng.normal(size=(20, 3)) * [1, 1, 0.02]
    W = np.r_[W, wset.max_scale(D)[:, None] * D]
    routed = go.withstands(g, W, hand=H, ik=ik)
    per_lp = go.withstands(g, W, hand=H, ik=ik, method="lp")
    np.testing.assert_array_equal(routed, per_lp)
    assert 0.05 < routed.mean() < 0.95


def _linprog_feasible(g, w, T, tau_max, f_max=None):
    """Feasibility of G x = -w with |f_t| <= mu f_n, 0 <= f_n <= f_max, |T x| <= tau_max,
    by HiGHS through scipy (no graspopt problem code)."""
    k = g.k
    G = np.zeros((3, 2 * k))
    for j in range(k):
        n, t, p = g.normals[j], np.array([-g.normals[j, 1], g.normals[j, 0]]), g.points[j]
        for c, f in enumerate((n, t)):
            G[:, 2 * j + c] = [f[0], f[1], p[0] * f[1] - p[1] * f[0]]
    rows, rhs = [], []
    for j in range(k):
        for sgn in (1, -1):
            r = np.zeros(2 * k)
            r[2 * j + 1], r[2 * j] = sgn, -g.mu[j]
            rows.append(r)
            rhs.append(0.0)
    rows += list(T) + list(-T)
    rhs += [tau_max] * 6
    bounds = [(0, f_max) if i % 2 == 0 else (None, None) for i in range(2 * k)]
    r = linprog(np.zeros(2 * k), A_ub=np.array(rows), b_ub=rhs, A_eq=G, b_eq=-np.asarray(w),
                bounds=bounds, method="highs")
    return r.status == 0


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_withstands_agrees_with_scipy_linprog(configured, wset, u):
    g, ik = configured
    w = np.array(u) * [60, 60, 1.5]
    if abs(wset.margin(w[None])[0]) < 1e-4:
        return  # on the boundary both answers are within tolerance of either
    T = _torque_map(g, ik)
    # with a hand the default normal-force limit is the rated fingertip force tau_max / l_f
    assert go.withstands(g, w, hand=H, ik=ik)[0] == _linprog_feasible(
        g, w, T, H.torque_limit, H.torque_limit / H.crank_length)


def _torque_map(g, ik):
    """tau = T x with x = (f_n, f_t) per contact, by virtual work: finite differences of the
    contact points moving rigidly with their fingers (shares no code with force_model)."""
    T = np.zeros((3, 2 * g.k))
    eps = 1e-7
    R = ik.rotation
    for i, j in enumerate(ik.labeling):
        th = ik.theta.copy()
        th2 = th.copy()
        th2[i] += eps
        c1 = H.contact_points(th, ik.alpha)[i]
        c2 = H.contact_points(th2, ik.alpha)[i]
        dc = (c2 - c1) / eps  # palm frame d(centre)/d(theta_i)
        n, t = g.normals[j], np.array([-g.normals[j, 1], g.normals[j, 0]])
        T[i, 2 * j] = dc @ (R.T @ n)
        T[i, 2 * j + 1] = dc @ (R.T @ t)
    return T


@settings(max_examples=12, deadline=None)
@given(tau=st.floats(0.2, 3.0), f_max=st.floats(5.0, 80.0), mu=st.floats(0.2, 1.0),
       seed=st.integers(0, 2**16))
def test_routing_gives_the_per_wrench_answers_for_any_limits(configured, tau, f_max, mu, seed):
    g, ik = configured
    lim = {"tau_max": tau, "f_max": f_max, "mu": mu}
    S = go.wrench_set(g, hand=H, ik=ik, **lim)
    rng = np.random.default_rng(seed)
    W = rng.uniform(-1, 1, (SET_ROUTE_MIN, 3)) * [60, 60, 1.5] * min(1.0, tau)
    D = rng.normal(size=(8, 3)) * [1, 1, 0.02]
    W = np.r_[W, S.max_scale(D)[:, None] * D]  # on the boundary
    np.testing.assert_array_equal(go.withstands(g, W, hand=H, ik=ik, **lim),
                                  go.withstands(g, W, hand=H, ik=ik, method="lp", **lim))


def test_max_wrench_scale_on_no_directions(configured):
    g, ik = configured
    assert go.max_wrench_scale(g, np.zeros((0, 3)), hand=H, ik=ik).shape == (0,)
