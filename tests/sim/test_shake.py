"""The shake protocol (graspopt.sim.shake): known answers in MuJoCo, the pass thresholds,
the rigid fixed-torque prediction, and CoACD's pieces of a non-convex solid."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import Delaunay
from scipy.spatial.transform import Rotation

import graspopt as go
from graspopt.errors import InvalidInputError
from graspopt.forces import Task
from graspopt.sim.shake import (
    SHAKE_DEFAULTS,
    fixed_torque_forces_6d,
    fixed_torque_scale_6d,
    shake_directions,
    shake_motion,
    shake_test,
)
from tests.mesh.shapes import prism

SIZE = (0.07, 0.06, 0.15)  # m


@pytest.fixture(scope="module")
def box():
    m = go.as_mesh(trimesh.creation.box(SIZE), name="box")
    task = Task(mass=0.2, com=(0, 0, 0), gravity=(0, 0, -1), accel=(0, 0, 1))
    r = go.grasp_mesh(m, task=task, directions=[[0, 0, 1]], max_planes=1)
    assert r.success, r.summary()
    return r


def test_directions_are_the_six_axes():
    D = shake_directions()
    ref = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    np.testing.assert_array_equal(D, ref)


def test_zero_torque_drops_the_object_under_gravity(box):
    """No squeeze: under its weight and the push along -z the object falls out of the
    hand (more than 5 cm) within the push, and the rigid prediction says it slips."""
    s = shake_test(box, torques=np.zeros(3), check_every=20)
    k = s.labels.index("-z")
    assert not s.held[k] and not s.passed
    assert s.translation[k] >= SHAKE_DEFAULTS["max_translation"]
    assert s.duration[k] < SHAKE_DEFAULTS["seconds"]  # stopped early, at the threshold
    assert not s.predicted[k]


def test_a_box_squeezed_hard_holds_every_push(box):
    """Torques near the motors' limit along the max-margin squeeze: 1 g pushes along every
    axis move the box by well under a millimetre (1 s pushes, a shortened protocol)."""
    from graspopt.forces.stability3d import max_margin_torques_6d

    c3 = box.contacts
    tau = max_margin_torques_6d(c3.grasp, c3.axes)
    tau = 0.8 * c3.axes.tau_max * tau / np.abs(tau).max()
    s = shake_test(box, torques=tau, seconds=1.0, check_every=50)
    assert s.passed, s.summary()
    assert np.all(s.translation < 1e-3) and np.all(s.rotation < np.radians(1.0))
    assert s.predicted_pass and s.force == pytest.approx(0.2 * 9.81)
    assert "PASSED" in s.summary()


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(0.0, 0.1), st.floats(0.0, 30.0))
def test_motion_is_the_com_distance_and_the_relative_angle(seed, dist, deg):
    """Random placements moved by a random rigid motion: the translation is the centre of
    mass's distance, the angle the relative rotation's (scipy's magnitude), and the
    thresholds (5 cm, 15 deg) split them: 6 cm fails, 4 cm passes."""
    rng = np.random.default_rng(seed)
    R0 = Rotation.random(random_state=seed).as_matrix()
    p0 = rng.normal(0.0, 10.0, 3)
    u = rng.normal(size=3)
    axis = rng.normal(size=3)
    Rrel = Rotation.from_rotvec(np.radians(deg) * axis / np.linalg.norm(axis))
    R = Rrel.as_matrix() @ R0
    p = p0 + dist * u / np.linalg.norm(u)
    t, a = shake_motion(p0, R0, p, R)
    assert t == pytest.approx(dist, abs=1e-9)
    assert a == pytest.approx(Rrel.magnitude(), abs=1e-6)
    passed = t < SHAKE_DEFAULTS["max_translation"] and a < SHAKE_DEFAULTS["max_rotation"]
    if abs(dist - 0.05) > 1e-6 and abs(deg - 15.0) > 1e-4:  # off the thresholds
        assert passed == (dist < 0.05 and deg < 15.0)
    t6, _ = shake_motion(p0, R0, p0 + 0.06 * u / np.linalg.norm(u), R0)
    assert t6 >= SHAKE_DEFAULTS["max_translation"]  # 6 cm fails the protocol


def test_fixed_torque_forces_solve_equilibrium_and_the_torques(box):
    """The forces of fixed torques: their wrench (summed here from the points, normals and
    the two tangents, not by the grasp matrix) balances the load, and the joint torques
    (lever arms about each finger's axis) are the commanded ones; the scale is where a
    cone is first left."""
    from graspopt.contacts import contact_frames
    from graspopt.forces.stability3d import max_margin_torques_6d

    c3 = box.contacts
    g, ax = c3.grasp, c3.axes
    tau = max_margin_torques_6d(g, ax)
    tau = 0.5 * ax.tau_max * tau / np.abs(tau).max()
    w = np.array([0.0, 0.0, -1.962, 0.0, 0.0, 0.0])
    x = fixed_torque_forces_6d(g, ax, tau, w)
    Fr = contact_frames(g.normals)
    f = np.einsum("kc,kcj->kj", x, Fr)  # each contact's force vector (mesh frame)
    np.testing.assert_allclose(f.sum(axis=0) + w[:3], 0.0, atol=1e-9)
    np.testing.assert_allclose(np.cross(g.points, f).sum(axis=0) + w[3:], 0.0, atol=1e-9)
    for i, j in enumerate(ax.labeling):
        assert ax.direction @ np.cross(g.points[j] - ax.points[i], f[j]) == \
            pytest.approx(tau[i], abs=1e-9)
    s = fixed_torque_scale_6d(g, ax, tau, w / np.linalg.norm(w))
    assert 0 < s < np.inf
    mu = np.asarray(g.mu)
    for scale, inside in ((0.999 * s, True), (1.001 * s, False)):
        y = fixed_torque_forces_6d(g, ax, tau, scale * w / np.linalg.norm(w))
        ok = np.all(np.hypot(y[:, 1], y[:, 2]) <= mu * y[:, 0])
        assert ok == inside


def test_bad_options(box):
    with pytest.raises(InvalidInputError, match="seconds"):
        shake_test(box, seconds=-1.0)
    with pytest.raises(InvalidInputError, match="unknown shake_test options"):
        shake_test(box, duration=1.0)
    with pytest.raises(InvalidInputError, match="torques"):
        shake_test(box, torques=[1.0, 2.0])
    with pytest.raises(InvalidInputError, match="gravity"):
        shake_test(box, gravity=1)
    from types import SimpleNamespace

    with pytest.raises(InvalidInputError, match="report"):
        shake_test(SimpleNamespace(success=False, contacts=None))


def test_coacd_pieces_fill_a_u_prism(tmp_path, monkeypatch):
    """CoACD's pieces of a U-shaped prism (turned by 90 deg about z and moved: CoACD's
    voxels are axis-aligned, and an oblique U costs it 10 s and 12 pieces): they cover at
    least 99 % of its volume and add at most 5 % (counted here on a grid against the U's
    own inside test, pieces by Delaunay, not by piece_fidelity); piece_fidelity agrees;
    a second call reads the disk cache."""
    pytest.importorskip("coacd")
    from graspopt.sim import decompose

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    decompose._MEMORY.clear()
    xy = np.array([[0, 0], [0.06, 0], [0.06, 0.06], [0.04, 0.06], [0.04, 0.02],
                   [0.02, 0.02], [0.02, 0.06], [0, 0.06]])
    V, F = prism(xy, 0.04, -0.02)
    Rm = Rotation.from_rotvec([0.0, 0.0, np.pi / 2])
    t = np.array([0.2, -0.1, 0.05])
    P = decompose.coacd_pieces(Rm.apply(V) + t, F)
    assert 2 <= len(P) <= decompose.COACD_DEFAULTS["max_convex_hull"]
    g = (np.arange(24) + 0.5) / 24
    X = np.stack(np.meshgrid(g * 0.06, g * 0.06, g * 0.04 - 0.02, indexing="ij"),
                 -1).reshape(-1, 3)
    in_u = ~((X[:, 0] > 0.02) & (X[:, 0] < 0.04) & (X[:, 1] > 0.02))
    Xw = Rm.apply(X) + t
    in_p = np.zeros(len(X), bool)
    for p in P:
        in_p |= Delaunay(p).find_simplex(Xw) >= 0
    missing = (in_u & ~in_p).sum() / in_u.sum()
    excess = (in_p & ~in_u).sum() / in_u.sum()
    assert missing <= 0.01 and excess <= 0.05, (missing, excess)
    fid = decompose.piece_fidelity(Rm.apply(V) + t, F, P, samples=800)
    assert fid["missing"] <= 0.02 and fid["excess"] <= 0.08
    assert fid["volume"] == pytest.approx(0.06 * 0.06 * 0.04 - 0.02 * 0.04 * 0.04, rel=0.25)
    assert len(list((tmp_path / "graspopt" / "coacd").glob("*.npz"))) == 1
    decompose._MEMORY.clear()
    again = decompose.coacd_pieces(Rm.apply(V) + t, F)
    assert len(again) == len(P) and all(np.array_equal(a, b) for a, b in zip(again, P,
                                                                            strict=True))
    with pytest.raises(InvalidInputError, match="unknown CoACD options"):
        decompose.coacd_pieces(V, F, thresh=0.1)


def test_coacd_band_pieces_are_the_band_of_a_box(tmp_path, monkeypatch):
    """pieces="coacd": CoACD's pieces of a box (moved off the plane by 1 cm) clipped to
    the band |z| <= 2 cm: every piece within the band, their volume the band's (the box's
    section times 4 cm, to 2 %)."""
    pytest.importorskip("coacd")
    from scipy.spatial import ConvexHull

    from graspopt.sim import decompose
    from graspopt.sim.mesh3d import band_pieces

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    decompose._MEMORY.clear()
    b = trimesh.creation.box(SIZE)
    V = np.asarray(b.vertices) + [0.003, -0.002, 0.01]
    P = band_pieces(V, np.asarray(b.faces), 0.02, "coacd")
    assert P and all(p[:, 2].min() >= -0.02 - 1e-9 and p[:, 2].max() <= 0.02 + 1e-9
                     for p in P)
    vol = sum(ConvexHull(p).volume for p in P)
    assert vol == pytest.approx(SIZE[0] * SIZE[1] * 0.04, rel=0.02)
    with pytest.raises(InvalidInputError, match="pieces"):
        band_pieces(V, np.asarray(b.faces), 0.02, "vhacd")


def test_simulate_a_mesh_refuses_the_polygon_options(tmp_path, capsys):
    """``graspopt simulate MESH`` shake-tests; the slip and picture options of polygons are
    refused in one line, exit 2, before any work."""
    from graspopt.cli import main

    path = tmp_path / "box.stl"
    trimesh.creation.box(SIZE).export(path)
    for extra in (["--laws", "fixed"], ["--directions", "3"], ["--image", "x.png"]):
        assert main(["simulate", str(path), *extra]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and extra[0] in err[0] and "polygons only" in err[0]


def _cartesian_forces(g, ax, tau, f_ext, m_ext):
    """Reference: the contact forces (3, 3) (N, mesh frame, on the object) that balance
    the external force and moment about the origin and give the joint torques ``tau``,
    solved as nine Cartesian unknowns (no contact frames)."""
    P, lab = np.asarray(g.points), list(ax.labeling)
    A, b = np.zeros((9, 9)), np.zeros(9)
    for j in range(3):
        A[0:3, 3 * j:3 * j + 3] = np.eye(3)
        x, y, z = P[j]
        A[3:6, 3 * j:3 * j + 3] = [[0, -z, y], [z, 0, -x], [-y, x, 0]]  # p x f
    b[0:3], b[3:6] = -np.asarray(f_ext), -np.asarray(m_ext)
    for i in range(3):
        j = lab[i]
        r = P[j] - ax.points[i]
        A[6 + i, 3 * j:3 * j + 3] = np.cross(ax.direction, r)  # a . (r x f)
        b[6 + i] = tau[i]
    return np.linalg.solve(A, b).reshape(3, 3)


def _in_cones(g, F) -> bool:
    n = np.asarray(g.normals)
    fn = np.einsum("ij,ij->i", F, n)
    ft = np.linalg.norm(F - fn[:, None] * n, axis=1)
    return bool(np.all(fn > 0) and np.all(ft <= np.asarray(g.mu) * fn))


def test_the_reports_push_prediction_is_the_fixed_torque_limit(box):
    """report.pushes against a Cartesian solve written here: each push's multiple is the
    edge of the cones (held just below it, not just above), the weight on throughout;
    shake_predicted is every push held, read back the same from the JSON record."""
    g, ax, tau = box.contacts.grasp, box.contacts.axes, box.forces.torques
    pw, com, m = box.pushes, np.zeros(3), 0.2
    weight = m * 9.81 * np.array([0.0, 0.0, -1.0])
    dirs = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1.0]])
    for k, e in enumerate(dirs):
        s = pw.multiples[k]
        assert np.isfinite(s) and s > 0
        for scale, inside in ((0.999, True), (1.001, False)):
            f = weight + scale * s * m * 9.81 * e
            assert _in_cones(g, _cartesian_forces(g, ax, tau, f, np.cross(com, f))) == inside
    assert box.shake_predicted == bool(np.all(pw.multiples >= 1.0))
    back = type(box).from_dict(box.to_dict())
    assert back.shake_predicted == box.shake_predicted
    assert ("shake (1 g pushes" in box.summary()) and ("shake (1 g pushes" in back.summary())


def test_torques_short_of_the_weight_are_flagged(box):
    """Torques scaled down until the weight alone slips: the report's flag names it;
    the commanded torques themselves hold the weight and carry no such flag."""
    import dataclasses

    from graspopt.pipeline.mesh_pushes import push_prediction

    g, ax, tau = box.contacts.grasp, box.contacts.axes, box.forces.torques
    assert not any("x the weight alone" in f for f in box.flags)
    assert box.pushes.weight_multiple >= 1.0
    weight = 0.2 * 9.81 * np.array([0.0, 0.0, -1.0])
    for scale in (0.3, 0.1):  # the squeeze scales with the torques; the weight does not
        low = push_prediction(g, ax, scale * np.asarray(tau), 0.2, (0, 0, 0))
        weak = dataclasses.replace(box, pushes=low)
        held = _in_cones(g, _cartesian_forces(g, ax, scale * np.asarray(tau), weight,
                                              np.zeros(3)))
        assert (low.weight_multiple >= 1.0) == held
        assert any("x the weight alone" in f for f in weak.flags) == (not held)
        assert scale > 0.2 or not held  # a tenth of the squeeze cannot carry the weight
