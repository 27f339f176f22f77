"""The withstandable-wrench set against one LP per wrench, on every backend."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt import plot

H = go.MDH.thesis()
NAMES = ["triangle_345", "regular_5gon", "regular_6gon", "square", "triangle_equilateral",
         "regular_8gon", "regular_12gon"]


def configured(name):
    obj = go.as_object(f"problems/objects/{name}.json")
    g = go.select_grasp(obj)
    return obj, g, go.solve_ik(H, g, obj=obj)[0]


@pytest.mark.parametrize("name", NAMES)
def test_set_equals_per_wrench_lp(name):
    _, g, ik = configured(name)
    lim = {"f_max": 100.0}  # a bound keeps every set finite (squeezes through a joint axis)
    S = go.wrench_set(g, hand=H, ik=ik, **lim)
    rng = np.random.default_rng(sum(map(ord, name)))
    W = rng.uniform(-1, 1, (300, 3)) * [70, 70, 2.0]
    m = S.margin(W)
    lp = go.withstands(g, W, hand=H, ik=ik, method="lp", **lim)
    away = np.abs(m) > 1e-6
    np.testing.assert_array_equal(S.contains(W)[away], lp[away])
    assert 0.05 < lp.mean() < 0.95  # both answers are exercised


@pytest.mark.parametrize("solver", go.solvers.available_solvers("lp"))
def test_every_backend_agrees_with_the_set(solver):
    _, g, ik = configured("triangle_345")
    S = go.wrench_set(g, hand=H, ik=ik)
    W = np.random.default_rng(5).uniform(-1, 1, (80, 3)) * [60, 60, 1.5]
    W = W[np.abs(S.margin(W)) > 1e-2][:40]  # first-order backends crawl near the boundary
    lp = go.withstands(g, W, hand=H, ik=ik, solver=solver)
    np.testing.assert_array_equal(S.contains(W), lp)


def test_max_scale_set_equals_lp():
    _, g, ik = configured("regular_5gon")
    S = go.wrench_set(g, hand=H, ik=ik)
    D = np.random.default_rng(2).normal(size=(25, 3)) * [1, 1, 0.02]
    np.testing.assert_allclose(S.max_scale(D), go.max_wrench_scale(g, D, hand=H, ik=ik),
                               rtol=1e-6)
    # on the boundary: s d is held, (1 + 1e-4) s d is not
    s = S.max_scale(D)
    assert go.withstands(g, (s[:, None] * (1 - 1e-6)) * D, hand=H, ik=ik).all()
    assert not go.withstands(g, (s[:, None] * (1 + 1e-4)) * D, hand=H, ik=ik).any()


def test_set_properties():
    _, g, ik = configured("triangle_345")
    S = go.wrench_set(g, hand=H, ik=ik)
    assert S.volume > 0 and S.inscribed_radius > 0
    u = S.worst_direction
    # along the worst direction the boundary is exactly the inscribed radius away
    d = u / np.array([1.0, 1.0, 1.0 / S.length])  # scaled -> unscaled direction
    s = S.max_scale(d[None])[0]
    assert s * np.linalg.norm(u) == pytest.approx(S.inscribed_radius, rel=1e-9)
    assert S.contains(np.zeros((1, 3)))[0]


def test_tighter_limits_shrink_the_set():
    _, g, ik = configured("triangle_345")
    big = go.wrench_set(g, hand=H, ik=ik)
    small = go.wrench_set(g, hand=H, ik=ik, tau_max=1.0, f_max=5.0)
    W = np.random.default_rng(1).uniform(-1, 1, (2000, 3)) * [60, 60, 1.5]
    assert not np.any(small.contains(W) & ~big.contains(W, tol=1e-9))
    assert small.volume < big.volume


def test_unbounded_set_is_refused():
    ang = np.deg2rad([90.0, 210.0, 330.0])
    p = 0.03 * np.c_[np.cos(ang), np.sin(ang)]
    g = go.Grasp(p, -p, mu=0.5)
    with pytest.raises(go.InvalidInputError, match="f_max"):
        go.wrench_set(g)
    S = go.wrench_set(g, f_max=10.0)
    assert S.contains([[0.0, -5.0, 0.0]])[0]


def test_plots_return_figures():
    obj, g, ik = configured("triangle_345")
    S = go.wrench_set(g, hand=H, ik=ik)
    d = go.distribute_forces(g, [0, -2, 0], hand=H, ik=ik)
    for fig in (plot.plot_grasp(obj, g, forces=d), plot.plot_hand(H, ik, obj, g),
                plot.plot_wrench_slice(S, ("fx", "mz"), 0.0, np.zeros((3, 3)))):
        assert fig.axes
    with pytest.raises(go.InvalidInputError, match="axes"):
        plot.plot_wrench_slice(S, ("fx", "fx"))
