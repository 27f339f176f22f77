"""The wrench set's vertex enumeration (per-contact blocks, batched) against a brute force
written here: every choice of 2k active rows of the limits, solved with numpy, and the
hull of the images built with scipy. Shares no code with graspopt.withstand."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

import graspopt as go

H = go.MDH.thesis()


def _limits(g, mu, f_min, f_max, T=None, tau_max=None):
    """Rows A x <= b on x = (f_n1, f_t1, ...): cone edges, f_min, f_max, +-T x <= tau."""
    k = g.k
    rows, rhs = [], []
    for j in range(k):
        for s in (1.0, -1.0):
            r = np.zeros(2 * k)
            r[2 * j], r[2 * j + 1] = -mu[j], s
            rows.append(r)
            rhs.append(0.0)
    for j in range(k):
        r = np.zeros(2 * k)
        r[2 * j] = -1.0
        rows.append(r)
        rhs.append(-f_min)
        if f_max is not None:
            rows.append(-r)
            rhs.append(f_max)
    if T is not None:
        for s in (1.0, -1.0):
            for t in T:
                rows.append(s * t)
                rhs.append(tau_max)
    return np.array(rows), np.array(rhs)


def _grasp_matrix(g):
    cols = []
    for p, n in zip(g.points, g.normals, strict=True):
        t = np.array([-n[1], n[0]])
        for d in (n, t):
            cols.append([d[0], d[1], p[0] * d[1] - p[1] * d[0]])
    return np.array(cols).T


def _brute_wrench_vertices(A, b, G):
    m, n = A.shape
    X = []
    for C in itertools.combinations(range(m), n):
        M = A[list(C)]
        if abs(np.linalg.det(M)) < 1e-10 * np.abs(M).max() ** n:
            continue
        x = np.linalg.solve(M, b[list(C)])
        if np.all(A @ x <= b + 1e-9 * (1 + np.abs(b).max())):
            X.append(x)
    return -(np.array(X) @ G.T)


def _same_polytope(S, W, L):
    Ws = W * [1, 1, 1 / L]
    hull = ConvexHull(Ws)
    ref = Ws[hull.vertices]
    got = S.vertices * [1, 1, 1 / L]
    scale = np.abs(ref).max()
    # every reference vertex is a vertex of the set, and vice versa
    d1 = np.min(np.linalg.norm(ref[:, None] - got[None], axis=2), axis=1)
    d2 = np.min(np.linalg.norm(got[:, None] - ref[None], axis=2), axis=1)
    assert d1.max() <= 1e-9 * scale and d2.max() <= 1e-9 * scale
    np.testing.assert_allclose(S.volume, hull.volume, rtol=1e-9)


@settings(max_examples=15, deadline=None)
@given(st.floats(0.1, 1.0), st.floats(0.0, 1.0), st.floats(2.0, 20.0),
       st.lists(st.floats(0.2, 0.9), min_size=3, max_size=3))
def test_set_without_hand_equals_brute_force(rot, f_min, f_max, mus):
    ang = rot + np.deg2rad([90.0, 210.0, 330.0])
    p = 0.03 * np.c_[np.cos(ang), np.sin(ang)]
    g = go.Grasp(p, -p / 0.03, mu=np.array(mus))
    S = go.wrench_set(g, mu=np.array(mus), f_min=f_min, f_max=f_max)
    A, b = _limits(g, mus, f_min, f_max)
    _same_polytope(S, _brute_wrench_vertices(A, b, _grasp_matrix(g)), g.torque_scale)


@pytest.mark.parametrize("name", ["triangle_345", "square", "regular_5gon"])
def test_set_with_hand_equals_brute_force(name):
    obj = go.as_object(f"problems/objects/{name}.json")
    g = go.select_grasp(obj)
    ik = go.solve_ik(H, g, obj=obj)[0]
    S = go.wrench_set(g, hand=H, ik=ik)
    # the torque map is graspopt's (tests/forces checks it against finite differences);
    # what is checked here is the enumeration of the set
    T = go.forces.force_model(g, H, ik).T
    # the documented default normal-force limit with a hand: tau_max / l_f
    A, b = _limits(g, np.full(g.k, 0.5), 0.0, H.torque_limit / H.crank_length, T, H.torque_limit)
    _same_polytope(S, _brute_wrench_vertices(A, b, _grasp_matrix(g)), g.torque_scale)


def test_unequal_blocks_and_an_empty_set():
    from graspopt.withstand.wrench_set import _vertices

    # block 1: a triangle in (x0, x1); block 2: a square in (x2, x3) with one more row
    A = np.array([[-1, 0, 0, 0], [0, -1, 0, 0], [1, 1, 0, 0],
                  [0, 0, 1, 0], [0, 0, -1, 0], [0, 0, 0, 1], [0, 0, 0, -1], [0, 0, 1, 1.0]])
    b = np.array([0, 0, 1, 1, 1, 1, 1, 1.5])
    X = _vertices(A, b)
    ref = []
    for C in itertools.combinations(range(8), 4):
        M = A[list(C)]
        if abs(np.linalg.det(M)) > 1e-12:
            x = np.linalg.solve(M, b[list(C)])
            if np.all(A @ x <= b + 1e-12):
                ref.append(x)
    ref = np.unique(np.round(ref, 12), axis=0)
    np.testing.assert_array_equal(np.unique(np.round(X, 12), axis=0), ref)
    assert len(ref) == 3 * 5
    # an f_min above f_max leaves no forces (linprog: infeasible): refused as bad limits
    ang = np.deg2rad([90.0, 210.0, 330.0])
    p = 0.03 * np.c_[np.cos(ang), np.sin(ang)]
    g = go.Grasp(p, -p / 0.03, mu=0.5)
    A2, b2 = _limits(g, [0.5] * 3, 3.0, 2.0)
    assert linprog(np.zeros(6), A_ub=A2, b_ub=b2, bounds=(None, None)).status == 2
    with pytest.raises(go.InvalidInputError):
        go.wrench_set(g, f_min=3.0, f_max=2.0)
