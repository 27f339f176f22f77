"""The solid's inertia about its centre of mass wherever the mesh sits.

The simulation's object bodies took trimesh's ``moment_inertia`` of the mesh as given: a
box 1 km out lost its inertia's precision with older trimesh (the weight ramp 1 km out
slipped at 0.945 of the origin's ratio at trimesh 4.0.6, the floor of the range).
:meth:`Object3D.inertia` works about the local origin. The reference is a box's closed
form ``m (b^2 + c^2) / 12`` turned into the mesh's axes, written here.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import InvalidInputError


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _box(a: float, b: float, c: float):
    """Vertices and outward-wound faces of the box ``[-a/2, a/2] x ...`` (m)."""
    import trimesh

    t = trimesh.creation.box(extents=(a, b, c))
    return np.asarray(t.vertices, dtype=float), np.asarray(t.faces)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("offset", [0.0, 30.0, 1e3, 1e5])
def test_box_inertia_is_the_closed_form_anywhere(seed, offset):
    rng = np.random.default_rng(seed)
    a, b, c = rng.uniform(0.02, 0.2, 3)
    mass = float(rng.uniform(0.05, 2.0))
    R = _rotation(rng)
    t = offset * rng.normal(size=3) / np.sqrt(3)
    V, F = _box(a, b, c)
    m = go.as_mesh((V @ R.T + t, F), name="box")
    ref = R @ np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * (mass / 12) @ R.T
    got = m.inertia(mass)
    assert np.abs(got - ref).max() <= 1e-9 * np.abs(ref).max()
    assert np.abs(m.inertia(mass, hull=True) - ref).max() <= 1e-9 * np.abs(ref).max()


@pytest.mark.parametrize("mass", [0.0, -1.0, float("nan"), "1"])
def test_inertia_refuses_a_bad_mass(mass):
    V, F = _box(0.1, 0.1, 0.1)
    with pytest.raises(InvalidInputError, match="mass"):
        go.as_mesh((V, F), name="box").inertia(mass)
