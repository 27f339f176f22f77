"""Every option of run_pipeline, solve_ik, plan_path, load_task and as_object is checked
once, before any work, by the one normaliser (:mod:`graspopt._validate`), with a message
naming the option (#31: ``run_pipeline(force_method="bogus")`` ran a whole spatial-task
pipeline and succeeded).

"Before any work": run_pipeline's first piece of work is the object's maximal inscribed
circle; the tests replace it by a function that fails the test if it is reached.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import graspopt as go
import graspopt.pipeline.run as run_mod
from graspopt.errors import GraspOptError, InvalidInputError
from graspopt.forces import load_task
from graspopt.forces.optimal import METHODS

H = go.MDH.thesis()
NUMBER_BAD = [math.nan, math.inf, -math.inf, -1.0, "0.5", True, [1.0, 2.0], object()]
COUNT_BAD = [math.nan, math.inf, -1, 2.5, "3", True, [1], object()]
FLAG_BAD = ["x", 1, 0, math.nan, [True], None]
NAME_BAD = ["bogus", 3, True, math.nan, ["qp"], object()]


@pytest.fixture
def no_work(monkeypatch):
    def reached(*a, **k):
        raise AssertionError("run_pipeline started work before checking its options")

    monkeypatch.setattr(run_mod, "maximal_inscribed_circle", reached)


RUN_CASES = (
    [("mu", v) for v in NUMBER_BAD] +
    [("opening", v) for v in NUMBER_BAD] +
    [("safety", v) for v in NUMBER_BAD + [0.5]] +
    [("max_attempts", v) for v in COUNT_BAD + [0]] +
    [("robust_candidates", v) for v in COUNT_BAD] +
    [("clean_search", v) for v in COUNT_BAD] +
    [("robust", v) for v in FLAG_BAD] +
    [("force_method", v) for v in NAME_BAD] +
    [("planner", v) for v in NAME_BAD] +
    [("path_metric", v) for v in NAME_BAD + [None]] +
    [("solver", v) for v in NAME_BAD] +
    [("start", v) for v in [[1.0, 2.0], [1.0, 2.0, math.nan], "x", [[1, 2, 3]], True]] +
    [("hand", v) for v in ["thesis", 3, object()]] +
    [("selector", v) for v in ["x", 3]] +
    [("stages", v) for v in ["x", 3]] +
    [("generators", v) for v in ["x", 3, [3], print]] +
    [("search_policy", v) for v in ["x", 3]] +
    [("task", v) for v in [3, [1], {"bogus": 1}, {"accel": True}, {"mass": "x"},
                           {"limits": {"f_min": 5, "f_max": 1}}]]
)


@pytest.mark.parametrize(("option", "value"), RUN_CASES,
                         ids=[f"{k}={v!r:.12}" for k, v in RUN_CASES])
def test_run_pipeline_refuses_before_work(no_work, option, value):
    with pytest.raises(GraspOptError) as e:
        go.run_pipeline("triangle_345", **{option: value})
    msg = str(e.value)
    want = {"task": ("task", "accel", "mass", "limits", "bogus", "field", "dict"),
            "search_policy": ("search_policy",), "path_metric": ("path_metric", "metric")}
    assert any(w in msg for w in want.get(option, (option,))), msg


def test_bogus_force_method_with_a_spatial_task_is_refused(no_work):
    """The reproducer: the default lift leaves the grasp plane, so the planar method was
    never read, and the run succeeded."""
    assert go.forces.task.is_spatial(go.forces.task_wrenches(
        go.forces.DEFAULT_TASK, go.as_object("triangle_345"))[0])
    with pytest.raises(InvalidInputError, match="force_method") as e:
        go.run_pipeline("triangle_345", force_method="bogus")
    assert all(m in str(e.value) for m in METHODS)
    # refused with stages given too (then the keyword is not read, but a typo is no less)
    with pytest.raises(InvalidInputError, match="force_method"):
        go.run_pipeline("triangle_345", force_method="bogus",
                        stages=go.pipeline.stages.Stages.default())


def _grasp():
    o = go.as_object("triangle_345")
    return o, go.select_grasp(o)


IK_CASES = (
    [("labelings", v) for v in ["bogus", 3, [], [(0, 1, 1)], [(0, 1, 2.5)], True]] +
    [("object_height", v) for v in NUMBER_BAD] +
    [("keep_out_of_range", v) for v in FLAG_BAD] +
    [("keep_colliding", v) for v in FLAG_BAD] +
    [("obj", v) for v in [3, "no_such_object", [[0, 0], [1, 0]]]]
)


@pytest.mark.parametrize(("option", "value"), IK_CASES,
                         ids=[f"{k}={v!r:.12}" for k, v in IK_CASES])
def test_solve_ik_refuses(option, value):
    _, g = _grasp()
    with pytest.raises(GraspOptError) as e:
        go.solve_ik(H, g, **{option: value})
    if option != "obj":
        assert option in str(e.value) or "labeling" in str(e.value)


PLAN_CASES = (
    [("method", v) for v in NAME_BAD] +
    [("metric", v) for v in NAME_BAD + [None]] +
    [("tau0", v) for v in NUMBER_BAD] +
    [("margin", v) for v in NUMBER_BAD] +
    [("tol", v) for v in NUMBER_BAD] +
    [("optimize", v) for v in FLAG_BAD] +
    [("start", v) for v in [[1.0, 2.0], [1.0, math.nan, 1.0], "x", True]]
)


@pytest.mark.parametrize(("option", "value"), PLAN_CASES,
                         ids=[f"{k}={v!r:.12}" for k, v in PLAN_CASES])
def test_plan_path_refuses(option, value):
    kw = {"start": np.full(3, 1.2), "goal": np.full(3, 1.5), option: value}
    with pytest.raises(InvalidInputError) as e:
        go.plan_path(H, **kw)
    assert option in str(e.value) or (option, "planner") == ("method", "planner") or \
        "planner" in str(e.value)


@pytest.mark.parametrize("task", [
    {"accel": True}, {"accel": "x"}, {"mass": True}, {"mass": -1}, {"mass": math.nan},
    {"com": [1, 2, math.inf]}, {"limits": {"mu": "a"}}, {"limits": {"mu": ["a"]}},
    {"limits": {"f_max": 0}}, {"limits": {"f_min": 5, "f_max": 1}}, {"gravity": [0, 0, 0]},
    {"limits": {"bogus": 1}}, [1, 2], 3])
def test_load_task_refuses(task):
    with pytest.raises(InvalidInputError):
        load_task(task)


@pytest.mark.parametrize("name", [math.nan, 3, None, True, ["x"]])
def test_as_object_name_is_a_string(name):
    with pytest.raises(InvalidInputError, match="name"):
        go.as_object(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), name=name)


@pytest.mark.parametrize("method", NAME_BAD + [[], {}, None])
def test_mic_method_is_one_of_the_methods(method):
    """``maximal_inscribed_circle(method=[])`` was a raw TypeError (unhashable list)."""
    tri = go.as_object([[0.0, 0.0], [0.08, 0.0], [0.0, 0.06]])
    with pytest.raises(InvalidInputError, match="MIC method"):
        go.maximal_inscribed_circle(tri, method=method)


@pytest.mark.parametrize("call", ["distribute_forces", "withstands", "max_wrench_scale",
                                  "wrench_set"])
def test_a_misspelt_limit_is_named(call):
    """``fmax=10`` (for ``f_max``) was Python's raw TypeError from ``force_model``."""
    g = go.select_grasp("triangle_345")
    args = {"distribute_forces": (g, [0.0, -1.0, 0.0]), "withstands": (g, [[0.0, -1.0, 0.0]]),
            "max_wrench_scale": (g, [[0.0, -1.0, 0.0]]), "wrench_set": (g,)}[call]
    with pytest.raises(InvalidInputError, match="fmax.*f_min, f_max"):
        getattr(go, call)(*args, fmax=10.0)
