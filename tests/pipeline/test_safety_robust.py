"""The pipeline's torques with margin, its robust choice across candidates, the default
task's centre of mass and the pre-grasp configuration it reports."""

from __future__ import annotations

import functools
import itertools
import warnings

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import PhysicsWarning
from graspopt.forces import Limits, load_task, task_wrenches
from graspopt.pipeline import stages
from graspopt.pipeline.candidates import couples, mic_grasp

from ..forces.test_torques import _holds

TRI = "problems/objects/triangle_345.json"
TASK = "problems/tasks/lift_300g.json"
H = go.MDH.thesis()


@functools.cache
def _run(**kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        return go.run_pipeline(TRI, task=TASK, **kw)


def test_the_reported_torques_hold_the_safety_factor():
    r = _run()
    f = r.forces
    assert f["safety"] == 2.0 and f["achieved_safety"] == 2.0 and f["torque_status"] == "achieved"
    task, _ = load_task(TASK)
    W = task_wrenches(task)
    tau = np.asarray(f["torques"])
    # an independent check: the fixed torques keep 2x every task wrench in the cones
    assert _holds(r.state.grasp, r.state.ik, tau, W, 2.0)
    base = np.asarray(f["baseline"]["torques"])
    assert not _holds(r.state.grasp, r.state.ik, base, W, 2.0)
    assert np.all(np.abs(tau) <= H.torque_limit + 1e-9)
    # safety=None: the baseline's torques, as before
    r0 = _run(safety=None)
    np.testing.assert_allclose(r0.forces["torques"], base, atol=1e-9)
    assert "achieved_safety" not in r0.forces


def test_an_unreachable_factor_is_reported_and_flagged():
    with pytest.warns(PhysicsWarning, match="largest factor"):
        r = go.run_pipeline(TRI, task=TASK, safety=500.0)
    assert r.success and r.forces["torque_status"] == "reduced"
    assert 1.0 <= r.forces["achieved_safety"] < 500.0
    assert any("joint torques" in f for f in r.physics["flags"])
    task, _ = load_task(TASK)
    assert _holds(r.state.grasp, r.state.ik, np.asarray(r.forces["torques"]),
                  task_wrenches(task), r.forces["achieved_safety"] * (1 - 1e-4))


def _fragile_first(s):
    """A candidate with no robust margin (closure by couples, contacts 14 mm apart on the
    triangle: quality 0 under the perturbations), then the MIC grasp."""
    yield from itertools.islice(couples(s), 1)
    yield from mic_grasp(s)


def test_robust_picks_the_candidate_with_the_best_robust_quality():
    plain = _run(generators=(_fragile_first,), clean_search=0)
    assert plain.grasp["construction"].startswith("closure by couples")
    # the fragile candidate is flagged (near a mechanism): by default the search goes on
    # to the first candidate that passes unflagged
    assert plain.physics["flags"]
    default = _run(generators=(_fragile_first,))
    assert default.grasp["construction"] == "mic_inseparable" and not default.physics["flags"]
    rank = [a for a in default.attempts if a.stage == "rank"]
    assert len(rank) == 1 and "passed unflagged" in rank[0].description
    r = _run(generators=(_fragile_first,), robust=True)
    passed = [a for a in r.attempts if a.stage == "analyse" and a.success]
    assert len(passed) == 2 and all(a.quality is not None for a in passed)
    q = [a.quality for a in passed]
    assert q[0] < q[1]  # the first is the fragile one
    assert r.grasp["construction"] == "mic_inseparable"
    assert r.physics["robust"]["quality"] == pytest.approx(max(q))
    rank = [a for a in r.attempts if a.stage == "rank"]
    assert len(rank) == 1 and "candidate 2 of 2" in rank[0].description
    # the report still round-trips with the qualities
    again = go.GraspReport.from_dict(r.to_dict())
    assert [a.quality for a in again.attempts] == [a.quality for a in r.attempts]
    # robust_candidates=1: the first passing candidate, as without robust
    one = _run(generators=(_fragile_first,), robust=True, robust_candidates=1, clean_search=0)
    assert one.grasp["construction"].startswith("closure by couples")


def test_default_task_com_is_the_objects_centroid():
    o = go.as_object(TRI)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        r = go.run_pipeline(o)
    np.testing.assert_allclose(r.task["com"], [*o.centroid, 0.0], atol=1e-12)
    # triangle (0,0), (0.08,0), (0,0.06): centroid (0.08/3, 0.02), not the origin
    np.testing.assert_allclose(o.centroid, [0.08 / 3, 0.02], atol=1e-12)
    # a task file's explicit com stays
    assert _run().task["com"] == [0.0, 0.0, 0.0]


def test_pregrasp_is_the_paths_end(monkeypatch):
    r = _run()
    np.testing.assert_array_equal(r.path["pregrasp"], r.path["waypoints"][-1])
    # a pre-grasp IK answer 2 pi off the joint range: the report gives the wrapped angles,
    # the path's end, not the raw ones
    raw = stages.pregrasp
    monkeypatch.setattr(stages, "pregrasp", lambda *a: raw(*a) - 2 * np.pi)
    ctx = stages.Context(r.context.obj, H, load_task(TASK)[0], Limits(None, None, None, None),
                         None, np.full(3, 1.2))
    st, why = stages.PlanPath()(ctx, r.state)
    assert not why
    np.testing.assert_array_equal(st.pregrasp, st.path.waypoints[-1])
    assert np.all(H.in_range(st.pregrasp)) and np.all(st.pregrasp > 0)


def test_cli_safety_default_is_the_librarys():
    from graspopt.cli import GRASP_SAFETY
    from graspopt.forces import DEFAULT_SAFETY

    assert GRASP_SAFETY == DEFAULT_SAFETY


def _normal_forces(g, ik, tau, W, s):
    """Normal force (N) at each contact, unloaded and under s times each wrench (rows)."""
    from ..forces.test_torques import _forces_at

    out = []
    for w in [np.zeros(6)] + [s * np.asarray(w) for w in W]:
        f = _forces_at(g, ik, tau, w)
        out.append(np.einsum("kj,kj->k", f[:, :2], g.normals))
    return np.array(out)


def test_every_fingertip_presses_under_the_commanded_torques():
    """The square's lift: the minimum-norm torques left the third fingertip at 0 N (in
    MuJoCo the object pitched about the line through the other two); the pipeline keeps
    every contact at PRESS_MIN or more, unloaded and under twice every task wrench."""
    from graspopt.pipeline import DEFAULT_TASK

    o = go.as_object("problems/objects/square.json")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        r = go.run_pipeline(o)
    g, ik, tau = r.state.grasp, r.state.ik, np.asarray(r.forces["torques"])
    W = task_wrenches(DEFAULT_TASK.at(o))
    fn = _normal_forces(g, ik, tau, W, r.forces["achieved_safety"])
    assert r.forces["torque_status"] == "achieved"
    assert fn.min() >= stages.PRESS_MIN - 1e-6, fn
    assert _holds(g, ik, tau, W, 2.0)
    # without the floor (the task's own f_min wins): a contact the load does not need
    # is left at (about) zero
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        r0 = go.run_pipeline(o, task={"mass": DEFAULT_TASK.mass, "accel": DEFAULT_TASK.accel,
                                      "com": None, "limits": {"f_min": 0.0}})
    assert np.allclose(r0.state.grasp.points, g.points)  # the same grasp, only f_min
    tau0 = np.asarray(r0.forces["torques"])
    assert _normal_forces(r0.state.grasp, r0.state.ik, tau0, W, 2.0).min() < 1e-3
