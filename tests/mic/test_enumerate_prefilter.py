"""The step LP's vertex enumeration (``mic/exact.py:_enumerate``) solves only the triples
of rows its prefilter (``_plausible``, Cramer's rule with a margin) keeps: its answer
must be, to the bit, the enumeration's over every triple. The reference here solves each
triple on its own, in a loop (LAPACK on one 3 x 3 matrix at a time)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import graspopt as go
from graspopt.mic import exact
from graspopt.mic.local import local_circles


def _every_triple(A, b, c_ref):
    """max r s.t. A @ (x, y, r) <= b over every triple of rows, each solved alone; the
    enumeration's rules: |det| above 1e-13 of its largest entry cubed, feasible to
    1e-12 (1 + max |b|), ties within 1e-15 nearest ``c_ref``, the first of the nearest.
    Also the feasible triples' positions in ``itertools.combinations`` order."""
    tol = 1e-12 * (1.0 + np.abs(b).max())
    best, where = [], []
    for i, rows in enumerate(itertools.combinations(range(A.shape[0]), 3)):
        M = A[list(rows)]
        if not abs(np.linalg.det(M)) > 1e-13 * np.abs(M).max() ** 3:
            continue
        x = np.linalg.solve(M, b[list(rows)])
        if ((x @ A.T - b) <= tol).all():
            best.append((x, rows))
            where.append(i)
    if not best:
        return (None, None), where
    rmax = max(x[2] for x, _ in best)
    near = [(x, rows) for x, rows in best if x[2] >= rmax - 1e-15 * (1.0 + abs(rmax))]
    dist = [np.hypot(*(x[:2] - c_ref)) for x, _ in near]
    return near[int(np.argmin(dist))], where


def _step_lp(rng: np.random.Generator, kmin: int = 5):
    """A step LP as the SLP builds it (tangent planes of points about a centre c, then
    a box of half-width rho), at scales from 1e-4 m to 10 m and centres out to 1e7 m:
    spread, bunched, nearly parallel (repeated to 1e-9 rad) or exactly regular planes."""
    k = int(rng.integers(kmin, exact.ENUM_ROWS + 1))
    m = k - 4
    c = rng.uniform(-1, 1, 2) * 10.0 ** rng.integers(-2, 8)
    scale = 10.0 ** rng.uniform(-4, 1)
    kind = rng.integers(4)
    if kind == 0:
        th = rng.uniform(0, 2 * np.pi, m)
    elif kind == 1:
        th = rng.uniform(0, 0.3, m) + rng.uniform(0, 6)
    elif kind == 2:
        th = rng.uniform(0, 2 * np.pi, m)
        th[: m // 2 + 1] = th[0] + rng.normal(0, 1e-9, m // 2 + 1)
    else:
        th = np.arange(m) * 2 * np.pi / m
    rad = scale * (1 + (0.05 * rng.standard_normal(m) if kind != 3 else np.zeros(m)))
    p = c + rad[:, None] * np.c_[np.cos(th), np.sin(th)]
    u = (c - p) / np.hypot(*(c - p).T)[:, None]
    rho = scale * 10.0 ** rng.uniform(-6, 0)
    A = np.zeros((k, 3))
    A[:m, :2], A[:m, 2] = -u, 1.0
    A[m:, :2] = [[1, 0], [-1, 0], [0, 1], [0, -1]]
    b = np.r_[-(u * p).sum(axis=1), c[0] + rho, rho - c[0], c[1] + rho, rho - c[1]]
    return A, b, c


def _same(got, ref):
    (x1, r1), (x0, r0) = got, ref
    if x0 is None or x1 is None:
        return x0 is None and x1 is None
    return x1.tobytes() == x0.tobytes() and tuple(int(i) for i in r1) == tuple(r0)


@pytest.mark.parametrize("seed", range(4))
def test_the_enumeration_is_every_triples_to_the_bit(seed):
    rng = np.random.default_rng(seed)
    kept = feasible = 0
    for _ in range(60):
        A, b, c = _step_lp(rng)
        ref, f = _every_triple(A, b, c)
        assert _same(exact._enumerate(A, b, c), ref)
        # the prefilter keeps every feasible triple, and drops most of the others
        T = exact._TRIPLES[A.shape[0]]
        keep = exact._plausible(A, b, T, 1e-12 * (1.0 + np.abs(b).max()))
        assert keep[f].all()
        kept, feasible = kept + keep.sum(), feasible + len(f)
    assert feasible > 0 and kept < 0.5 * 60 * len(exact._TRIPLES[exact.ENUM_ROWS])


def test_a_prefilter_that_drops_a_feasible_triple_is_caught(monkeypatch):
    # the check above can fail: drop the first feasible triple and the answer moves
    rng = np.random.default_rng(7)
    moved = 0
    real = exact._plausible
    for _ in range(20):
        A, b, c = _step_lp(rng, exact.PREFILTER_ROWS)
        ref, f = _every_triple(A, b, c)
        if not f:
            continue
        best = exact._TRIPLES[A.shape[0]].tolist().index(list(ref[1]))
        monkeypatch.setattr(exact, "_plausible", lambda A, b, T, tol, i=best, f=real:
                            f(A, b, T, tol) & (np.arange(len(T)) != i))
        moved += not _same(exact._enumerate(A, b, c), ref)
        monkeypatch.setattr(exact, "_plausible", real)
    assert moved > 0


def test_the_step_lps_of_local_circles(monkeypatch):
    """The first 100 step LPs of 12 rows or more (those the prefilter runs on) that local
    circles enumerate on two noisy stars and an L, moved and scaled: the enumeration's
    answer is every triple's."""
    seen = []
    real = exact._enumerate

    def spy(A, b, c_ref):
        out = real(A, b, c_ref)
        if len(seen) < 100 and len(A) >= exact.PREFILTER_ROWS:
            seen.append((A.copy(), b.copy(), np.array(c_ref, float), out))
        return out

    monkeypatch.setattr(exact, "_enumerate", spy)
    for name, move in (("noisy_star_100", (0.0, (0.0, 0.0), 1.0)),
                       ("noisy_star_1000", (2.1, (-1e3, 5e2), 3.0)),
                       ("L_shape", (0.7, (3.0, -2.0), 1.0))):
        local_circles(go.as_object(name).transformed(*move))
    assert len(seen) == 100
    for A, b, c, out in seen:
        assert _same(out, _every_triple(A, b, c)[0])
