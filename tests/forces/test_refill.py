"""``refill``: a prismatic force problem re-filled for another MDH configuration of the
same grasp is the problem a fresh build gives, entry for entry, and its torque rows are
the joint torques ``J_i . f`` the hand itself computes (an independent reference).
Families: bundled objects under random rigid motions and scales, every collision-free IK
configuration, both objectives and two sets of limits."""

import warnings
from pathlib import Path

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import InvalidInputError
from graspopt.forces.model import force_model
from graspopt.forces.problem import refill
from graspopt.forces.spatial import build_prismatic_problem
from graspopt.pipeline import Stages

from ..families import moved_objects

ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "problems/tasks/lift_300g.json"
W = np.array([0.0, 0.0, -2.943, 0.0, 0.0, 0.0])


def _no_path(ctx, state):
    return state, ""


@pytest.fixture(scope="module")
def grasps():
    """(grasp, IK solutions) of a few objects, each turned, moved and scaled at random."""
    out = []
    for obj in moved_objects(30):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = go.run_pipeline(obj, task=TASK, stages=Stages(plan=_no_path))
        if r.state is not None and len(r.state.ik_solutions) > 1:
            out.append((r.state.grasp, list(r.state.ik_solutions)))
    assert len(out) >= 3
    return out


def _same(a, b):
    assert a.A.shape == b.A.shape
    np.testing.assert_array_equal(a.A.indptr, b.A.indptr)
    np.testing.assert_array_equal(a.A.indices, b.A.indices)
    np.testing.assert_array_equal(a.A.data, b.A.data)
    np.testing.assert_array_equal(a.b, b.b)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.cones == b.cones and a.blocks == b.blocks


@pytest.mark.parametrize("objective", ["squeeze", "margin"])
@pytest.mark.parametrize("lim", [{}, {"f_max": 9.0, "tau_max": 0.4, "mu": 0.6}])
def test_refill_is_a_fresh_build(grasps, objective, lim):
    H = go.MDH()
    rng = np.random.default_rng(4)
    for g, sols in grasps:
        first = build_prismatic_problem(g, W, H, sols[0], objective=objective, **lim)
        for s in sols:
            fresh = build_prismatic_problem(g, W, H, s, objective=objective, **lim)
            fp = refill(first, force_model(g, H, s, **lim))
            _same(fp.problem, fresh.problem)
            assert fp.model.ik is s and fp.method == fresh.method
            # the torque rows against the hand's own joint torques, J_i . f (palm frame)
            x = rng.normal(size=len(fp.problem.q))
            c = x[: 3 * g.k].reshape(g.k, 3)
            f_obj = c[:, :1] * g.normals + c[:, 1:2] * g.tangents  # in-plane force
            f_palm = (s.rotation.T @ f_obj[list(s.labeling)].T).T
            tau = H.joint_torques(s.theta, s.alpha, f_palm)
            rows = fp.problem.A[fp.problem.rows("torque")] @ x
            if objective == "margin":
                rows = rows - x[-1] * H.crank_length
            np.testing.assert_allclose(np.abs(rows[:3]), np.abs(tau), rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(rows[3:], -rows[:3], rtol=1e-12, atol=1e-12)
        d_new = refill(first, force_model(g, H, sols[-1], **lim))
        d_old = build_prismatic_problem(g, W, H, sols[-1], objective=objective, **lim)
        a, b = (fp.read(fp.prepare().solve()) for fp in (d_new, d_old))
        assert a.feasible == b.feasible and a.message == b.message
        np.testing.assert_array_equal(a.forces, b.forces)


def test_refill_refuses_another_grasp_or_limits(grasps):
    H = go.MDH()
    (g, sols), (g2, sols2) = grasps[0], grasps[1]
    first = build_prismatic_problem(g, W, H, sols[0])
    with pytest.raises(InvalidInputError, match="refill"):
        refill(first, force_model(g2, H, sols2[0]))
    with pytest.raises(InvalidInputError, match="refill"):
        refill(first, force_model(g, H, sols[1], f_max=3.0))
    with pytest.raises(InvalidInputError, match="refill"):
        refill(build_prismatic_problem(g, W), force_model(g))


def test_refill_with_a_zero_torque_entry_converts_afresh(grasps):
    """A configuration whose torque map has a zero where the first had none (the sparse
    pattern changes): the matrix a fresh build of that model gives, all the same."""
    import dataclasses

    from graspopt.forces.problem import build

    H = go.MDH()
    g, sols = grasps[0]
    first = build_prismatic_problem(g, W, H, sols[0])
    for j in range(3):
        m = force_model(g, H, sols[1])
        T = m.T.copy()
        T[j, 2 * j] = 0.0
        m0 = dataclasses.replace(m, T=T)
        fresh = build(m0, W, dim=6, objective="squeeze", cone="soc", method=first.method)
        fp = refill(first, m0)
        _same(fp.problem, fresh.problem)
        np.testing.assert_array_equal(fp.problem.dense_A(), fresh.problem.dense_A())
