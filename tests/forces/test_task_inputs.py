"""Task input found wrong by the hardening campaigns (issue 31, benchmarks/campaigns.py):
each a reproducer. A bad task is an InvalidInputError naming the field; never a raw
TypeError or RecursionError, never accepted."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspopt.errors import InvalidInputError
from graspopt.forces import Task, load_task

GOOD = {"mass": 0.3, "com": [0.0, 0.0, 0.0], "gravity": [0.0, 0.0, -1.0],
        "limits": {"mu": 0.5}}


@pytest.mark.parametrize("value", [np.nan, np.inf, -1, 0, True, None, "x"])
def test_disturbances_that_are_not_rows_are_refused(value):
    """A number or null as the disturbances was a raw TypeError ('not iterable')."""
    with pytest.raises(InvalidInputError, match="disturbances"):
        load_task({**GOOD, "disturbances": value})


def test_disturbances_as_rows_still_load():
    rows = [[0.1, 0, 0, 0, 0, 0], [0, -0.2, 0, 0, 0, 0.01]]
    t, _ = load_task({**GOOD, "disturbances": rows})
    assert np.array_equal(np.array(t.disturbances), rows)
    t0, _ = load_task({**GOOD, "disturbances": []})
    assert t0.disturbances == ()


@pytest.mark.parametrize("g", [0, 0.0, -9.81])
def test_gravity_of_zero_is_refused(g):
    """TASK_FIELDS says g > 0; g=0 was accepted (a weightless task checked as a lift)."""
    with pytest.raises(InvalidInputError, match="g"):
        load_task({**GOOD, "g": g})
    with pytest.raises(InvalidInputError, match="g"):
        Task(mass=0.3, g=g)


@pytest.mark.parametrize("limits, needle", [
    ({"tau_max": 0}, "tau_max"),     # LIMIT_FIELDS: strict; 0 was accepted
    ({"tau_max": 0.0}, "tau_max"),
    ({"mu": []}, "mu"),              # no friction coefficient at all was accepted
    ({"f_max": 0}, "f_max"),
])
def test_limits_at_their_strict_bound_are_refused(limits, needle):
    with pytest.raises(InvalidInputError, match=needle):
        load_task({**GOOD, "limits": limits})


def test_limits_within_their_bounds_load():
    _, lim = load_task({**GOOD, "limits": {"mu": [0.3, 0.4, 0.5], "tau_max": 1e-6,
                                           "f_min": 0.0, "f_max": np.inf}})
    assert lim["mu"] == [0.3, 0.4, 0.5] and lim["tau_max"] == 1e-6


@pytest.mark.parametrize("depth", [17, 1000, 100_000])
def test_deeply_nested_task_is_refused(depth, tmp_path):
    """A mass nested 1e5 deep was a raw RecursionError (the message's repr of it)."""
    deep: object = 0.3
    for _ in range(depth):
        deep = [deep]
    with pytest.raises(InvalidInputError, match="nested"):
        load_task({**GOOD, "mass": deep})
    with pytest.raises(InvalidInputError, match="mass is nested"):
        Task(mass=deep)
    p = tmp_path / "deep.json"
    p.write_text(json.dumps({**GOOD, "box": [[deep]]}) if depth < 500 else
                 '{"mass": ' + "[" * depth + "0.3" + "]" * depth + "}")
    with pytest.raises(InvalidInputError, match="nested|deep"):
        load_task(str(p))


def test_the_deepest_valid_task_loads():
    """The box (a list of two lists) inside a task: 3 levels, well within the bound."""
    t, _ = load_task({**GOOD, "box": [[-1, -1, 0, 0, 0, 0], [1, 1, 0, 0, 0, 0]]})
    assert t.box is not None


_ATOM = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-3, 3),
                  st.booleans(), st.none(), st.just("x"), st.just([]),
                  st.lists(st.floats(-2, 2), max_size=7),
                  st.lists(st.lists(st.floats(-2, 2), min_size=6, max_size=6), max_size=3))
_FIELDS = ("mass", "com", "gravity", "accel", "ang_accel", "inertia", "disturbances", "box",
           "g")


@settings(max_examples=60, deadline=None)
@given(st.dictionaries(st.sampled_from(_FIELDS), _ATOM, max_size=4),
       st.dictionaries(st.sampled_from(["mu", "f_min", "f_max", "tau_max"]), _ATOM,
                       max_size=3))
def test_any_task_is_a_task_or_an_invalid_input_error(fields, limits):
    """Any field or limit given any atom: a checked task (its numbers finite where they
    must be) or an InvalidInputError; never a raw TypeError/ValueError."""
    try:
        t, lim = load_task({**GOOD, **fields, "limits": limits})
    except InvalidInputError:
        return
    assert np.isfinite(t.mass) and t.mass >= 0 and np.isfinite(t.g) and t.g > 0
    assert np.all(np.isfinite(np.asarray(t.disturbances, float)))
    for key in ("f_max", "tau_max"):
        assert lim.get(key) is None or lim[key] > 0
