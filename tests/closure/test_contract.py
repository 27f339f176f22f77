"""Input contract of Grasp, force/form closure, ferrari_canny, closure_batch, select_grasp.

Invalid inputs must raise a GraspOptError naming the argument; valid random inputs must
give answers that agree with an independent check (scipy's linprog on the closure LP
written here, a dense sampling of the support function). No case may raise a raw
exception or accept nonsense (docs/contract_closure_hand.md).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import graspopt as go
from graspopt.closure import CLOSURE_TOL, closure_batch

FAST = settings(max_examples=40, deadline=None)
P3 = np.array([[1.0, 0.0], [-0.5, 0.8], [-0.5, -0.8]])
G3 = go.Grasp(P3, -P3, mu=0.5)
TRI = [[0.0, 0.0], [0.1, 0.0], [0.0, 0.1]]

BAD_ARRAYS = [np.nan, np.inf, "abc", 1j, [[1, 2], [3]], None, [], [[np.nan, 0.0]] * 3,
              [[1j, 0.0]] * 3, [[0.0, 0.0, 0.0]] * 3]


def _raises(name, fn):
    with pytest.raises(go.GraspOptError) as e:
        fn()
    assert name in str(e.value), str(e.value)


# ------------------------------------------------------------------ independent LP
def generators(points, normals, mu, model, origin, ts):
    """Primitive wrenches written from the contact model, not the package's code."""
    cols = []
    for p, n, m in zip(points, normals, mu, strict=True):
        n = n / np.hypot(*n)
        t = np.array([-n[1], n[0]])
        dirs = [n] if model == "frictionless" else [n + m * t, n - m * t]
        for f in dirs:
            r = p - origin
            cols.append([f[0], f[1], (r[0] * f[1] - r[1] * f[0]) / ts])
    return np.array(cols).T


def lp_margin(W):
    """d* of max d s.t. W lam = 0, sum lam = 1, lam_i >= d, d <= 1 (scipy HiGHS)."""
    g = W.shape[1]
    c = np.r_[np.zeros(g), -1.0]
    A_eq = np.vstack([np.c_[W, np.zeros(3)], np.r_[np.ones(g), 0.0]])
    b_eq = np.r_[np.zeros(3), 1.0]
    A_ub = np.c_[-np.eye(g), np.ones(g)]
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(g), A_eq=A_eq, b_eq=b_eq,
                  bounds=[(None, None)] * g + [(None, 1.0)], method="highs")
    if res.status == 2:
        return -np.inf
    assert res.status == 0, res.message
    return -res.fun


@st.composite
def grasps(draw, model=None):
    k = draw(st.integers(2, 5))
    ang = np.array(draw(st.lists(st.floats(0, 2 * np.pi), min_size=k, max_size=k)))
    rad = np.array(draw(st.lists(st.floats(0.02, 0.2), min_size=k, max_size=k)))
    tilt = np.array(draw(st.lists(st.floats(-1.0, 1.0), min_size=k, max_size=k)))
    P = np.c_[rad * np.cos(ang), rad * np.sin(ang)]
    N = -np.c_[np.cos(ang + tilt), np.sin(ang + tilt)]
    mu = draw(st.floats(0.0, 1.0))
    model = model or draw(st.sampled_from(["frictionless", "point_friction", "soft_finger"]))
    return go.Grasp(P, N, mu=mu, model=model)


# ------------------------------------------------------------------ valid: checked
@FAST
@given(grasps())
def test_force_closure_agrees_with_linprog(g):
    W = generators(g.points, g.normals, g.mu, g.model, g.origin, g.torque_scale)
    # wrenches within 1e-6 of spanning only a plane: the reference LP's own tolerance
    # (HiGHS, 1e-7) decides feasibility there, so neither answer is a reference
    sv = np.linalg.svd(W, compute_uv=False)
    assume(len(sv) < 3 or not 1e-12 < sv[2] / sv[0] < 1e-6)
    d = lp_margin(W)
    rank = np.linalg.matrix_rank(W, tol=1e-9)
    assume(not np.isfinite(d) or abs(d) > 1e-6)
    # |d| of 1e3 or more needs multipliers of that size: wrenches a hair from dependent
    # (a random run found normals 1e-7 apart, d = -1.8e7), where 1e-8 agreement is luck
    assume(not np.isfinite(d) or abs(d) < 1e3)
    r = go.force_closure(g)
    assert r.closed == bool(rank == 3 and d > CLOSURE_TOL)
    assert (r.margin > 0) == r.closed
    if rank == 3 and np.isfinite(d):
        assert r.margin == pytest.approx(d, rel=1e-8, abs=1e-7)
    rf = go.form_closure(g)
    Wf = generators(g.points, g.normals, g.mu, "frictionless", g.origin, g.torque_scale)
    df = lp_margin(Wf)
    assume(not np.isfinite(df) or abs(df) > 1e-6)
    assert rf.closed == bool(np.linalg.matrix_rank(Wf, tol=1e-9) == 3 and df > 1e-7)


@FAST
@given(grasps(), st.sampled_from(["l1", "linf"]))
def test_ferrari_canny_inside_every_support_plane(g, norm):
    eps = go.ferrari_canny(g, norm=norm)
    assert eps >= 0
    W = generators(g.points, g.normals, g.mu, g.model, g.origin, g.torque_scale)
    u = np.random.default_rng(0).normal(size=(4000, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    if norm == "l1":
        h = (u @ W).max(axis=1)
    else:  # one normal force per contact in [0, 1]: sum over contacts of max(0, best edge)
        per = W.shape[1] // g.k
        h = sum(np.maximum(0.0, (u @ W[:, i * per:(i + 1) * per]).max(1)) for i in range(g.k))
    # the eps-ball lies inside the wrench space: no support value below eps
    assert eps <= max(h.min(), 0.0) + 1e-9
    d = lp_margin(W)
    assume(not np.isfinite(d) or abs(d) > 1e-6)
    # eps > 0 iff the generators positively span R^3 (the LP's closure)
    assert (eps > 1e-12) == bool(np.linalg.matrix_rank(W, tol=1e-9) == 3 and d > 0)


@FAST
@given(st.lists(grasps(model="frictionless"), min_size=1, max_size=5))
def test_closure_batch_agrees_with_linprog(gs):
    k = gs[0].k
    gs = [g for g in gs if g.k == k]
    W = np.stack([generators(g.points, g.normals, g.mu, g.model, g.origin, g.torque_scale)
                  for g in gs])
    closed, eps = closure_batch(W)
    assert closed.shape == eps.shape == (len(gs),)
    for Wi, c, e in zip(W, closed, eps, strict=True):
        d = lp_margin(Wi)
        if np.isfinite(d) and abs(d) < 1e-6:
            continue
        assert c == bool(np.linalg.matrix_rank(Wi, tol=1e-9) == 3 and d > 0)
        assert (e > 0) == c


@settings(max_examples=12, deadline=None)
@given(st.integers(3, 7), st.floats(0.2, 1.0), st.integers(0, 10**6))
def test_select_grasp_closed_is_checked(n, mu, seed):
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    assume(np.diff(np.r_[ang, ang[0] + 2 * np.pi]).max() < np.pi * 0.9)
    poly = 0.05 * np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.6, 1.0, (n, 1))
    try:
        obj = go.as_object(poly)
    except go.InvalidObjectError:
        assume(False)
    g = go.select_grasp(obj, mu=mu)
    assert obj.segments.distance(g.points).max() < 1e-9  # contacts on the boundary
    W = generators(g.points, g.normals, g.mu, g.model, g.origin, g.torque_scale)
    d = lp_margin(W)
    if abs(d) > 1e-6:
        assert g.info["closure"].closed == bool(np.linalg.matrix_rank(W, tol=1e-9) == 3
                                                and d > 0)


# ------------------------------------------------------------------ invalid: named
@pytest.mark.parametrize("bad", BAD_ARRAYS)
def test_grasp_points_refused(bad):
    _raises("points", lambda: go.Grasp(bad, -P3))


@pytest.mark.parametrize("bad", BAD_ARRAYS)
def test_grasp_normals_refused(bad):
    _raises("normal", lambda: go.Grasp(P3, bad))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -0.1, "0.5", 1j, [0.5, 0.5], [[0.5]] * 3])
def test_grasp_mu_refused(bad):
    _raises("mu", lambda: go.Grasp(P3, -P3, mu=bad))


@pytest.mark.parametrize("bad", [5, "bogus", None, ["x"]])
def test_grasp_model_refused(bad):
    _raises("model", lambda: go.Grasp(P3, -P3, model=bad))


@pytest.mark.parametrize("bad", [np.nan, np.inf, 0.0, -1.0, "1", 1j])
def test_grasp_torque_scale_refused(bad):
    _raises("torque_scale", lambda: go.Grasp(P3, -P3, torque_scale=bad))


@pytest.mark.parametrize("bad", [np.nan, "ab", [0.0], [0, 0, 0], 1j])
def test_grasp_origin_refused(bad):
    _raises("origin", lambda: go.Grasp(P3, -P3, origin=bad))


@FAST
@given(st.one_of(st.none(), st.integers(), st.text(), st.just(P3)))
def test_closure_grasp_refused(bad):
    for fn in (go.force_closure, go.ferrari_canny):
        _raises("grasp", lambda fn=fn: fn(bad))


@pytest.mark.parametrize("bad", [None, 5, "g", P3])
def test_form_closure_grasp_refused(bad):
    _raises("grasp", lambda: go.form_closure(bad))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -1e-3, "0", None, 1j])
def test_force_closure_tol_refused(bad):
    _raises("tol", lambda: go.force_closure(G3, tol=bad))


def test_force_closure_tol_bool_refused():
    _raises("tol", lambda: go.force_closure(G3, tol=True))


@pytest.mark.parametrize("bad", [5, "bogus-solver"])
def test_force_closure_solver_refused(bad):
    _raises("solver", lambda: go.force_closure(G3, solver=bad))


@pytest.mark.parametrize("bad", [5, "l2", None])
def test_ferrari_canny_norm_refused(bad):
    _raises("norm", lambda: go.ferrari_canny(G3, norm=bad))


@pytest.mark.parametrize("bad", [np.zeros((3, 4)), np.zeros((2, 2, 4)), 5.0])
def test_closure_batch_shape_refused(bad):
    _raises("W", lambda: closure_batch(bad))


@pytest.mark.parametrize("bad", ["abc", np.full((1, 3, 4), np.nan), np.ones((1, 3, 4)) * 1j,
                                 [[[0.0] * 4] * 3, [[0.0] * 4]]])
def test_closure_batch_values_refused(bad):
    _raises("W", lambda: closure_batch(bad))


@pytest.mark.parametrize("bad", [-1.0, np.nan])
def test_closure_batch_tol_refused(bad):
    _raises("tol", lambda: closure_batch(np.random.default_rng(0).normal(size=(1, 3, 5)),
                                         tol=bad))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -1.0, 0.0])
def test_select_grasp_mu_refused(bad):
    _raises("mu", lambda: go.select_grasp(TRI, mu=bad))


@pytest.mark.parametrize("bad", ["0.5", [0.5, 0.5]])
def test_select_grasp_mu_type_refused(bad):
    _raises("mu", lambda: go.select_grasp(TRI, mu=bad))


@pytest.mark.parametrize("bad", [2, 5, "3", None])
def test_select_grasp_fingers_refused(bad):
    _raises("fingers", lambda: go.select_grasp(TRI, fingers=bad))


@pytest.mark.parametrize("bad", ["x", 5, G3])
def test_select_grasp_mic_refused(bad):
    _raises("mic", lambda: go.select_grasp(TRI, mic=bad))


def test_select_grasp_mic_of_another_object_refused():
    m = go.maximal_inscribed_circle([[0, 0], [0.3, 0], [0, 0.15]])
    _raises("mic", lambda: go.select_grasp([[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]], mic=m))
