"""The Linf Ferrari-Canny epsilon built incrementally (issue 16.6) against full enumeration."""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, QhullError

import graspopt as go
from graspopt.closure import ferrari_canny, wrench_space_points


def _enumerated_epsilon(g: go.Grasp) -> float:
    """3^k (or 2^k) sums, one hull: the definition, sharing no code with the package."""
    W = g.primitive_wrenches(scaled=True).T
    per = len(W) // g.k
    ch = [np.vstack([np.zeros(3), W[k * per:(k + 1) * per]]) for k in range(g.k)]
    pts = np.array([np.sum(c, axis=0) for c in itertools.product(*ch)])
    try:
        h = ConvexHull(pts)
    except QhullError:
        return 0.0
    return max(float((-h.equations[:, -1]).min()), 0.0)


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 7), st.sampled_from(["point_friction", "frictionless"]),
       st.integers(0, 2**32 - 1), st.sampled_from([0.0, 0.3, 1.0]))
def test_incremental_sum_equals_enumeration(k, model, seed, spread):
    rng = np.random.default_rng(seed)
    ang = rng.uniform(0, 2 * np.pi, k)
    P = np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.05, 3.0)
    n = -P + spread * rng.normal(size=(k, 2))
    n[np.linalg.norm(n, axis=1) < 1e-9] = [1.0, 0.0]
    g = go.Grasp(P, n, mu=float(rng.uniform(0.05, 1.0)), model=model)
    e = _enumerated_epsilon(g)
    assert abs(ferrari_canny(g, "linf") - e) <= 1e-10 * max(1.0, e)


def test_twenty_contacts_answer_quickly_and_correctly():
    ang = np.linspace(0, 2 * np.pi, 20, endpoint=False)
    P = np.c_[np.cos(ang), np.sin(ang)]
    g = go.Grasp(P, -P, mu=0.5)
    pts = wrench_space_points(g, "linf")
    assert len(pts) < 5000  # pruned: 3^20 = 3.5e9 sums in full
    eps = ferrari_canny(g, norm="linf")
    u = np.random.default_rng(0).normal(size=(20_000, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    support = (u @ pts.T).max(axis=1)
    assert 0 < eps <= support.min() + 1e-12
    assert eps >= 0.97 * support.min()
    # frictionless normals all through the centre resist no moment: no interior
    assert ferrari_canny(g.with_(model="frictionless"), norm="linf") == 0.0
