"""Input contract of Grasp, force/form closure, ferrari_canny, closure_batch, select_grasp.

Invalid inputs must raise a GraspOptError naming the argument; valid random inputs must
give answers that agree with an independent check (scipy's linprog on the closure LP
written here, a dense sampling of the support function). No case may raise a raw
exception or accept nonsense (docs/contract_closure_hand.md).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

import graspopt as go
from graspopt.closure import CLOSURE_TOL, closure_batch

from ..oracles import closure_oracle, generators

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
# generators, lp_margin and the undecidable band: tests/oracles.py (shared by every suite)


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
    verdict, d, rank = closure_oracle(W, tol=CLOSURE_TOL)
    assume(verdict is not None)
    r = go.force_closure(g)
    assert r.closed == verdict
    assert (r.margin > 0) == r.closed
    if rank == 3 and np.isfinite(d):
        # rel 1e-7, not tighter: the reference is scipy's HiGHS LP, whose primal/dual
        # feasibility tolerance is 1e-7, so its d* is itself only good to about 1e-7
        # relative (a draw with |d*| ~ 12 differed by 1.1e-8 relative, both answers right)
        assert r.margin == pytest.approx(d, rel=1e-7, abs=1e-7)
    rf = go.form_closure(g)
    Wf = generators(g.points, g.normals, g.mu, "frictionless", g.origin, g.torque_scale)
    verdict_f, _, _ = closure_oracle(Wf, tol=CLOSURE_TOL)
    assume(verdict_f is not None)
    assert rf.closed == verdict_f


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
    verdict, _, _ = closure_oracle(W)
    assume(verdict is not None)
    # eps > 0 iff the generators positively span R^3 (the LP's closure)
    assert (eps > 1e-12) == verdict


def _radial_with_one_normal_off(off: float, back: float = 0.0) -> go.Grasp:
    """Five frictionless contacts with radial normals (moments all zero: rank 2), one
    normal turned by ``off`` rad (and another by ``-back``): the draw a fresh run found
    at 1e-12."""
    ang = np.linspace(0.0, 2 * np.pi, 5, endpoint=False)
    P = 0.05 * np.c_[np.cos(ang), np.sin(ang)]
    tilt = np.r_[off, 0.0, -back, 0.0, 0.0]
    return go.Grasp(P, -np.c_[np.cos(ang + tilt), np.sin(ang + tilt)], model="frictionless")


def test_the_oracle_leaves_near_degenerate_draws_undecided():
    """The regression of a fresh draw (one normal 1e-12 off): undecidable, not a verdict;
    with two normals turned 0.1 rad either way it is decided, and closed (the moments now
    take both signs)."""
    for off in (1e-12, 1e-9):
        g = _radial_with_one_normal_off(off)
        W = generators(g.points, g.normals, g.mu, g.model, g.origin, g.torque_scale)
        assert closure_oracle(W)[0] is None
    g = _radial_with_one_normal_off(0.1, back=0.1)
    W = generators(g.points, g.normals, g.mu, g.model, g.origin, g.torque_scale)
    assert closure_oracle(W)[0] is True
    assert closure_batch(W[None])[0][0]


@FAST
@given(st.lists(grasps(model="frictionless"), min_size=1, max_size=5))
@example([_radial_with_one_normal_off(1e-12)])
def test_closure_batch_agrees_with_linprog(gs):
    k = gs[0].k
    gs = [g for g in gs if g.k == k]
    W = np.stack([generators(g.points, g.normals, g.mu, g.model, g.origin, g.torque_scale)
                  for g in gs])
    closed, eps = closure_batch(W)
    assert closed.shape == eps.shape == (len(gs),)
    for Wi, c, e in zip(W, closed, eps, strict=True):
        verdict, _, _ = closure_oracle(Wi)
        if verdict is None:
            continue
        assert c == verdict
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
    verdict, _, _ = closure_oracle(W)
    if verdict is not None:
        assert g.info["closure"].closed == verdict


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
