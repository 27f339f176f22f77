"""The contact-position sensitivity of a grasp's capacity (graspopt.withstand.sensitivity).

The independent reference recomputes each moved grasp's capacity with
``max_wrench_scale`` (the scale LP, not the homogeneous re-solves the measure uses),
at the IK solution of the same labelling nearest the nominal one.
"""

import warnings
from pathlib import Path

import numpy as np
import pytest

import graspopt as go
from graspopt.contacts import Grasp
from graspopt.errors import InvalidInputError
from graspopt.pipeline.stages import robust_directions
from graspopt.withstand.sensitivity import contact_sensitivity

OBJ = Path(__file__).resolve().parents[2] / "problems" / "objects"


def _chosen(name: str, clean_search: int = 0):
    """The pipeline's first passing candidate (``clean_search=0``: flagged or not), selected
    in the object's own coordinates (``frame="given"``: the grasps physics.md reports; the
    arcs' is a steep one there)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = go.run_pipeline(OBJ / f"{name}.json", planner=None, clean_search=clean_search,
                            frame="given")
    return r, r.context.obj, r.state.grasp, r.state.ik, r.context.hand


def _reference(o, g, ik, h, D, shift):
    """max over contacts, both ways and directions of |c_moved / c - 1|, per mm."""
    fmax = h.tip_force_limit
    c0 = go.max_wrench_scale(g, D, hand=h, ik=ik, f_max=fmax)
    ok = np.isfinite(c0) & (c0 > 0)
    worst = 0.0
    for k in range(g.k):
        for sgn in (1, -1):
            j, t = o.locate(g.points[k])
            p, n = o.walk(j, t, sgn * shift)
            P, N = g.points.copy(), g.normals.copy()
            P[k], N[k] = p, n
            gm = Grasp(P, N, mu=g.mu, origin=g.origin, torque_scale=g.torque_scale)
            sols = go.solve_ik(h, gm, labelings=[ik.labeling])
            if not sols:
                return np.inf
            dist = [np.abs(np.angle(np.exp(1j * (s.theta - ik.theta)))).max() for s in sols]
            s = sols[int(np.argmin(dist))]
            c = go.max_wrench_scale(gm, D, hand=h, ik=s, f_max=fmax)
            worst = max(worst, float(np.max(np.abs(c[ok] / c0[ok] - 1))))
    return worst / (shift * 1e3)


@pytest.mark.parametrize("name", ["fig3_2a_arcs", "triangle_345", "notched_square",
                                  "ellipse_64", "regular_5gon"])
def test_measure_equals_an_independent_recomputation(name):
    _, o, g, ik, h = _chosen(name)
    D = robust_directions(g)
    s = contact_sensitivity(o, g, h, ik, D)
    assert s.per_mm == pytest.approx(_reference(o, g, ik, h, D, 1e-3), rel=1e-4, abs=1e-6)
    assert s.change.shape == (6, 6) and len(s.labels) == 6


def test_arcs_and_the_notch_are_steep_flat_grasps_are_not():
    """The values the physics benchmark reports (its first candidates)."""
    for name, steep in (("fig3_2a_arcs", True), ("notched_square", True),
                        ("triangle_345", False), ("regular_6gon", False),
                        ("rectangle_2x1", False)):
        _, o, g, ik, h = _chosen(name)
        s = contact_sensitivity(o, g, h, ik, robust_directions(g))
        assert s.sensitive is steep, (name, s.per_mm)
        assert ("sensitive" in s.message) is steep


def test_a_smaller_move_gives_the_same_slope_on_a_smooth_grasp():
    """Per mm is a slope: on the arcs (smooth in the contact position) halving the move
    halves the change."""
    _, o, g, ik, h = _chosen("fig3_2a_arcs")
    D = robust_directions(g)
    a = contact_sensitivity(o, g, h, ik, D, shift=1e-3).per_mm
    b = contact_sensitivity(o, g, h, ik, D, shift=5e-4).per_mm
    assert b == pytest.approx(a, rel=0.15)
    assert contact_sensitivity(o, g, h, ik, D, threshold=a * 1.01).sensitive is False


def test_the_pipeline_does_not_flag_on_it():
    """Physics follows steep grasps (benchmarks/results/physics.md): not a flag."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", go.errors.PhysicsWarning)
        r = go.run_pipeline(OBJ / "fig3_2a_arcs.json", planner=None)
    assert r.success and not r.physics["flags"]


def test_bad_input_is_refused():
    _, o, g, ik, h = _chosen("triangle_345")
    D = robust_directions(g)
    for kw in ({"shift": 0.0}, {"shift": -1e-3}, {"threshold": 0.0}, {"f_max": -1.0}):
        with pytest.raises(InvalidInputError):
            contact_sensitivity(o, g, h, ik, D, **kw)
    with pytest.raises(InvalidInputError, match="directions"):
        contact_sensitivity(o, g, h, ik, np.ones((2, 2)))
    with pytest.raises(InvalidInputError, match="directions"):
        contact_sensitivity(o, g, h, ik, [[np.nan, 0, 0]])


def test_batched_capacities_equal_one_lp_per_model_and_direction():
    """One joint LP per direction (separable blocks) against max_wrench_scale per model;
    a frictionless grasp cannot resist some directions at all: the joint LP is then
    infeasible and each model is solved alone (its capacity 0, the others' unchanged)."""
    from graspopt.forces import force_model
    from graspopt.withstand.robust import model_capacities

    _, o, g, ik, h = _chosen("triangle_345")
    g0 = Grasp(g.points, g.normals, mu=0.0, origin=g.origin, torque_scale=g.torque_scale)
    rng = np.random.default_rng(3)
    D = np.r_[robust_directions(g), rng.standard_normal((6, 3))]
    models = [force_model(g, h, ik, f_max=30.0), force_model(g0, h, ik, f_max=30.0),
              force_model(g, h, ik, f_max=10.0)]
    C = model_capacities(models, D)
    ref = [go.max_wrench_scale(g, D, hand=h, ik=ik, f_max=30.0),
           go.max_wrench_scale(g0, D, hand=h, ik=ik, f_max=30.0),
           go.max_wrench_scale(g, D, hand=h, ik=ik, f_max=10.0)]
    np.testing.assert_allclose(C, np.array(ref), rtol=1e-5, atol=1e-9)
    assert (C[1] == 0).any() and (C[0] > 0).all()
    assert model_capacities([], D).shape == (0, len(D))


def test_a_sensitivity_encodes_to_json():
    import json

    from graspopt.pipeline.encode import encode

    _, o, g, ik, h = _chosen("fig3_2a_arcs")
    s = contact_sensitivity(o, g, h, ik, robust_directions(g))
    d = json.loads(json.dumps(encode(s)))
    assert d["per_mm"] == pytest.approx(s.per_mm) and d["sensitive"] is True
    assert d["worst"] == s.worst[0] and d["worst_direction"] == s.worst[1]
    np.testing.assert_allclose(d["nominal"], s.nominal)
