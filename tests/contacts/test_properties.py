"""Property tests of the contact layer: grasp matrices against forces summed by hand,
rigid-motion invariance, 3-D frames and the in-plane frames of the force problem."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import graspopt as go
from graspopt.contacts import contact_frames, grasp_matrix_3d, pyramid_edges

SETTINGS = settings(max_examples=40, deadline=None)
coords = st.floats(-1.0, 1.0)


def vecs(k, d=2):
    return arrays(float, (k, d), elements=coords)


def rot(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s], [s, c]])


@SETTINGS
@given(p=vecs(4), a=arrays(float, 4, elements=st.floats(0, 2 * np.pi)),
       length=arrays(float, 4, elements=st.floats(1e-2, 1.0)),
       o=arrays(float, 2, elements=coords), comp=arrays(float, 8, elements=st.floats(-10, 10)))
def test_grasp_matrix_is_the_sum_of_forces_and_moments(p, a, length, o, comp):
    # normals of any length from angles, not vectors filtered for a tiny norm: that
    # filter failed hypothesis's filter_too_much health check under its derandomised draws
    n = length[:, None] * np.c_[np.cos(a), np.sin(a)]
    g = go.Grasp(p, n, origin=o)
    nn = n / np.linalg.norm(n, axis=1)[:, None]
    t = np.c_[-nn[:, 1], nn[:, 0]]
    c = comp.reshape(4, 2)
    f = c[:, :1] * nn + c[:, 1:] * t
    r = p - o
    w = np.r_[f.sum(0), np.sum(r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0])]
    np.testing.assert_allclose(g.grasp_matrix() @ comp, w, atol=1e-9)


@SETTINGS
@given(p=vecs(3), n=vecs(3), a=st.floats(0, 2 * np.pi), shift=arrays(float, 2, elements=coords))
def test_a_rigid_motion_rotates_the_forces_and_keeps_the_moments(p, n, a, shift):
    assume(np.all(np.linalg.norm(n, axis=1) > 1e-3))
    R = rot(a)
    g = go.Grasp(p, n)
    h = go.Grasp(p @ R.T + shift, n @ R.T, origin=shift)
    G, Gh = g.grasp_matrix(), h.grasp_matrix()
    np.testing.assert_allclose(Gh[:2], R @ G[:2], atol=1e-9)
    np.testing.assert_allclose(Gh[2], G[2], atol=1e-9)


@SETTINGS
@given(n=vecs(5, 3))
def test_contact_frames_are_orthonormal_and_start_at_the_normal(n):
    assume(np.all(np.linalg.norm(n, axis=1) > 1e-3))
    F = contact_frames(n)
    np.testing.assert_allclose(np.einsum("kij,klj->kil", F, F), np.broadcast_to(np.eye(3),
                               (5, 3, 3)), atol=1e-9)
    np.testing.assert_allclose(F[:, 0], n / np.linalg.norm(n, axis=1)[:, None], atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(F), 1.0, atol=1e-9)


@SETTINGS
@given(p=vecs(3), n=vecs(3), mu=st.floats(0.0, 2.0), k=st.integers(3, 12))
def test_in_plane_frames_and_pyramids(p, n, mu, k):
    """For in-plane normals the default frames are (n, rot90(n), z), so the force problem's
    exact frames give the same 6-D grasp matrix; pyramid edges lie on the cone."""
    assume(np.all(np.linalg.norm(n, axis=1) > 1e-3))
    g = go.Grasp(p, n)
    z = np.zeros(3)
    frames = np.stack([np.c_[g.normals, z], np.c_[g.tangents, z], np.tile([0, 0, 1.0], (3, 1))],
                      axis=1)
    P3, N3 = np.c_[g.points, z], np.c_[g.normals, z]
    np.testing.assert_allclose(grasp_matrix_3d(P3, N3, frames=frames), grasp_matrix_3d(P3, N3),
                               atol=1e-12)
    E = pyramid_edges(N3, mu, k)
    normal = np.einsum("kej,kj->ke", E, N3)
    tang = np.linalg.norm(E - normal[..., None] * N3[:, None], axis=-1)
    np.testing.assert_allclose(normal, 1.0, atol=1e-12)
    np.testing.assert_allclose(tang, mu, atol=1e-12)


@pytest.mark.parametrize("frames", [np.zeros((2, 3, 3)), [[1, 0, 0]], "x"])
def test_bad_frames_are_refused(frames):
    with pytest.raises(go.InvalidInputError, match="frames"):
        grasp_matrix_3d(np.zeros((3, 3)), np.eye(3), frames=frames)
