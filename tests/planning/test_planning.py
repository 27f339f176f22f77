"""Certified self-collision-free paths: thesis planner, default planner, certification."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import graspopt as go
from graspopt.planning import OCTANT_DIRECTIONS, CSpace, certify_path
from graspopt.planning.certify import certify_segments
from graspopt.planning.cspace import PAIRS

H = go.MDH.thesis()
LO, HI = H.joint_limits
CS = CSpace(H)


def dense_free(W, n=4000):
    """Independent dense check: clearance at many points of every segment."""
    W = np.asarray(W)
    for a, b in zip(W[:-1], W[1:], strict=True):
        s = np.linspace(0, 1, n)[:, None]
        if go.self_collision_clearance(H, a + s * (b - a)).min() <= 0:
            return False
    return True


def random_pairs(k, seed):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < k:
        a, b = rng.uniform(LO, HI, (2, 3))
        if min(go.self_collision_clearance(H, a), go.self_collision_clearance(H, b)) > 2e-3:
            out.append((a, b))
    return out


def test_clearance_definition():
    assert go.self_collision_clearance(H, [np.pi] * 3) == pytest.approx(-2 * H.tip_radius)
    th = np.random.default_rng(0).uniform(LO, HI, (100, 3))
    c = H.fingertip_centers(th)
    ref = np.min([np.linalg.norm(c[:, i] - c[:, j], axis=1) for i, j in PAIRS], axis=0)
    np.testing.assert_allclose(go.self_collision_clearance(H, th), ref - 2 * H.tip_radius)


def test_octant_table_never_decreases_a_fingertip_distance():
    g = np.linspace(LO, HI, 31)
    T = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    c = H.fingertip_centers(T)
    A = H.beta + T
    J = H.crank_length * np.stack([-np.sin(A), np.cos(A)], -1)
    sgn = np.stack([np.sign(T[:, i] + T[:, j] - 2 * np.pi) for i, j in PAIRS], -1)
    for oct_, d in OCTANT_DIRECTIONS.items():
        m = (sgn == np.array(oct_)).all(1)
        assert m.any()
        for i, j in PAIRS:
            diff = c[m, i] - c[m, j]
            near = np.linalg.norm(diff, axis=1) < 4 * H.tip_radius
            rate = (diff * (J[m, i] * d[i] - J[m, j] * d[j])).sum(-1)
            assert np.all(rate[near] >= -1e-12), (oct_, i, j)


def test_cube_edges_are_free():
    t = np.linspace(LO, HI, 5001)
    for free in range(3):
        for a, b in itertools.product([LO, HI], repeat=2):
            T = np.zeros((len(t), 3))
            others = [k for k in range(3) if k != free]
            T[:, free], T[:, others[0]], T[:, others[1]] = t, a, b
            assert go.self_collision_clearance(H, T).min() > 0.05


def test_certification_is_sound():
    """Certified segments are free under a dense check; a colliding one is refused."""
    rng = np.random.default_rng(3)
    A = rng.uniform(LO, HI, (300, 3))
    B = rng.uniform(LO, HI, (300, 3))
    ok = certify_segments(CS, A, B, 0.0)
    for a, b, k in zip(A, B, ok, strict=True):
        if k:
            assert dense_free([a, b], 2000)
    assert not certify_segments(CS, np.full((1, 3), LO), np.full((1, 3), HI), 0.0)[0]


@pytest.mark.parametrize("method", [None, "thesis"])
@pytest.mark.parametrize("metric", ["euclidean", "time"])
def test_canonical_pair(method, metric):
    S, G = np.full(3, LO), np.full(3, HI)  # the straight line meets the triple point
    p = go.plan_path(H, S, G, method=method, metric=metric)
    np.testing.assert_allclose(p.waypoints[0], S)
    np.testing.assert_allclose(p.waypoints[-1], G)
    assert len(p.waypoints) > 2 and dense_free(p.waypoints)
    assert p.linf_length >= np.abs(G - S).max() - 1e-12
    assert p.length >= np.linalg.norm(G - S) - 1e-12
    assert certify_path(CS, p.waypoints, p.certified_margin)


def test_default_beats_the_thesis_on_the_canonical_pair():
    S, G = np.full(3, LO), np.full(3, HI)
    th = go.plan_path(H, S, G, method="thesis")
    eu = go.plan_path(H, S, G, metric="euclidean")
    ti = go.plan_path(H, S, G, metric="time")
    assert eu.length < th.length and ti.linf_length < th.linf_length


@pytest.mark.parametrize("pair", random_pairs(12, 1), ids=[str(i) for i in range(12)])
def test_random_pairs(pair):
    a, b = pair
    for method in (None, "thesis"):
        p = go.plan_path(H, a, b, method=method)
        np.testing.assert_allclose(p.waypoints[[0, -1]], [a, b])
        assert dense_free(p.waypoints)
        assert H.in_range(p.waypoints).all()


def test_bad_requests():
    with pytest.raises(go.PlanningError, match="collision"):
        go.plan_path(H, [np.pi] * 3, [LO] * 3)
    with pytest.raises(go.PlanningError, match="range"):
        go.plan_path(H, [0.1, 1.0, 1.0], [LO] * 3)
    with pytest.raises(go.InvalidInputError, match="planner"):
        go.plan_path(H, [LO] * 3, [HI] * 3, method="rrt")
    with pytest.raises(go.InvalidInputError, match="metric"):
        go.plan_path(H, [LO] * 3, [HI] * 3, metric="fuel")


def test_object_obstacle_blocking_the_goal():
    # a wall in the palm frame that finger 0's fingertip must cross to reach the goal
    S = np.array([LO + 0.2, LO, LO])
    G = np.array([HI - 0.2, LO, LO])
    th = np.linspace(S[0], G[0], 200)
    tips = H.fingertip_centers(np.c_[th, np.full(200, LO), np.full(200, LO)])[:, 0]
    mid = tips[100]
    wall = np.array([[-0.01, -0.01], [0.01, -0.01], [0.01, 0.01], [-0.01, 0.01]]) + mid
    with pytest.raises(go.PlanningError, match="finger 0"):
        go.plan_path(H, S, G, objects=[wall])
    # the same wall away from finger 0's sweep does not stop it
    far = wall + np.array([0.3, 0.3])
    p = go.plan_path(H, S, G, objects=[far])
    assert dense_free(p.waypoints)


def test_trajectory_timing():
    p = go.plan_path(H, np.full(3, LO), np.full(3, HI), metric="time")
    t, v = p.trajectory(vmax=2.0)
    assert t[-1] == pytest.approx(p.linf_length / 2.0)
    assert np.abs(v).max() <= 2.0 + 1e-9


def test_path_figures(tmp_path):
    from graspopt.plot import animate_path, plot_cspace_path

    p = go.plan_path(H, [1.0, 1.0, 1.0], [2.0, 3.0, 1.5])
    fig = plot_cspace_path(H, p, obstacle_samples=2000)
    assert fig.axes
    out = animate_path(H, p, tmp_path / "p.gif", frames=6)
    assert (tmp_path / "p.gif").stat().st_size > 1000 and out


def test_roadmap_method_and_fallback_with_objects():
    S, G = np.full(3, LO), np.full(3, HI)
    r = go.plan_path(H, S, G, method="roadmap")
    assert r.info["stage"] == "roadmap" and dense_free(r.waypoints)
    # with an object in the workspace the roadmap does not apply: the default falls back
    wall = np.array([[0.3, 0.3], [0.31, 0.3], [0.31, 0.31], [0.3, 0.31]])
    p = go.plan_path(H, S, G, objects=[wall])
    assert p.method == "shortcut" and dense_free(p.waypoints)
