"""Force and form closure: known cases, every backend, batches, quality, synthesis."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.closure import closure_batch, ferrari_canny, force_closure, wrench_space_points

from ..conftest import library

LP = go.solvers.available_solvers("lp")


def incircle_grasp(model="point_friction", mu=0.5):
    m = go.maximal_inscribed_circle([[0, 0], [0.08, 0], [0, 0.06]])
    return go.Grasp(m.points, m.normals, mu=mu, model=model, origin=m.center)


@pytest.mark.parametrize("solver", LP)
def test_known_cases_on_every_backend(solver):
    assert force_closure(incircle_grasp(), solver=solver).closed
    fl = force_closure(incircle_grasp("frictionless"), solver=solver)
    assert not fl.closed  # normals through the centre: rotation is free
    anti = go.Grasp([[0, -1.0], [0, 1.0]], [[0, 1.0], [0, -1.0]], mu=0.3)
    assert force_closure(anti, solver=solver).closed  # eq. 3.5
    assert not force_closure(anti.with_(model="frictionless"), solver=solver).closed
    g4 = go.select_grasp("problems/objects/triangle_345.json", mu=0, fingers=4)
    assert g4.model == "frictionless" and g4.k == 4
    assert force_closure(g4, solver=solver).closed


def test_backends_agree_on_margins():
    grasps = [incircle_grasp(), incircle_grasp(mu=0.1),
              go.select_grasp("problems/objects/L_shape.json"),
              go.select_grasp("problems/objects/square.json", mu=0, fingers=4)]
    for g in grasps:
        margins = [force_closure(g, solver=s).margin for s in LP]
        np.testing.assert_allclose(margins, margins[0], atol=1e-6)


def test_rank_deficient_is_not_closed():
    # two antipodal frictionless contacts plus their copies: no moment, rank 1
    g = go.Grasp([[0, -1], [0, 1], [0, -1], [0, 1]], [[0, 1], [0, -1], [0, 1], [0, -1]],
                 model="frictionless")
    r = force_closure(g)
    assert not r.closed and r.rank < 3


def test_batch_matches_the_lp():
    rng = np.random.default_rng(0)
    for k in (2, 3, 4):
        Ws, expect = [], []
        for _ in range(150):
            ang = rng.uniform(0, 2 * np.pi, k)
            p = np.c_[np.cos(ang), np.sin(ang)]
            n = -p + rng.normal(scale=0.4, size=(k, 2))
            g = go.Grasp(p, n, mu=rng.uniform(0.05, 0.8))
            Ws.append(g.primitive_wrenches(scaled=True))
            expect.append(force_closure(g).closed)
        closed, eps = closure_batch(np.array(Ws))
        np.testing.assert_array_equal(closed, expect)
        assert np.all(eps[~closed] == 0) and np.all(eps[closed] > 0)
        if k == 3:
            assert 0.1 < np.mean(expect) < 0.9  # both outcomes are exercised


@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_ferrari_canny_against_sampled_support(norm):
    g = go.select_grasp("problems/objects/regular_5gon.json")
    eps = ferrari_canny(g, norm)
    pts = wrench_space_points(g, norm)
    rng = np.random.default_rng(1)
    u = rng.normal(size=(200_000, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    support = (u @ pts.T).max(axis=1)  # the hull's support function
    assert eps > 0
    assert eps <= support.min() + 1e-12  # the inscribed ball fits under every support plane
    assert eps >= 0.98 * support.min()
    if norm == "l1":
        _, e_batch = closure_batch(g.primitive_wrenches(scaled=True)[None])
        assert e_batch[0] == pytest.approx(eps, rel=1e-9)


def test_not_closed_has_zero_epsilon():
    assert ferrari_canny(incircle_grasp("frictionless")) == 0.0


@pytest.mark.parametrize(("name", "data", "path"), library(), ids=[n for n, _, _ in library()])
def test_every_library_object_gets_a_closed_grasp(name, data, path):
    obj = go.as_object(path)
    g = go.select_grasp(obj, mu=0.5)
    assert g.k == 3 and g.info["closure"].closed
    assert np.all(obj.segments.distance(g.points) < 1e-12 * obj.size)
    g4 = go.select_grasp(obj, mu=0.0, fingers=4)
    assert g4.k == 4 and g4.info["closure"].closed
    assert np.all(obj.segments.distance(g4.points) < 1e-12 * obj.size)


def test_fig36_exception_is_reported():
    g4 = go.select_grasp("problems/objects/fig3_6_parallel_arcs.json", mu=0, fingers=4)
    assert g4.info["exception"] == "fig3_6"
    assert "Fig 3.6" in g4.info["theorem1"]
    assert g4.info["closure"].closed  # found elsewhere (Fig 3.7), and checked
    g4r = go.select_grasp("problems/objects/rectangle_2x1.json", mu=0, fingers=4)
    assert g4r.info["exception"] is None


@pytest.mark.parametrize("rot", [0.4, 2.5])
def test_closure_invariant_under_rigid_motion(rot):
    obj = go.as_object("problems/objects/notched_square.json")
    g = go.select_grasp(obj)
    t = go.select_grasp(obj.transformed(rot, (0.2, -0.3)))
    assert t.info["closure"].closed == g.info["closure"].closed
    assert t.info["closure"].margin == pytest.approx(g.info["closure"].margin, abs=1e-7)
    assert ferrari_canny(t) == pytest.approx(ferrari_canny(g), rel=1e-7)


def test_bad_requests():
    with pytest.raises(go.InvalidInputError, match="mu=0"):
        go.select_grasp("problems/objects/square.json", mu=0.5, fingers=4)
    with pytest.raises(go.InvalidInputError, match="friction"):
        go.select_grasp("problems/objects/square.json", mu=0.0, fingers=3)
