"""GEOS's and JTS's far-offset thin quad (their ``testThinQuad`` of the largest empty /
maximum inscribed circle tests, a sliver 10.8 m long and 2e-5 m thick at (1.16e6,
6.14e6); issue 31), and JTS's small thin quad moved there.

The references are the same polygons moved to the origin by an exact subtraction (the
difference of nearby doubles is exact): every answer at the offset must be that one
moved back, to the rounding of the offset's coordinates (half an ulp of 6.1e6 m is
4.7e-10 m, which a radius of 1.07e-5 m sees as 4.4e-5 rad).
"""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go

FAR = np.array([[1158415.1, 6142668.8001], [1158415.0999843003, 6142668.800147668],
                [1158416.4403733865, 6142679.523159596], [1158416.4404, 6142679.5232]])
SMALL = np.array([[1, 2], [9, 3], [9, 1], [1, 1]], dtype=float) + FAR[0]


@pytest.mark.parametrize("V", [FAR, SMALL], ids=["far_sliver", "jts_quad_moved"])
def test_exact_contacts_point_to_the_centre(V):
    m = go.maximal_inscribed_circle(go.as_object(V))
    m0 = go.maximal_inscribed_circle(go.as_object(V - V[0]))
    ulp = np.spacing(np.abs(V).max())
    assert m.radius == pytest.approx(m0.radius, rel=1e-12)
    assert np.abs(m.center - V[0] - m0.center).max() <= ulp
    assert len(m.contacts) == len(m0.contacts)
    for a, b in zip(m.contacts, m0.contacts, strict=True):
        assert a.kind == b.kind
        np.testing.assert_array_equal(a.normal, b.normal)  # the edges' own normals
        assert np.abs(a.point - V[0] - b.point).max() <= ulp
        d = m.center - a.point  # an exact difference of the two rounded points
        # towards the centre, to the angle the points' rounding subtends at the radius
        ang = np.arccos(min(1.0, float(a.normal @ d) / float(np.hypot(*d))))
        assert ang <= 2 * ulp / m.radius + 1e-12
    if V is FAR:  # GEOS's check: the radius within (1e-5, 1e-3)
        assert 1e-5 < m.radius < 1e-3


def test_thesis_growth_far_from_the_origin():
    """The growth algorithm grew the far sliver's circle to a radius of 4.4e9 m."""
    m = go.maximal_inscribed_circle(go.as_object(FAR), method="thesis")
    m0 = go.maximal_inscribed_circle(go.as_object(FAR - FAR[0]), method="thesis")
    assert m.radius == pytest.approx(m0.radius, rel=1e-9)
    assert np.abs(m.center - FAR[0] - m0.center).max() <= 4 * np.spacing(6.2e6)
    exact = go.maximal_inscribed_circle(go.as_object(FAR))
    assert m.radius <= exact.radius * (1 + 1e-9)
    assert m.radius == pytest.approx(exact.radius, rel=1e-2)  # its densified boundary


def test_lp_far_sliver():
    o = go.as_object(FAR)
    m = go.maximal_inscribed_circle(o, method="lp")
    exact = go.maximal_inscribed_circle(o)
    assert abs(m.radius - exact.radius) <= 1e-8 * o.size
