"""One answer from max_wrench_scale, withstands and wrench_set (issue 18, item 3): the same
limits (the hand's default normal-force limit tau_max / l_f), and where the forces are
unbounded the same sentence, as wrench_set's refusal and as the queries' warning."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.optimize import linprog

import graspopt as go
from graspopt.errors import UnboundedForcesWarning
from graspopt.forces import force_model

H = go.MDH.thesis()
DIRS = np.array([[0, -1, 0], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, 0, 0.01], [0.5, -1, -0.02]])


@pytest.fixture(scope="module", params=["triangle_345", "square", "regular_5gon",
                                        "regular_8gon"])
def configured(request):
    obj = go.as_object(f"problems/objects/{request.param}.json")
    g = go.select_grasp(obj)
    return g, go.solve_ik(H, g, obj=obj, labelings="all")[0]


def test_default_normal_force_limit_is_the_rated_fingertip_force(configured):
    g, ik = configured
    assert force_model(g, H, ik).limits.f_max == pytest.approx(H.torque_limit / H.crank_length)
    assert force_model(g, H, ik, tau_max=1.0).limits.f_max == pytest.approx(1.0 / H.crank_length)
    assert force_model(g, H, ik, f_max=7.0).limits.f_max == 7.0
    assert force_model(g).limits.f_max == np.inf


def _scale_linprog(g, ik, d, f_max):
    """max s: G x + s d = 0, friction edges, 0 <= f_n <= f_max, |T x| <= tau (linprog)."""
    m = force_model(g, H, ik, f_max=np.inf)
    k = g.k
    A, b = [], []
    for j in range(k):
        for s in (1, -1):
            r = np.zeros(2 * k + 1)
            r[2 * j], r[2 * j + 1] = -0.5, s
            A.append(r)
            b.append(0)
        r = np.zeros(2 * k + 1)
        r[2 * j] = 1
        A.append(r)
        b.append(f_max)
    for s in (1, -1):
        for t in m.T:
            A.append(np.r_[s * t, 0])
            b.append(H.torque_limit)
    Aeq = np.c_[m.G, d]
    bounds = [(0, None) if i % 2 == 0 else (None, None) for i in range(2 * k)] + [(0, None)]
    r = linprog(np.r_[np.zeros(2 * k), -1], A_ub=A, b_ub=b, A_eq=Aeq, b_eq=np.zeros(3),
                bounds=bounds)
    assert r.status == 0
    return r.x[-1]


def test_queries_and_set_agree_under_the_default(configured):
    g, ik = configured
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnboundedForcesWarning)
        s = go.max_wrench_scale(g, DIRS, hand=H, ik=ik)
        S = go.wrench_set(g, hand=H, ik=ik)
        assert np.all(np.isfinite(s))
        np.testing.assert_allclose(S.max_scale(DIRS), s, rtol=1e-6, atol=1e-9)
        ref = [_scale_linprog(g, ik, d, H.torque_limit / H.crank_length) for d in DIRS]
        np.testing.assert_allclose(s, ref, rtol=1e-6, atol=1e-9)
        inside = go.withstands(g, 0.999 * s[:, None] * DIRS, hand=H, ik=ik)
        outside = go.withstands(g, 1.001 * s[:, None] * DIRS + 1e-9, hand=H, ik=ik)
        assert inside.all() and not outside.any()


def test_unbounded_forces_same_sentence_everywhere():
    ang = np.deg2rad([90.0, 210.0, 330.0])
    p = 0.03 * np.c_[np.cos(ang), np.sin(ang)]
    g = go.Grasp(p, -p / 0.03, mu=0.5)
    with pytest.raises(go.InvalidInputError) as refusal:
        go.wrench_set(g)
    with pytest.warns(UnboundedForcesWarning) as w1:
        s = go.max_wrench_scale(g, DIRS[:2])
    with pytest.warns(UnboundedForcesWarning) as w2:
        go.withstands(g, [[0, -1e6, 0]])
    sentence = str(refusal.value).split(": ", 1)[1]
    assert sentence in str(w1[0].message) and sentence in str(w2[0].message)
    assert np.all(np.isinf(s))
    with warnings.catch_warnings():  # bounded by f_max: neither warns nor refuses
        warnings.simplefilter("error", UnboundedForcesWarning)
        go.max_wrench_scale(g, DIRS[:2], f_max=10.0)
        go.wrench_set(g, f_max=10.0)
