"""Every place a fingertip touches the object, not only the intended contact.

A fingertip is a disc of radius ``r_t`` in the grasp plane. It touches the
object at every local minimum of the distance from its centre to the
boundary (a segment's interior foot point, or a vertex nearer than both
its segments' other points) that lies within ``r_t + tol``; minima closer
than ``separation`` are one touch. A fingertip pushed
into a reflex corner, or within a fraction of a millimetre of a second
feature, touches twice: the one-contact-per-finger model of the analysis
is then wrong (the simulation holds more, or less).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..contacts import Grasp
from ..geometry import Object2D
from .ik import IKSolution
from .mdh import MDH

__all__ = ["Touch", "disc_touches", "fingertip_touches", "secondary_touches"]


@dataclass(frozen=True)
class Touch:
    """One place fingertip ``finger`` touches the object (object frame, m)."""

    finger: int
    point: np.ndarray
    normal: np.ndarray  # inward normal of the object there (unit)
    gap: float  # distance from the disc to the boundary (m, <= tol)
    intended: bool


def disc_touches(obj: Object2D, center: object, radius: float, tol: float = 2e-4,
                 separation: float = 1e-3) -> list[tuple[np.ndarray, float, int]]:
    """Every place a disc of ``radius`` (m) centred at ``center`` touches the object.

    The local minima of the distance from the centre to the boundary within
    ``radius + tol``, nearest first, minima closer than ``separation`` (m) to a
    nearer one merged into it (the module docstring's rule; the one home of it,
    shared by :func:`fingertip_touches` and the pipeline's contact moves).

    Parameters
    ----------
    obj : Object2D
    center : array_like, shape (2,)
        The disc's centre (m, object frame).
    radius : float
        Its radius (m).
    tol, separation : float
        As in :func:`fingertip_touches` (m).

    Returns
    -------
    list of (point, gap, segment)
        The boundary point (2,) (m), its gap ``distance - radius`` (m, < ``tol``)
        and the boundary segment it lies on, nearest first.
    """
    c = np.asarray(center, dtype=float)
    seg = obj.segments
    d, pts, t = seg.closest(c)
    local = ((t > 0) & (t < 1)) | ((t >= 1) & (t[seg.next] <= 0))
    near = np.flatnonzero(local & (d < radius + tol))
    groups: list[tuple[np.ndarray, float, int]] = []
    for j in near[np.argsort(d[near], kind="stable")]:
        p = pts[j]
        if all(np.hypot(*(p - q)) > separation for q, _, _ in groups):
            groups.append((p, float(d[j] - radius), int(j)))
    return groups


def fingertip_touches(hand: MDH, obj: Object2D, grasp: Grasp, ik: IKSolution,
                      tol: float = 2e-4, separation: float = 1e-3) -> list[Touch]:
    """Every touch of every fingertip at the IK configuration (see the module docstring).

    Parameters
    ----------
    tol : float
        A boundary within ``tol`` (m) of a fingertip counts as touching.
    separation : float
        Touches closer than this (m) along the plane are one.
    """
    centers = ik.palm_to_object(hand.fingertip_centers(ik.theta))
    out: list[Touch] = []
    for i, c in enumerate(centers):
        target = grasp.points[ik.labeling[i]]
        for p, gap, _ in disc_touches(obj, c, hand.tip_radius, tol, separation):
            v = p - c  # from the fingertip centre to the boundary: into the object
            nv = v / max(np.hypot(*v), 1e-15)
            out.append(Touch(i, p, -nv if obj.contains(c) else nv, gap,
                             bool(np.hypot(*(p - target)) <= separation)))
    return out


def secondary_touches(hand: MDH, obj: Object2D, grasp: Grasp, ik: IKSolution,
                      tol: float = 2e-4, separation: float = 1e-3) -> list[Touch]:
    """The touches that are not the intended contacts (empty for a clean grasp)."""
    return [t for t in fingertip_touches(hand, obj, grasp, ik, tol, separation)
            if not t.intended]
