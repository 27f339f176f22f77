"""Grasp's methods refuse bad arguments with an InvalidInputError (issue 31's campaigns:
``moments`` of a scalar, a string or an empty list was a raw IndexError/ValueError;
``scaled="x"`` was taken as true)."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go

G = go.Grasp([[0.0, 0.0], [0.05, 0.0], [0.02, 0.04]], [[0.3, 1.0], [-1.0, 0.2], [0.1, -1.0]],
             mu=0.4)


@pytest.mark.parametrize("bad", [np.nan, 0, "x", True, [], None, np.ones((2, 2)),
                                 np.ones((3, 3)), [["a", "b"]] * 3])
def test_moments_refuse_bad_forces(bad):
    with pytest.raises(go.InvalidInputError, match="forces"):
        G.moments(bad)


@pytest.mark.parametrize("method", ["grasp_matrix", "primitive_wrenches"])
@pytest.mark.parametrize("bad", ["x", 2, None, [1]])
def test_scaled_is_a_flag(method, bad):
    with pytest.raises(go.InvalidInputError, match="scaled"):
        getattr(G, method)(scaled=bad)


def test_moments_are_the_cross_products():
    """Against the definition, one contact at a time, in a batch of (4, k, 2) forces."""
    rng = np.random.default_rng(0)
    F = rng.normal(size=(4, 3, 2))
    want = np.array([[np.cross(np.r_[G.points[i] - G.origin, 0], np.r_[F[b, i], 0])[2]
                      for i in range(3)] for b in range(4)])
    assert np.allclose(G.moments(F), want, rtol=0, atol=1e-15)
    for flag in (True, np.bool_(True)):
        W = G.grasp_matrix(scaled=flag)
        assert np.allclose(W[2] * G.torque_scale, G.grasp_matrix()[2])


@pytest.mark.parametrize("bad", [True, False, np.bool_(True), "x", None, np.nan, -0.1])
def test_a_single_friction_coefficient_is_a_real_number(bad):
    """``mu=True`` was taken as friction 1 (the campaigns' accepted invalid input)."""
    with pytest.raises(go.InvalidInputError, match="mu"):
        go.Grasp(G.points, G.normals, mu=bad)


def test_friction_as_numbers_is_kept():
    for mu in (0.4, np.float64(0.4), 0, np.array(0.4), [0.3, 0.4, 0.5]):
        g = go.Grasp(G.points, G.normals, mu=mu)
        assert np.allclose(g.mu, np.broadcast_to(np.asarray(mu, float), (3,)))
