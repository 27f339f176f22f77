"""score_grasps(ik_for="closed") and the stacked scale models: every entry the single call's.

References: the one-at-a-time calls (:func:`graspopt.force_closure`, :func:`graspopt.solve_ik`,
:func:`graspopt.max_wrench_scale`) and :func:`graspopt.forces.force_model` per grasp, over
random candidate families of objects under random rigid motions and scales (far from the
origin too, where closure is decided about the contacts' centroid).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspopt as go
from graspopt.forces import force_model
from graspopt.withstand.batch import mdh_inputs
from graspopt.withstand.scale_kernel import SCALE_RTOL

H = go.MDH.thesis()
BASE = {name: go.as_object(f"problems/objects/{name}.json")
        for name in ("triangle_345", "regular_5gon")}
D = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 0.02]])


def _moved(obj, angle, shift, scale):
    R = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    return go.as_object(scale * obj.exterior @ R.T + shift)


def _family(name, seed, n):
    rng = np.random.default_rng(seed)
    obj = _moved(BASE[name], rng.uniform(0, 2 * np.pi),
                 rng.choice([0.0, 0.3, 1e3]) * rng.normal(size=2), rng.choice([0.7, 1.0, 1.5]))
    P, N = obj.sample_boundary(obj.size / 80)
    mu = float(rng.uniform(0.3, 0.8))
    cands = [go.Grasp(P[i], N[i], mu=mu) for i in (rng.choice(len(P), 3, replace=False)
                                                   for _ in range(n))]
    return obj, cands + [go.select_grasp(obj, mu=mu)]


@settings(max_examples=5, deadline=None)
@given(st.sampled_from(sorted(BASE)), st.integers(0, 2**32 - 1), st.integers(2, 8))
def test_closed_only_scores_equal_the_single_calls(name, seed, n):
    obj, cands = _family(name, seed, n)
    s = go.score_grasps(obj, cands, hand=H, directions=D, ik_for="closed")
    for i, g in enumerate(cands):
        c = go.force_closure(g)
        assert (s.closed[i], s.margin[i]) == (c.closed, c.margin)
        if not c.closed:  # not solved: marked, never a count
            assert (s.n_ik[i], s.best_ik[i], s.advantage[i]) == (-1, None, np.inf)
            assert np.isnan(s.scale[i]).all() and not s.feasible[i]
            continue
        sols = go.solve_ik(H, g, obj=obj)
        assert s.n_ik[i] == len(sols)
        if not sols:
            assert s.best_ik[i] is None and np.isnan(s.scale[i]).all()
            continue
        np.testing.assert_array_equal(s.best_ik[i].theta, sols[0].theta)
        assert s.advantage[i] == sols[0].advantage
        ref = go.max_wrench_scale(g, D, hand=H, ik=sols[0])
        assert np.array_equal(np.isinf(s.scale[i]), np.isinf(ref))
        fin = np.isfinite(ref)
        assert np.all(np.abs(s.scale[i][fin] - ref[fin]) <= SCALE_RTOL * (1 + np.abs(ref[fin])))
    nf = int(s.feasible.sum())  # the feasible ones first, as with every IK solved
    assert s.feasible[s.ranking()[:nf]].all()


@pytest.fixture(scope="module")
def reachable():
    """Closed and reachable candidates of the triangle and their best configurations."""
    obj, cands = _family("triangle_345", 11, 60)
    s = go.score_grasps(obj, cands, hand=H, ik_for="closed")
    idx = np.flatnonzero(s.feasible)
    assert len(idx) >= 3
    return [cands[i] for i in idx], [s.best_ik[i] for i in idx]


@pytest.mark.parametrize("limits", [{}, {"mu": 0.3, "f_min": 0.1, "f_max": 20.0,
                                         "tau_max": 1.0}])
def test_stacked_models_are_force_models_bit_for_bit(reachable, limits):
    gs, iks = reachable
    got = mdh_inputs(gs, iks, H, D, limits)
    for b, (g, ik) in enumerate(zip(gs, iks, strict=True)):
        m = force_model(g, H, ik, **limits)
        G = m.G_local.copy()
        G[2] /= m.length
        Dl = m.to_local(D)
        Dl[:, 2] /= m.length
        for a, ref in zip(got, (G, Dl, m.limits.mu, m.limits.f_min, m.limits.f_max, m.T,
                                m.limits.tau_max), strict=True):
            np.testing.assert_array_equal(a[b], ref)


def test_unbounded_forces_and_a_foreign_configuration(reachable):
    gs, iks = reachable
    assert mdh_inputs(gs, iks, H, D, {"f_max": np.inf}) is None  # the per-model route warns
    with pytest.raises(go.errors.InvalidInputError, match="not a solution of this grasp"):
        mdh_inputs(gs[:2], [iks[0], iks[0]], H, D, {})


def test_ik_for_refused():
    obj, cands = _family("triangle_345", 1, 2)
    with pytest.raises(go.errors.InvalidInputError, match="ik_for"):
        go.score_grasps(obj, cands, hand=H, ik_for="open")
