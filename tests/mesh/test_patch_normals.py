"""Contact normals over the fingertip's patch on noisy scans: a noisy plane and a noisy
cylinder, whose true normals are known by construction, against the facet normals."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import graspopt as go
from graspopt.contacts.contacts3d import fingertip_contacts, patch_normals, seat_fingertips

from .shapes import cone

RT = 0.0127  # fingertip radius (m)


def _angle(a, b):
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0)))


def _sheet(noise: float, seed: int = 0, h: float = 2e-3, half: float = 0.03):
    """A square sheet z ~ 0 on a grid of spacing h, heights N(0, noise) (m)."""
    x = np.arange(-half, half + h / 2, h)
    X, Y = np.meshgrid(x, x, indexing="ij")
    Z = np.random.default_rng(seed).normal(0.0, noise, X.shape) if noise else 0 * X
    V = np.c_[X.ravel(), Y.ravel(), Z.ravel()]
    n = len(x)
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (i * n + j).ravel()
    F = np.r_[np.c_[a, a + n, a + n + 1], np.c_[a, a + n + 1, a + 1]]
    # one triangle 1 cm below a corner gives the sheet a thickness (as_mesh refuses flat)
    k = len(V)
    V = np.r_[V, [[-half, -half, -0.01], [-half + h, -half, -0.01], [-half, -half + h, -0.01]]]
    F = np.r_[F, [[k, k + 2, k + 1]]]
    return go.as_mesh((V, F), watertight="ignore")


def _seated_above(mesh, xy):
    C0 = np.c_[xy, np.full(len(xy), 0.02)]
    D = np.tile([0.0, 0.0, -1.0], (len(xy), 1))  # into the object: down
    C, _ = seat_fingertips(mesh, C0, D, RT, tol=1e-10)
    return C


@pytest.fixture(scope="module")
def xy():
    return np.random.default_rng(1).uniform(-0.01, 0.01, (12, 2))


def test_flat_face_gives_its_normal_exactly(xy):
    m = _sheet(0.0)
    C = _seated_above(m, xy)
    P, N, gap = fingertip_contacts(m, C, RT, patch_depth=1e-3)
    np.testing.assert_allclose(N, np.tile([0.0, 0.0, -1.0], (len(xy), 1)), atol=1e-12)
    np.testing.assert_allclose(P, C - [0.0, 0.0, RT], atol=1e-12)
    np.testing.assert_allclose(gap, 0.0, atol=1e-9)


def test_noisy_plane_normal_over_the_patch(xy):
    """Heights N(0, 0.15 mm) on a 2 mm grid tilt single facets by several degrees; the
    patch normal (1 mm indentation, a 5 mm patch) is within 2 deg of the plane's (median
    under a degree)."""
    m = _sheet(1.5e-4)
    C = _seated_above(m, xy)
    true = np.array([0.0, 0.0, -1.0])
    _, n_facet, _ = fingertip_contacts(m, C, RT)
    P, n_patch, _ = fingertip_contacts(m, C, RT, patch_depth=1e-3)
    e_facet, e_patch = _angle(n_facet, true), _angle(n_patch, true)
    assert np.median(e_facet) > 3.0  # the noise is real at the facet scale
    assert e_patch.max() < 2.0 and np.median(e_patch) < np.median(e_facet) / 4
    # the contact point is where the sphere touches the patch normal's tangent plane
    np.testing.assert_allclose(np.linalg.norm(P - C, axis=1), RT, atol=1e-12)
    # a deeper indentation averages over more of the surface: closer still
    e_deep = _angle(patch_normals(m, C, RT, 2e-3), true)
    assert np.median(e_deep) <= np.median(e_patch) + 0.1


def test_noisy_cylinder_normal_over_the_patch():
    """A cylinder of radius 40 mm (faces about 2 mm) with radial noise N(0, 0.1 mm): the
    patch normal points at the axis within 2 deg (median well under); the facets' do not."""
    R = 0.04
    c = trimesh.creation.cylinder(R, 0.05, sections=128)
    V, F = trimesh.remesh.subdivide_to_size(c.vertices, c.faces, max_edge=2e-3)
    rad = np.hypot(V[:, 0], V[:, 1])
    side = (np.abs(rad - R) < 1e-9) & (np.abs(V[:, 2]) < 0.025 - 1e-9)
    rng = np.random.default_rng(2)
    V = V.copy()
    V[side, :2] *= (1 + rng.normal(0.0, 1e-4, side.sum()) / R)[:, None]
    m = go.as_mesh((V, F), watertight="ignore")
    a = rng.uniform(0, 2 * np.pi, 6)
    z = rng.uniform(-0.008, 0.008, 6)
    out = np.c_[np.cos(a), np.sin(a), np.zeros(6)]
    C, _ = seat_fingertips(m, out * (R + RT) + np.c_[0 * a, 0 * a, z], -out, RT, tol=1e-10)
    _, n_facet, _ = fingertip_contacts(m, C, RT)
    _, n_patch, _ = fingertip_contacts(m, C, RT, patch_depth=1e-3)
    # the true inward normal at the seated centre: towards the axis, horizontal
    true = -np.c_[C[:, :2], np.zeros(6)] / np.hypot(C[:, 0], C[:, 1])[:, None]
    e_facet, e_patch = _angle(n_facet, true), _angle(n_patch, true)
    assert np.median(e_facet) > 2.0
    assert e_patch.max() < 2.0 and np.median(e_patch) < np.median(e_facet) / 3


@pytest.mark.parametrize("s", [0.02, 0.05])
def test_smooth_cone_keeps_its_tilt(s):
    """On a smooth surface the patch normal is the closest point's up to the curvature over
    the patch: a cone's 21.8 deg tilt (closed form) within 0.1 deg."""
    m = go.as_mesh(cone())
    psi = np.arctan(0.04 / 0.1)
    ang = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    rhat = np.c_[np.cos(ang), np.sin(ang), np.zeros(3)]
    C = (0.04 * (1 - s / 0.1) + RT / np.cos(psi)) * rhat + [0.0, 0.0, s]  # seated
    _, N, gap = fingertip_contacts(m, C, RT, patch_depth=1e-3)
    assert np.allclose(gap, 0.0, atol=1e-6)
    tilt = np.degrees(np.arcsin(-N[:, 2]))
    assert np.allclose(tilt, np.degrees(psi), atol=0.1)


def test_bad_depth():
    m = _sheet(0.0)
    C = np.array([[0.0, 0.0, RT]])
    with pytest.raises(go.InvalidInputError, match="patch_depth"):
        fingertip_contacts(m, C, RT, patch_depth=-1e-3)
    with pytest.raises(go.InvalidInputError, match="depth"):
        patch_normals(m, C, RT, 0.0)
