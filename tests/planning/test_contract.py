"""The planners' input contract: wrapped joint angles, the index pin, bad arguments.

The reference checks here share no code with the planner: fingertip centres from
the hand's published parameters, dense resampling of every segment, and the raw
(not wrapped) joint values of every sample against the joint range.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import graspopt as go
from graspopt.planning import CSpace, PlannerSettings, Roadmap
from graspopt.planning.certify import certify_segments

H = go.MDH.thesis()
LO, HI = H.joint_limits
CS = CSpace(H)
TWO_PI = 2 * np.pi
METHODS = (None, "roadmap", "shortcut", "thesis")


def tips(theta):
    """Fingertip centres (..., 3, 2) from the hand's parameters (independent formula)."""
    beta = np.pi / 2 + TWO_PI * np.arange(3) / 3
    phi = beta + np.asarray(theta)
    bx, by = H.axis_radius * np.cos(beta), H.axis_radius * np.sin(beta)
    return np.stack([bx + H.crank_length * np.cos(phi), by + H.crank_length * np.sin(phi)], -1)


def dense_clearance(W, n=3000):
    """Smallest fingertip-pair clearance over every segment sampled at n points (m)."""
    W = np.asarray(W, float)
    s = np.linspace(0.0, 1.0, n)[:, None, None]
    P = (W[:-1] + s * (W[1:] - W[:-1])).reshape(-1, 3)
    c = tips(P)
    d = [np.linalg.norm(c[:, i] - c[:, j], axis=1) for i, j in ((0, 1), (1, 2), (2, 0))]
    return float(np.min(d)) - 2 * H.tip_radius


def raw_in_range(W, n=200):
    """Every densely sampled joint value (not wrapped) inside [LO, HI]."""
    W = np.asarray(W, float)
    s = np.linspace(0.0, 1.0, n)[:, None, None]
    P = W[:-1] + s * (W[1:] - W[:-1])
    return bool(np.all((P >= LO - 1e-12) & (P <= HI + 1e-12)))


def wrapped(t):
    """Reference wrap: the representative of t mod 2 pi in [LO, LO + 2 pi)."""
    return LO + np.mod(np.asarray(t, float) - LO, TWO_PI)


# ----------------------------------------------------------- the reproducer
@pytest.mark.parametrize("method", METHODS)
def test_wrapped_start_never_sweeps_through_the_pin(method):
    start, goal = [TWO_PI + 1.0, 3.0, 5.0], [5.0, 3.0, 1.0]
    p = go.plan_path(H, start, goal, method=method)
    W = p.waypoints
    np.testing.assert_allclose(W[0], [1.0, 3.0, 5.0], atol=1e-12)
    np.testing.assert_allclose(W[-1], goal)
    assert raw_in_range(W)
    assert dense_clearance(W) > p.certified_margin * 0.999


def test_certification_refuses_a_pin_crossing_segment_and_accepts_a_wrapped_one():
    a = np.array([5.0, 3.0, 1.0])
    b = np.array([TWO_PI + 1.0, 3.0, 1.0])  # joint 0 from 5.0 up through 2 pi - gamma/2
    assert dense_clearance([a, b]) > 0.0  # free of self-collision, but across the pin
    assert not certify_segments(CS, a[None], b[None], 0.0)[0]
    assert not go.planning.certify_path(CS, [a, b])
    # the same motion as 1.0 -> 1.5, written 2 pi higher: does not cross the pin
    c, d = np.array([1.0, 3.0, 5.0]), np.array([1.5, 3.0, 5.0])
    k = certify_segments(CS, np.array([c, c + TWO_PI]), np.array([d, d + TWO_PI]), 0.0)
    assert k[0] and k[1]


angle = st.floats(LO + 1e-3, HI - 1e-3)
turns = st.integers(-3, 3)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(a=st.tuples(st.floats(-4 * np.pi, 4 * np.pi), st.floats(-4 * np.pi, 4 * np.pi),
                   st.floats(-4 * np.pi, 4 * np.pi)),
       d=st.tuples(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0), st.floats(-3.0, 3.0)))
def test_certified_segments_are_free_and_pin_free_anywhere(a, d):
    A = np.array(a)
    B = A + np.array(d)
    if certify_segments(CS, A[None], B[None], 0.0)[0]:
        assert dense_clearance([A, B], 2000) > 0.0
        s = np.linspace(0.0, 1.0, 2000)[:, None]
        w = np.mod(A + s * (B - A), TWO_PI)
        assert np.all((w >= LO - 1e-9) & (w <= HI + 1e-9))  # never behind the pin


@st.composite
def queries(draw):
    """A start and a goal out of collision, each joint offset by 2 pi k."""
    while True:
        S = np.array([draw(angle) for _ in range(3)])
        G = np.array([draw(angle) for _ in range(3)])
        if min(CS.clearance(S), CS.clearance(G)) > 2e-3:
            break
    kS = np.array([draw(turns) for _ in range(3)])
    kG = np.array([draw(turns) for _ in range(3)])
    return S, G, S + TWO_PI * kS, G + TWO_PI * kG


@pytest.mark.parametrize("method,metric,n", [(None, "euclidean", 30), (None, "time", 8),
                                             ("roadmap", "euclidean", 20),
                                             ("shortcut", "euclidean", 4),
                                             ("thesis", "euclidean", 12)])
def test_random_wrapped_queries(method, metric, n):
    @settings(max_examples=n, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(q=queries())
    def check(q):
        S, G, start, goal = q
        p = go.plan_path(H, start, goal, method=method, metric=metric)
        W = p.waypoints
        np.testing.assert_allclose(W[0], wrapped(start), atol=1e-9)
        np.testing.assert_allclose(W[-1], wrapped(goal), atol=1e-9)
        np.testing.assert_allclose(W[0], S, atol=1e-9)
        assert H.in_range(W).all() and raw_in_range(W)
        assert dense_clearance(W) > 0.0

    check()


def test_pin_and_wrap_edges():
    with pytest.raises(go.PlanningError, match="start.*joint range"):
        go.plan_path(H, [0.1, 3.0, 5.0], [5.0, 3.0, 1.0])
    with pytest.raises(go.PlanningError, match="goal.*joint range"):
        go.plan_path(H, [1.0, 3.0, 5.0], [5.0, 3.0, TWO_PI - 0.1])
    # exactly on a limit, written 2 pi lower, is the limit itself
    p = go.plan_path(H, [LO - TWO_PI, 3.0, 5.0], [HI, 3.0, 1.0])
    np.testing.assert_allclose(p.waypoints[0], [LO, 3.0, 5.0], atol=1e-12)
    assert raw_in_range(p.waypoints)


# ------------------------------------------------------------------- bad arguments
S0, G0 = [1.0, 1.0, 1.0], [2.0, 3.0, 1.5]
BAD = [
    (dict(objects=None), "objects"),
    (dict(objects=5), "objects"),
    (dict(objects="wall"), "objects"),
    (dict(start=[np.nan, 1.0, 1.0]), "start"),
    (dict(start=[1.0, 1.0]), "start"),
    (dict(goal=[[1.0, 1.0, 1.0]]), "goal"),
    (dict(goal="1,2,3"), "goal"),
    (dict(goal=["1", "2", "3"]), "goal"),
    (dict(start=[1.0 + 1j, 1.0, 1.0]), "start"),
    (dict(start=[1.0, [1.0], 1.0]), "start"),
    (dict(start=None), "start"),
    (dict(method="rrt"), "planner"),
    (dict(method=5), "planner"),
    (dict(metric="fuel"), "metric"),
    (dict(metric=None), "metric"),
    (dict(metric=["time"]), "metric"),
    (dict(tol=-1.0), "tol"),
    (dict(tol=np.nan), "tol"),
    (dict(tol=np.inf), "tol"),
    (dict(tol="0.1"), "tol"),
    (dict(margin=-1e-4), "margin"),
    (dict(margin=np.nan), "margin"),
    (dict(margin=2e-3), "margin"),
    (dict(tau0=3e-3), "tau0"),
    (dict(tau1="big"), "tau1"),
    (dict(optimize="yes"), "optimize"),
    (dict(roadmap="x"), "roadmap"),
    (dict(settings={"metric": "time"}), "settings"),
    (dict(hand=None), "hand"),
]


@pytest.mark.parametrize("kw,name", BAD, ids=[f"{k}" for k, _ in BAD])
def test_bad_arguments_name_the_argument(kw, name):
    args = dict(hand=H, start=S0, goal=G0)
    args.update(kw)
    with pytest.raises(go.InvalidInputError, match=name):
        go.plan_path(args.pop("hand"), args.pop("start"), args.pop("goal"), **args)


def test_a_roadmap_of_another_hand_is_refused():
    other = go.MDH(tip_radius=0.011)
    R = Roadmap(other, n=200, k=8)
    with pytest.raises(go.InvalidInputError, match="roadmap"):
        go.plan_path(H, S0, G0, roadmap=R)


# ------------------------------------------------------- settings and owned roadmaps
def test_settings_are_frozen_and_equivalent_to_keywords():
    s = PlannerSettings(metric="time", margin=2e-4)
    assert s.tol == 0.02
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.metric = "euclidean"
    S, G = np.full(3, LO), np.full(3, HI)
    a = go.plan_path(H, S, G, settings=s)
    b = go.plan_path(H, S, G, metric="time", margin=2e-4)
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    assert a.certified_margin == 2e-4


def test_an_owned_roadmap_answers_the_same_whatever_came_before():
    rng = np.random.default_rng(4)
    qs = []
    while len(qs) < 8:
        a, b = rng.uniform(LO, HI, (2, 3))
        if min(CS.clearance(a), CS.clearance(b)) > 2e-3 and \
                not certify_segments(CS, a[None], b[None], 1e-4)[0]:
            qs.append((a, b))
    first = [go.plan_path(H, a, b, roadmap=Roadmap(H, n=800, k=12)).waypoints for a, b in qs]
    shared = Roadmap(H, n=800, k=12)
    for a, b in qs[::-1]:  # other queries first, in the other order
        go.plan_path(H, b, a, roadmap=shared, metric="time")
    again = [go.plan_path(H, a, b, roadmap=shared).waypoints for a, b in qs]
    for x, y in zip(first, again, strict=True):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("vmax", [0.0, -1.0, np.nan, np.inf, [1.0, 2.0], "fast"])
def test_trajectory_refuses_bad_speed_limits(vmax):
    p = go.plan_path(H, S0, G0)
    with pytest.raises(go.InvalidInputError, match="vmax"):
        p.trajectory(vmax)


@pytest.mark.parametrize("n", [0, -3, 2.5, "10"])
def test_sample_refuses_bad_counts(n):
    with pytest.raises(go.InvalidInputError, match="n must"):
        go.plan_path(H, S0, G0).sample(n)


def test_certify_path_input():
    with pytest.raises(go.InvalidInputError, match="waypoints"):
        go.planning.certify_path(CS, [1.0, 2.0, 3.0])
    with pytest.raises(go.InvalidInputError, match="waypoints"):
        go.planning.certify_path(CS, "abc")
    W = np.array([[1.0, 1.0, 1.0], [np.nan, 1.0, 1.0]])
    assert not go.planning.certify_path(CS, W)  # never a certificate for NaN
    assert not go.planning.certify_path(CS, [[1.0, 1.0, 1.0], [np.inf, 1.0, 1.0]])


def test_wrapped_angles_with_an_object_in_the_workspace():
    """The shortcut planner (objects present) also plans from wrapped angles, in range."""
    wall = np.array([[0.3, 0.3], [0.31, 0.3], [0.31, 0.31], [0.3, 0.31]])
    start, goal = np.array([TWO_PI + 1.0, 3.0, 5.0]), np.array([5.0, 3.0, 1.0 - TWO_PI])
    p = go.plan_path(H, start, goal, objects=[wall])
    assert p.method == "shortcut"
    np.testing.assert_allclose(p.waypoints[[0, -1]], [wrapped(start), wrapped(goal)],
                               atol=1e-12)
    assert raw_in_range(p.waypoints) and dense_clearance(p.waypoints) > 0.0
    cs = CSpace(H, (wall,))
    assert go.planning.certify_path(cs, p.waypoints, p.certified_margin)


@settings(max_examples=200, deadline=None)
@given(t=st.tuples(angle, angle, angle), k=st.tuples(turns, turns, turns))
def test_wrap_is_the_angle_mod_two_pi_in_range(t, k):
    t = np.array(t)
    w = CS.wrap(t + TWO_PI * np.array(k), "start")
    np.testing.assert_allclose(w, t, atol=1e-9)
    assert np.all((w >= LO) & (w <= HI))


def test_self_collision_clearance_refuses_nan_and_bad_shapes():
    with pytest.raises(go.InvalidInputError, match="theta"):
        go.self_collision_clearance(H, [np.nan, 1.0, 1.0])
    with pytest.raises(go.InvalidInputError, match="theta"):
        go.self_collision_clearance(H, [1.0, 1.0])
    th = np.random.default_rng(5).uniform(LO, HI, (50, 3))
    c = tips(th)
    ref = np.min([np.linalg.norm(c[:, i] - c[:, j], axis=1)
                  for i, j in ((0, 1), (1, 2), (2, 0))], axis=0) - 2 * H.tip_radius
    np.testing.assert_allclose(go.self_collision_clearance(H, th), ref, rtol=1e-12)
