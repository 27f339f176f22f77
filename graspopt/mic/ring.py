"""The exact MIC of a convex hole-free ring in one compiled call (planners' loops).

:func:`._convex.ring_circle_into` solves the Chebyshev LP and extracts the contacts
into a buffer allocated here (numba's conversion of a returned array costs more than a
triangle's solve); the result is an :class:`~.result.InscribedCircle` whose radius,
class and largest gap are set at once and whose centre, contact arrays and ``info``
are views of that buffer made on first access (:func:`.result.ring_result`): the same
values, bit for bit, as the general route's convex LP (``info["global"] ==
"convex-lp"``).
"""

from __future__ import annotations

import numpy as np

from ..geometry import Object2D
from ._convex import ring_circle_into, ring_slide_into
from .result import InscribedCircle, ring_result

__all__ = ["ring_circle", "ring_solve", "slide_circle", "SEPARATIONS"]

#: The separation classes by the kernel's code.
SEPARATIONS = ("inseparable", "improper", "separable")


def ring_solve(obj: Object2D) -> tuple[np.ndarray, int, float, float, int]:
    """The compiled convex route on ``obj.exterior`` (a convex hole-free ring).

    Returns
    -------
    buf : ndarray, shape (n + 1, 7)
        Row 0 ``(x, y, r, steps, 1, max_gap, gap_tol)`` (m, m, m, -, -, rad, rad); rows
        ``1..k`` the contacts ``(px, py, nx, ny, is_vertex, gap, *)`` sorted by angle
        (``buf[1, 6]``: the number of vertex contacts).
    k : int
        The number of contacts; 0 when the general route must decide, minus the number
        of contacts when the circle may slide (a gap of about pi: :func:`slide_circle`).
    r : float
        Radius (m).
    max_gap : float
        The largest angular gap between contacts (rad).
    code : int
        Index into :data:`SEPARATIONS`.
    """
    V = obj.exterior
    buf = np.empty((len(V) + 1, 7))
    k, r, max_gap, code = ring_circle_into(V, buf)
    return buf, k, r, max_gap, code


def ring_circle(obj: Object2D) -> InscribedCircle | None:
    """The exact MIC of a convex hole-free ring, or None when the general route must
    decide (a failed LP, or a circle that may slide between parallel edges)."""
    V = obj.exterior
    buf = np.empty((len(V) + 1, 7))
    k, r, max_gap, code = ring_circle_into(V, buf)
    if k <= 0:
        return None
    return ring_result(buf, k, r, max_gap, SEPARATIONS[code])


def slide_circle(obj: Object2D, buf: np.ndarray, k: int,
                 prefer: np.ndarray | None = None) -> InscribedCircle | None:
    """The circle of a convex ring that may slide (:func:`ring_solve`'s ``buf`` and its
    ``k < 0``), its slide resolved in one compiled call (:func:`._convex.ring_slide_into`):
    both ends, the one nearest ``prefer`` (default: the area centroid) returned, the
    others in ``ties``. None when the general route must decide.

    Parameters
    ----------
    obj : Object2D
        A convex hole-free ring (m).
    buf : ndarray, shape (n + 1, 7)
        :func:`ring_solve`'s buffer (overwritten by the winner's circle).
    k : int
        :func:`ring_solve`'s ``k`` (negative: minus the number of contacts).
    prefer : ndarray, shape (2,), optional
        The tie point (m).
    """
    ref = obj.centroid if prefer is None else prefer
    k, r, max_gap, code, nt, x0, y0, x1, y1 = ring_slide_into(obj.exterior, buf, -k,
                                                              ref[0], ref[1])
    if k <= 0:
        return None
    m = ring_result(buf, k, r, max_gap, SEPARATIONS[code])
    if nt:
        m.__dict__["ties"] = (np.array((x0, y0)),) if nt == 1 else \
            (np.array((x0, y0)), np.array((x1, y1)))
    return m
