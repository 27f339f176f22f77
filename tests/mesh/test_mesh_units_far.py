"""The coordinate bound is in metres, whatever unit the mesh is given in (issue 31's
campaigns: a box 3.5e9 m out given in mm, 3.5e12 in its numbers, was refused)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import graspopt as go

BOX = trimesh.creation.box((0.04, 0.06, 0.1))
V, F = np.asarray(BOX.vertices), np.asarray(BOX.faces)


@pytest.mark.parametrize("units, per_m", [("mm", 1e3), ("cm", 1e2), ("in", 1 / 0.0254)])
@pytest.mark.parametrize("far", [3.5e9, 9e11])
def test_far_mesh_in_small_units_is_the_metre_mesh(units, per_m, far):
    t = far * np.array([0.6, -0.8, 0.0])
    m = go.as_mesh(((V + t) * per_m, F), units=units)
    ref = go.as_mesh((V + t, F))
    tol = 64 * np.finfo(float).eps * far
    assert m.volume() == pytest.approx(ref.volume(), rel=1e-6 + tol / 0.04)
    assert np.allclose(m.center_mass(), ref.center_mass(), rtol=0, atol=tol + 1e-9)


@pytest.mark.parametrize("units, per_m", [("m", 1.0), ("mm", 1e3)])
def test_beyond_the_bound_in_metres_is_refused(units, per_m):
    with pytest.raises(go.InvalidObjectError, match="1e\\+12 m"):
        go.as_mesh(((V + 2e12) * per_m, F), units=units)
