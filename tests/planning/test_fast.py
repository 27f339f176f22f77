"""The default planner's compiled fast path and the batched query.

The fast path must give the general code's answers (the same waypoints, lengths and
stage, bit for bit) and every path it returns must pass an independent dense check:
fingertip centres from the hand's published parameters (no package code), every
segment sampled at a fine step, the fingertip-pair clearances above the certified
margin and every raw joint value inside the range.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

import graspopt as go
from graspopt.planning import CSpace, Roadmap, _fast, _plan_general, _query
from graspopt.planning.roadmap import roadmap

H = go.MDH.thesis()
LO, HI = H.joint_limits
CS = CSpace(H)
TWO_PI = 2 * np.pi
compiled = pytest.mark.skipif(not _fast._COMPILED, reason="the fast path needs compiled kernels")


def tips(theta):
    """Fingertip centres (..., 3, 2) from the hand's parameters (independent formula)."""
    beta = np.pi / 2 + TWO_PI * np.arange(3) / 3
    phi = beta + np.asarray(theta)
    bx, by = H.axis_radius * np.cos(beta), H.axis_radius * np.sin(beta)
    return np.stack([bx + H.crank_length * np.cos(phi), by + H.crank_length * np.sin(phi)], -1)


def dense_clearance(W, step=5e-4):
    """Smallest fingertip-pair clearance (m) over every segment of W sampled every
    ``step`` rad (L-infinity) and at its ends."""
    W = np.asarray(W, float)
    out = np.inf
    for a, b in zip(W[:-1], W[1:], strict=True):
        n = max(2, int(np.ceil(np.abs(b - a).max() / step)) + 1)
        P = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        c = tips(P)
        d = [np.linalg.norm(c[:, i] - c[:, j], axis=1) for i, j in ((0, 1), (1, 2), (2, 0))]
        out = min(out, float(np.min(d)) - 2 * H.tip_radius)
    return out


def pairs(k, seed, clearance=2e-3):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < k:
        a, b = rng.uniform(LO, HI, (2, 3))
        if min(CS.clearance(a), CS.clearance(b)) > clearance:
            out.append((a, b))
    return out


def same(p, q):
    return (p.waypoints.shape == q.waypoints.shape and np.array_equal(p.waypoints, q.waypoints)
            and p.length == q.length and p.linf_length == q.linf_length
            and p.method == q.method and p.metric == q.metric
            and p.certified_margin == q.certified_margin
            and p.info["stage"] == q.info["stage"] and p.info.get("bound") == q.info.get("bound"))


def general(a, b, metric="euclidean", **kw):
    args = dict(method=None, metric=metric, objects=(), tau0=1e-3, tau1=2e-3, margin=1e-4,
                optimize=True, tol=None, roadmap=None, settings=None)
    args.update(kw)
    return _plan_general(H, a, b, **args)


@compiled
@pytest.mark.parametrize("metric", ["euclidean", "time"])
def test_fast_path_gives_the_general_codes_answers(metric):
    roadmap(H).precompute(metric)
    used, n = 0, 60 if metric == "euclidean" else 20
    for a, b in pairs(n, 31):
        shift = TWO_PI * np.array([1, 0, -1])  # wrapped angles take the same route
        s = _fast.settings_of(metric, 1e-3, 2e-3, 1e-4, True, None, None)
        fast = _fast.plan_fast(H, a + shift, b, None, s, (), None)
        ref = general(a + shift, b, metric)
        used += fast is not None
        if fast is not None:
            assert same(fast, ref)
        assert same(go.plan_path(H, a + shift, b, metric=metric), ref)
    assert used >= n // 2  # most queries take the fast path (the time metric's SCP not)


@compiled
def test_fast_paths_pass_an_independent_dense_check():
    s = _fast.settings_of("euclidean", 1e-3, 2e-3, 1e-4, True, None, None)
    n_road = 0
    for a, b in pairs(120, 32, clearance=2e-4):
        p = _fast.plan_fast(H, a, b, None, s, (), None)
        assert p is not None
        n_road += p.info["stage"] != "straight"
        W = p.waypoints
        np.testing.assert_allclose(W[[0, -1]], [a, b], atol=1e-12)
        assert np.all((W >= LO) & (W <= HI))  # straight segments between in-range points
        assert dense_clearance(W) > p.certified_margin
    assert n_road >= 40


@compiled
def test_a_larger_margin_on_the_fast_path():
    s = _fast.settings_of("euclidean", 1e-3, 2e-3, 6e-4, True, None, None)
    for a, b in pairs(25, 33):
        p = _fast.plan_fast(H, a, b, None, s, (), None)
        if p is not None:
            assert p.certified_margin == 6e-4 and dense_clearance(p.waypoints) > 6e-4
            assert same(p, general(a, b, margin=6e-4))


@compiled
def test_a_roadmap_with_cold_rows_answers_the_same():
    qs = pairs(6, 34)
    cold = Roadmap(H, n=700, k=12)
    got = [go.plan_path(H, a, b, roadmap=cold) for a, b in qs]  # rows computed on demand
    ref = Roadmap(H, n=700, k=12)
    for (a, b), p in zip(qs, got, strict=True):
        assert same(p, general(a, b, roadmap=ref))


def test_batched_equals_one_at_a_time():
    qs = pairs(40, 35)
    A, B = np.array([a for a, _ in qs]), np.array([b for _, b in qs])
    for metric in ("euclidean", "time"):
        batch = go.plan_paths(H, A, B, metric=metric)
        assert len(batch) == len(qs)
        for (a, b), p in zip(qs, batch, strict=True):
            assert same(p, go.plan_path(H, a, b, metric=metric))
    # other planners and objects go one at a time through the general code
    wall = np.array([[0.3, 0.3], [0.31, 0.3], [0.31, 0.31], [0.3, 0.31]])
    batch = go.plan_paths(H, A[:2], B[:2], objects=[wall])
    assert all(same(p, go.plan_path(H, a, b, objects=[wall]))
               for a, b, p in zip(A[:2], B[:2], batch, strict=True))
    assert go.plan_paths(H, np.empty((0, 3)), np.empty((0, 3))) == []


def test_batched_paths_pass_the_dense_check():
    qs = pairs(60, 36, clearance=2e-4)
    batch = go.plan_paths(H, [a for a, _ in qs], [b for _, b in qs])
    for p in batch:
        assert dense_clearance(p.waypoints) > p.certified_margin


def test_batched_errors():
    A = np.array([[1.0, 1.0, 1.0], [np.pi] * 3, [1.0, 3.0, 5.0]])  # the second in collision
    B = np.array([[2.0, 3.0, 1.5], [LO] * 3, [5.0, 3.0, 1.0]])
    with pytest.raises(go.PlanningError, match="query 1: start .* collision"):
        go.plan_paths(H, A, B)
    got = go.plan_paths(H, A, B, errors="none")
    assert got[1] is None and same(got[2], go.plan_path(H, A[2], B[2]))
    for kw, name in ((dict(starts=A[:, :2]), "starts"), (dict(goals=B[:2]), "same shape"),
                     (dict(starts=np.where(A > 2, np.nan, A)), "starts"),
                     (dict(goals="abc"), "goals"), (dict(errors="ignore"), "errors"),
                     (dict(metric="fuel"), "metric"), (dict(margin=-1.0), "margin")):
        args = dict(starts=A, goals=B)
        args.update(kw)
        with pytest.raises(go.InvalidInputError, match=name):
            go.plan_paths(H, args.pop("starts"), args.pop("goals"), **args)


@compiled
def test_fast_screen_decides_as_the_exact_screen():
    """Rotation-recurrence screens against the exact sampled screen, in both directions,
    with thresholds put exactly at (and a hair around) sampled clearances."""
    from graspopt.planning import _kernels

    rng = np.random.default_rng(37)
    rk = _fast.roadmap_constants(roadmap(H))[0]
    kn = CS.kernel
    s = np.arange(1, 16) / 16.0
    A = rng.uniform(LO, HI, (3000, 3))
    B = np.clip(A + rng.normal(0.0, 0.8, A.shape), LO, HI)
    samples = A[:, None] + s[None, :, None] * (B - A)[:, None]
    cl = CS.clearance(samples)  # (n, 15)
    taus = [np.full(len(A), 1e-3), cl.min(1), cl.min(1) - 1e-15, cl.min(1) + 1e-15,
            cl[:, 7] + 1e-13]
    d, t = np.empty(3), np.empty(6)
    for tau in taus:
        tau = np.maximum(tau, 0.0)
        for k in range(len(A)):
            ref = np.empty(1, bool)
            _kernels.screen_pairs(A[k:k + 1], B[k:k + 1], s, kn.ax, kn.ay, kn.beta, kn.lf,
                                  kn.contact, tau[k], ref)
            _query._trig(A[k], rk, t)
            assert _query._screen(A[k], B[k], t, False, s, rk, tau[k], d) == ref[0]
            _query._trig(B[k], rk, t)
            assert _query._screen(B[k], A[k], t, True, s, rk, tau[k], d) == ref[0]


@compiled
def test_grid_neighbours_are_the_kd_trees():
    R = roadmap(H)
    rk, nodes, grid = _fast.roadmap_constants(R)
    g = int(rk[17])
    cstart, corder = grid[:g**3 + 1], grid[g**3 + 1:]
    X = np.random.default_rng(38).uniform(LO, HI, (500, 3))
    _, ref = cKDTree(nodes).query(X, k=16)
    bi, bd = np.empty(16, np.int64), np.empty(16)
    for x, r in zip(X, ref, strict=True):
        assert _query._knn(x, 16, nodes, cstart, corder, rk, bi, bd)
        np.testing.assert_array_equal(bi, r)


@compiled
def test_lengths_are_summed_as_numpy_sums():
    rng = np.random.default_rng(39)
    for n in list(range(0, 300)) + [1000, 4097]:
        v = rng.random(n) * rng.random(n) * 100
        assert _query._np_sum(v, 0, n) == v.sum()


@compiled
def test_rotated_certification_gives_the_exact_proofs_answer():
    """Piece ends by rotation, decisions only where sure: the exact proof's answer on
    random segments, and on margins put at a segment's own piece-end clearances (where
    decisions fall inside the band and the exact proof takes over)."""
    from graspopt.planning import _kernels
    from graspopt.planning.certify import certify_segments

    rng = np.random.default_rng(40)
    rk = _fast.roadmap_constants(roadmap(H))[0]
    work, rw, t = _kernels.certify_work(30), _query.rotation_work(), np.empty(6)
    for scale in (0.05, 0.5, 3.0):
        A = rng.uniform(LO, HI, (1500, 3))
        B = np.clip(A + rng.normal(0.0, scale, A.shape), LO, HI)
        for margin in (0.0, 1e-4, 1e-3):
            ref = certify_segments(CS, A, B, margin)
            for a, b, r in zip(A, B, ref, strict=True):
                _query._trig(a, rk, t)
                assert _query._certified(a, b, t, rk, margin, work, rw) == r
                got = _query._certified_rotated(a, b, t, rk, margin, work, rw)
                assert got < 0 or (got == 1) == r
    unsure = 0
    A = rng.uniform(LO, HI, (400, 3))
    B = np.clip(A + rng.normal(0.0, 0.3, A.shape), LO, HI)
    for a, b in zip(A, B, strict=True):
        ends = a + np.linspace(0.0, 1.0, 9)[:, None] * (b - a)
        for margin in np.unique(np.clip(CS.clearance(ends), 0.0, 1.9e-3))[:3]:
            ref = certify_segments(CS, a[None], b[None], margin)[0]
            _query._trig(a, rk, t)
            assert _query._certified(a, b, t, rk, margin, work, rw) == ref
            unsure += _query._certified_rotated(a, b, t, rk, margin, work, rw) < 0
    assert unsure > 0  # the band was met, and the exact proof decided
