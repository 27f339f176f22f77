"""Contact models, grasp matrices and wrench bases."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.contacts import (
    contact_frames,
    grasp_matrix_3d,
    pyramid_edges,
    wrench_generators_3d,
)

RNG = np.random.default_rng(3)


def test_grasp_matrix_maps_forces_to_wrenches():
    p = RNG.normal(size=(3, 2))
    n = RNG.normal(size=(3, 2))
    g = go.Grasp(p, n, origin=(0.3, -0.1))
    G = g.grasp_matrix()
    assert G.shape == (3, 6)
    comp = RNG.normal(size=6)
    f = (g.force_map() @ comp.reshape(3, 2, 1))[..., 0]  # Cartesian forces (3, 2)
    w = np.r_[f.sum(0), g.moments(f).sum()]
    np.testing.assert_allclose(G @ comp, w, atol=1e-14)
    assert go.Grasp(p, n, model="frictionless").grasp_matrix().shape == (3, 3)
    np.testing.assert_allclose(g.grasp_matrix(scaled=True)[2], G[2] / g.torque_scale)


def test_primitive_wrenches_are_cone_edges():
    g = go.Grasp([[0, -1.0]], [[0, 1.0]], mu=0.5)
    W = g.primitive_wrenches()
    np.testing.assert_allclose(W[:2].T, [[-0.5, 1.0], [0.5, 1.0]])  # n +- mu t, t = rot90(n)


def test_bad_grasps():
    with pytest.raises(go.InvalidInputError, match="nonzero normal"):
        go.Grasp([[0, 0]], [[0, 0]])
    with pytest.raises(go.InvalidInputError, match="model"):
        go.Grasp([[0, 0]], [[0, 1]], model="sticky")
    with pytest.raises(go.InvalidInputError, match=">= 0"):
        go.Grasp([[0, 0]], [[0, 1]], mu=-1)


def test_3d_frames_pyramids_and_grasp_matrix():
    n = RNG.normal(size=(5, 3))
    F = contact_frames(n)
    np.testing.assert_allclose(np.einsum("kij,klj->kil", F, F), np.broadcast_to(np.eye(3),
                               (5, 3, 3)), atol=1e-12)
    E = pyramid_edges(n, 0.4, 6)
    nn = n / np.linalg.norm(n, axis=1)[:, None]
    # every edge sits on the cone: tangential part exactly mu times the normal part
    normal_part = np.einsum("kej,kj->ke", E, nn)
    tang = np.linalg.norm(E - normal_part[..., None] * nn[:, None], axis=-1)
    np.testing.assert_allclose(tang, 0.4 * normal_part)
    p = RNG.normal(size=(5, 3))
    G = grasp_matrix_3d(p, n, "soft_finger")
    assert G.shape == (6, 20)
    W = wrench_generators_3d(p, n, 0.4, k=6)
    assert W.shape == (6, 30)
    np.testing.assert_allclose(W[3:, 0], np.cross(p[0], E[0, 0]))
