"""Planar grasps: contact points, inward normals, friction, the grasp matrix.

Wrenches on the object are ``(f_x, f_y, m_z)`` (N, N, N m) about a chosen
origin (default: the object frame's origin). At contact ``k`` with point
``p_k`` and inward unit normal ``n_k`` the contact frame is ``(n_k, t_k)``
with ``t_k = rot90(n_k) = (-n_y, n_x)``; a contact force ``f = f_n n + f_t t``
(applied *to* the object) produces the wrench ``(f, (p - o) x f)``.

Contact models (planar):

- ``"frictionless"``: ``f = f_n n``, ``f_n >= 0`` (one column per contact).
- ``"point_friction"``: ``|f_t| <= mu f_n``; in the plane the cone is
  exactly the two edges ``n +- mu t`` (two columns per contact).
- ``"soft_finger"``: in the plane the same as point friction; the torsional
  moment it adds acts about the normal, an in-plane axis, so it only matters
  in 3-D (:mod:`graspopt.contacts.spatial`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validate import as_array, as_flag, as_per_contact, as_scalar
from ..errors import InvalidInputError

__all__ = ["Grasp", "MODELS"]

MODELS = ("frictionless", "point_friction", "soft_finger")

#: Shortest normal (before normalisation) accepted as a direction.
NORMAL_TOL = 1e-12


def _rot90(v: np.ndarray) -> np.ndarray:
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


@dataclass(frozen=True, eq=False)
class Grasp:
    """A planar grasp.

    Parameters
    ----------
    points : array_like, shape (k, 2)
        Contact points (m).
    normals : array_like, shape (k, 2)
        Inward normals (normalised here; zero vectors are refused).
    mu : float or array_like (k,)
        Friction coefficient(s) (ignored by ``"frictionless"``).
    model : str
        One of :data:`MODELS`.
    torque_scale : float, optional
        Characteristic length (m) dividing moments so that wrench margins
        are comparable across object sizes; default: the largest distance of
        a contact from ``origin``.
    origin : array_like, shape (2,)
        Point about which moments are taken (m); default (0, 0).
    info : dict
        Provenance (which MIC, which construction, closure check...).
    """

    points: np.ndarray
    normals: np.ndarray
    mu: Any = 0.5
    model: str = "point_friction"
    torque_scale: float | None = None
    origin: Any = (0.0, 0.0)
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        p = as_array("points", self.points, (None, 2))
        n = as_array("normals", self.normals, (None, 2))
        if p.shape[0] < 1:
            raise InvalidInputError("points must have shape (k, 2) with k >= 1 contacts")
        if n.shape != p.shape:
            raise InvalidInputError(f"normals must have the shape of points {p.shape}, got "
                                    f"{n.shape}")
        nn = np.linalg.norm(n, axis=1)
        if np.any(nn < NORMAL_TOL):
            raise InvalidInputError("every contact needs a nonzero normal")
        n = n / nn[:, None]
        if self.model not in MODELS:
            raise InvalidInputError(f"unknown contact model {self.model!r}; choose one of "
                                    f"{MODELS}")
        if not isinstance(self.mu, (list, tuple, np.ndarray)):  # one number: a real one
            as_scalar("mu (friction coefficient)", self.mu, low=0.0)  # (True is not 1)
        mu = as_per_contact("mu (friction coefficient)", self.mu, p.shape[0], low=0.0)
        o = as_array("origin", self.origin, (2,))
        for a in (p, n, mu, o):
            a.setflags(write=False)
        object.__setattr__(self, "points", p)
        object.__setattr__(self, "normals", n)
        object.__setattr__(self, "mu", mu)
        object.__setattr__(self, "origin", o)
        ts = self.torque_scale
        if ts is None:
            ts = float(np.max(np.linalg.norm(p - o, axis=1))) or 1.0
        ts = as_scalar("torque_scale", ts, low=0.0, strict_low=True, unit="m")
        object.__setattr__(self, "torque_scale", ts)

    # ------------------------------------------------------------------ sizes
    @property
    def k(self) -> int:
        """Number of contacts."""
        return self.points.shape[0]

    @property
    def tangents(self) -> np.ndarray:
        """``t_k = rot90(n_k)``, shape (k, 2)."""
        return _rot90(self.normals)

    @property
    def d(self) -> int:
        """Force components per contact (1 frictionless, 2 otherwise)."""
        return 1 if self.model == "frictionless" else 2

    def with_(self, **changes: Any) -> Grasp:
        """A copy with some fields changed (``mu``, ``model``, ``origin``...)."""
        kw = dict(points=self.points, normals=self.normals, mu=self.mu, model=self.model,
                  torque_scale=self.torque_scale, origin=self.origin, info=self.info)
        if "origin" in changes and "torque_scale" not in changes:
            kw["torque_scale"] = None
        kw.update(changes)
        return Grasp(**kw)

    # ---------------------------------------------------------------- wrenches
    def moments(self, forces: np.ndarray) -> np.ndarray:
        """Moments ``(p - o) x f`` of forces ``(..., k, 2)`` about the origin, ``(..., k)``."""
        r = self.points - self.origin
        f = as_array("forces (N)", forces, finite=False)
        if f.shape[-2:] != (self.k, 2):
            raise InvalidInputError(f"forces must have shape (..., {self.k}, 2) (N, one per "
                                    f"contact), got {f.shape}")
        return r[..., 0] * f[..., 1] - r[..., 1] * f[..., 0]

    def grasp_matrix(self, scaled: bool = False) -> np.ndarray:
        """The grasp matrix ``G``, shape ``(3, k d)``: contact-frame force components
        (``f_n``, then ``f_t`` per contact) to the object wrench about the origin.

        Parameters
        ----------
        scaled : bool
            Divide the moment row by :attr:`torque_scale`.
        """
        cols = [self.normals] if self.d == 1 else [self.normals, self.tangents]
        F = np.stack(cols, axis=1).reshape(-1, 2)  # (k d, 2) in contact order
        pts = np.repeat(self.points - self.origin, self.d, axis=0)
        m = pts[:, 0] * F[:, 1] - pts[:, 1] * F[:, 0]
        if scaled is not False and (scaled is True or as_flag("scaled", scaled)):
            m = m / self.torque_scale
        return np.vstack([F.T, m])

    def force_map(self) -> np.ndarray:
        """Contact-frame components to Cartesian forces: ``(k, 2, d)`` per contact."""
        cols = [self.normals] if self.d == 1 else [self.normals, self.tangents]
        return np.stack(cols, axis=-1)

    def primitive_wrenches(self, scaled: bool = False) -> np.ndarray:
        """Unit-normal-force generators of the contact wrench cones, shape ``(3, g)``.

        Frictionless: one per contact (``n``); with friction: the two cone
        edges ``n +- mu t`` per contact (normal component 1).
        """
        if self.d == 1:
            F = self.normals
        else:
            t = self.tangents
            mu = self.mu[:, None]
            F = np.stack([self.normals + mu * t, self.normals - mu * t], axis=1).reshape(-1, 2)
        pts = np.repeat(self.points - self.origin, len(F) // self.k, axis=0)
        m = pts[:, 0] * F[:, 1] - pts[:, 1] * F[:, 0]
        if scaled is not False and (scaled is True or as_flag("scaled", scaled)):
            m = m / self.torque_scale
        return np.vstack([F.T, m])
