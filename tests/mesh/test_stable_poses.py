"""geometry/mesh_poses.stable_poses: trimesh's stable poses bit for bit, and physically right.

References: trimesh's own ``compute_stable_poses`` (another implementation: networkx
graphs, per-face loops) on a family of hulls under random rigid motions, boxes with tied
poses among them; and, written out here, the physics: each pose rests on a hull face that
holds the centre of mass's projection, and the probabilities (solid angles by Van
Oosterom and Strackee's formula, not L'Huilier's) sum to one.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from graspopt.geometry.mesh_poses import stable_poses


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _clouds():
    """(points, centre of mass) per case: pebbles, a box (tied poses), a thin slab, a
    long bar; each under a seeded rigid motion (points and centre of mass together)."""
    rng = np.random.default_rng(7)
    out = []
    for k in range(6):
        if k == 0:
            P = np.array([[x, y, z] for x in (0, 0.1) for y in (0, 0.06) for z in (0, 0.03)],
                         dtype=float)
        elif k == 1:
            P = rng.uniform(-1, 1, (40, 3)) * [0.08, 0.05, 0.004]
        elif k == 2:
            P = rng.uniform(-1, 1, (40, 3)) * [0.15, 0.01, 0.012]
        else:
            P = rng.normal(size=(60, 3)) * rng.uniform(0.01, 0.05, 3)
        com = P.mean(0) + rng.uniform(-0.1, 0.1, 3) * np.ptp(P, axis=0) * 0.2
        R, t = _rotation(rng), rng.uniform(-0.2, 0.2, 3)
        out.append((P @ R.T + t, com @ R.T + t))
    return out


CASES = _clouds()


@pytest.mark.parametrize("k", range(len(CASES)))
def test_the_same_bits_as_trimesh(k):
    P, com = CASES[k]
    ref_T, ref_p = trimesh.convex.convex_hull(P).compute_stable_poses(center_mass=com)
    R, p = stable_poses(trimesh.convex.convex_hull(P), com)
    assert R.shape == (len(ref_p), 3, 3)
    assert np.array_equal(R, np.asarray(ref_T)[:, :3, :3])
    assert np.array_equal(p, ref_p)


def _solid_angle(tri: np.ndarray, c: np.ndarray) -> float:
    a, b, d = tri - c
    la, lb, ld = np.linalg.norm(a), np.linalg.norm(b), np.linalg.norm(d)
    num = abs(a @ np.cross(b, d))
    den = la * lb * ld + (a @ b) * ld + (a @ d) * lb + (b @ d) * la
    return 2.0 * np.arctan2(num, den)


@pytest.mark.parametrize("k", range(len(CASES)))
def test_each_pose_rests_on_a_face_that_holds_the_centre_of_mass(k):
    P, com = CASES[k]
    hull = trimesh.convex.convex_hull(P)
    R, p = stable_poses(hull, com)
    assert len(p) >= 1 and np.all(p > 0) and np.all(np.diff(p) <= 0)
    omega = sum(_solid_angle(t, com) for t in hull.triangles)
    assert omega == pytest.approx(4 * np.pi, rel=1e-9)  # every face's share counted once
    assert p.sum() == pytest.approx(1.0, abs=1e-9)
    for Ri in R:
        assert np.allclose(Ri @ Ri.T, np.eye(3), atol=1e-12)
        down = Ri[2]  # the table's -z in the body frame: the resting face's outward normal
        dist = hull.vertices @ -down
        on = np.flatnonzero(np.isclose(hull.face_normals @ -down, 1.0, atol=1e-6))
        assert len(on) >= 1
        # the resting plane is a support plane, and the centre of mass projects inside it
        assert np.all(dist <= dist[hull.faces[on[0]]].max() + 1e-12)
        face_pts = np.unique(hull.vertices[hull.faces[on].ravel()], axis=0)
        basis = np.linalg.svd(np.eye(3) - np.outer(down, down))[0][:, :2]
        poly = face_pts @ basis
        q = com @ basis
        centre = poly.mean(0)
        ang = np.argsort(np.arctan2(*(poly - centre).T[::-1]))
        ring = poly[ang]
        edges = np.roll(ring, -1, axis=0) - ring
        cross = edges[:, 0] * (q - ring)[:, 1] - edges[:, 1] * (q - ring)[:, 0]
        assert np.all(cross >= -1e-12) or np.all(cross <= 1e-12)
