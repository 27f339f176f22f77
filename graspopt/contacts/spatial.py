"""3-D contacts: friction cones in R^3, k-edge pyramids, 6-D wrenches, soft fingers.

Wrenches are ``(f_x, f_y, f_z, m_x, m_y, m_z)`` about an origin. A contact
with point ``p`` and inward unit normal ``n`` has the frame ``(n, t1, t2)``;
its force ``f = f_n n + f_1 t1 + f_2 t2`` lies in the Coulomb cone
``sqrt(f_1^2 + f_2^2) <= mu f_n`` (a second-order cone), approximated from
inside by the k-edge pyramid with edges ``n + mu (cos a_j t1 + sin a_j t2)``.
A soft finger adds a torsional moment ``m_n n`` with ``|m_n| <= mu_t f_n``.
"""

from __future__ import annotations

import numpy as np

from .._validate import as_array, as_count, as_per_contact
from ..errors import InvalidInputError

__all__ = ["contact_frames", "pyramid_edges", "grasp_matrix_3d", "wrench_generators_3d",
           "MODELS_3D"]

MODELS_3D = {"frictionless": 1, "point_friction": 3, "soft_finger": 4}

#: Shortest normal accepted as a direction.
NORMAL_TOL = 1e-12
#: Above this |n_z| the frame is built from the x axis instead of z.
HELPER_SWITCH = 0.9


def contact_frames(normals: object) -> np.ndarray:
    """Orthonormal frames ``(n, t1, t2)`` per contact, shape (k, 3, 3) (rows)."""
    n = as_array("normals", normals, (None, 3))
    nn = np.linalg.norm(n, axis=1)
    if np.any(nn < NORMAL_TOL):
        raise InvalidInputError("every contact needs a nonzero normal")
    n = n / nn[:, None]
    # a helper axis not parallel to n
    helper = np.where(np.abs(n[:, 2:3]) < HELPER_SWITCH, np.array([[0.0, 0.0, 1.0]]),
                      np.array([[1.0, 0.0, 0.0]]))
    t1 = np.cross(helper, n)
    t1 /= np.linalg.norm(t1, axis=1)[:, None]
    t2 = np.cross(n, t1)
    return np.stack([n, t1, t2], axis=1)


def pyramid_edges(normals: object, mu: object, k: int) -> np.ndarray:
    """Edges of the inscribed k-edge friction pyramids, shape (c, k, 3), normal part 1."""
    k = as_count("k (a friction pyramid's edges)", k, low=3)
    F = contact_frames(normals)
    mu = as_per_contact("mu (friction coefficient)", mu, F.shape[0], low=0.0)
    a = 2 * np.pi * np.arange(k) / k
    dirs = np.cos(a)[:, None, None] * F[None, :, 1] + np.sin(a)[:, None, None] * F[None, :, 2]
    return np.transpose(F[None, :, 0] + mu[None, :, None] * dirs, (1, 0, 2))


def _moment(r: np.ndarray, f: np.ndarray) -> np.ndarray:
    return np.cross(r, f)


def grasp_matrix_3d(points: object, normals: object, model: str = "point_friction",
                    origin: object = (0.0, 0.0, 0.0), frames: object = None) -> np.ndarray:
    """The 3-D grasp matrix, shape (6, c d): contact-frame components to the wrench.

    ``d`` is 1 (frictionless: ``f_n``), 3 (``f_n, f_1, f_2``) or 4 (soft
    finger: also the torsional moment ``m_n``). ``frames`` (c, 3, 3), rows
    ``(n, t1, t2)``, replaces :func:`contact_frames` (for example the exact
    frames ``(n, rot90(n), z)`` of in-plane normals).
    """
    if model not in MODELS_3D:
        raise InvalidInputError(f"unknown model {model!r}; choose one of {sorted(MODELS_3D)}")
    p = as_array("points", points, (None, 3))
    if frames is None:
        F = contact_frames(normals)
    else:
        F = as_array("frames", frames, (p.shape[0], 3, 3))
    r = p - as_array("origin", origin, (3,))
    axes = F[:, :1] if model == "frictionless" else F  # (c, d, 3)
    cols = np.concatenate([axes, _moment(r[:, None, :], axes)], axis=2)  # (c, d, 6)
    if model == "soft_finger":
        cols = np.concatenate([cols, np.c_[np.zeros((len(F), 3)), F[:, 0]][:, None]], axis=1)
    return np.ascontiguousarray(cols.reshape(-1, 6).T)


def wrench_generators_3d(points: object, normals: object, mu: object, k: int = 8,
                         model: str = "point_friction", torsion: object = 0.0,
                         origin: object = (0.0, 0.0, 0.0)) -> np.ndarray:
    """Unit-normal-force wrench generators (6, g) of k-edge pyramids (and, for soft
    fingers, the torsional extremes ``+- torsion`` per edge)."""
    if model not in MODELS_3D:
        raise InvalidInputError(f"unknown model {model!r}; choose one of {sorted(MODELS_3D)}")
    p = as_array("points", points, (None, 3))
    r = p - as_array("origin", origin, (3,))
    if model == "frictionless":
        F = contact_frames(normals)[:, 0][:, None, :]
    else:
        F = pyramid_edges(normals, mu, k)
    W = []
    n = contact_frames(normals)[:, 0]
    tors = np.broadcast_to(np.asarray(torsion, dtype=float), (p.shape[0],))
    for i in range(p.shape[0]):
        for f in F[i]:
            w = np.r_[f, _moment(r[i], f)]
            if model == "soft_finger":
                W.append(w + np.r_[np.zeros(3), tors[i] * n[i]])
                W.append(w - np.r_[np.zeros(3), tors[i] * n[i]])
            else:
                W.append(w)
    return np.array(W).T
