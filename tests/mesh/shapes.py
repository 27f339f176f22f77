"""Meshes with known geometry for the mesh tests (built here, not by the code under test)."""

from __future__ import annotations

import numpy as np
import trimesh
from shapely.geometry import Polygon


def _ears(ring: np.ndarray) -> list[list[int]]:
    """Ear-clipping triangulation of a simple CCW polygon (indices into ``ring``)."""
    idx = list(range(len(ring)))
    out = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    while len(idx) > 3:
        for k in range(len(idx)):
            i, j, l = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = ring[i], ring[j], ring[l]
            if cross(a, b, c) <= 0:
                continue  # reflex
            if any(cross(a, b, ring[m]) > 0 and cross(b, c, ring[m]) > 0 and
                   cross(c, a, ring[m]) > 0 for m in idx if m not in (i, j, l)):
                continue  # another vertex inside
            out.append([i, j, l])
            idx.pop(k)
            break
    out.append(idx)
    return out


def prism(xy, height: float, z0: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """A right prism over the simple polygon ``xy`` (CCW or CW), from z0 to z0 + height."""
    ring = np.asarray(xy, dtype=float)
    if not Polygon(ring).exterior.is_ccw:
        ring = ring[::-1]
    n = len(ring)
    V = np.r_[np.c_[ring, np.full(n, z0)], np.c_[ring, np.full(n, z0 + height)]]
    F = []
    for ids in _ears(ring):
        F.append(ids[::-1])  # bottom, facing down
        F.append([i + n for i in ids])  # top, facing up
    for i in range(n):
        j = (i + 1) % n
        F += [[i, j, j + n], [i, j + n, i + n]]
    return V, np.array(F)


def cone(radius: float = 0.04, height: float = 0.1, sections: int = 512):
    """Apex up at (0, 0, height), base radius ``radius`` at z = 0."""
    m = trimesh.creation.cone(radius, height, sections=sections)
    return np.asarray(m.vertices), np.asarray(m.faces)


def sphere(radius: float = 0.04):
    m = trimesh.creation.icosphere(subdivisions=5, radius=radius)
    return np.asarray(m.vertices), np.asarray(m.faces)


def banded(sections: int = 64, stretch: float = 1.3):
    """A solid of revolution stretched by ``stretch`` along x: a cone out from r 20 mm at
    z 0 to r 35 mm at z 30 mm, a cylinder of r 35 mm up to z 70 mm (the one prismatic band),
    a cone back to r 20 mm at z 100 mm. The elliptic sections keep the MIC (radius 35 mm,
    the minor half-axis) to two contacts."""
    prof = np.array([[0, 0], [0.02, 0], [0.035, 0.03], [0.035, 0.07], [0.02, 0.10],
                     [0, 0.10]])
    m = trimesh.creation.revolve(prof, sections=sections)
    return np.asarray(m.vertices) * [stretch, 1.0, 1.0], np.asarray(m.faces)


def rotation(a: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector ``a`` (Rodrigues)."""
    th = float(np.linalg.norm(a))
    if th < 1e-12:
        return np.eye(3)
    k = a / th
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K
