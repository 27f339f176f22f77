"""The same grasp however the mesh is turned, moved, stored or measured (issue #27).

Stated tolerance (graspopt/closure/plane.py's docstring): under any rigid motion of the
mesh (the task moved with it) and a change of units, the chosen plane's normal within
0.01 deg, its contacts within 0.01 mm and its capacity within 0.01 %; on an exactly
symmetric solid (docs/mesh.md) its capacity within 2 % and its MIC centre within 1 mm,
up to the solid's symmetry.
The references here are written out in the test: the motions act on the inputs, and the
answers are turned back by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

import graspopt as go
from graspopt.closure.plane import select_grasp_plane
from graspopt.forces import Task
from graspopt.geometry.canonical import canonical_frame

TOL_DEG, TOL_M, TOL_REL = 0.01, 1e-5, 1e-4


def _pebble(seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """A convex hull of 60 seeded points near an ellipsoid: no symmetry at all."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(60, 3))
    P = d / np.linalg.norm(d, axis=1)[:, None] * [0.04, 0.03, 0.05] * \
        rng.uniform(0.9, 1.0, (60, 1))
    h = trimesh.convex.convex_hull(P)
    return np.asarray(h.vertices), np.asarray(h.faces)


@pytest.fixture(scope="module")
def pebble():
    return go.as_mesh(_pebble(), name="pebble")


def _rotation(q) -> np.ndarray:
    """The rotation of the quaternion ``q`` (any nonzero 4-vector), written out."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _lift(com, R=None, t=None) -> Task:
    """The lift task (0.2 kg, 1 m/s^2 up) of an object whose centre of mass is ``com``,
    moved by ``(R, t)`` with the object (default: not moved)."""
    R = np.eye(3) if R is None else R
    t = np.zeros(3) if t is None else t
    return Task(mass=0.2, com=tuple(R @ np.asarray(com) + t),
                gravity=tuple(R @ [0.0, 0.0, -1.0]), accel=tuple(R @ [0.0, 0.0, 1.0]),
                name="lift")


_quats = st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.2)
_shifts = st.lists(st.floats(-2, 2), min_size=3, max_size=3)


@settings(max_examples=6, deadline=None)
@given(_quats, _shifts)
def test_canonical_frame_turns_with_the_mesh(pebble, q, t):
    R, t = _rotation(q), np.asarray(t)
    f, g = canonical_frame(pebble), canonical_frame(pebble.transformed(R, t))
    assert np.allclose(g.origin, R @ f.origin + t, atol=1e-12)
    assert np.allclose(g.axes, f.axes @ R.T, atol=1e-9)
    assert np.allclose(np.cross(g.axes[0], g.axes[1]), g.axes[2], atol=1e-12)


def test_canonical_frame_ignores_the_vertex_and_face_order(pebble):
    rng = np.random.default_rng(1)
    p = rng.permutation(len(pebble.vertices))
    inv = np.argsort(p)
    F = inv[pebble.faces][rng.permutation(len(pebble.faces))]
    F = np.roll(F, 1, axis=1)  # each face's corners cycled: the same orientation
    m = go.as_mesh((pebble.vertices[p], F), watertight="ignore")
    f, g = canonical_frame(pebble), canonical_frame(m)
    assert np.allclose(f.origin, g.origin, atol=1e-12)
    assert np.allclose(f.axes, g.axes, atol=1e-9)


def _planes_match(P, Q, R, t, k=3):
    """The first ``k`` planes of two rankings, ``Q`` for the mesh moved by ``(R, t)``."""
    assert len(P) == len(Q)
    for a, b in zip(P[:k], Q[:k], strict=True):
        assert a.source == b.source
        ang = np.degrees(np.arccos(np.clip((R @ a.normal) @ b.normal, -1, 1)))
        assert ang < TOL_DEG
        assert np.linalg.norm(R @ a.mic_center + t - b.mic_center) < TOL_M
        assert abs(a.capacity - b.capacity) <= TOL_REL * abs(a.capacity)
        assert abs(a.mic_radius - b.mic_radius) < TOL_M


@pytest.fixture(scope="module")
def pebble_planes(pebble):
    return select_grasp_plane(pebble, task=_lift(pebble.center_mass()))


@settings(max_examples=2, deadline=None)
@given(_quats, _shifts)
def test_select_grasp_plane_turns_with_the_mesh(pebble, pebble_planes, q, t):
    R, t = _rotation(q), np.asarray(t)
    m = pebble.transformed(R, t)
    Q = select_grasp_plane(m, task=_lift(pebble.center_mass(), R, t))
    _planes_match(pebble_planes, Q, R, t)


@pytest.fixture(scope="module")
def pebble_grasp(pebble):
    r = go.run_pipeline_3d(pebble, task=_lift(pebble.center_mass()))
    assert r.success
    return r


def _hausdorff(A, B) -> float:
    D = np.linalg.norm(np.asarray(A)[:, None] - np.asarray(B)[None], axis=2)
    return float(max(D.min(1).max(), D.min(0).max()))


@settings(max_examples=1, deadline=None)
@given(_quats, _shifts)
def test_run_pipeline_3d_turns_with_the_mesh(pebble, pebble_grasp, q, t):
    R, t = _rotation(q), np.asarray(t)
    r = go.run_pipeline_3d(pebble.transformed(R, t), task=_lift(pebble.center_mass(), R, t))
    assert r.success
    a, b = pebble_grasp, r
    assert _hausdorff(a.contacts.grasp.points @ R.T + t, b.contacts.grasp.points) < TOL_M
    assert np.degrees(np.arccos(np.clip((R @ a.plane.normal) @ b.plane.normal, -1, 1))) \
        < TOL_DEG
    assert abs(a.plane.capacity - b.plane.capacity) <= TOL_REL * a.plane.capacity
    assert np.allclose(a.stability.margins, b.stability.margins, rtol=TOL_REL, atol=1e-6)


def test_a_turn_about_the_vertical_needs_no_turned_task(pebble, pebble_planes):
    """Turned about z (gravity unchanged), the task built for the turned mesh is the
    turned task: the default lift task gives the same planes."""
    c, s = np.cos(0.65), np.sin(0.65)  # 37 deg, as the outside measurement
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    t = np.array([0.1, -0.3, 0.05])
    m = pebble.transformed(R, t)
    _planes_match(pebble_planes, select_grasp_plane(m, task=_lift(m.center_mass())), R, t)


def test_millimetres_give_the_same_planes(pebble, pebble_planes):
    V, F = _pebble()
    m = go.as_mesh((V * 1e3, F), units="mm", name="pebble")
    Q = select_grasp_plane(m, task=_lift(m.center_mass()))
    _planes_match(pebble_planes, Q, np.eye(3), np.zeros(3))


def test_tied_configurations_are_chosen_by_geometry_not_by_order():
    """The 2-D route's choice between tied configurations (mirror images, equal torques
    to the solver's rounding) does not depend on the order IK listed them."""
    from types import SimpleNamespace

    from graspopt.pipeline.stages import _first_best

    def cfg(name, clearance, theta, torque):
        s = SimpleNamespace(name=name, clearance=clearance, theta=np.array(theta))
        return ((False, 0.0, torque), s, None, torque, {})

    ranked = [cfg("a", 0.004, [1.0, 2.0, 3.0], 0.2), cfg("b", 0.006, [3.0, 2.0, 1.0],
                                                             0.2 * (1 + 1e-8)),
              cfg("c", 0.006, [2.0, 2.0, 1.0], 0.2), cfg("d", 0.009, [0.0, 0.0, 0.0], 0.25)]
    for k in range(len(ranked)):
        order = ranked[k:] + ranked[:k]
        assert _first_best(order)[1].name == "c"  # the larger clearance, then the angles
        assert _first_best(order[::-1])[1].name == "c"


# -- an exactly symmetric solid: the same answer up to its symmetry -----------------------
#: The stated tolerance there (docs/mesh.md): the plane's capacity within 2 %, its MIC
#: centre within 1 mm of the turned one up to the solid's symmetry.
SYM_REL, SYM_M = 0.02, 1e-3


@pytest.fixture(scope="module")
def ellipsoid():
    """An icosphere scaled to 35 x 25 x 50 mm: symmetric under each axis's mirror, its
    equator's inscribed circle touching two points (the minor axis's ends) and the third
    contact a near-tie."""
    ico = trimesh.creation.icosphere(3, 1.0)
    return go.as_mesh((np.asarray(ico.vertices) * [0.035, 0.025, 0.05],
                       np.asarray(ico.faces)), name="ellipsoid")


def _ellipsoid_planes(mesh, R, t):
    return select_grasp_plane(mesh.transformed(R, t), task=_lift(np.zeros(3), R, t),
                              directions=[R @ [0.0, 0.0, 1.0]], n_evaluate=4, n_capacity=2)


@pytest.fixture(scope="module")
def ellipsoid_planes(ellipsoid):
    return _ellipsoid_planes(ellipsoid, np.eye(3), np.zeros(3))


@pytest.mark.parametrize("q, t", [((0.3, -0.5, 0.8, 0.1), (0.21, -0.37, 0.05)),
                                  ((-0.7, 0.2, 0.1, 0.6), (-0.44, 0.12, 0.31))])
def test_an_ellipsoid_turned_gives_the_same_plane_up_to_its_symmetry(ellipsoid,
                                                                      ellipsoid_planes, q, t):
    R, t = _rotation(q), np.asarray(t)
    a, b = ellipsoid_planes[0], _ellipsoid_planes(ellipsoid, R, t)[0]
    assert abs(a.capacity - b.capacity) <= SYM_REL * a.capacity
    centre = R.T @ (b.mic_center - t)  # back in the ellipsoid's frame
    mirrors = [np.diag([x, y, z]) for x in (1, -1) for y in (1, -1) for z in (1, -1)]
    assert min(np.linalg.norm(S @ a.mic_center - centre) for S in mirrors) < SYM_M
    assert abs(abs((R @ a.normal) @ b.normal) - 1.0) < 1e-9
