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
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidInputError

__all__ = ["Grasp3D", "fingertip_contacts", "seat_fingertips", "tilt_angles"]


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
        P = np.asarray(self.points, dtype=float)
        N = np.asarray(self.normals, dtype=float)
        if P.ndim != 2 or P.shape[1] != 3 or N.shape != P.shape:
            raise InvalidInputError(f"points and normals must both be (k, 3), got {P.shape} "
                                    f"and {N.shape}")
        if not (np.all(np.isfinite(P)) and np.all(np.isfinite(N))):
            raise InvalidInputError("contact points and normals must be finite")
        nn = np.linalg.norm(N, axis=1)
        if np.any(nn < 1e-12):
            raise InvalidInputError("every contact needs a nonzero normal")
        mu = np.broadcast_to(np.asarray(self.mu, dtype=float), (len(P),)).copy()
        if np.any(mu < 0) or not np.all(np.isfinite(mu)):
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


def fingertip_contacts(mesh, centers: object, tip_radius: float
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Contact of each fingertip sphere with ``mesh``.

    Parameters
    ----------
    mesh : Object3D
    centers : array_like, shape (k, 3)
        Fingertip centres (m, mesh frame).
    tip_radius : float
        ``r_t`` (m).

    Returns
    -------
    points : ndarray (k, 3)
        The mesh's closest points (m).
    normals : ndarray (k, 3)
        Inward unit normals ``(p - c) / |p - c|``.
    gap : ndarray (k,)
        ``|p - c| - r_t`` (m): 0 touching, negative penetrating.
    """
    c = np.asarray(centers, dtype=float)
    p, d, _ = mesh.closest_points(c)
    if np.any(d < 1e-12):
        raise InvalidInputError("a fingertip centre lies on the mesh surface: no normal")
    return p, (p - c) / d[:, None], d - tip_radius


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
