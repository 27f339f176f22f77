"""geometry/mesh_sections.section_rings: a cut's loops as trimesh's Path2D gives them.

References: trimesh's own path (``load_path``, networkx cycle bases, ``polygons_closed``)
on the cuts of a box, a torus (two loops) and an icosphere under seeded rigid motions,
compared loop by loop as cyclic sequences of coordinates (start and direction free, the
same floats); the box's cut area against its width times its height (written out); and
the graphs it must leave to trimesh (a repeated segment, a vertex of degree four).
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from trimesh.intersections import mesh_multiplane
from trimesh.path.exchange.load import load_path

import graspopt as go
from graspopt.geometry.mesh_sections import section_rings
from graspopt.geometry.slicing import slice_mesh


def _cyclic(ring: np.ndarray) -> tuple:
    """A loop (k + 1, 2) as a hashable cyclic sequence: start at its smallest vertex,
    the direction whose second vertex is the smaller."""
    P = [tuple(p) for p in ring[:-1]]
    k = P.index(min(P))
    P = P[k:] + P[:k]
    Q = [P[0]] + P[1:][::-1]
    return tuple(min(P, Q))


def _rigid(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return (q if np.linalg.det(q) > 0 else -q), rng.uniform(-0.1, 0.1, 3)


@pytest.fixture(scope="module")
def cuts():
    rng = np.random.default_rng(11)
    shapes = [trimesh.creation.box((0.08, 0.05, 0.03)),
              trimesh.creation.torus(0.04, 0.012, major_sections=24, minor_sections=12),
              trimesh.creation.icosphere(2, 0.03)]
    out = []
    for tm in shapes:
        for _ in range(2):
            R, t = _rigid(rng)
            m = trimesh.Trimesh(tm.vertices @ R.T + t, tm.faces, process=False)
            n = R @ np.array([0.0, 0.0, 1.0])
            c = m.vertices.mean(0)
            hs = np.linspace(-0.01, 0.01, 5)
            lines, T, _ = mesh_multiplane(m, c, n, hs)
            out += [s for s in lines if len(s)]
    return out


def test_the_loops_of_trimesh_path(cuts):
    used = 0
    for seg in cuts:
        rings = section_rings(seg)
        ref = [np.asarray(P.exterior.coords) for P in load_path(seg).polygons_closed
               if P is not None]
        if rings is None:
            continue
        used += 1
        assert sorted(map(_cyclic, rings)) == sorted(map(_cyclic, ref))
    assert used >= len(cuts) - 2  # clean cuts take the fast route


def test_a_box_cut_has_the_box_area():
    rng = np.random.default_rng(5)
    for _ in range(2):
        R, t = _rigid(rng)
        box = trimesh.creation.box((0.08, 0.05, 0.03))
        m = go.as_mesh((box.vertices @ R.T + t, box.faces))
        for h in (-0.01, 0.0, 0.007):
            s = slice_mesh(m, R @ [0.0, 0.0, 1.0], [h], origin=t, tolerance=1e-5)[0]
            assert s.obj is not None and s.obj.area == pytest.approx(0.08 * 0.05, rel=1e-9)


def test_graphs_left_to_trimesh():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    seg = np.stack([sq, np.roll(sq, -1, axis=0)], axis=1)
    assert len(section_rings(seg)) == 1
    assert section_rings(np.concatenate([seg, seg[:1]])) is None  # a repeated segment
    eight = np.concatenate([seg, seg + [1.0, 1.0]])  # two squares sharing a corner
    assert section_rings(eight) is None


def test_multiplane_segments_are_trimesh_s():
    from graspopt.geometry.mesh_sections import multiplane_segments

    rng = np.random.default_rng(2)
    for tm in (trimesh.creation.torus(0.04, 0.012, major_sections=24, minor_sections=12),
               trimesh.creation.icosphere(3, 0.03)):
        R, t = _rigid(rng)
        m = trimesh.Trimesh(tm.vertices @ R.T + t, tm.faces, process=False)
        n = rng.normal(size=3)
        hs = np.linspace(-0.02, 0.02, 9)
        a = multiplane_segments(m, t, n, hs)
        b = mesh_multiplane(m, t, n, hs)
        assert np.array_equal(a[1], b[1])
        for x, y, fx, fy in zip(a[0], b[0], a[2], b[2], strict=True):
            assert np.array_equal(x, y) and np.array_equal(fx, fy)
