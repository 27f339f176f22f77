"""The mesh wing's indexed closest-point queries (``pipeline/mesh_contacts.py``): the tube
clearance's smallest distance and the seating's closest points against a brute-force
point-triangle distance written here (every face, a plane projection or the nearest of
the three edges), over random rigid motions and scales of a mesh; and the same numbers as
the unindexed ``closest_points`` they replace."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import graspopt as go
from graspopt.pipeline.mesh_contacts import IndexedMesh, min_distance


def _segment(p, a, b):
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + t * ab))


def _brute(p, T) -> float:
    """The distance from ``p`` to the nearest of the triangles ``T`` (f, 3, 3)."""
    best = np.inf
    for a, b, c in T:
        n = np.cross(b - a, c - a)
        n = n / np.linalg.norm(n)
        q = p - ((p - a) @ n) * n  # projection on the plane
        inside = all(np.cross(v1 - v0, q - v0) @ n >= 0 for v0, v1 in ((a, b), (b, c), (c, a)))
        d = abs((p - a) @ n) if inside else min(_segment(p, a, b), _segment(p, b, c),
                                                 _segment(p, c, a))
        best = min(best, d)
    return best


@pytest.fixture(scope="module")
def meshes():
    rng = np.random.default_rng(3)
    base = trimesh.creation.icosphere(subdivisions=1, radius=0.04)
    box = trimesh.creation.box((0.08, 0.03, 0.05))
    out = []
    for tm in (base, box):
        for _ in range(2):  # random rigid motions and scales
            R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
            R = R * np.sign(np.linalg.det(R))
            s = float(rng.uniform(0.5, 3.0))
            out.append(go.as_mesh((tm.vertices * s @ R.T + rng.normal(size=3) * 0.1,
                                   tm.faces)))
    return out


def test_min_distance_and_closest_points_against_brute_force(meshes):
    rng = np.random.default_rng(4)
    for m in meshes:
        T = m.triangles
        c, size = m.vertices.mean(axis=0), m.size
        Q = c + rng.normal(size=(12, 3)) * size * 0.6
        ref = np.array([_brute(q, T) for q in Q])
        assert min_distance(m, Q) == pytest.approx(ref.min(), rel=1e-9, abs=1e-12)
        pts, d, face = IndexedMesh(m).closest_points(Q)
        np.testing.assert_allclose(d, ref, rtol=1e-9, atol=1e-12)
        # the closest point lies on its face: its distance is that face's
        for q, p, f, dd in zip(Q, pts, face, d, strict=True):
            assert np.linalg.norm(q - p) == pytest.approx(dd, rel=1e-9, abs=1e-12)
            assert _brute(q, T[f][None]) == pytest.approx(dd, rel=1e-9, abs=1e-12)
        # the same numbers as the unindexed query
        a = m.closest_points(Q)
        assert all(np.array_equal(x, y) for x, y in zip(a, (pts, d, face), strict=True))
        assert min_distance(m, Q) == float(a[1].min())
