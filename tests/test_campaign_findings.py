"""Regressions of the hardening campaigns' findings (#31, ``benchmarks/campaigns.py``):
each reproducer as the campaign found it, checked against an independent reference
(the untouched input's answer, or a refusal naming the option)."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import InvalidInputError

TRIANGLE = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]])  # the 3-4-5 triangle (m)


def _rot(t: float) -> np.ndarray:
    return np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])


@pytest.fixture(scope="module")
def triangle_grasp():
    return go.select_grasp(go.as_object(TRIANGLE), mu=0.5)


@pytest.mark.parametrize("angle, shift", [(0.7, (1e9, 3e8)), (-2.1, (-4e10, 7e9)),
                                          (3.0, (2e6, -5e5)), (0.0, (0.0, 0.0))])
@pytest.mark.parametrize("solver", [None, "highs"])
def test_closure_is_invariant_under_far_rigid_motions(triangle_grasp, angle, shift, solver):
    """Finding 1: 1e9 m out, the default origin (0, 0) flattened the moment row
    (closed=False, margin 0); the margin of a grasp moved rigidly is the untouched one's."""
    g = triangle_grasp
    ref = go.force_closure(go.Grasp(g.points, g.normals, mu=0.5), solver=solver)
    assert ref.closed and ref.margin == pytest.approx(0.138888888, rel=1e-6)
    R = _rot(angle)
    moved = go.Grasp(g.points @ R.T + np.array(shift), g.normals @ R.T, mu=0.5)
    got = go.force_closure(moved, solver=solver)
    assert got.closed and got.rank == 3
    # rounding of the moved points alone: |t| * 2**-52 / the triangle's size
    assert got.margin == pytest.approx(ref.margin, rel=1e-6)


def test_an_open_grasp_stays_open_far_away():
    """The frame change must not close a grasp: two antipodal frictionless contacts."""
    pts, nrm = np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[1.0, 0.0], [-1.0, 0.0]])
    for shift in ((0.0, 0.0), (1e9, -3e9)):
        r = go.force_closure(go.Grasp(pts + shift, nrm, mu=0.0, model="frictionless"))
        assert not r.closed and r.margin <= 0


@pytest.mark.parametrize("call", ["distribute_forces", "withstands", "max_wrench_scale",
                                  "wrench_set"])
@pytest.mark.parametrize("mu", [True, False, np.bool_(True), [True, False, True]])
def test_boolean_friction_is_refused(triangle_grasp, call, mu):
    """Finding 4: ``mu=True`` was taken as friction 1."""
    from graspopt._normalise import as_per_contact

    with pytest.raises(InvalidInputError, match="mu"):
        as_per_contact("mu", mu, 3)
    fn = getattr(go, call)
    with pytest.raises(InvalidInputError, match="mu"):
        if call == "wrench_set":
            fn(triangle_grasp, mu=mu)
        else:
            fn(triangle_grasp, np.array([[0.0, -1.0, 0.0]]), mu=mu)


def test_a_deeply_nested_value_gives_a_short_message():
    """Finding 4: the message printed the whole repr (RecursionError 1e5 deep)."""
    x: list = []
    for _ in range(100_000):
        x = [x]
    for check in (lambda: go._validate.as_scalar("alpha", x),
                  lambda: go._validate.as_count("count", x),
                  lambda: go._validate.as_choice("kind", x, ("a", "b"))):
        with pytest.raises(InvalidInputError) as e:
            check()
        assert len(str(e.value)) < 300 and str(e.value).split()[0] in ("alpha", "count",
                                                                         "kind")


def test_the_moved_box_has_the_same_planes_moved():
    """Finding 2: the 4x6x10 cm box moved by (0.2, -0.1, 0.1) m lost its "principal axis 2"
    plane (the box is symmetric: its principal axes' signs are the rounding's, and a plane
    with the palm either side was dropped behind a stable pose's only with one sign)."""
    import trimesh

    box = trimesh.creation.box((0.04, 0.06, 0.1))
    V, F = np.asarray(box.vertices), np.asarray(box.faces)
    t = np.array([0.2, -0.1, 0.1])
    p0 = go.select_grasp_plane(go.as_mesh((V, F)), n_evaluate=4)
    p1 = go.select_grasp_plane(go.as_mesh((V + t, F)), n_evaluate=4)
    assert sorted(p.source for p in p1) == sorted(p.source for p in p0)
    assert "principal axis 2" in {p.source for p in p1}
    # the same planes, moved: each plane's point set {x : n.x = h} shifted by t
    key = lambda p, s: (round(abs(float(p.normal @ (p.frame.origin - s))), 6),  # noqa: E731
                        tuple(np.round(np.abs(p.normal), 6)), round(p.mic_radius, 6))
    assert sorted(key(p, t) for p in p1) == sorted(key(p, 0 * t) for p in p0)


@pytest.mark.parametrize("hand", [float("nan"), 0, -1, True, "x", [], None, (1, 2)])
def test_self_collision_clearance_checks_its_hand(hand):
    """Finding 6: anything but a hand was a raw AttributeError / TypeError."""
    with pytest.raises(InvalidInputError, match="hand"):
        go.self_collision_clearance(hand, [1.0, 2.0, 3.0])


def test_self_collision_clearance_still_answers():
    H = go.MDH()
    # one configuration, the reference by hand: the fingertip centres' distances
    theta = np.array([1.2, 1.2, 1.2])
    c = H.fingertip_centers(theta[None])[0]
    d = min(np.linalg.norm(c[i] - c[j]) for i, j in ((0, 1), (1, 2), (0, 2)))
    assert float(go.self_collision_clearance(H, theta)) == pytest.approx(d - 2 * H.tip_radius,
                                                                        abs=1e-12)


@pytest.mark.parametrize("tol", [-1e-3, float("nan"), True, "0"])
def test_plan_path_refuses_a_bad_tolerance(tol):
    """``tol=0`` is valid (every round, no early stop: tests/planning/test_polish.py)."""
    with pytest.raises(InvalidInputError, match="tol"):
        go.plan_path(go.MDH(), [1.0, 2.0, 3.0], [2.0, 3.0, 4.0], tol=tol)


@pytest.mark.parametrize("tips", [float("nan"), 0, -1, True, [], [1, 2], {"a": 1}])
def test_load_hand_refuses_fingertips_that_are_not_names(tips):
    """Finding 8: ``fingertips=<number>`` was a raw TypeError."""
    pytest.importorskip("mujoco")
    with pytest.raises(InvalidInputError, match="fingertips"):
        go.load_hand("parallel_jaw", fingertips=tips)


@pytest.mark.parametrize("image", ["x", "", "picture.nope", "dir/"])
def test_simulate_checks_the_image_suffix_before_running(image, monkeypatch):
    """Finding 9: ``image="x"`` reached the image writer after the whole simulation."""
    import graspopt.pipeline as pipeline

    def no_work(*a, **k):  # the options must be refused before any work
        raise AssertionError("the pipeline ran")

    monkeypatch.setattr(pipeline, "run_pipeline", no_work)
    with pytest.raises(InvalidInputError, match="image"):
        go.simulate("square", image=image)


@pytest.mark.parametrize("task", ["", "   "])
def test_grasp_refuses_an_empty_task(task, capsys):
    """Finding 10: ``graspopt grasp OBJ --task ''`` ran with the default task."""
    from graspopt.cli import main

    assert main(["grasp", "square", "--task", task]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--task" in err[0]


@pytest.mark.parametrize("kw", [{"force_method": None}, {"robust_candidates": 0},
                                {"robust_candidates": True}])
def test_run_pipeline_refuses_unset_options(kw, monkeypatch):
    """Finding 11: ``force_method=None`` and ``robust_candidates=0`` were accepted."""
    import graspopt.pipeline.run as run

    monkeypatch.setattr(run, "maximal_inscribed_circle", lambda *a: 1 / 0)  # no work
    with pytest.raises(InvalidInputError, match=next(iter(kw))):
        go.run_pipeline("square", **kw)


def test_the_turned_box_keeps_its_planes():
    """Finding 2 (the rest): turned about z and moved 3 m, the box's sliding MICs
    (rectangles) put their centres at either end of the slide by rounding, which cut the
    prismatic bands and reordered (and so thinned) the planes; 14 planes either way."""
    import trimesh

    box = trimesh.creation.box((0.04, 0.06, 0.1))
    V, F = np.asarray(box.vertices), np.asarray(box.faces)
    c, s = np.cos(4.734462493192759), np.sin(4.734462493192759)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    p0 = go.select_grasp_plane(go.as_mesh((V, F)), n_evaluate=4)
    t = np.array([-2.48649873, -0.5500348, -1.62778519])  # one the campaign drew
    p1 = go.select_grasp_plane(go.as_mesh((V @ R.T + t, F)), n_evaluate=4)
    assert sorted(p.source for p in p1) == sorted(p.source for p in p0)
    np.testing.assert_allclose(sorted(p.mic_radius for p in p1),
                               sorted(p.mic_radius for p in p0), rtol=1e-6)


@pytest.mark.parametrize("offset", [(1e9, 3e8), (-4e7, 2e6)])
def test_score_grasps_decides_closure_where_force_closure_does(offset):
    """``score_grasps`` built its generators about each grasp's origin; far out (the
    contacts 1e9 m from it) it said not closed where ``force_closure`` (about the contacts'
    centroid) says closed: both now agree bit for bit, and with the untouched grasp."""
    obj = go.as_object("triangle_345")
    g = go.select_grasp(obj)
    R = np.array([[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]])
    far = go.Grasp(g.points @ R.T + np.array(offset), g.normals @ R.T, mu=0.5)
    ref = go.force_closure(go.Grasp(g.points, g.normals, mu=0.5))
    c = go.force_closure(far)
    s = go.score_grasps(obj, [far], hand=go.MDH.thesis())
    assert (s.closed[0], s.margin[0]) == (c.closed, c.margin)
    assert c.closed and c.margin == pytest.approx(ref.margin, rel=1e-5)
