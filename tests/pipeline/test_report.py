"""The typed report: attributes, the JSON parts derived from them, a JSON-only record, and
the run's typed inputs (Context.limits, the task wrenches once, the search policy)."""

from __future__ import annotations

import functools
import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import graspopt as go
from graspopt.forces import Limits, load_task, task_wrenches
from graspopt.pipeline import (
    Context,
    ReportNotLiveError,
    RunResults,
    SearchPolicy,
    Stages,
    State,
    encode,
)
from graspopt.pipeline.report import PARTS, REPORT_FIELDS
from graspopt.pipeline.stages import ChooseTorques, PlanPath, RankByForces

ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "problems/tasks/lift_300g.json"
SQUARE = ROOT / "problems/objects/square.json"
HOLED = ROOT / "problems/objects/square_with_hole.json"


@functools.cache
def _square():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", go.errors.PhysicsWarning)
        return go.run_pipeline(SQUARE, task=TASK)


def test_readers_use_attributes():
    r = _square()
    assert r.success and isinstance(r.results, RunResults)
    assert isinstance(r.context, Context) and isinstance(r.state, State)
    assert r.context.obj.name == "square" and r.context.hand is not None
    st = r.state
    assert st.ik is not None and st.path is not None and st.grasp.k == 3
    assert isinstance(r.circle, go.mic.InscribedCircle)
    assert r.selected.info["construction"] == r.grasp["construction"]
    assert r.selected_closure.closed
    # the commanded forces are those of the torques chosen for the safety factor
    assert st.commanded_forces is st.torques.forces
    np.testing.assert_allclose(r.forces["torques"], st.torques.torques, atol=0)


def test_the_json_parts_are_views_of_the_typed_results():
    r = _square()
    st = r.state
    assert r.mic == encode(r.circle)
    assert r.grasp == encode(st.grasp) and r.closure == encode(st.closure)
    assert r.ik == {**encode(st.ik), "n_solutions": len(st.ik_solutions)}
    assert r.stability == encode(st.check)
    assert r.task == encode(r.context.task)
    assert r.path["waypoints"] == encode(st.path.waypoints)
    assert r.path["pregrasp"] == encode(st.pregrasp)
    assert r.forces["baseline"]["torques"] == encode(st.forces.torques)
    assert r.forces["torque_status"] == st.torques.status
    assert r.forces["achieved_safety"] == st.torques.achieved
    assert r.physics["flags"] == list(st.flags)
    # the same dict on every read (derived once)
    assert r.forces is r.forces
    assert list(r.to_dict()) == list(REPORT_FIELDS)


def test_a_failed_run_keeps_the_selection():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", go.errors.PhysicsWarning)
        r = go.run_pipeline(HOLED, task=TASK)
    assert not r.success and r.state is None
    assert r.grasp == encode(r.selected) and r.closure == encode(r.selected_closure)
    assert not (r.ik or r.forces or r.stability or r.path or r.physics)


def test_a_record_read_from_json_has_no_live_objects():
    r = _square()
    d = json.loads(r.to_json())
    again = go.GraspReport.from_dict(d)
    assert again.to_dict() == d
    assert again.results is None and again.summary() == r.summary()
    for name in ("context", "circle", "selected", "selected_closure", "state"):
        with pytest.raises(ReportNotLiveError, match="read back from JSON"):
            getattr(again, name)
    assert getattr(again, "state", None) is None  # an AttributeError too
    with pytest.raises(go.InvalidInputError, match="live objects"):
        go.plot.report_figure(again)
    # a record without physics (older) reads; an unknown or missing field is refused
    old = {k: v for k, v in d.items() if k != "physics"}
    assert go.GraspReport.from_dict(old).physics == {}
    with pytest.raises(go.InvalidInputError, match="unknown"):
        go.GraspReport.from_dict({**d, "extra": 1})
    with pytest.raises(go.InvalidInputError, match="missing"):
        go.GraspReport.from_dict({k: v for k, v in d.items() if k != "ik"})


def test_objects_still_works_with_a_deprecation_warning():
    r = _square()
    with pytest.warns(DeprecationWarning, match="attributes"):
        ob = r.objects
    st = r.state
    assert ob["object"] is r.context.obj and ob["hand"] is r.context.hand
    assert ob["mic_obj"] is r.circle and ob["state"] is st
    assert ob["grasp_obj"] is st.grasp and ob["ik_obj"] is st.ik
    assert ob["forces_obj"] is st.commanded_forces and ob["baseline_forces_obj"] is st.forces
    assert ob["torques_obj"] is st.torques and ob["check_obj"] is st.check
    assert ob["path_obj"] is st.path
    again = go.GraspReport.from_dict(r.to_dict())
    with pytest.warns(DeprecationWarning):
        assert again.objects == {}


def test_context_limits_are_typed_and_the_wrenches_computed_once():
    r = _square()
    ctx = r.context
    assert isinstance(ctx.limits, Limits)
    # lift_300g's limits give mu only: it chose the grasps; every bound is each call's default
    assert ctx.limits.keywords() == {}
    task, _ = load_task(TASK)
    np.testing.assert_array_equal(ctx.wrenches, task_wrenches(task.at(ctx.obj)))
    assert ctx.wrenches is ctx.wrenches and not ctx.wrenches.flags.writeable
    lim = Limits(None, f_min=1.0, f_max=None, tau_max=0.5)
    assert lim.keywords() == {"f_min": 1.0, "tau_max": 0.5}
    with pytest.warns(DeprecationWarning, match="Limits"):
        old = Context(ctx.obj, ctx.hand, ctx.task, {"f_max": 20.0}, None, ctx.start)
    assert isinstance(old.limits, Limits) and old.limits.keywords() == {"f_max": 20.0}


def test_the_callers_mu_beside_a_task_mu_keeps_the_tasks_for_the_analyses():
    """As before the typed limits: the caller's mu chooses the grasps, the task file's
    ``limits.mu`` stays the analyses' friction."""
    from graspopt.pipeline.run import _context

    ctx, mu = _context(SQUARE, TASK, None, 0.3, None, None)
    assert mu == 0.3 and ctx.limits.keywords() == {"mu": 0.5}
    ctx, mu = _context(SQUARE, TASK, None, None, None, None)
    assert mu == 0.5 and ctx.limits.keywords() == {}


def test_stage_options_build_the_default_stages():
    s = Stages.default("lp", "thesis", "euclidean", 0.002, robust=True, safety=3.0)
    assert s.analysis[1] == RankByForces("lp", robust=True)
    assert s.analysis[3] == ChooseTorques(3.0)
    assert s.plan == PlanPath("thesis", "euclidean", 0.002)
    assert Stages.default() == Stages()
    with pytest.raises(go.InvalidInputError, match="opening"):
        Stages.default(opening=-1.0)


def test_the_search_policy_is_one_object():
    p = SearchPolicy()
    assert (p.max_attempts, p.robust, p.compare, p.clean_search) == (60, False, 1, 12)
    assert SearchPolicy(robust=True, robust_candidates=3).compare == 3
    for bad in ({"max_attempts": 0}, {"clean_search": -1}, {"clean_search": True},
                {"robust": True, "robust_candidates": 0}):
        with pytest.raises(go.InvalidInputError, match=next(iter(bad.keys() - {"robust"}))):
            SearchPolicy(**bad)
    SearchPolicy(robust_candidates=0)  # only checked with robust
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", go.errors.PhysicsWarning)
        a = go.run_pipeline(SQUARE, task=TASK, clean_search=0, planner=None)
        b = go.run_pipeline(SQUARE, task=TASK, planner=None,
                            search_policy=SearchPolicy(clean_search=0))
    assert a.to_dict() == b.to_dict()
    with pytest.raises(go.InvalidInputError, match="clean_search in search_policy"):
        go.run_pipeline(SQUARE, task=TASK, clean_search=0, search_policy=SearchPolicy())
    with pytest.raises(go.InvalidInputError, match="SearchPolicy"):
        go.run_pipeline(SQUARE, task=TASK, search_policy={"clean_search": 0})


def test_every_part_is_in_the_record():
    assert set(PARTS) <= set(REPORT_FIELDS)


def test_the_clean_search_counts_candidates_after_a_flagged_first():
    from graspopt.pipeline.search import CleanSearch

    c = CleanSearch(2)
    assert all(c.admits_another() for _ in range(5)) and c.tried == 0  # not started
    c.started = True
    assert [c.admits_another() for _ in range(3)] == [True, True, False] and c.tried == 2
    z = CleanSearch(0, started=True)
    assert not z.admits_another()  # clean_search=0: the first that passed is taken


def test_a_stage_that_unpacks_the_limits_as_a_dict_still_works():
    lim = Limits(None, f_min=None, f_max=20.0, tau_max=None)

    def call(**kw):
        return kw

    with pytest.warns(DeprecationWarning, match="keywords"):
        assert call(**lim) == {"f_max": 20.0}
    with pytest.warns(DeprecationWarning):
        assert lim.get("f_max") == 20.0 and lim.get("f_min") is None
