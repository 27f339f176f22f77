"""The grasp moves with the object: the canonical frame of a planar object
(:mod:`graspopt.geometry.canonical2d`), the pipelines' selection in it
(:mod:`graspopt.pipeline.frame`) and any hand's placement in its targets' own frame
(:func:`graspopt.hand.place_contacts`).

Families: random convex polygons and the bundled shapes whose inscribed circle ties
(touches four points, slides, or is one of several equal local circles), each turned by a
random angle and moved by up to 10 km, its vertex list started anywhere. The references
are the test's own arithmetic: the motion applied to the unmoved run's contacts, sorted
torque magnitudes, shapely's area centroid.
"""

from __future__ import annotations

import functools
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import MultiPoint, Polygon

import graspopt as go
from graspopt.geometry.canonical2d import canonical_object
from graspopt.hand import place_contacts

pytestmark = pytest.mark.property

TIES = ("cross", "star_5", "fig3_2a_arcs", "C_shape", "square", "rectangle_2x1",
        "regular_5gon", "L_shape")
angles = st.floats(0.0, 2 * np.pi)
offsets = st.tuples(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4))


def _turn(a: float) -> np.ndarray:
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def _moved(obj, a: float, t, start: int = 0):
    """``obj`` turned by ``a`` (rad) about the origin and moved by ``t`` (m), its exterior
    listed from vertex ``start`` (the test's own arithmetic)."""
    V = np.roll(np.asarray(obj.exterior), -start, axis=0) @ _turn(a).T + np.asarray(t)
    return go.as_object(V, name=obj.name)


def _random_polygon(seed: int):
    P = np.random.default_rng(seed).uniform(-0.04, 0.04, (9, 2))
    return go.as_object(np.asarray(MultiPoint(P).convex_hull.exterior.coords)[:-1],
                        name=f"random_{seed}")


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(TIES + ("triangle_345", "noisy_star_10")), a=angles,
       t=offsets, start=st.integers(0, 40), seed=st.integers(0, 10 ** 6))
def test_canonical_object_is_the_same_bit_for_bit(name, a, t, start, seed):
    obj = go.as_object(name) if seed % 2 else _random_polygon(seed)
    ref, _ = canonical_object(obj)
    got, motion = canonical_object(_moved(obj, a, t, start % len(obj.exterior)))
    assert got.exterior.shape == ref.exterior.shape
    # bit for bit, but where a coordinate sits within the motion's rounding (1e-12 m at
    # 10 km) of a half-step of the 1 nm grid: then one step
    assert np.max(np.abs(got.exterior - ref.exterior)) <= 1.000001e-9
    # the motion puts the canonical vertices back on the moved object's, to the 1 nm grid
    moved = _moved(obj, a, t)
    back = motion.points(got.exterior)
    d = np.min(np.linalg.norm(back[:, None] - np.asarray(moved.exterior)[None], axis=2),
               axis=1)
    assert np.all(d <= 1e-9 + 1e-15 * np.max(np.abs(t)))


@settings(max_examples=20, deadline=None)
@given(name=st.sampled_from(TIES + ("triangle_345", "noisy_star_10")), a=angles,
       t=st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)), start=st.integers(0, 40))
def test_near_the_origin_the_copy_is_the_same_bit_for_bit(name, a, t, start):
    obj = go.as_object(name)
    ref, _ = canonical_object(obj)
    got, _ = canonical_object(_moved(obj, a, t, start % len(obj.exterior)))
    assert np.array_equal(got.exterior, ref.exterior)


@pytest.mark.parametrize(("name", "vertex", "shift"), [("square", 2, 20e-9),
                                                       ("cross", 3, 50e-9)])
def test_a_nearly_symmetric_shape_takes_the_same_turn(name, vertex, shift):
    """An asymmetry below the moments' threshold but above the grid (a vertex moved
    tens of nanometres): the same copy at every turn, not the turn rounding picks."""
    V = np.asarray(go.as_object(name).exterior).copy()
    V[vertex, 1] += shift
    obj = go.as_object(V)
    ref, _ = canonical_object(obj)
    for a in np.linspace(0.3, 5.5, 7):
        got, _ = canonical_object(_moved(obj, a, (0.3, -0.2)))
        assert np.array_equal(got.exterior, ref.exterior), a


def test_a_small_objects_grid_does_not_turn_with_it():
    """A 0.6 x 0.42 mm plate: its grid (finer than 1 nm under 1 cm) is the same turned by
    45 deg (it was read from the bounding box's diagonal, which a turn changes)."""
    V = np.array([[0.0, 0.0], [0.6e-3, 0.0], [0.6e-3, 0.42e-3], [0.0, 0.42e-3]])
    ref, _ = canonical_object(go.as_object(V))
    for a in (np.pi / 4, 1.0, 2.0):
        got, _ = canonical_object(_moved(go.as_object(V), a, (0.0, 0.0)))
        assert np.array_equal(got.exterior, ref.exterior), a


def test_a_dense_convex_curve_keeps_its_convex_route():
    """A 20,000-vertex ellipse 1 cm across: the 1 nm grid would bend its micrometre edges
    inwards; it has no canonical copy, and its selection stays in the given frame."""
    u = np.linspace(0.0, 2 * np.pi, 20000, endpoint=False)
    obj = go.as_object(np.c_[0.005 * np.cos(u), 0.003 * np.sin(u)])
    assert obj.convex_ring and canonical_object(obj) is None


@pytest.mark.parametrize("name", TIES)
def test_canonical_origin_is_the_area_centroid(name):
    obj = go.as_object(name)
    _, motion = canonical_object(obj)
    c = Polygon(obj.exterior, [h for h in obj.holes]).centroid
    np.testing.assert_allclose(motion.translation, [c.x, c.y], atol=1e-12)
    assert np.allclose(motion.rotation.T @ motion.rotation, np.eye(2), atol=1e-15)


def test_the_long_axis_of_a_rectangle_is_x():
    can, _ = canonical_object(_moved(go.as_object("rectangle_2x1"), 0.7, (3.0, -2.0)))
    ext = np.asarray(can.exterior)
    span = ext.max(axis=0) - ext.min(axis=0)
    np.testing.assert_allclose(span, [0.08, 0.04], atol=2e-9)


@functools.cache
def _run(name: str, hand: str | None):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return go.run_pipeline(go.as_object(name), hand=hand)


def _torques(r) -> np.ndarray:
    if getattr(r.state, "hand", None) is not None:
        return np.sort(np.abs(np.asarray(r.state.hand.forces.torques[0], dtype=float)))
    return np.sort(np.abs(np.asarray(r.forces["torques"], dtype=float).ravel()))


def _shape_of(P: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Contacts ``(k, 2)`` up to a rigid motion that keeps the centroid ``c``: their sorted
    distances to it and to each other."""
    d = np.linalg.norm(P[:, None] - P[None], axis=2)[np.triu_indices(len(P), 1)]
    return np.r_[np.sort(np.linalg.norm(P - c, axis=1)), np.sort(d)]


def _same_grasp(ref, got, a, t):
    """The moved run's contacts are the unmoved run's moved (on a shape with a turn that
    maps it onto itself, the canonical frame is one of those turns: then their image under
    it), and its torques the same (1e-4 of the largest, the benchmark's rule)."""
    assert got.success == ref.success
    if not ref.success:
        return
    want = np.asarray(ref.grasp["points"]) @ _turn(a).T + np.asarray(t)
    P = np.asarray(got.grasp["points"])
    c = np.asarray(got.context.obj.centroid)
    np.testing.assert_allclose(_shape_of(P, c), _shape_of(want, c), atol=1e-6)
    a_, b_ = _torques(ref), _torques(got)
    assert np.max(np.abs(a_ - b_)) <= 1e-4 * a_[-1]


def test_an_asymmetric_shapes_contacts_are_the_moved_ones():
    obj = _random_polygon(7)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = go.run_pipeline(obj)
        got = go.run_pipeline(_moved(obj, 2.2, (4e3, -7e3)))
    want = np.asarray(ref.grasp["points"]) @ _turn(2.2).T + np.array([4e3, -7e3])
    d = np.linalg.norm(np.asarray(got.grasp["points"])[:, None] - want[None], axis=2)
    assert np.all(d.min(axis=1) <= 1e-6)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(TIES), a=angles, t=offsets)
def test_the_mdh_grasp_moves_with_the_object(name, a, t):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        got = go.run_pipeline(_moved(go.as_object(name), a, t))
    _same_grasp(_run(name, None), got, a, t)


@pytest.mark.parametrize(("name", "hand", "a", "t"), [
    ("square", "barrett", 0.0, (1e4, -1e4)),       # another placement before (residual ties)
    ("rectangle_2x1", "allegro", 0.0, (1e4, -1e4)),
    ("C_shape", "barrett", 2.146754979953, (3.0, 7.0)),
    ("star_5", "parallel_jaw", 0.0, (1e4, -1e4)),
    ("cross", "parallel_jaw", 0.6457718232, (0.0, 0.0)),
])
def test_another_hands_grasp_moves_with_the_object(name, hand, a, t):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        got = go.run_pipeline(_moved(go.as_object(name), a, t), hand=hand)
    _same_grasp(_run(name, hand), got, a, t)


def test_frame_given_selects_in_the_objects_coordinates():
    """``frame="given"`` selects on the object as given: its first grasp is exactly
    ``select_grasp`` of the object (the canonical route's is the same within the grid);
    an unknown frame is refused."""
    obj = _moved(go.as_object("triangle_345"), 0.7, (2.0, -1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        given = go.run_pipeline(obj, frame="given")
        canonical = go.run_pipeline(obj)
    direct = go.select_grasp(obj)
    assert np.array_equal(given.selected.points, direct.points)
    np.testing.assert_allclose(canonical.selected.points, direct.points, atol=2e-9)
    with pytest.raises(go.InvalidInputError, match="frame"):
        go.run_pipeline("cross", frame="local")


def test_the_attempts_quote_the_objects_coordinates():
    """The descriptions that name a point (another local circle's centre) name it in the
    object's frame, not the canonical copy's."""
    obj = go.as_object("C_shape")
    far = _moved(obj, 1.0, (5.0, -3.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = go.run_pipeline(far)
    import re

    found = [tuple(map(float, m.groups())) for a in r.attempts
             for m in re.finditer(r"at \((-?[\d.]+), (-?[\d.]+)\)", a.description)]
    assert found
    for x, y in found:  # inside the moved object's bounding box
        b = far.bounds
        assert b[0] - 1e-3 <= x <= b[2] + 1e-3 and b[1] - 1e-3 <= y <= b[3] + 1e-3


def _rotation3(a: float, b: float, c: float) -> np.ndarray:
    def rz(x):
        return np.array([[np.cos(x), -np.sin(x), 0], [np.sin(x), np.cos(x), 0], [0, 0, 1]])

    def ry(x):
        return np.array([[np.cos(x), 0, np.sin(x)], [0, 1, 0], [-np.sin(x), 0, np.cos(x)]])

    return rz(a) @ ry(b) @ rz(c)


@functools.cache
def _barrett():
    return go.load_hand("barrett")


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(a=angles, b=st.floats(0.0, np.pi), c=angles,
       t=st.tuples(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4), st.floats(-1e4, 1e4)))
def test_placements_move_with_their_targets(a, b, c, t):
    """Three targets turned in space and moved: the same joints, bit for bit, and the palm
    moved with them (every placement, in the same order)."""
    hand = _barrett()
    P = np.array([[0.03, 0.0, 0.0], [-0.015, 0.026, 0.0], [-0.015, -0.026, 0.0]])
    N = -P / np.linalg.norm(P, axis=1, keepdims=True)
    R, t = _rotation3(a, b, c), np.asarray(t)
    ref = place_contacts(hand, (P, N))
    got = place_contacts(hand, (P @ R.T + t, N @ R.T))
    assert len(got) == len(ref)
    for p, q in zip(ref, got, strict=True):
        assert np.array_equal(p.q, q.q)
        np.testing.assert_allclose(q.rotation, R @ p.rotation, atol=1e-9)
        np.testing.assert_allclose(q.translation, R @ p.translation + t,
                                   atol=1e-9 + 1e-15 * np.max(np.abs(t)))
        assert q.reachable == p.reachable


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(a=angles, t=offsets)
def test_a_planar_pairs_palm_stays_over_the_plane(a, t):
    """Two opposed contacts in the plane (the jaw on a rectangle's width), turned and moved
    in it: the palm's normal stays the plane's (its links above the section, as for the
    pair unmoved), the joints the same bit for bit."""
    hand = go.load_hand("parallel_jaw")
    P = np.array([[0.06, 0.0], [0.06, 0.03]]) @ _turn(a).T + np.asarray(t)
    N = np.array([[0.0, 1.0], [0.0, -1.0]]) @ _turn(a).T
    ref = place_contacts(hand, go.Grasp(np.array([[0.06, 0.0], [0.06, 0.03]]),
                                        np.array([[0.0, 1.0], [0.0, -1.0]])))
    got = place_contacts(hand, go.Grasp(P, N))
    assert got and len(got) == len(ref)
    for p, q in zip(ref, got, strict=True):
        assert abs(q.rotation[2, 2]) > 1 - 1e-9 and abs(p.rotation[2, 2]) > 1 - 1e-9
        np.testing.assert_allclose(q.q, p.q, atol=1e-12)
