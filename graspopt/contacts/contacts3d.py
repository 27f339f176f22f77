"""True 3-D contacts: fingertip spheres against a mesh.

A fingertip is a sphere of radius ``r_t`` whose centre ``c`` lies in the
grasp plane. Its contact with the mesh is the mesh's closest point ``p`` to
``c``; the inward surface normal there is ``n = (p - c) / |p - c|`` (exact
also on edges and vertices, where the surface has no single normal), and the
sphere touches when ``|p - c| = r_t``. On a locally prismatic object ``n``
lies in the grasp plane; on a cone or a bottle's shoulder it is tilted out
of it, and a fingertip placed from the 2-D section (``r_t`` from the
section's boundary) penetrates the surface. :func:`seat_fingertips` moves
each centre within the plane, along the section's outward normal, until
the sphere just touches (Newton on the gap with the exact derivative
``d gap / dt = n . n_2d``, safeguarded by bisection).

Scanned meshes (the YCB scans) are noisy at the scale of a facet: a can's side
has facets tilted up to 9 deg from its axis, and the closest-point normal is
the one facet's. A fingertip does not resolve that: it covers a patch.
:func:`patch_normals` (``patch_depth > 0`` in :func:`fingertip_contacts`)
is the contact normal of the sphere pressed ``delta`` into the surface with
a pressure proportional to the indentation (an elastic-foundation contact):
the sum of the inward face normals over the surface within ``delta`` of the
sphere, each area element weighted by ``delta - gap``,

    n = normalise( sum_faces  int_face (delta - gap(x))_+ n_face dA ),

``gap(x) = |x - c| - r_t``; the integral is a quadrature on each face
subdivided into sub-triangles well below the patch radius
``a = sqrt(2 r_t delta + delta^2)`` (5.1 mm for the thesis's 12.7 mm tip at
``delta = 1 mm``). The contact point is then where the sphere touches the
plane of that normal, ``c + r_t n``: the force passes through the sphere's
centre, as a sphere's contact force does, and the surface the analysis uses
at each fingertip is that tangent plane (what :mod:`graspopt.sim.mesh3d`
builds there). On a flat face the normal is the face's; on a smooth curved
surface it is the closest-point normal up to the curvature over the patch
(a sphere: exact by symmetry; a cone's 21.8 deg tilt grows by 0.03 to
0.06 deg at 32 and 20 mm radius with the thesis's tip: the normals around
the patch lean further); within ``a`` of a sharp edge it leans towards the
other face, as a soft fingertip pressed there does.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from .._validate import as_array, as_scalar
from ..errors import InvalidInputError

__all__ = ["Grasp3D", "fingertip_contacts", "patch_normals", "seat_fingertips", "tilt_angles"]


@dataclass(frozen=True, eq=False)
class Grasp3D:
    """Contacts in 3-D.

    Parameters
    ----------
    points : array_like, shape (k, 3)
        Contact points (m).
    normals : array_like, shape (k, 3)
        Inward unit normals (normalised here).
    mu : float or (k,)
        Coulomb friction coefficients.
    model : {"point_friction", "soft_finger", "frictionless"}
    torsion_radius : float
        Soft finger: torsion length ``rho`` (m), ``|m_n| / rho`` enters the cone.
    """

    points: np.ndarray
    normals: np.ndarray
    mu: object = 0.5
    model: str = "point_friction"
    torsion_radius: float = 0.005
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        P = as_array("points (contact points, m)", self.points)  # finite numbers
        N = as_array("normals (contact normals)", self.normals)
        if P.ndim != 2 or P.shape[1] != 3 or N.shape != P.shape:
            raise InvalidInputError(f"points and normals must both be (k, 3), got {P.shape} "
                                    f"and {N.shape}")
        nn = np.linalg.norm(N, axis=1)
        if np.any(nn < 1e-12):
            raise InvalidInputError("every contact needs a nonzero normal")
        mu = np.broadcast_to(as_array("mu (friction coefficient)", self.mu), (len(P),)).copy()
        if np.any(mu < 0):
            raise InvalidInputError(f"mu must be finite and >= 0, got {mu}")
        if self.model not in ("point_friction", "soft_finger", "frictionless"):
            raise InvalidInputError(f"model must be 'point_friction', 'soft_finger' or "
                                    f"'frictionless', got {self.model!r}")
        if not self.torsion_radius > 0:
            raise InvalidInputError("torsion_radius must be positive (m)")
        object.__setattr__(self, "points", P)
        object.__setattr__(self, "normals", N / nn[:, None])
        object.__setattr__(self, "mu", mu if self.model != "frictionless" else 0 * mu)

    @property
    def k(self) -> int:
        return self.points.shape[0]

    def transformed(self, rotation: object, translation: object = (0.0, 0.0, 0.0)) -> Grasp3D:
        """The contacts moved rigidly with the object: ``R p + t``, ``R n``."""
        R = np.asarray(rotation, dtype=float)
        t = np.asarray(translation, dtype=float)
        return Grasp3D(self.points @ R.T + t, self.normals @ R.T, self.mu, self.model,
                       self.torsion_radius, dict(self.info))


def fingertip_contacts(mesh, centers: object, tip_radius: float, patch_depth: float = 0.0
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Contact of each fingertip sphere with ``mesh``.

    Parameters
    ----------
    mesh : Object3D
    centers : array_like, shape (k, 3)
        Fingertip centres (m, mesh frame).
    tip_radius : float
        ``r_t`` (m).
    patch_depth : float
        ``delta`` (m). 0 (default): the closest point and its normal
        ``(p - c) / |p - c|``, the facet's. Positive: the normal over the patch the
        sphere pressed ``delta`` in covers (:func:`patch_normals`) and the point
        ``c + r_t n`` where the sphere touches the plane of that normal.

    Returns
    -------
    points : ndarray (k, 3)
        Contact points (m): the mesh's closest points, or ``c + r_t n``.
    normals : ndarray (k, 3)
        Inward unit normals.
    gap : ndarray (k,)
        ``|p - c| - r_t`` (m) to the mesh's closest point ``p``: 0 touching, negative
        penetrating.
    """
    c = np.asarray(centers, dtype=float)
    p, d, _ = mesh.closest_points(c)
    if np.any(d < 1e-12):
        raise InvalidInputError("a fingertip centre lies on the mesh surface: no normal")
    n = (p - c) / d[:, None]
    if not patch_depth > 0:
        if patch_depth != 0:
            raise InvalidInputError(f"patch_depth must be >= 0 (m), got {patch_depth}")
        return p, n, d - tip_radius
    n = patch_normals(mesh, c, tip_radius, patch_depth, fallback=n)
    return c + tip_radius * n, n, d - tip_radius


@functools.lru_cache(maxsize=128)
def _subdivision_points(n: int) -> np.ndarray:
    """Barycentric centroids of the ``n^2`` equal sub-triangles of a triangle, (n^2, 3)
    (read-only, computed once per ``n``: the patch quadrature asks for the same few
    hundred times per contact)."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    up = (i + j <= n - 1)
    dn = (i + j <= n - 2)
    u = np.r_[(i[up] + 1 / 3), (i[dn] + 2 / 3)] / n
    v = np.r_[(j[up] + 1 / 3), (j[dn] + 2 / 3)] / n
    out = np.c_[1 - u - v, u, v]
    out.setflags(write=False)
    return out


def patch_normals(mesh, centers: object, tip_radius: float, depth: float = 1e-3,
                  fallback: object = None, max_subdivision: int = 64) -> np.ndarray:
    """Contact normal of each fingertip sphere over the patch it covers pressed ``depth`` in.

    Parameters
    ----------
    mesh : Object3D
    centers : array_like, shape (k, 3)
        Fingertip centres (m, mesh frame), touching the mesh (gap about 0).
    tip_radius : float
        ``r_t`` (m).
    depth : float
        ``delta`` (m): the indentation; the patch is the surface within ``delta`` of the
        sphere (radius about ``sqrt(2 r_t delta)`` on a flat face).
    fallback : array_like (k, 3), optional
        Normals returned where no surface lies within ``delta`` (default: the closest
        point's).
    max_subdivision : int
        Largest number of sub-triangles along a face's edge in the quadrature.

    Returns
    -------
    ndarray, shape (k, 3)
        Inward unit normals: ``normalise(sum (delta - gap)_+ n_face dA)``, each face's
        normal oriented away from the sphere's centre (see the module docstring).
    """
    from ..geometry.closest3d import closest_on_triangles

    C = np.atleast_2d(as_array("centers (fingertip centres, m)", centers))  # finite numbers
    r = as_scalar("tip_radius", tip_radius, low=0.0, strict_low=True, unit="m")
    dl = as_scalar("depth", depth, low=0.0, strict_low=True, unit="m")
    if C.shape[1:] != (3,):
        raise InvalidInputError(f"centers must be finite with shape (k, 3), got {C.shape}")
    if fallback is None:
        p, d, _ = mesh.closest_points(C)
        fallback = (p - C) / np.maximum(d, 1e-300)[:, None]
    out = np.array(fallback, dtype=float, copy=True)
    T = mesh.triangles
    lo, hi = T.min(axis=1), T.max(axis=1)
    fn = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
    area2 = np.linalg.norm(fn, axis=1)
    a = np.sqrt(2 * r * dl + dl * dl)  # the patch radius on a flat face
    for k, c in enumerate(C):
        box = np.maximum(0.0, np.maximum(lo - c, c - hi))
        cand = np.flatnonzero((np.linalg.norm(box, axis=1) <= r + dl) & (area2 > 0))
        if len(cand):
            q = closest_on_triangles(c[None], T[cand])[0]
            cand = cand[np.linalg.norm(q - c, axis=1) <= r + dl]
        acc = np.zeros(3)
        for f in cand:
            tri = T[f]
            edge = max(np.linalg.norm(tri[1] - tri[0]), np.linalg.norm(tri[2] - tri[1]),
                       np.linalg.norm(tri[0] - tri[2]))
            m = int(np.clip(np.ceil(8 * edge / a), 1, max_subdivision))
            x = _subdivision_points(m) @ tri
            w = np.maximum(0.0, dl - (np.linalg.norm(x - c, axis=1) - r))
            if not np.any(w > 0):
                continue
            nf = fn[f] / area2[f]
            # inward: away from the centre (the sample-weighted mean position decides)
            sgn = 1.0 if nf @ (w @ x / w.sum() - c) >= 0 else -1.0
            acc += sgn * nf * (0.5 * area2[f] / (m * m)) * w.sum()
        nrm = np.linalg.norm(acc)
        if nrm > 0:
            out[k] = acc / nrm
    return out


def seat_fingertips(mesh, centers: object, directions: object, tip_radius: float,
                    tol: float = 1e-8, max_iter: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """Move each centre along ``-direction`` until its sphere just touches the mesh.

    Parameters
    ----------
    mesh : Object3D
    centers : array_like (k, 3)
        Starting centres (m), e.g. the 2-D section's fingertip targets.
    directions : array_like (k, 3)
        Unit directions into the object (the section's inward normals, in the
        plane); the centre moves along ``c - t d`` (``t`` may be negative).
    tip_radius : float
        ``r_t`` (m).
    tol : float
        Gap tolerance (m).

    Returns
    -------
    centers : ndarray (k, 3)
        Seated centres.
    offsets : ndarray (k,)
        ``t`` per finger (m): how far each moved out of the object.
    """
    C = np.array(centers, dtype=float)
    D = np.asarray(directions, dtype=float)
    out_t = np.zeros(len(C))
    for k in range(len(C)):
        lo, hi = -tip_radius, 4 * tip_radius  # bracket on t
        t = 0.0
        for _ in range(max_iter):
            p, n, g = fingertip_contacts(mesh, (C[k] - t * D[k])[None], tip_radius)
            g = float(g[0])
            if abs(g) <= tol:
                break
            if g < 0:
                lo = t
            else:
                hi = t
            slope = float(n[0] @ D[k])  # d gap / dt
            t_new = t - g / slope if slope > 1e-3 else 0.5 * (lo + hi)
            t = t_new if lo < t_new < hi else 0.5 * (lo + hi)
        out_t[k] = t
        C[k] = C[k] - t * D[k]
    return C, out_t


def tilt_angles(normals: object, plane_normal: object) -> np.ndarray:
    """Angle of each contact normal out of the grasp plane (rad), signed along the plane
    normal: ``asin(n . n_plane)``."""
    n = np.asarray(normals, dtype=float)
    a = np.asarray(plane_normal, dtype=float)
    return np.arcsin(np.clip(n @ (a / np.linalg.norm(a)), -1.0, 1.0))
