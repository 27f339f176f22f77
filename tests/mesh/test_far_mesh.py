"""The mesh route's 6-D forces the same wherever the mesh is (issue 31): the
equilibrium rows were written about the mesh origin, and 1e5 m out a prism's minimum
squeeze fell from 10.85 to 9.38 N with the solver reporting success."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.forces import Task
from graspopt.forces.stability3d import (
    check_task_6d,
    distribute_forces_6d,
    max_wrench_scale_6d,
    withstands_6d,
)
from tests.mesh.shapes import prism

V0, F0 = prism([[0, 0], [0.08, 0], [0.01, 0.06]], 0.12, -0.06)
#: Tolerance of the far answers relative to the origin's (measured: 1e-9).
RTOL = 1e-6


def _grasp(off):
    t = np.array([off, -0.5 * off, 0.3 * off])
    m = go.as_mesh((V0 + t, F0), name="prism")
    task = Task(mass=0.2, com=tuple(t), gravity=(0, 0, -1), accel=(0, 0, 1))
    r = go.grasp_mesh(m, task=task, directions=[[0, 0, 1]], max_planes=2)
    assert r.success, r.summary()
    return r, t


@pytest.fixture(scope="module")
def origin_grasp():
    return _grasp(0.0)


def test_squeeze_margins_and_capacity_the_same_1e5_m_out(origin_grasp):
    r0, _ = origin_grasp
    r1, t = _grasp(1e5)
    np.testing.assert_allclose(r1.contacts.grasp.points - t, r0.contacts.grasp.points,
                               atol=1e-9)
    # (the 2-D pipeline may pick another IK solution far out, so the torques and task
    # margins of the two reports can differ; the minimum squeeze does not here)
    assert r1.forces.objective == pytest.approx(r0.forces.objective, rel=RTOL)
    # the same grasp and axes, only moved: task margins, forces and capacity
    g0, a0 = r0.contacts.grasp, r0.contacts.axes
    g1 = type(g0)(g0.points + t, g0.normals, mu=g0.mu)
    a1 = type(a0)(**{**a0.__dict__, "points": a0.points + t})
    w0 = np.r_[0.0, 0.0, -1.0, np.cross(g0.points.mean(0), [0.0, 0.0, -1.0])]
    w1 = np.r_[0.0, 0.0, -1.0, np.cross(g0.points.mean(0) + t, [0.0, 0.0, -1.0])]
    s0 = max_wrench_scale_6d(g0, w0[None], a0)[0]
    s1 = max_wrench_scale_6d(g1, w1[None], a1)[0]
    assert s1 == pytest.approx(s0, rel=RTOL)
    task0 = Task(mass=0.2, com=tuple(g0.points.mean(0)), gravity=(0, 0, -1),
                 accel=(0, 0, 1))
    task1 = Task(mass=0.2, com=tuple(g0.points.mean(0) + t), gravity=(0, 0, -1),
                 accel=(0, 0, 1))
    np.testing.assert_allclose(check_task_6d(g1, task1, a1).margins,
                               check_task_6d(g0, task0, a0).margins, rtol=RTOL, atol=RTOL)
    assert withstands_6d(g1, [2 * w1, 1e3 * w1], a1).tolist() == \
        withstands_6d(g0, [2 * w0, 1e3 * w0], a0).tolist() == [True, False]
    f0 = distribute_forces_6d(g0, 2 * w0, a0)
    f1 = distribute_forces_6d(g1, 2 * w1, a1)
    np.testing.assert_allclose(f1.forces, f0.forces, rtol=RTOL, atol=RTOL)
    np.testing.assert_allclose(f1.torques, f0.torques, rtol=RTOL, atol=RTOL)


@pytest.mark.parametrize("w", ["abc", [["a"] * 6], [1.0] * 5, [np.nan] * 6, [1j] * 6])
def test_6d_wrenches_through_the_normaliser(w, origin_grasp):
    r, _ = origin_grasp
    g, a = r.contacts.grasp, r.contacts.axes
    with pytest.raises(go.InvalidInputError, match="wrench"):
        distribute_forces_6d(g, w, a)
    with pytest.raises(go.InvalidInputError, match="wrench"):
        withstands_6d(g, w, a)
