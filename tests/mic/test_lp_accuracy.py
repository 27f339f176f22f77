"""The Chebyshev LP's circle is right or says it is not (issue 31): far from the origin
and with a first-order backend (osqp), the radius was 0.012 % to 0.26 % small with the
status "optimal" and no warning (an ellipse: 3e-5 small, "optimal_inaccurate", no
warning).

The reference is scipy's HiGHS on the LP written out here about the polygon's first
vertex (inward normals from the edge directions), not graspopt's LP.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.optimize import linprog

import graspopt as go
from graspopt.errors import AccuracyWarning

TH = np.linspace(0, 2 * np.pi, 64, endpoint=False)
SHAPES = {
    "thin": np.array([[0, 0], [0.1, 0.001], [0.2, 0.004], [0.1, 0.006], [0.0, 0.004]]),
    "ellipse": np.c_[0.1 * np.cos(TH), 0.02 * np.sin(TH)],
}


def _reference_radius(V: np.ndarray) -> float:
    """max r: n_j . (c - a_j) >= r for every edge (counter-clockwise ring), via HiGHS,
    coordinates taken from the first vertex."""
    P = V - V[0]
    if np.sum(P[:, 0] * np.roll(P[:, 1], -1) - np.roll(P[:, 0], -1) * P[:, 1]) < 0:
        P = P[::-1]
    e = np.roll(P, -1, axis=0) - P
    n = np.c_[-e[:, 1], e[:, 0]] / np.linalg.norm(e, axis=1)[:, None]
    r = linprog([0, 0, -1], A_ub=np.c_[-n, np.ones(len(n))], b_ub=-(n * P).sum(1),
                bounds=[(None, None)] * 3, method="highs")
    assert r.status == 0
    return float(r.x[2])


@pytest.mark.parametrize("shape", sorted(SHAPES))
@pytest.mark.parametrize("offset", [0.0, 1e3, 1e5])
def test_lp_osqp_right_or_says_so(shape, offset):
    V = SHAPES[shape]
    o = go.as_object(V + [offset, 0.7 * offset])
    ref = _reference_radius(np.asarray(o.exterior))  # the rounded vertices' own LP
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always", AccuracyWarning)
        m = go.maximal_inscribed_circle(o, method="lp", solver="osqp")
    said = any(issubclass(x.category, AccuracyWarning) for x in w)
    err = abs(m.radius - ref) / o.size
    # right to 1e-8 of the object's size, or a warning says it is not
    assert err <= 1e-8 or said, (err, m.info)
    assert err <= 1e-6
    assert m.radius <= ref * (1 + 1e-12) + 1e-15  # the centre's clearance: never above


@pytest.mark.parametrize("offset", [0.0, 1e5])
def test_lp_default_at_offset(offset):
    V = SHAPES["thin"]
    m = go.maximal_inscribed_circle(go.as_object(V + [offset, -offset]), method="lp")
    o = go.as_object(V + [offset, -offset])
    assert m.radius == pytest.approx(_reference_radius(np.asarray(o.exterior)),
                                     abs=1e-8 * o.size)
    assert m.info["status"] == "optimal"


def test_a_centre_that_does_not_hold_is_no_answer(monkeypatch):
    """A backend's OPTIMAL whose centre is off (its contacts let the circle move: the
    LP's KKT condition fails on the geometry) is solved again and said so."""
    import graspopt.mic.chebyshev as C
    from graspopt.solvers.result import finish

    sq = go.as_object([[0, 0], [1, 0], [1, 1], [0, 1]])
    real = C.solve
    calls = []

    def off_centre(prob, solver=None, **kw):
        calls.append(solver)
        r = real(prob, solver=solver, **kw)
        if len(calls) > 1:
            return r
        x = np.array(r.x, dtype=float)
        x[:2] += [0.1, 0.0]  # towards one side: the circle touches that side only
        x[2] = 0.4
        return finish(prob, r.solver, go.solvers.Status.OPTIMAL, "shifted", x)

    monkeypatch.setattr(C, "solve", off_centre)
    with pytest.warns(AccuracyWarning, match="separable"):
        m = go.maximal_inscribed_circle(sq, method="lp", solver="highs")
    assert m.radius == pytest.approx(0.5, abs=1e-9) and len(calls) == 2
    calls.clear()
    with pytest.warns(AccuracyWarning, match="may be below"):
        m = go.maximal_inscribed_circle(sq, method="lp")
    assert m.radius == pytest.approx(0.4, abs=1e-9)
