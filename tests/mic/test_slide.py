"""The compiled slide resolution of the convex route (``_convex.ring_slide_into``): a
circle that can slide between parallel edges ends at one of the slide's two ends, the
other in ``ties``, the nearer to the area centroid (or to ``prefer``) chosen.

The references are the ends in closed form in each shape's own frame (a ``w x 1``
rectangle: ``(0.5, 0.5)`` and ``(w - 0.5, 0.5)``; a trapezoid and a chamfered strip:
the points at height 0.5 whose distance to the slanted edge is 0.5), moved by the same
random rigid motion and scale as the polygon; numpy only.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go


def _end_on_line(a, b, inward_sign):
    """The point at height 0.5 at distance 0.5 from the line through ``a`` and ``b``,
    on its inner side (``inward_sign`` +1 / -1: left / right of ``a -> b``)."""
    d = (b - a) / np.hypot(*(b - a))
    n = inward_sign * np.array([-d[1], d[0]])  # inward unit normal
    # points p with n . (p - a) = 0.5 and p_y = 0.5: solve for p_x
    return np.array([(0.5 - n[1] * (0.5 - a[1])) / n[0] + a[0], 0.5])


def _shapes():
    """(vertices, end A, end B) in the shape's frame: the radius is 0.5 in all."""
    out = []
    for w in (1.5, 3.0, 40.0, 1e4):
        out.append((np.array([[0, 0], [w, 0], [w, 1], [0, 1]], float),
                    np.array([0.5, 0.5]), np.array([w - 0.5, 0.5])))
    V = np.array([[0, 0], [10, 0], [9, 1], [2, 1]], float)  # trapezoid, parallel bases
    out.append((V, _end_on_line(V[3], V[0], 1), _end_on_line(V[1], V[2], 1)))
    V = np.array([[0.25, 0], [99.75, 0], [100, 0.25], [100, 0.75], [99.75, 1], [0.25, 1],
                  [0, 0.75], [0, 0.25]])  # polylabel's chamfered strip
    out.append((V, np.array([0.5, 0.5]), np.array([99.5, 0.5])))
    return out


def _moved(rng, P, th, s, o):
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    return np.asarray(P, float) @ R.T * s + o


@pytest.mark.parametrize("seed", range(3))
def test_slide_ends_and_tie_rule(seed):
    rng = np.random.default_rng(seed)
    for V, ea, eb in _shapes():
        th, s, o = rng.uniform(0, 2 * np.pi), 10 ** rng.uniform(-2, 2), rng.uniform(-1e3, 1e3, 2)
        P, A, B = (_moved(rng, x, th, s, o) for x in (V, ea, eb))
        tol = 1e-11 * (np.abs(P).max() + s * np.hypot(*np.ptp(V, axis=0)))
        obj = go.as_object(P if seed != 1 else P[::-1])
        m = go.maximal_inscribed_circle(obj)
        assert m.info["global"] == "convex-lp"
        assert m.radius == pytest.approx(0.5 * s, rel=1e-11)
        assert m.separation == "improper" and len(m.ties) == 1
        (T,) = m.ties
        got = sorted([tuple(m.center), tuple(T)])
        for g, want in zip(got, sorted([tuple(A), tuple(B)]), strict=True):
            assert np.abs(np.subtract(g, want)).max() <= tol
        # the centre has three contacts at the radius (an end, not a point mid-slide)
        assert len(m.contact_points) >= 3
        np.testing.assert_allclose(np.hypot(*(m.contact_points - m.center).T), m.radius,
                                   rtol=1e-9)
        # the rule: the nearer to the area centroid (ends equally near: either)
        g = obj.centroid
        assert np.hypot(*(m.center - g)) <= np.hypot(*(T - g)) + tol
        # prefer= picks the end nearer to it, the other one becoming the tie
        for want, other in ((A, B), (B, A)):
            mp = go.maximal_inscribed_circle(obj, prefer=want + 0.1 * (want - other))
            assert np.abs(mp.center - want).max() <= tol
            assert np.abs(mp.ties[0] - other).max() <= tol
            assert mp.radius == pytest.approx(0.5 * s, rel=1e-11)


def test_converging_edges_do_not_slide():
    """Edges antiparallel only to 1e-7 rad (a circle that shrinks as it moves): no
    tie; the circle in the wide end's corner, from its closed form."""
    rng = np.random.default_rng(5)
    V = np.array([[0, 0], [20, 0], [20, 1], [0, 1 + 2e-6]])  # wider at x = 0
    # the circle at (r, r) touching x = 0, y = 0 and the top line y = 1 + 2e-6 - 1e-7 x
    r = (1 + 2e-6) / (1 + 1e-7 + np.sqrt(1 + 1e-14))
    for _ in range(6):
        th, s, o = rng.uniform(0, 2 * np.pi), 10 ** rng.uniform(-1, 1), rng.uniform(-50, 50, 2)
        m = go.maximal_inscribed_circle(go.as_object(_moved(rng, V, th, s, o)))
        assert m.ties == ()
        assert len(m.contact_points) == 3 and m.separation == "inseparable"
        assert m.radius == pytest.approx(r * s, rel=1e-12)
        want = _moved(rng, [[r, r]], th, s, o)[0]
        assert np.abs(m.center - want).max() <= 1e-12 * (100 + 20 * s)


def test_a_slide_in_a_holed_polygon_is_bounded_not_split():
    """polylabel's rectangle with a hole: its circle slides along two plateaus (x from
    0.5 to 48.5 and from 51.5 to 99.5 at y = 0.5, radius 0.5). The branch and bound
    bounds the cells along them by the mean distance to the two parallel edges (the
    radius) instead of splitting them to its tolerance (195,789 cells before); the
    answer is a plateau's end, the tie its other end."""
    rng = np.random.default_rng(8)
    ext = [[0, 0], [100, 0], [100, 1], [0, 1]]
    hole = [[49, 0.25], [51, 0.25], [51, 0.75], [49, 0.75]]
    ends = np.array([[0.5, 0.5], [48.5, 0.5], [51.5, 0.5], [99.5, 0.5]])
    for i in range(3):
        th, s, o = (0.0, 1.0, np.zeros(2)) if i == 0 else \
            (rng.uniform(0, 2 * np.pi), 10 ** rng.uniform(-1, 1), rng.uniform(-1e3, 1e3, 2))
        E, H, W = (_moved(rng, x, th, s, o) for x in (ext, hole, ends))
        m = go.maximal_inscribed_circle(go.as_object({"exterior": E, "holes": [H]}))
        assert m.info["global"] == "branch-and-bound" and m.info["cells"] < 50_000
        assert m.radius == pytest.approx(0.5 * s, rel=1e-9)
        tol = 1e-9 * (np.abs(E).max() + 100 * s)
        j = int(np.argmin(np.hypot(*(W - m.center).T)))
        assert np.abs(W[j] - m.center).max() <= tol
        assert len(m.ties) == 1 and np.abs(W[j ^ 1] - m.ties[0]).max() <= tol
