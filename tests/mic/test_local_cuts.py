"""The SLP's cutting-plane step LP (``mic/exact.py:_cuts``) against an independent LP
solve and against the HiGHS route it stands in for, and the local circles of a noisy
polygon (the route's large case) against dense sampling of the clearance."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from scipy.optimize import linprog

import graspopt as go
from graspopt.mic import exact
from graspopt.mic.local import local_circles


def _step_lp(rng: np.random.Generator, n: int):
    """A step LP as the SLP builds it: ``n`` tangent planes r <= u . (c' - p) of points
    p on a noisy ring about a centre c (nearest first), then a box of half-width rho."""
    c = rng.uniform(-3, 3, 2)
    th = np.sort(rng.uniform(0, 2 * np.pi, n))
    rad = 1.0 + 0.05 * rng.standard_normal(n)
    p = c + 0.1 * rng.standard_normal(2) + rad[:, None] * np.c_[np.cos(th), np.sin(th)]
    d = np.hypot(*(c - p).T)
    order = np.argsort(d)
    p, d = p[order], d[order]
    u = (c - p) / d[:, None]
    rho = 0.2
    A = np.zeros((n + 4, 3))
    A[:n, :2], A[:n, 2] = -u, 1.0
    b = np.r_[-(u * p).sum(axis=1), c[0] + rho, rho - c[0], c[1] + rho, rho - c[1]]
    A[n:, :2] = [[1, 0], [-1, 0], [0, 1], [0, -1]]
    return A, b, c


@pytest.mark.parametrize("seed", range(6))
def test_cuts_solve_the_step_lp(seed):
    rng = np.random.default_rng(seed)
    for n in (20, 200, 2000):
        A, b, c = _step_lp(rng, n)
        x, rows = exact._cuts(A, b, c)
        ref = linprog([0, 0, -1], A_ub=A, b_ub=b, bounds=[(None, None)] * 3, method="highs")
        assert ref.status == 0
        if x is None:  # not a simple vertex: HiGHS decides (allowed, but rare here)
            continue
        scale = 1.0 + np.abs(b).max()
        assert (A @ x - b).max() <= 1e-12 * scale
        assert abs(x[2] - ref.x[2]) <= 1e-8 * scale
        # the exact vertex of the three rows most active at the reference's point
        near = np.argsort(b - A @ ref.x)[:3]
        assert sorted(near) == sorted(rows)
        assert np.allclose(np.linalg.solve(A[near], b[near]), x, rtol=0, atol=1e-13 * scale)
        # the HiGHS route's answer, to the bit
        xh, rh = exact._highs(A, b)
        assert xh.tobytes() == x.tobytes() and sorted(rh) == sorted(rows)


def test_cuts_leave_a_degenerate_optimum_to_highs():
    # a regular polygon's tangent planes at its centre: every row active at once
    th = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    u = -np.c_[np.cos(th), np.sin(th)]
    A = np.zeros((28, 3))
    A[:24, :2], A[:24, 2] = -u, 1.0
    b = np.r_[np.ones(24), 0.1, 0.1, 0.1, 0.1]
    A[24:, :2] = [[1, 0], [-1, 0], [0, 1], [0, -1]]
    assert exact._cuts(A, b, np.zeros(2)) == (None, None)


@pytest.fixture(scope="module")
def noisy():
    return go.as_object("problems/objects/noisy_star_100.json")


@pytest.mark.parametrize("motion", [(0.0, (0.0, 0.0), 1.0), (1.1, (3.0, -2.0), 0.01)])
def test_local_circles_are_local_maxima_by_sampling(noisy, motion):
    obj = noisy.transformed(*motion)
    boundary = shapely.boundary(obj.polygon)
    circles = local_circles(obj)
    assert circles
    rng = np.random.default_rng(1)
    for m in circles:
        h = 1e-3 * obj.size
        r_at = shapely.distance(boundary, shapely.points(m.center))
        assert abs(r_at - m.radius) <= 1e-9 * obj.size
        # no point of a small disc about the centre is clearer
        q = m.center + h * np.sqrt(rng.uniform(0, 1, (400, 1))) * np.c_[
            np.cos(t := rng.uniform(0, 2 * np.pi, 400)), np.sin(t)]
        inside = shapely.contains_xy(obj.polygon, q[:, 0], q[:, 1])
        clear = shapely.distance(boundary, shapely.points(q[inside]))
        assert clear.max() <= m.radius + 1e-9 * obj.size
