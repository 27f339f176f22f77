"""The vertex enumeration skips the bases with ``d = 1`` active (issue 30.3): its answer
against every basis of the closure LP enumerated here (numpy's solve, sharing no code
with ``graspopt/closure/_exact.py``), on families of generators: random, scaled over
five decades, rotated, with repeated columns; rank-deficient ones against scipy's
simplex."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest

from graspopt.closure._exact import closure_lp_vertices_batch


def _all_bases(W: np.ndarray) -> float:
    """max d over every vertex of {W l = 0, 1'l = 1, l_i >= d, d <= 1}: each choice of
    g - 3 active inequalities of the g + 1 (d = 1 included) solved, the feasible ones'
    best d (nan when none is feasible). Full-rank equalities only."""
    g = W.shape[1]
    E = np.zeros((4, g + 1))
    E[:3, :g], E[3, :g] = W, 1.0
    best = np.nan
    for act in combinations(range(g + 1), g - 3):
        A = np.zeros((g + 1, g + 1))
        b = np.zeros(g + 1)
        A[:4], b[3] = E, 1.0
        for row, k in enumerate(act, start=4):
            A[row, g] = 1.0
            if k < g:
                A[row, k] = -1.0
            else:
                b[row] = 1.0
        if abs(np.linalg.det(A)) < 1e-12 * max(1.0, np.abs(W).max()) ** 4:
            continue
        x = np.linalg.solve(A, b)
        tol = 1e-9 * max(1.0, np.abs(W).max())
        if x[g] <= 1 + tol and np.all(x[:g] >= x[g] - tol) and not best >= x[g]:
            best = x[g]
    return min(best, 1.0)


def _family(rng: np.random.Generator, g: int, n: int) -> np.ndarray:
    W = rng.normal(size=(n, 3, g))
    W[1::5] *= 10.0 ** rng.uniform(-3, 2, (len(W[1::5]), 1, 1))  # scales
    c, s = np.cos(a := rng.uniform(0, 2 * np.pi, len(W[2::5]))), np.sin(a)
    R = np.stack([np.c_[c, -s], np.c_[s, c]], axis=1)  # forces rotated, moments kept
    W[2::5, :2] = np.einsum("nij,njk->nik", R, W[2::5, :2])
    W[3::5, :, 1] = W[3::5, :, 0]  # a repeated generator
    W[4::5] = np.abs(W[4::5])  # all in one orthant: not closed
    return np.ascontiguousarray(W)


@pytest.mark.parametrize("g", [4, 6, 8])
def test_enumeration_equals_every_basis(g):
    rng = np.random.default_rng(g)
    W = _family(rng, g, {4: 60, 6: 40, 8: 15}[g])
    status, d, rank = closure_lp_vertices_batch(W)
    assert np.all(rank == 3)
    for i in range(len(W)):
        ref = _all_bases(W[i])
        if np.isnan(ref):
            assert status[i] == 0 or not np.isfinite(d[i])
        else:
            assert status[i] == 1
            assert d[i] == pytest.approx(ref, rel=1e-7, abs=1e-9 * max(1.0, np.abs(W[i]).max()))


def test_rank_deficient_generators_match_the_simplex():
    """Planar rank-2 generators (moments zero) or one repeated direction: the
    enumeration's d* is scipy's (highs, the equalities as given)."""
    from scipy.optimize import linprog

    rng = np.random.default_rng(3)
    W = rng.normal(size=(16, 3, 6))
    W[::2, 2] = 0.0
    W[1::2, :, 3:] = W[1::2, :, :3]
    status, d, rank = closure_lp_vertices_batch(np.ascontiguousarray(W))
    for i in range(len(W)):
        g = W.shape[2]
        r = linprog(np.r_[np.zeros(g), -1.0], A_ub=np.c_[-np.eye(g), np.ones(g)],
                    b_ub=np.zeros(g), A_eq=np.r_[np.c_[W[i], np.zeros(3)],
                                                 [np.r_[np.ones(g), 0.0]]],
                    b_eq=np.r_[0, 0, 0, 1.0], bounds=[(None, None)] * g + [(None, 1.0)],
                    method="highs")
        assert status[i] == 1 and rank[i] == np.linalg.matrix_rank(W[i], 1e-10)
        if r.status == 2:  # infeasible equalities
            assert d[i] == -np.inf
        else:
            assert d[i] == pytest.approx(-r.fun, abs=1e-8)
