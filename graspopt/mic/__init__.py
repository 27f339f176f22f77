"""The maximal inscribed circle (MIC) of a planar object, with its contacts.

``maximal_inscribed_circle(obj, method)`` with ``method``:

- ``"exact"`` (default): any polygon, holes included, to machine precision
  (compiled: a dense cutting-plane LP for convex polygons; enumeration for
  small non-convex ones; a branch and bound then a closed-form or SLP local
  solve for the others; :mod:`.exact`).
- ``"thesis"``: the growth algorithm of the thesis's section 3.3 (reference).
- ``"lp"``: the Chebyshev-centre LP through the solver layer, convex polygons
  only, ``solver=``; contacts read from the geometry at its centre.
- ``"geos"``: shapely's ``maximum_inscribed_circle`` (baseline; ``tolerance=``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InvalidInputError
from ..geometry import Object2D, as_object
from ._convex import ring_circle_into
from .chebyshev import build_chebyshev_lp, chebyshev_mic
from .exact import exact_mic
from .geos import geos_mic
from .many import maximal_inscribed_circles
from .result import Contact, InscribedCircle, angular_gaps, classify, contacts_at
from .ring import SEPARATIONS, slide_circle
from .thesis import thesis_mic

__all__ = [
    "METHODS",
    "Contact",
    "InscribedCircle",
    "angular_gaps",
    "build_chebyshev_lp",
    "classify",
    "contacts_at",
    "maximal_inscribed_circle",
    "maximal_inscribed_circles",
]

_new = object.__new__

METHODS = {"exact": exact_mic, "thesis": thesis_mic, "lp": chebyshev_mic, "geos": geos_mic}


def maximal_inscribed_circle(obj: Any, method: str = "exact", **options: Any) -> InscribedCircle:
    """The maximal inscribed circle of ``obj`` and its contacts.

    Parameters
    ----------
    obj : anything :func:`graspopt.as_object` accepts
        The object (m).
    method : {"exact", "thesis", "lp", "geos"}
        See the module docstring.
    **options
        Passed to the method: ``solver=`` (``"lp"``), ``tolerance=``
        (``"geos"``, m), ``global_tol=`` and ``prefer=`` (``"exact"``),
        ``delta_factor=`` (``"thesis"``).

    Returns
    -------
    InscribedCircle
    """
    if method == "exact" and not options:  # the common call, without the dispatch
        if type(obj) is Object2D and obj.convex_ring:
            # a convex ring: one compiled call, the result filled on first use (inlined
            # from .ring.ring_circle: planners call this in loops)
            V = obj.exterior
            buf = np.empty((len(V) + 1, 7))
            k, r, g, code = ring_circle_into(V, buf)
            if k > 0:
                m = _new(InscribedCircle)
                d = m.__dict__  # item by item: faster than an update with keywords
                d["radius"], d["separation"], d["max_gap"] = r, SEPARATIONS[code], g
                d["method"], d["_ring"] = "exact", (buf, k)
                return m
            if k < 0:  # a slide between parallel edges: one more compiled call
                m = slide_circle(obj, buf, k)
                if m is not None:
                    return m
        return exact_mic(as_object(obj))
    if not isinstance(method, str) or method not in METHODS:
        raise InvalidInputError(f"unknown MIC method {method!r}; choose one of {sorted(METHODS)}")
    o = as_object(obj)
    try:
        return METHODS[method](o, **options)
    except TypeError as e:
        if "unexpected keyword" in str(e):
            raise InvalidInputError(f"MIC method {method!r}: {e}") from e
        raise
