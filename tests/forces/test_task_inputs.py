"""Task input found wrong by the hardening campaigns (issue 31, benchmarks/campaigns.py):
each a reproducer. A bad task is an InvalidInputError naming the field; never a raw
TypeError or RecursionError, never accepted."""

from __future__ import annotations

import json

import numpy as np
import pytest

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
    p = tmp_path / "deep.json"
    p.write_text(json.dumps({**GOOD, "box": [[deep]]}) if depth < 500 else
                 '{"mass": ' + "[" * depth + "0.3" + "]" * depth + "}")
    with pytest.raises(InvalidInputError, match="nested|deep"):
        load_task(str(p))


def test_the_deepest_valid_task_loads():
    """The box (a list of two lists) inside a task: 3 levels, well within the bound."""
    t, _ = load_task({**GOOD, "box": [[-1, -1, 0, 0, 0, 0], [1, 1, 0, 0, 0, 0]]})
    assert t.box is not None
