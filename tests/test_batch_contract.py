"""Input contract of score_grasps / GraspScores.

Valid random candidates: ``closed`` agrees with scipy's linprog on the closure LP written
here, ``margin > 0`` iff closed, ``n_ik`` equals solve_ik's count one at a time, and the
best solution puts the fingertips on the targets (forward kinematics + palm pose).
Invalid inputs must raise a GraspOptError naming the argument: never a raw numpy
exception, never silently accepted nonsense.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import graspopt as go
from graspopt.closure.closure import CLOSURE_TOL

H = go.MDH.thesis()
SQ = 0.03 * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
P3 = np.array([[0.03, 0.0], [-0.03, 0.01], [-0.03, -0.01]])
G3 = go.Grasp(P3, [[-1, 0], [1, 0], [1, 0]], mu=0.5)


def _raises(name, fn):
    with pytest.raises(go.GraspOptError) as e:
        fn()
    assert name in str(e.value), str(e.value)


def lp_closed(g):
    """Closure by scipy's HiGHS on max d s.t. W lam = 0, 1'lam = 1, lam >= d, d <= 1."""
    cols = []
    for p, n, m in zip(g.points, g.normals, g.mu, strict=True):
        t = np.array([-n[1], n[0]])
        for f in ([n] if g.model == "frictionless" else [n + m * t, n - m * t]):
            r = p - g.origin
            cols.append([f[0], f[1], (r[0] * f[1] - r[1] * f[0]) / g.torque_scale])
    W = np.array(cols).T
    k = W.shape[1]
    res = linprog(np.r_[np.zeros(k), -1.0], A_ub=np.c_[-np.eye(k), np.ones(k)],
                  b_ub=np.zeros(k), A_eq=np.vstack([np.c_[W, np.zeros(3)],
                                                    np.r_[np.ones(k), 0.0]]),
                  b_eq=np.r_[0, 0, 0, 1.0], bounds=[(None, None)] * k + [(None, 1.0)],
                  method="highs")
    d = -np.inf if res.status == 2 else -res.fun
    return d, np.linalg.matrix_rank(W, tol=1e-9) == 3


@st.composite
def square_grasps(draw):
    """Contacts on the square's boundary with its inward normals."""
    k = draw(st.integers(2, 4))
    out_p, out_n = [], []
    normals = {0: (0, 1), 1: (-1, 0), 2: (0, -1), 3: (1, 0)}
    for _ in range(k):
        e = draw(st.integers(0, 3))
        s = draw(st.floats(0.05, 0.95))
        a, b = SQ[e], SQ[(e + 1) % 4]
        out_p.append(a + s * (b - a))
        out_n.append(normals[e])
    return go.Grasp(np.array(out_p), np.array(out_n, float),
                    mu=draw(st.sampled_from([0.0, 0.3, 0.6])),
                    model=draw(st.sampled_from(["frictionless", "point_friction"])))


@settings(max_examples=30, deadline=None)
@given(st.lists(square_grasps(), min_size=1, max_size=6))
def test_score_grasps_checked(cands):
    S = go.score_grasps(SQ, cands, hand=H)
    N = len(cands)
    assert S.closed.shape == S.margin.shape == S.n_ik.shape == S.advantage.shape == (N,)
    assert len(S.best_ik) == len(S.closure) == N and S.with_hand
    # closed iff the margin exceeds the closure tolerance, not 0: a grasp on the boundary
    # (true margin 0) may come back with a margin of a few 1e-16 and rightly not closed
    assert np.array_equal(S.margin > CLOSURE_TOL, S.closed)
    for i, g in enumerate(cands):
        d, full = lp_closed(g)
        if not (np.isfinite(d) and abs(d) < 1e-6):
            assert S.closed[i] == bool(full and d > 1e-7)
        sols = go.solve_ik(H, g, obj=SQ) if g.k == 3 else []
        assert S.n_ik[i] == len(sols)
        s = S.best_ik[i]
        assert (s is None) == (len(sols) == 0)
        if s is not None:
            targets = g.points - H.tip_radius * g.normals
            c = s.palm_to_object(H.fingertip_centers(s.theta))
            assert np.allclose(c, targets[list(s.labeling)], atol=1e-6)
            assert S.advantage[i] == pytest.approx(s.advantage)
        else:
            assert S.advantage[i] == np.inf
    assert np.array_equal(S.feasible, S.closed & (S.n_ik > 0))
    assert sorted(S.ranking().tolist()) == list(range(N))


@pytest.mark.parametrize("bad", [5, None, "abc", [G3, 5]])
def test_score_grasps_candidates_refused(bad):
    _raises("candidate", lambda: go.score_grasps(SQ, bad))


@pytest.mark.parametrize("bad", [5, "MDH"])
def test_score_grasps_hand_refused(bad):
    _raises("hand", lambda: go.score_grasps(SQ, [G3], hand=bad))


@pytest.mark.parametrize("bad", [[np.nan, 0, 0], [1, 0], np.zeros((2, 4)), [np.inf, 0, 0],
                                 [0, 0, 0], "ab", [1j, 0, 0], [[1, 0, 0], [1]]])
def test_score_grasps_directions_refused(bad):
    _raises("directions", lambda: go.score_grasps(SQ, [G3], directions=bad))


@pytest.mark.parametrize("bad", [np.nan, -1.0, np.inf, "a"])
def test_score_grasps_object_height_refused(bad):
    _raises("object_height", lambda: go.score_grasps(SQ, [G3], hand=H, object_height=bad))


@pytest.mark.parametrize("bad", [np.nan, -1.0, "a", True, np.inf])
def test_score_grasps_tol_refused(bad):
    _raises("tol", lambda: go.score_grasps(SQ, [G3], tol=bad))


@pytest.mark.parametrize("directions", [None, [1, 0, 0]])
def test_score_grasps_unknown_limit_refused(directions):
    _raises("bogus", lambda: go.score_grasps(SQ, [G3], directions=directions, bogus=3))


@pytest.mark.parametrize("bad", [5, "lift", {"mass": 1.0}])
def test_score_grasps_task_refused(bad):
    _raises("task", lambda: go.score_grasps(SQ, [G3], task=bad))


def test_score_grasps_labelings_refused_without_hand():
    _raises("labelings", lambda: go.score_grasps(SQ, [G3], labelings="bogus"))
    _raises("object_height", lambda: go.score_grasps(SQ, [G3], object_height=-1.0))


def test_score_grasps_obj_refused():
    with pytest.raises(go.GraspOptError):
        go.score_grasps(5, [G3])
