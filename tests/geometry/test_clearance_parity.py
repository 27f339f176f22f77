"""Object2D.clearance's sign (the compiled ray parity, GEOS near the boundary) is GEOS's.

Reference: shapely's ``covers`` on a polygon built here from the object's rings, and the
unsigned boundary distance, over objects under random rigid motions (far from the origin
too) and points on, at the height of, and just off the boundary.
"""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import graspopt as go

NAMES = ("triangle_345", "L_shape", "square_with_hole", "star_5", "ellipse_64")
BASE = {n: go.as_object(f"problems/objects/{n}.json") for n in NAMES}


def _points(obj, rng):
    lo, hi = obj.exterior.min(0), obj.exterior.max(0)
    V = np.vstack(obj.rings)
    P, _ = obj.sample_boundary(obj.size / 100)
    return np.vstack([
        rng.uniform(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo), (400, 2)),
        V, P,  # on the boundary
        np.c_[rng.uniform(lo[0], hi[0], 4 * len(V)), np.repeat(V[:, 1], 4)],  # vertex heights
        P + 1e-13 * obj.size * rng.normal(size=P.shape),
        P + 1e-8 * obj.size * rng.normal(size=P.shape)])


@settings(max_examples=6, deadline=None)
@given(st.sampled_from(NAMES), st.integers(0, 2**32 - 1), st.sampled_from([0.0, 1.0, 1e3, 1e6]))
def test_clearance_sign_is_geos_covers(name, seed, far):
    rng = np.random.default_rng(seed)
    obj = BASE[name].transformed(rotation=float(rng.uniform(0, 2 * np.pi)),
                                 translation=far * rng.normal(size=2))
    X = _points(obj, rng)
    poly = shapely.Polygon(obj.exterior, [h for h in obj.holes])
    inside = shapely.covers(poly, shapely.points(X))
    d = obj.segments.distance(X)
    np.testing.assert_array_equal(obj.clearance(X), np.where(inside, d, -d))
