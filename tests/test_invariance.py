"""Invariance under placement: the same answers wherever the object is, however it is
turned, and in whatever unit of length it is given.

Every force and withstand answer is computed for a grasp and the same grasp moved by a
rigid motion (a rotation in the plane, or in space for the 3-D contacts, and a
translation up to 1e12 m where no hand is involved; up to 1e7 m with the hand, as far
as the hand's inverse kinematics reaches) and, without a hand, scaled by a change of
unit. The wrench a caller passes is about the object frame's origin; the tests build it
from a wrench about a point of the object with their own arithmetic (a cross product),
moved as the object is: forces rotate, moments about the object's point rotate (3-D)
and scale with length.

Tolerance: relative to the answer's own size, ``1e-6`` (the solvers' accuracy) plus
``64 eps |t| / L``: the precision of a coordinate at the offset ``|t|`` relative to the
object's size ``L`` (a 5 cm grasp at 1e12 m has its points to 1.2e-4 m, 0.2 % of its
size; the answers can be no better than that).
"""

from __future__ import annotations

import functools
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import graspopt as go
from graspopt.contacts.contacts3d import Grasp3D
from graspopt.forces import Task, check_task, distribute_forces_3d, task_torques, task_wrenches
from graspopt.forces.stability3d import (
    check_task_6d,
    distribute_forces_6d,
    max_wrench_scale_6d,
    withstands_6d,
)
from graspopt.withstand.robust import robust_capacity
from graspopt.withstand.touching import max_wrench_scale_touching

H = go.MDH.thesis()
EPS = np.finfo(float).eps
FEW = settings(max_examples=25, deadline=None,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
FEWER = settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def rel_tol(offset: float, size: float) -> float:
    """The relative tolerance of an answer for an object of ``size`` (m) at ``offset``
    (m): the solvers' 1e-6 and the coordinates' precision there."""
    return 1e-6 + 64 * EPS * offset / size


def rot(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def cross2(p, f) -> np.ndarray:
    p, f = np.asarray(p, dtype=float), np.asarray(f, dtype=float)
    return p[..., 0] * f[..., 1] - p[..., 1] * f[..., 0]


angles = st.floats(0.0, 2 * np.pi)
far = st.floats(-3.0, 12.0)   # log10 of the translation (m), no hand
reach = st.floats(-3.0, 7.0)  # with the hand
units = st.sampled_from([1e-3, 1e-2, 0.0254, 1.0, 100.0])


@functools.cache
def _triangle():
    o = go.as_object("problems/objects/triangle_345.json")
    g = go.select_grasp(o, mu=0.5)
    return o, g, go.solve_ik(H, g, obj=o)[0]


class Placed:
    """A planar placement ``p -> lam R p + t`` and how a wrench moves with it."""

    def __init__(self, theta: float, angle: float, log_t: float, lam: float = 1.0):
        self.R = rot(theta)
        self.t = 10.0 ** log_t * np.array([np.cos(angle), np.sin(angle)])
        self.lam = lam

    @property
    def offset(self) -> float:
        return float(np.linalg.norm(self.t))

    def representable(self, size: float) -> bool:
        """Whether an object of ``size`` (m, before scaling) placed so keeps its shape:
        its scaled size at least 256 ulps of its coordinates (the objects' rule)."""
        return self.lam * size >= 256 * np.spacing(self.offset + self.lam * size)

    def point(self, p):
        return self.lam * np.asarray(p, dtype=float) @ self.R.T + self.t

    def vector(self, v):
        return np.asarray(v, dtype=float) @ self.R.T

    def grasp(self, g: go.Grasp) -> go.Grasp:
        return go.Grasp(self.point(g.points), self.vector(g.normals), mu=g.mu, model=g.model,
                        origin=self.point(g.origin), torque_scale=self.lam * g.torque_scale)

    def object(self, o):
        return go.as_object(self.point(np.asarray(o.exterior)))

    def wrench(self, w, about):
        """A planar wrench (..., 3) about the origin, for an object whose point ``about``
        (2,) is moved with it: about that point, rotated and scaled, then back."""
        w = np.asarray(w, dtype=float)
        f, m = w[..., :2], w[..., 2] - cross2(about, w[..., :2])
        q = self.point(about)
        f2 = self.vector(f)
        return np.concatenate([f2, (self.lam * m + cross2(q, f2))[..., None]], axis=-1)

    def wrench6(self, w, about):
        """A 6-D wrench (..., 6) of the grasp plane (rotation about z) moved likewise."""
        w = np.asarray(w, dtype=float)
        a3 = np.r_[about, 0.0]
        f, m = w[..., :3], w[..., 3:] - np.cross(a3, w[..., :3])
        R3 = np.eye(3)
        R3[:2, :2] = self.R
        q = np.r_[self.point(about), 0.0]
        f2, m2 = f @ R3.T, self.lam * (m @ R3.T)
        return np.concatenate([f2, m2 + np.cross(q, f2)], axis=-1)


def _close(a, b, tol, scale=None):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    s = float(np.max(np.abs(b))) if scale is None else scale
    np.testing.assert_allclose(a, b, rtol=0, atol=tol * max(s, 1e-300))


# --------------------------------------------------------------- no hand: any placement
W0 = np.array([0.3, -1.9, 0.02])  # about the object origin (N, N, N m)


@pytest.mark.parametrize("method", ["qp", "lp", "socp", "margin", "thesis"])
@FEW
@given(theta=angles, angle=angles, log_t=far, lam=units)
def test_distribute_forces_any_placement(method, theta, angle, log_t, lam):
    _, g, _ = _triangle()
    P = Placed(theta, angle, log_t, lam)
    assume(P.representable(0.03))
    limits = {"f_max": 40.0} if method in ("margin", "thesis") else {}
    ref = go.distribute_forces(g, W0, method=method, **limits)
    c = g.points.mean(0)
    d = go.distribute_forces(P.grasp(g), P.wrench(W0, c), method=method, **limits)
    assert d.feasible == ref.feasible
    tol = rel_tol(P.offset, lam * 0.03)
    F = np.abs(ref.forces).max()
    if method in ("qp", "thesis"):  # a unique answer: the forces themselves
        _close(d.forces, P.vector(ref.forces), tol)
        _close(d.normal, ref.normal, tol, F)
    else:  # the optimum (a squeeze, a margin) is unique, the forces need not be
        assert d.objective == pytest.approx(ref.objective, abs=tol * F * 3)
        _balances(P.grasp(g), d.forces, P.wrench(W0, c), tol * F * 3)


def _balances(g, forces, w, atol):
    """The contact forces (k, 2) balance the wrench (3,) about the origin, checked about
    the contacts' centroid with the test's own arithmetic."""
    q = g.points.mean(0)
    m_q = w[2] - cross2(q, w[:2])
    np.testing.assert_allclose(forces.sum(0), -w[:2], atol=atol)
    assert abs(cross2(g.points - q, forces).sum() + m_q) <= atol * g.torque_scale


def test_distribute_forces_far_reproducer():
    """At 10 km and 100 km the minimum-norm forces were off by percent (moments about the
    origin: moment arms of 1e4 m next to forces of 1 N)."""
    _, g, _ = _triangle()
    ref = go.distribute_forces(g, W0)
    for log_t in (4.0, 5.0, 8.0, 12.0):
        P = Placed(0.3, 0.7, log_t)
        d = go.distribute_forces(P.grasp(g), P.wrench(W0, g.points.mean(0)))
        assert d.status is go.solvers.Status.OPTIMAL
        _close(d.forces, P.vector(ref.forces), rel_tol(P.offset, 0.03))


# --------------------------------------------------------------- with the hand
def _moved_ik(P: Placed):
    """The triangle, grasp and configuration of ``_triangle`` placed by ``P`` (the IK
    solution with the same labelling and joints)."""
    o, g, ik = _triangle()
    o2, g2 = P.object(o), P.grasp(g)
    sols = [s for s in go.solve_ik(H, g2, obj=o2)
            if tuple(s.labeling) == tuple(ik.labeling) and s.mirrored == ik.mirrored]
    assert sols, "the placed grasp has no IK solution of the same labelling"
    s = min(sols, key=lambda s: np.abs(s.theta - ik.theta).max())
    assert np.abs(s.theta - ik.theta).max() < 1e-6
    return o2, g2, s


def _lift(o) -> Task:
    """The default lift (weight along the tubes) and a planar push, both at the centroid."""
    com = np.asarray(o.centroid)
    return Task(mass=0.2, com=np.r_[com, 0.0], accel=(0.0, 0.0, 1.0),
                box=([-0.3, -0.3, 0, 0, 0, -0.004], [0.3, 0.3, 0, 0, 0, 0.004]))


@FEWER
@given(theta=angles, angle=angles, log_t=reach)
def test_torques_and_task_any_placement(theta, angle, log_t):
    o, g, ik = _triangle()
    P = Placed(theta, angle, log_t)
    o2, g2, ik2 = _moved_ik(P)
    tol = rel_tol(P.offset, 0.03)
    c = g.points.mean(0)
    W = task_wrenches(_lift(o))
    W2 = P.wrench6(W, c)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t1 = task_torques(g, W, H, ik)
        t2 = task_torques(g2, W2, H, ik2)
    assert t1.status == t2.status
    _close(t2.torques, t1.torques, tol)
    c1, c2 = check_task(g, _lift(o), H, ik), check_task(g2, Task(
        mass=0.2, com=np.r_[P.point(o.centroid), 0.0], accel=(0.0, 0.0, 1.0),
        box=_lift(o).box), H, ik2)
    # the box's corners in the moved frame are different wrenches; compare the weight's
    assert c1.held[0] == c2.held[0]
    assert c2.margins[0] == pytest.approx(c1.margins[0], abs=tol * 10)
    d1 = go.distribute_forces(g, W[0, [0, 1, 5]] + [0.5, -1.0, 0.01], hand=H, ik=ik)
    d2 = go.distribute_forces(g2, P.wrench(W[0, [0, 1, 5]] + [0.5, -1.0, 0.01], c), hand=H,
                              ik=ik2)
    assert d1.feasible == d2.feasible
    _close(d2.torques, d1.torques, tol)


def test_torques_far_reproducer():
    """The commanded torques of the triangle's lift were [0.2954 0.3323 0.1268] at the
    origin, [0.3080 0.3198 0.1231] at 10 km and [0.2390 0.2695 0.1453] at 100 km."""
    o, g, ik = _triangle()
    W = task_wrenches(go.forces.DEFAULT_TASK, o)
    ref = task_torques(g, W, H, ik).torques
    # (0.1268014 before the torque problems were solved to a gap of 1e-12: their argmin is
    # accurate to about the square root of the gap)
    # (the same configuration as [0.2954 0.3323 0.1268], relabelled: solve_ik's order of the
    # hand's cyclically symmetric solutions is canonical now, labelling (0, 1, 2) first)
    np.testing.assert_allclose(ref, [0.1268003, 0.2954319, 0.3322776], atol=2e-7)
    for t in (1e4, 1e5, 1e7):
        o2 = go.as_object(np.asarray(o.exterior) + [t, t / 2])
        g2 = go.select_grasp(o2, mu=0.5)
        ik2 = go.solve_ik(H, g2, obj=o2)[0]
        tt = task_torques(g2, task_wrenches(go.forces.DEFAULT_TASK, o2), H, ik2)
        np.testing.assert_allclose(tt.torques, ref, atol=rel_tol(t, 0.03) * 0.4)


@FEWER
@given(theta=angles, angle=angles, log_t=reach)
def test_withstand_any_placement(theta, angle, log_t):
    o, g, ik = _triangle()
    P = Placed(theta, angle, log_t)
    o2, g2, ik2 = _moved_ik(P)
    c = g.points.mean(0)
    tol = rel_tol(P.offset, 0.03)
    rng = np.random.default_rng(0)
    D = rng.standard_normal((12, 3)) * [1.0, 1.0, 0.03]
    D = D - np.c_[0 * D[:, :2], -cross2(c, D[:, :2])]  # directions about the grasp, then origin
    s1 = go.max_wrench_scale(g, D, hand=H, ik=ik)
    D2 = P.wrench(D, c)
    s2 = go.max_wrench_scale(g2, D2, hand=H, ik=ik2)
    np.testing.assert_allclose(s2, s1, rtol=tol * 10)
    # wrenches 10 % inside and outside the set along each direction
    Wt = np.r_[0.9 * s1[:, None] * D, 1.1 * s1[:, None] * D]
    expect = np.r_[np.ones(12, bool), np.zeros(12, bool)]
    Wt2 = P.wrench(Wt, c)
    for method in ("lp", "set"):
        assert (go.withstands(g2, Wt2, hand=H, ik=ik2, method=method) == expect).all()
    t1 = max_wrench_scale_touching(o, g, H, ik, D)
    t2 = max_wrench_scale_touching(o2, g2, H, ik2, D2)
    np.testing.assert_allclose(t2, t1, rtol=tol * 10)
    S1, S2 = go.wrench_set(g, hand=H, ik=ik), go.wrench_set(g2, hand=H, ik=ik2)
    assert (S2.contains(Wt2) == expect).all() and (S1.contains(Wt) == expect).all()
    np.testing.assert_allclose(S2.max_scale(D2), s1, rtol=tol * 10)
    assert S2.volume == pytest.approx(S1.volume * (S1.length / S2.length), rel=tol * 100)


@FEW
@given(theta=angles, angle=angles, log_t=far, lam=units)
def test_withstand_no_hand_any_placement(theta, angle, log_t, lam):
    _, g, _ = _triangle()
    P = Placed(theta, angle, log_t, lam)
    assume(P.representable(0.03))
    c = g.points.mean(0)
    tol = rel_tol(P.offset, lam * 0.03)
    D = np.random.default_rng(1).standard_normal((10, 3)) * [1.0, 1.0, 0.03]
    s1 = go.max_wrench_scale(g, D, f_max=20.0)
    g2, D2 = P.grasp(g), P.wrench(D, c)
    np.testing.assert_allclose(go.max_wrench_scale(g2, D2, f_max=20.0), s1, rtol=tol * 10)
    expect = np.r_[np.ones(10, bool), np.zeros(10, bool)]
    W2 = P.wrench(np.r_[0.9 * s1[:, None] * D, 1.1 * s1[:, None] * D], c)
    assert (go.withstands(g2, W2, f_max=20.0, method="lp") == expect).all()
    S2 = go.wrench_set(g2, f_max=20.0)
    assert (S2.contains(W2) == expect).all()
    np.testing.assert_allclose(S2.max_scale(D2), s1, rtol=tol * 10)


def test_planar_task_any_rotation():
    """check_task's planar route (gravity in the grasp plane, turned with the object)."""
    o, g, ik = _triangle()
    for theta, log_t in ((0.8, 4.0), (2.5, 6.0)):
        P = Placed(theta, 0.3, log_t)
        _, g2, ik2 = _moved_ik(P)
        t1 = Task(mass=0.3, com=np.r_[o.centroid, 0.0], gravity=(0.3, -1.0, 0.0))
        R3 = np.eye(3)
        R3[:2, :2] = P.R
        t2 = Task(mass=0.3, com=np.r_[P.point(o.centroid), 0.0],
                  gravity=R3 @ np.array([0.3, -1.0, 0.0]))
        c1, c2 = check_task(g, t1, H, ik), check_task(g2, t2, H, ik2)
        assert not c1.spatial and not c2.spatial and c1.held[0] == c2.held[0]
        assert c2.margins[0] == pytest.approx(c1.margins[0], abs=10 * rel_tol(P.offset, 0.03))


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(theta=angles, angle=angles, log_t=st.floats(-3.0, 6.0))
def test_robust_capacity_any_placement(theta, angle, log_t):
    o, g, ik = _triangle()
    P = Placed(theta, angle, log_t)
    o2, g2, ik2 = _moved_ik(P)
    c = g.points.mean(0)
    L = g.torque_scale
    D = np.array([[1, 0, 0], [0, -1, 0], [0, 0, L], [0, 0, -L]], dtype=float)
    D = D + np.c_[np.zeros((4, 2)), cross2(c, D[:, :2])]
    r1 = robust_capacity(o, g, H, ik, D)
    r2 = robust_capacity(o2, g2, H, ik2, P.wrench(D, c))
    tol = rel_tol(P.offset, 0.03)
    np.testing.assert_allclose(r2.nominal, r1.nominal, rtol=tol * 10)
    # the perturbed grasps land on the boundary by a walk of millimetres: 1e-6 relative
    np.testing.assert_allclose(r2.worst, r1.worst, rtol=1e-5 + tol * 10)


# --------------------------------------------------------------- 3-D
def test_box_squeeze_3d_far_reproducer():
    """The locally prismatic squeeze of a box's lift was 11.24 N at the origin and 9.49 N
    (OPTIMAL_INACCURATE) at 10 km."""
    box = np.array([[0, 0], [0.08, 0], [0.08, 0.05], [0, 0.05]])
    ref = None
    for t in (0.0, 1e4, 1e5, 1e7):
        o = go.as_object(box + [t, t])
        g = go.select_grasp(o, mu=0.5)
        d = distribute_forces_3d(g, task_wrenches(go.forces.DEFAULT_TASK, o)[0])
        assert d.status is go.solvers.Status.OPTIMAL
        ref = d.squeeze if ref is None else ref
        assert d.squeeze == pytest.approx(ref, rel=rel_tol(t, 0.05))


@FEW
@given(theta=angles, angle=angles, log_t=far, lam=units)
def test_distribute_forces_3d_any_placement(theta, angle, log_t, lam):
    _, g, _ = _triangle()
    P = Placed(theta, angle, log_t, lam)
    assume(P.representable(0.03))
    w = np.array([0.2, -0.4, -2.0, 0.01, -0.02, 0.003])
    c = g.points.mean(0)
    ref = distribute_forces_3d(g, w, f_max=40.0)
    d = distribute_forces_3d(P.grasp(g), P.wrench6(w, c), f_max=40.0)
    R3 = np.eye(3)
    R3[:2, :2] = P.R
    assert d.feasible == ref.feasible
    # the least squeeze is unique, its forces need not be
    assert d.squeeze == pytest.approx(ref.squeeze, rel=3 * rel_tol(P.offset, lam * 0.03))


@FEW
@given(theta=angles, angle=angles, log_t=far, lam=units)
def test_check_task_no_hand_any_placement(theta, angle, log_t, lam):
    """The lift (weight along the tubes: the 3-D analysis) and an in-plane push, about
    the object origin from the task's centre of mass, wherever the object is."""
    o, g, _ = _triangle()
    P = Placed(theta, angle, log_t, lam)
    assume(P.representable(0.03))
    R3 = np.eye(3)
    R3[:2, :2] = P.R
    com = np.r_[o.centroid, 0.0]
    for grav in ((0.0, 0.0, -1.0), (0.4, -1.0, 0.0)):
        t1 = Task(mass=0.2, com=com, gravity=grav, accel=(0.0, 0.0, 0.5))
        t2 = Task(mass=0.2, com=np.r_[P.point(com[:2]), 0.0], gravity=R3 @ np.array(grav),
                  accel=(0.0, 0.0, 0.5))
        c1 = check_task(g, t1, f_max=20.0)
        c2 = check_task(P.grasp(g), t2, f_max=20.0)
        assert c1.spatial == c2.spatial and (c1.held == c2.held).all()
        assert c2.margins[0] == pytest.approx(c1.margins[0],
                                              abs=10 * rel_tol(P.offset, lam * 0.03) * 20.0)


def _rotation3(a, b, c) -> np.ndarray:
    """A rotation from three angles (z, y, z), rad."""
    def rz(t):
        return np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])

    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    return rz(a) @ ry @ rz(c)


BOX_P = np.array([[0.0, 0.025, 0.01], [0.08, 0.01, 0.0], [0.08, 0.04, 0.015]])
BOX_N = np.array([[1.0, 0, 0], [-1.0, 0, 0], [-1.0, 0, 0]])
BOX_C = np.array([0.04, 0.025, 0.005])
W6 = np.array([0.1, 0.2, -2.16, 0.004, -0.01, 0.002])  # about BOX_C (N, N m)


@FEW
@given(a=angles, b=st.floats(0.0, np.pi), c=angles, angle=angles, log_t=far, lam=units)
def test_6d_any_placement(a, b, c, angle, log_t, lam):
    R = _rotation3(a, b, c)
    t = 10.0 ** log_t * np.array([np.cos(angle), np.sin(angle), 0.3])
    assume(lam * 0.08 >= 256 * np.spacing(float(np.abs(t).max()) + lam))
    g1 = Grasp3D(BOX_P, BOX_N, mu=0.5)
    g2 = Grasp3D(lam * BOX_P @ R.T + t, BOX_N @ R.T, mu=0.5)
    q = lam * BOX_C @ R.T + t
    w1 = np.r_[W6[:3], W6[3:] + np.cross(BOX_C, W6[:3])]
    w2 = np.r_[R @ W6[:3], lam * R @ W6[3:] + np.cross(q, R @ W6[:3])]
    tol = rel_tol(float(np.linalg.norm(t)), lam * 0.08)
    s1, s2 = distribute_forces_6d(g1, w1, f_max=40.0), distribute_forces_6d(g2, w2, f_max=40.0)
    assert s1.feasible == s2.feasible
    assert s2.objective == pytest.approx(s1.objective, rel=3 * tol)
    d1 = np.array([w1, -w1])
    d2 = np.array([w2, -w2])
    m1 = max_wrench_scale_6d(g1, d1, f_max=40.0)
    m2 = max_wrench_scale_6d(g2, d2, f_max=40.0)
    np.testing.assert_allclose(m2, m1, rtol=tol * 10)
    inside = np.array([0.9 * m1[0] * w1, 1.1 * m1[0] * w1])
    inside2 = np.array([0.9 * m1[0] * w2, 1.1 * m1[0] * w2])
    assert (withstands_6d(g1, inside, f_max=40.0) == [True, False]).all()
    assert (withstands_6d(g2, inside2, f_max=40.0) == [True, False]).all()
    k1 = check_task_6d(g1, Task(mass=0.2, com=BOX_C), f_max=40.0)
    k2 = check_task_6d(g2, Task(mass=0.2, com=q, gravity=R @ [0, 0, -1.0]), f_max=40.0)
    assert k1.stable == k2.stable
    assert k2.margins[0] == pytest.approx(k1.margins[0], abs=tol * 40.0)


# --------------------------------------------------------------- the pipeline
L_SHAPE = go.as_object("problems/objects/L_shape.json")


def _sorted_torques(r) -> np.ndarray:
    # a symmetric object's mirror configurations are equivalent: compare |torques| sorted
    return np.sort(np.abs(np.asarray(r.forces["torques"], dtype=float)))


def test_pipeline_L_far_reproducer():
    """A 7 cm L turned and moved 1 km: clarabel reached its iteration limit on the
    locally prismatic force problem and run_pipeline raised SolverError."""
    V = np.asarray(L_SHAPE.exterior) * 7 / 6
    ref = go.run_pipeline(go.as_object(V))
    P = Placed(2.57107400134529, 5.200608776207033, 3.0)
    r = go.run_pipeline(go.as_object(P.point(V)))
    assert r.success and ref.success
    np.testing.assert_allclose(_sorted_torques(r), _sorted_torques(ref), atol=1e-6)


def test_pipeline_L_plateau_reproducer():
    """The bundled L turned 1.4777 rad and moved (3191793.17, -5901706.07) m: the SLP of
    local_circles (then in mic/exact.py) stopped part-way along an arm's plateau (its
    rounded edges are not exactly parallel there), the arm's end circle was never
    tried, and run_pipeline failed where the untouched L succeeds."""
    from graspopt.mic.local import local_circles

    P = Placed(1.4777, 0.0, 0.0)
    P.t = np.array([3191793.17, -5901706.07])
    moved = P.object(L_SHAPE)
    back = sorted(np.round((c.center - P.t) @ P.R, 6).tolist() for c in local_circles(moved))
    assert back == [[0.015, 0.045], [0.017574, 0.017574], [0.045, 0.015]]
    assert go.run_pipeline(moved).success  # as the untouched L (pipeline_outcomes.md)


_PLATEAU_OBJECTS = {n: go.as_object(f"problems/objects/{n}.json")
                    for n in ("L_shape", "C_shape", "cross")}


@functools.cache
def _local_circles_ref(name: str):
    from graspopt.mic.local import local_circles

    return [(c.radius, c.center) for c in local_circles(_PLATEAU_OBJECTS[name])]


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(sorted(_PLATEAU_OBJECTS)), theta=angles, angle=angles,
       log_t=reach)
def test_local_circles_any_placement(name, theta, angle, log_t):
    """The pipeline's candidate circles are geometric points: the same circles (radius
    and centre, moved back) wherever the object is and however it is turned, plateau
    ends (arms of width 3 cm) included."""
    from graspopt.mic.local import local_circles

    o, P = _PLATEAU_OBJECTS[name], Placed(theta, angle, log_t)
    L = float(np.ptp(o.exterior, axis=0).max())
    tol = max(rel_tol(P.offset, L), 1e-7) * L
    got = local_circles(P.object(o))
    ref = _local_circles_ref(name)
    assert len(got) == len(ref)
    for c in got:  # each moved circle is one of the untouched ones, radius and centre
        back = (c.center - P.t) @ P.R
        d = [np.hypot(*(back - q)) for _, q in ref]
        j = int(np.argmin(d))
        assert d[j] <= tol and abs(c.radius - ref[j][0]) <= tol


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(theta=angles, angle=angles, log_t=st.floats(-3.0, 7.0))
def test_pipeline_any_placement(theta, angle, log_t):
    o, _, _ = _triangle()
    P = Placed(theta, angle, log_t)
    ref, r = go.run_pipeline(o), go.run_pipeline(P.object(o))
    assert r.success == ref.success and r.failed_stage == ref.failed_stage
    np.testing.assert_allclose(_sorted_torques(r), _sorted_torques(ref),
                               atol=rel_tol(P.offset, 0.03))
