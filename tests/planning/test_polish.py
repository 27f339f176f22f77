"""The fast default planner's pieces: certification bounds, shortcuts, tightening,
the all-pairs roadmap table and the proven optimality bound."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

import graspopt as go
from graspopt.planning import CSpace, certify_path
from graspopt.planning.certify import certify_segments
from graspopt.planning.path import SEGMENT_COST as _COSTS
from graspopt.planning.roadmap import roadmap
from graspopt.planning.shorten import _local_optimum, bisect, shortcut, tighten

H = go.MDH.thesis()
LO, HI = H.joint_limits
CS = CSpace(H)
RNG = np.random.default_rng(11)


def test_channel_bounds_hold_along_segments():
    """|D'| <= L and (D^2)'' >= -M along random segments, by finite differences."""
    A = RNG.uniform(LO, HI, (200, 3))
    B = RNG.uniform(LO, HI, (200, 3))
    L, M = CS.bounds(B - A)
    s = np.linspace(0.0, 1.0, 4001)
    h = s[1] - s[0]
    D = CS.tip_distances(A[:, None] + s[None, :, None] * (B - A)[:, None])  # (200, s, 3)
    d1 = np.abs(np.diff(D, axis=1)) / h
    Q = D * D
    d2 = (Q[:, 2:] - 2 * Q[:, 1:-1] + Q[:, :-2]) / h**2
    assert np.all(d1 <= L[:, None, :] * (1 + 1e-9) + 1e-12)
    assert np.all(d2 >= -M[:, None, :] * (1 + 1e-6) - 1e-9)
    # and the bounds are not vacuous: within a factor of a few of what is attained
    assert np.median(d1.max(1) / L) > 0.2


def test_tip_distances_and_gradient():
    th = RNG.uniform(LO, HI, (500, 3))
    c = H.fingertip_centers(th)
    ref = np.stack([np.linalg.norm(c[:, i] - c[:, j], axis=1) for i, j in
                    ((0, 1), (1, 2), (2, 0))], -1)
    np.testing.assert_allclose(CS.tip_distances(th), ref, rtol=1e-14, atol=1e-16)
    e = 1e-6
    fd = np.stack([(CS.clearance(th + e * np.eye(3)[k]) - CS.clearance(th - e * np.eye(3)[k]))
                   / (2 * e) for k in range(3)], -1)
    np.testing.assert_allclose(CS.gradient(th), fd, atol=1e-8)


def test_certification_at_many_margins_is_sound_and_decisive():
    A = RNG.uniform(LO, HI, (400, 3))
    B = A + RNG.normal(0, 0.4, (400, 3))
    B = np.clip(B, LO, HI)
    s = np.linspace(0, 1, 3001)[None, :, None]
    dense = CS.clearance(A[:, None] + s * (B - A)[:, None]).min(axis=1)
    for margin in (0.0, 1e-4, 1e-3):
        ok = certify_segments(CS, A, B, margin)
        assert np.all(dense[ok] > margin)  # sound
        assert np.all(ok[dense > margin + 1e-6])  # and decides the clear ones
    assert certify_segments(CS, A[:0], B[:0]).shape == (0,)


@pytest.mark.parametrize("metric", ["euclidean", "time"])
def test_local_optimum_reaches_the_chord_cost(metric):
    a, b, w = (RNG.uniform(LO, HI, (300, 3)) for _ in range(3))
    x = _local_optimum(a, w, b, metric)
    c = _COSTS[metric]
    np.testing.assert_allclose(c(x - a) + c(b - x), c(b - a), rtol=1e-12)
    # never further from w than w's own projection would need (x = w when w is optimal)
    xw = _local_optimum(a, x, b, metric)
    np.testing.assert_allclose(xw, x, atol=1e-12)


def _roadmap_path(S, G, metric):
    return roadmap(H).query(S, G, metric, shorten=False)


def _pairs(k):
    out = []
    while len(out) < k:
        a, b = RNG.uniform(LO, HI, (2, 3))
        if min(CS.clearance(a), CS.clearance(b)) > 2e-3 and \
                not certify_segments(CS, a[None], b[None], 1e-4)[0]:
            out.append((a, b))
    return out


BLOCKED = _pairs(6)


@pytest.mark.parametrize("metric", ["euclidean", "time"])
def test_shortcut_and_tighten_shorten_and_stay_certified(metric):
    c = _COSTS[metric]
    for S, G in BLOCKED:
        W = _roadmap_path(S, G, metric)
        assert certify_path(CS, W, 1e-4)
        Ws = shortcut(CS, W, metric, 1e-4, 1e-3)
        assert Ws is not None and certify_path(CS, Ws, 1e-4)
        assert c(np.diff(Ws, axis=0)).sum() <= c(np.diff(W, axis=0)).sum() + 1e-12
        np.testing.assert_allclose(Ws[[0, -1]], [S, G])
        Wt = tighten(CS, bisect(Ws), metric, 1e-3)
        assert c(np.diff(Wt, axis=0)).sum() <= c(np.diff(Ws, axis=0)).sum() + 1e-12
        W2 = shortcut(CS, Wt, metric, 1e-4, 1e-3)
        if W2 is not None:
            assert certify_path(CS, W2, 1e-4)


def test_shortcut_refuses_an_uncertified_input():
    W = np.array([np.full(3, LO), np.full(3, np.pi), np.full(3, HI)])  # through the obstacle
    assert shortcut(CS, W, "euclidean", 1e-4, 1e-3) is None


def test_answers_do_not_depend_on_history():
    """A fresh roadmap with cold rows, one warmed by other queries, and one with its table
    precomputed give bitwise the same routes; each route's cost is the graph optimum of
    an independent Dijkstra search over the roadmap plus the start and goal links."""
    from graspopt.planning.roadmap import TABLE_AFTER, Roadmap

    cold = Roadmap(H, n=600, k=12)
    warm = Roadmap(H, n=600, k=12)
    for S, G in BLOCKED[3:]:
        warm.query(G, S, "euclidean", shorten=False)
    full = Roadmap(H, n=600, k=12)
    full.precompute("euclidean")
    auto = Roadmap(H, n=600, k=12)  # fills its table itself at the TABLE_AFTER-th cold query
    for _ in range(10 * TABLE_AFTER):
        a, b = RNG.uniform(LO, HI, (2, 3))
        auto.query(a, b, "euclidean", shorten=False)
        if "euclidean" in auto._rows and auto._rows["euclidean"][2].all():
            break
    assert auto._rows["euclidean"][2].all()
    c = _COSTS["euclidean"]
    for S, G in BLOCKED[:3]:
        routes = [R.query(S, G, "euclidean", shorten=False) for R in (cold, warm, full, auto)]
        assert all((r is None) == (routes[0] is None) for r in routes)
        if routes[0] is None:
            continue
        for r in routes[1:]:
            np.testing.assert_array_equal(r, routes[0])
        # the reference: the roadmap graph plus S and G linked to the same nodes
        n = len(full.nodes)
        a, b, w = full.graphs["euclidean"]
        _, idx = full.tree.query(np.array([S, G]), k=16)
        ok = certify_segments(CS, np.repeat([S, G], 16, 0), full.nodes[idx.ravel()], 1e-4)
        iS, iG = idx[0][ok[:16]], idx[1][ok[16:]]
        ea = np.r_[a, np.full(len(iS), n), np.full(len(iG), n + 1)]
        eb = np.r_[b, iS, iG]
        ew = np.r_[w, c(full.nodes[iS] - S), c(full.nodes[iG] - G)]
        Mx = coo_matrix((ew, (ea, eb)), shape=(n + 2, n + 2)).tocsr()
        ref = dijkstra(Mx, directed=False, indices=n)[n + 1]
        assert c(np.diff(routes[0], axis=0)).sum() == pytest.approx(ref, rel=1e-6)
    with pytest.raises(go.InvalidInputError, match="metric"):
        full.precompute("fuel")


def test_all_pairs_table_matches_dijkstra():
    R = roadmap(H)
    for metric in ("euclidean", "time"):
        D, _ = R.table(metric)
        a, b, w = R.graphs[metric]
        n = len(R.nodes)
        Mx = coo_matrix((w, (a, b)), shape=(n, n)).tocsr()
        src = RNG.integers(0, n, 5)
        ref = dijkstra(Mx, directed=False, indices=src)
        np.testing.assert_allclose(D[src], ref, rtol=1e-6)


@pytest.mark.parametrize("metric", ["euclidean", "time"])
def test_default_reports_a_true_optimality_bound(metric):
    c = _COSTS[metric]
    for S, G in BLOCKED[:3]:
        p = go.plan_path(H, S, G, metric=metric)
        lower = c(G - S)
        length = p.length if metric == "euclidean" else p.linf_length
        assert p.info["bound"] == pytest.approx(length / lower)
        assert p.info["bound"] >= 1.0
        assert certify_path(CS, p.waypoints, p.certified_margin)


def test_tol_is_validated_and_zero_tol_still_returns_a_path():
    S, G = BLOCKED[0]
    with pytest.raises(go.InvalidInputError, match="tol"):
        go.plan_path(H, S, G, tol=-1.0)
    p = go.plan_path(H, S, G, tol=0.0)
    assert certify_path(CS, p.waypoints, p.certified_margin)


def test_a_larger_margin_is_proven_too():
    for S, G in BLOCKED[:3]:
        p = go.plan_path(H, S, G, margin=5e-4)
        assert p.certified_margin == 5e-4
        assert certify_path(CS, p.waypoints, 5e-4)
        s = np.linspace(0, 1, 2001)[:, None]
        W = p.waypoints
        dense = min(CS.clearance(a + s * (b - a)).min() for a, b in zip(W[:-1], W[1:],
                                                                          strict=True))
        assert dense > 5e-4


def test_compiled_certification_takes_the_array_codes_decisions():
    """The compiled kernel and the breadth-first array code decide every segment alike
    (at several margins and segment lengths), and both are sound under dense sampling."""
    from graspopt.planning.certify import _certify_arrays

    rng = np.random.default_rng(21)
    for scale in (0.05, 0.5, 3.0):
        A = rng.uniform(LO, HI, (3000, 3))
        B = np.clip(A + rng.normal(0.0, scale, A.shape), LO, HI)
        for margin in (0.0, 1e-4, 1e-3):
            k = certify_segments(CS, A, B, margin)
            r = _certify_arrays(CS, A, B, np.ones(len(A), bool), margin, 30, 2e-3)
            np.testing.assert_array_equal(k, r)
        s = np.linspace(0, 1, 400)[None, :, None]
        dense = CS.clearance(A[k][:, None] + s * (B[k] - A[k])[:, None]).min(axis=1)
        assert np.all(dense > 1e-3)


def test_compiled_screens_and_chord_costs_match_sampling():
    from graspopt.planning.shorten import chord_costs

    rng = np.random.default_rng(22)
    A = rng.uniform(LO, HI, (2000, 3))
    B = np.clip(A + rng.normal(0.0, 0.6, A.shape), LO, HI)
    from graspopt.planning.certify import screen_segments

    s = np.arange(1, 16)[:, None, None] / 16.0
    ref = CS.clearance(A + s * (B - A)).min(axis=0) > 2e-4
    np.testing.assert_array_equal(screen_segments(CS, A, B, 2e-4), ref)
    for metric in ("euclidean", "time"):
        W = rng.uniform(LO, HI, (12, 3))
        C = chord_costs(CS, W, metric, 1e-3)
        for i in range(12):
            for j in range(12):
                free = j == i + 1 or (j > i + 1 and
                                      CS.clearance(W[i] + s[:, 0] * (W[j] - W[i])).min() > 1e-3)
                want = _COSTS[metric](W[j] - W[i]) if free else np.inf
                assert C[i, j] == pytest.approx(want, rel=1e-12)


def test_cheapest_chain_is_the_dag_shortest_path():
    from graspopt.planning._kernels import cheapest_chain

    rng = np.random.default_rng(23)
    for _ in range(50):
        m = int(rng.integers(2, 15))
        C = np.where(rng.random((m, m)) < 0.4, rng.random((m, m)), np.inf)
        C = np.triu(C, 1) + np.tril(np.full((m, m), np.inf))
        C[np.arange(m - 1), np.arange(1, m)] = rng.random(m - 1)
        path, total = cheapest_chain(C)
        ref = dijkstra(np.where(np.isfinite(C), C, 0.0), directed=True, indices=0)[m - 1]
        assert total == pytest.approx(ref)
        assert path[0] == 0 and path[-1] == m - 1 and np.all(np.diff(path) > 0)
        assert C[path[:-1], path[1:]].sum() == pytest.approx(total)
