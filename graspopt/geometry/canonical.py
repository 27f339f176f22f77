"""A mesh's canonical frame: the same axes however the mesh is turned, moved or stored.

The grasp-plane search slices the mesh in this frame, so that everything it computes
(section outlines and their simplification, in-plane axes, the hull the stable poses
come from, the order of the candidates) is the same for a mesh and for any rigid motion
of it; only the answer is turned back into the mesh frame.

The frame is built from the surface alone (area-weighted, so neither the vertex order
nor the face order matters):

- origin: the centre of mass (of the hull when the mesh is open);
- axes: the principal axes of the surface's second moments about it, largest spread
  first; each axis's sign makes the surface's third moment along it positive (the
  longer tail, measured by a quadrature exact for quadratics per triangle), or, where
  that vanishes, the vertex extent larger on the + side, or, where the surface is
  symmetric along the axis, the side of the task's up direction (when given);
- where principal moments coincide (to 1e-6 of the largest: a sphere, a cube, a cylinder's
  cross-section), the axis in that subspace points along the surface's cubic moment
  vector ``sum a_i p_i |p_i|^2`` projected on it, or, when that vanishes too, at the
  vertex farthest from the axis already fixed (the projection with the largest norm);
- the last axis completes a right-handed frame.

On an exactly symmetric solid the choice among equivalent frames the task's up cannot
make either is left to rounding: the answer is then the same up to a symmetry of the
solid and its task together (a mirror image that keeps gravity).

The mesh's coordinates in that frame (:func:`canonical_mesh`) are rounded to
:data:`QUANTUM` (1 nm): a rigid motion changes them only by rounding (about 1e-17 m),
which the rounding removes (directions too, to 1e-12: :func:`canonical_direction`),
so that a near-tie later on (a slice through a ring of vertices; which three of four
nearly equidistant points a degenerate inscribed circle touches, as on an ellipsoid's
section) is broken the same way however the mesh is placed.
"""

from __future__ import annotations

import numpy as np

from .slicing import PlaneFrame

__all__ = ["canonical_frame", "canonical_mesh", "canonical_direction", "QUANTUM"]

#: Principal moments closer than this (relative to the largest) count as equal.
DEGENERATE = 1e-6
#: Third moments below this (relative to size^3) count as zero.
FLAT_SKEW = 1e-9
#: The grid (m) the canonical coordinates are rounded to (:func:`canonical_mesh`).
QUANTUM = 1e-9
#: The grid the canonical components of unit directions are rounded to
#: (:func:`canonical_direction`).
DIRECTION_QUANTUM = 1e-12


def _surface_samples(tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Three points per triangle (exact for quadratics: 2/3, 1/6, 1/6) and their weights
    (a third of the triangle's area each): shapes (3F, 3) and (3F,)."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    pts = np.concatenate([(4 * a + b + c) / 6, (a + 4 * b + c) / 6, (a + b + 4 * c) / 6])
    return pts, np.tile(area / 3.0, 3)


def _second_moment(tri: np.ndarray) -> np.ndarray:
    """Area-weighted second moment (3, 3) of the surface (m^4), exact per triangle:
    ``area (sum v v^T + s s^T) / 12`` with ``s`` the corners' sum."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    s = a + b + c
    M = sum(np.einsum("f,fi,fj->ij", area, v, v) for v in (a, b, c))
    return (M + np.einsum("f,fi,fj->ij", area, s, s)) / 12.0


def _pick(basis: np.ndarray, pts: np.ndarray, w: np.ndarray, V: np.ndarray,
          size: float, up: np.ndarray | None = None) -> np.ndarray:
    """One unit direction within the span of ``basis`` (k, 3) fixed by the geometry (or,
    where the surface cannot tell, by ``up``)."""
    cubic = (w * np.einsum("ij,ij->i", pts, pts)) @ pts
    d = basis.T @ (basis @ cubic)
    total = float(w.sum()) or 1.0
    if np.linalg.norm(d) > FLAT_SKEW * size ** 3 * total:
        return d / np.linalg.norm(d)
    if up is not None:
        d = basis.T @ (basis @ up)
        if np.linalg.norm(d) > 1e-6:
            return d / np.linalg.norm(d)
    P = V @ basis.T @ basis  # the vertices projected on the subspace
    j = int(np.argmax(np.einsum("ij,ij->i", P, P)))
    return P[j] / max(np.linalg.norm(P[j]), 1e-300)


def _signed(a: np.ndarray, pts: np.ndarray, w: np.ndarray, V: np.ndarray,
            size: float, up: np.ndarray | None = None) -> np.ndarray:
    """``a`` or ``-a``: the surface's third moment along it positive, or its extent larger
    on the + side, or (a surface symmetric along ``a``) ``a . up`` positive."""
    t = pts @ a
    skew = float(w @ t ** 3)
    if abs(skew) > FLAT_SKEW * size ** 3 * float(w.sum()):
        return a if skew > 0 else -a
    p = V @ a
    if abs(p.max() + p.min()) > 1e-9 * size:
        return a if p.max() + p.min() > 0 else -a
    if up is not None and abs(a @ up) > 1e-6:
        return a if a @ up > 0 else -a
    return a


def canonical_frame(mesh, up: object = None) -> PlaneFrame:
    """The canonical frame of ``mesh`` (see the module docstring).

    Parameters
    ----------
    mesh : Object3D
    up : array_like (3,), optional
        A direction that moves with the mesh (the task's up, ``-gravity``): decides what
        the surface cannot (an axis along which it is symmetric), so that on a symmetric
        solid the frame still turns with the mesh and its task together.

    Returns
    -------
    PlaneFrame
        ``origin`` (3,) the centre of mass (m, mesh frame), ``axes`` (3, 3) rows the
        canonical axes in the mesh frame (right-handed); canonical coordinates of a point
        ``p`` are ``frame.to_plane(p)``.
    """
    c = np.asarray(mesh.center_mass(hull=not mesh.watertight), dtype=float)
    if up is not None:
        up = np.asarray(up, dtype=float)
        up = up / np.linalg.norm(up) if np.linalg.norm(up) > 0 else None
    V = np.asarray(mesh.vertices, dtype=float) - c
    tri = V[mesh.faces]
    size = float(np.linalg.norm(np.ptp(V, axis=0))) or 1.0
    lam, U = np.linalg.eigh(_second_moment(tri))
    lam, U = lam[::-1], U[:, ::-1].T  # rows: axes, largest spread first
    pts, w = _surface_samples(tri)
    tied = lam[0] - lam <= DEGENERATE * max(lam[0], 1e-300)  # moments equal to the largest
    g0 = int(tied.sum())
    a0 = _signed(U[0], pts, w, V, size, up) if g0 == 1 else \
        _pick(U[:g0], pts, w, V, size, up)
    if g0 == 1:  # the next axis: U[1], or within span(U[1], U[2]) when they tie
        tie12 = lam[1] - lam[2] <= DEGENERATE * max(lam[0], 1e-300)
        basis = U[1:3] if tie12 else U[1:2]
    else:  # the rest of the tied group, orthogonal to a0
        B = U[:g0] - np.outer(U[:g0] @ a0, a0)
        basis = np.linalg.svd(B)[2][:g0 - 1]  # an orthonormal basis of its row space
    if len(basis) == 1:
        b = basis[0] - (basis[0] @ a0) * a0
        a1 = _signed(b / np.linalg.norm(b), pts, w, V, size, up)
    else:
        a1 = _pick(basis, pts, w, V, size, up)
    a1 = a1 - (a1 @ a0) * a0
    a1 /= np.linalg.norm(a1)
    A = np.array([a0, a1])
    return PlaneFrame(c, np.array([A[0], A[1], np.cross(A[0], A[1])]))


def canonical_mesh(mesh, frame: PlaneFrame | None = None):
    """``mesh`` in its canonical frame: vertices ``frame.to_plane(v)`` rounded to
    :data:`QUANTUM` (m), the faces as they are.

    Parameters
    ----------
    mesh : Object3D
    frame : PlaneFrame, optional
        Its :func:`canonical_frame` (computed when not given).

    Returns
    -------
    Object3D
        The same name, watertightness, source and info; vertices (n, 3) in m.
    """
    from .mesh import Object3D

    fr = canonical_frame(mesh) if frame is None else frame
    V = (np.asarray(mesh.vertices, dtype=float) - fr.origin) @ np.asarray(fr.axes).T
    V = np.round(V / QUANTUM) * QUANTUM
    return Object3D(V, np.asarray(mesh.faces).copy(), mesh.name, mesh.watertight,
                    mesh.source, mesh.licence, dict(mesh.info))


def canonical_direction(frame: PlaneFrame, v: object) -> np.ndarray:
    """The direction ``v`` (3,) (mesh frame, any length > 0) in the canonical ``frame``:
    a unit vector (3,) whose components are rounded to :data:`DIRECTION_QUANTUM` and
    normalised again (the same for a direction turned with the mesh, to rounding)."""
    d = np.asarray(frame.axes, dtype=float) @ np.asarray(v, dtype=float)
    d = np.round(d / np.linalg.norm(d) / DIRECTION_QUANTUM) * DIRECTION_QUANTUM
    return d / np.linalg.norm(d)
