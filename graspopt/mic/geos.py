"""shapely's ``maximum_inscribed_circle`` (GEOS), the external baseline.

GEOS returns a centre and one boundary point, to a distance tolerance; it
has no contacts of its own. Contacts are extracted afterwards as the edges
and vertices within the tolerance of the radius, which is the approximate
recovery graspopt's exact method avoids: compare them.
"""

from __future__ import annotations

import numpy as np
import shapely

from .._validate import as_scalar
from ..geometry import Object2D
from .result import InscribedCircle, contact_arrays, gap_tolerance, make_circle

__all__ = ["geos_mic"]


def geos_mic(obj: Object2D, tolerance: float | None = None) -> InscribedCircle:
    """GEOS's MIC at ``tolerance`` (m; default ``1e-6 * size``; must be positive and
    finite: GEOS's search stops when its cells are smaller than it)."""
    if tolerance is None:
        tol = 1e-6 * obj.size
    else:  # GEOS's search stops when its cells are smaller than it (e.g. 1e-6 of the size)
        tol = as_scalar("tolerance (GEOS's cell size)", tolerance, low=0.0, strict_low=True,
                        unit="m")
    line = shapely.maximum_inscribed_circle(obj.polygon, tol)
    c = np.asarray(line.coords[0], dtype=float)
    r = float(line.length)
    contacts = contact_arrays(obj, c, r, rel_tol=2.0 * tol / obj.size)
    return make_circle(c, r, contacts, "geos", info={"tolerance": tol},
                       gap_tol=gap_tolerance(obj, r))
