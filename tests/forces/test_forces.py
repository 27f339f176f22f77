"""Force distribution: the thesis solve by hand, optimal formulations, backends, tasks."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import graspopt as go
from graspopt.forces import (
    Task,
    build_force_problem,
    check_task,
    distribute_forces_prismatic,
    force_model,
    prism_inertia,
    task_wrenches,
    thesis_matrix,
    thesis_solve_batch,
)
from graspopt.solvers import Status

from ..conftest import library

H = go.MDH.thesis()


def circle_grasp(mu=0.5):
    ang = np.deg2rad([90.0, 210.0, 330.0])
    p = 0.03 * np.c_[np.cos(ang), np.sin(ang)]
    return go.Grasp(p, -p, mu=mu)


def test_thesis_solve_by_hand():
    """Contacts at 90, 210, 330 deg on a circle, weight W down through the centre:
    pure normal forces (M - 2W)/3 at the top and (M + W)/3 at the bottom two."""
    g = circle_grasp()
    W, M = 2.0, 12.0
    f = thesis_solve_batch(thesis_matrix(g), np.array([0.0, -W, 0.0]), M)
    fn = (f * g.normals).sum(1)
    ft = (f * g.tangents).sum(1)
    np.testing.assert_allclose(fn, [(M - 2 * W) / 3, (M + W) / 3, (M + W) / 3], atol=1e-12)
    np.testing.assert_allclose(ft, 0.0, atol=1e-12)


def _unit(a):
    return np.c_[np.cos(a), np.sin(a)]


@settings(max_examples=30, deadline=None)
@given(r=arrays(float, 3, elements=st.floats(0.005, 0.06)),
       spread=arrays(float, 3, elements=st.floats(-0.8, 0.8)),
       tilt=arrays(float, 3, elements=st.floats(-0.3, 0.3)),
       turn=st.floats(0.0, 2 * np.pi),
       w=st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-0.05, 0.05)),
       M=st.floats(1.0, 30.0))
def test_thesis_satisfies_its_own_equations(r, spread, tilt, turn, w, M):
    # contacts around the centre, roughly a third of a turn apart, with roughly inward
    # unit normals (turned by up to 0.3 rad) built from angles: no draw has a zero normal
    # or coincident contacts for an assume to throw away (filtering those failed
    # hypothesis's filter_too_much health check under its derandomised draws)
    ang = turn + 2 * np.pi * np.arange(3) / 3 + spread
    p = r[:, None] * _unit(ang)
    g = go.Grasp(p, _unit(ang + np.pi + tilt), mu=0.5)
    A = thesis_matrix(g)
    assume(abs(np.linalg.det(A)) > 1e-6 * np.abs(A).max() ** 6)
    f = thesis_solve_batch(A, np.asarray(w), M)
    scale = 1 + np.abs(f).max()
    np.testing.assert_allclose(f.sum(0), -np.asarray(w[:2]), atol=1e-9 * scale)
    np.testing.assert_allclose(g.moments(f).sum(), -w[2], atol=1e-9 * scale)
    tang = ((f * g.tangents).sum(1)[:, None] * g.tangents).sum(0)
    np.testing.assert_allclose(tang, 0.0, atol=1e-9 * scale)
    assert (f * g.normals).sum() == pytest.approx(M)


def test_thesis_batch_matches_single():
    g = circle_grasp()
    A = thesis_matrix(g)
    w = np.random.default_rng(1).normal(size=(100, 3))
    M = np.linspace(5, 20, 100)
    fb = thesis_solve_batch(A, w, M)
    for i in (0, 50, 99):
        np.testing.assert_allclose(fb[i], thesis_solve_batch(A, w[i], M[i]), atol=1e-12)


@functools.cache
def _configured(name):
    obj = go.as_object(f"problems/objects/{name}.json")
    g = go.select_grasp(obj)
    sols = go.solve_ik(H, g, obj=obj)
    return g, (sols[0] if sols else None)


# library objects whose MIC grasp has collision-free IK solutions
CONFIGURED = ["triangle_345", "regular_5gon", "regular_6gon", "square", "triangle_equilateral",
              "regular_8gon", "regular_12gon"]


@pytest.mark.parametrize("name", CONFIGURED)
@pytest.mark.parametrize("method", ["qp", "lp", "socp", "margin"])
def test_optimal_distributions_satisfy_every_constraint(name, method):
    g, ik = _configured(name)
    w = np.array([0.3, -1.962, 0.004])
    d = go.distribute_forces(g, w, hand=H, ik=ik, method=method)
    assert d.feasible
    np.testing.assert_allclose(d.forces.sum(0), -w[:2], atol=1e-9 * (1 + d.squeeze))
    m0 = g.points[:, 0] * d.forces[:, 1] - g.points[:, 1] * d.forces[:, 0]  # about (0, 0)
    np.testing.assert_allclose(m0.sum(), -w[2], atol=1e-9 * (1 + d.squeeze))
    tol = 1e-6 * (1 + d.squeeze)
    assert np.all(d.cone_margin >= -tol)
    assert np.all(np.abs(d.torques) <= H.torque_limit + 1e-6)
    np.testing.assert_allclose(d.torques, H.joint_torques(
        ik.theta, ik.alpha, d.forces[list(ik.labeling)] @ ik.rotation),
        atol=1e-9)


@pytest.mark.parametrize("method", ["qp", "lp", "socp", "margin"])
def test_backends_agree(method):
    g, ik = _configured("triangle_345")
    w = np.array([0.5, -3.0, 0.01])
    kind = build_force_problem(force_model(g, H, ik), w, method).problem.kind
    vals = {}
    for s in go.solvers.available_solvers(kind):
        d = go.distribute_forces(g, w, hand=H, ik=ik, method=method, solver=s)
        assert d.feasible, s
        vals[s] = d.objective
    ref = vals["clarabel"]
    for s, v in vals.items():
        assert v == pytest.approx(ref, abs=1e-6, rel=1e-6), s


def test_infeasible_is_a_result():
    g, ik = _configured("triangle_345")
    d = go.distribute_forces(g, [0, -500.0, 0], hand=H, ik=ik, method="lp")
    assert not d.feasible and d.status is Status.INFEASIBLE and d.forces is None
    m = go.distribute_forces(g, [0, -500.0, 0], hand=H, ik=ik, method="margin")
    assert not m.feasible and m.objective < 0 and "limited by" in m.message


def test_unbounded_margin_is_reported():
    g = circle_grasp()  # no hand, no f_max: the squeeze can grow for ever
    d = go.distribute_forces(g, [0, -1.0, 0], method="margin")
    assert d.status is Status.UNBOUNDED and not d.feasible and d.forces is None


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(CONFIGURED),
       w=st.tuples(st.floats(-12, 12), st.floats(-12, 12), st.floats(-0.15, 0.15)))
def test_optimum_never_worse_than_the_thesis(name, w):
    g, ik = _configured(name)
    t = go.distribute_forces(g, w, hand=H, ik=ik, method="thesis")
    o = go.distribute_forces(g, w, hand=H, ik=ik, method="lp")
    if t.feasible:  # the optimum exists wherever the thesis's forces do, and is lower
        assert o.feasible
        assert o.squeeze <= t.squeeze + 1e-6


def test_lifting_case_is_carried_by_friction():
    g, ik = _configured("triangle_345")
    t = Task(mass=0.2, com=(0.02, 0.02, 0.0))  # gravity along the tubes
    W = task_wrenches(t)
    d = distribute_forces_prismatic(g, W[0], hand=H, ik=ik)
    assert d.feasible
    assert d.forces[:, 2].sum() == pytest.approx(0.2 * 9.81, rel=1e-7)
    assert np.all(d.cone_margin >= -1e-7)
    soft = distribute_forces_prismatic(g, W[0], hand=H, ik=ik, soft_finger=True)
    assert soft.feasible and soft.objective <= d.objective + 1e-6
    heavy = distribute_forces_prismatic(g, task_wrenches(Task(mass=20.0))[0], hand=H, ik=ik)
    assert not heavy.feasible


def test_task_check_names_the_limiter():
    g, ik = _configured("triangle_345")
    ok = check_task(g, Task(mass=0.2, gravity=(0, -1, 0)), hand=H, ik=ik)
    assert ok.stable and not ok.spatial
    bad = check_task(g, Task(mass=30.0, gravity=(0, -1, 0)), hand=H, ik=ik)
    assert not bad.stable and ("torque" in bad.limiting[0] or "friction" in bad.limiting[0])
    box = Task(mass=0.1, gravity=(0, -1, 0), box=((-1, -1, 0, 0, 0, -0.01),
                                                  (1, 1, 0, 0, 0, 0.01)))
    assert len(task_wrenches(box)) == 1 + 64


def test_prism_inertia_of_a_box():
    I = prism_inertia(go.as_object([[0, 0], [0.1, 0], [0.1, 0.2], [0, 0.2]]), 0.05, 2.0)
    np.testing.assert_allclose(np.diag(I), 2.0 / 12 * np.array([0.2**2 + 0.05**2,
                                                                 0.1**2 + 0.05**2,
                                                                 0.1**2 + 0.2**2]))


def test_bad_input():
    g = circle_grasp()
    with pytest.raises(go.InvalidInputError, match="shape"):
        go.distribute_forces(g, [0, 1])
    with pytest.raises(go.InvalidInputError, match="method"):
        go.distribute_forces(g, [0, 1, 0], method="magic")
    with pytest.raises(go.InvalidInputError, match="both"):
        go.distribute_forces(g, [0, 1, 0], hand=H)
    with pytest.raises(go.InvalidInputError, match="f_min"):
        go.distribute_forces(g, [0, 1, 0], f_min=5, f_max=1)


@pytest.mark.parametrize(("name", "data", "path"), library(max_vertices=300),
                         ids=[n for n, _, _ in library(max_vertices=300)])
def test_library_equilibrium(name, data, path):
    g = go.select_grasp(path)
    d = go.distribute_forces(g, [0.1, -1.0, 0.002], method="qp")
    assert d.feasible
    np.testing.assert_allclose(d.forces.sum(0), [-0.1, 1.0], atol=1e-9)


def test_task_wrenches_rows_as_one_wrench_at_a_time():
    """``task_wrenches``: the base load, then base + each disturbance, then base + each box
    corner in ``itertools.product`` order, bit for bit as adding them one at a time (the
    reference below), over random tasks."""
    import itertools

    rng = np.random.default_rng(23)
    for _ in range(30):
        n_dist = int(rng.integers(0, 4))
        lo = rng.normal(size=6) * (rng.random(6) < 0.7)
        box = None if rng.random() < 0.3 else (lo, lo + np.abs(rng.normal(size=6)))
        task = go.forces.Task(mass=float(rng.uniform(0.05, 2)),
                              com=tuple(rng.normal(size=3) * 0.02), gravity=(0.0, 0.0, -1.0),
                              accel=tuple(rng.normal(size=3)),
                              disturbances=tuple(rng.normal(size=(n_dist, 6))), box=box)
        W = go.forces.task_wrenches(task)
        F = task.mass * (task.g * np.asarray(task.gravity) - np.asarray(task.accel))
        base = np.r_[F, np.cross(task.com, F)]
        ref = [base] + [base + np.asarray(d) for d in task.disturbances]
        if box is not None:
            ref += [base + np.array(c) for c in itertools.product(*zip(*task.box, strict=True))]
        np.testing.assert_array_equal(W, np.array(ref))
        assert W.dtype == np.float64 and W.shape == (len(ref), 6)
