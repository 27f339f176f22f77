"""Issue 16 in geometry and the MIC: bad input gets an InvalidObjectError or
InvalidInputError naming the field; extreme magnitudes are refused, not mangled;
the boundary walk wraps in constant time."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspopt as go

TRI = [[0, 0], [1, 0], [0, 1]]


@pytest.mark.parametrize(("x", "field"), [
    ("", "empty path"),
    ({"exterior": TRI, "holes": 5}, "holes"),
    ({"exterior": TRI, "holes": None}, "holes"),
    ({"exterior": TRI, "holes": [5]}, "hole 0"),
    ({"exterior": TRI, "units": ["mm"]}, "units"),
    ({"exterior": TRI, "units": "furlong"}, "units"),
    ({"exterior": TRI, "name": 3}, "name"),
    ({"type": "FeatureCollection", "features": [5]}, "features"),
    ({"type": "FeatureCollection", "features": 5}, "features"),
    ({"type": "Feature", "geometry": 5}, "geometry"),
    ({"exterior": "abc"}, "exterior"),
    (np.array([[0, 0], [1, 0], [0, 1j]]), "complex"),
    ([[10**400, 0], [1, 0], [0, 1]], "too large"),
    ([[1e77, 0], [2e77, 0], [1e77, 1e77]], "beyond"),
    ([[0, 0], [1e-100, 0], [0, 1e-100]], "below"),
    ([[1e8, 1e8], [1e8 + 1e-7, 1e8], [1e8, 1e8 + 1e-7]], "precision"),
])
def test_bad_objects_name_the_field(x, field):
    with pytest.raises(go.InvalidObjectError, match=field):
        go.as_object(x)


def test_a_folder_or_deep_json_is_refused(tmp_path):
    with pytest.raises(go.InvalidObjectError, match="not a file"):
        go.as_object(tmp_path)
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(go.InvalidObjectError, match="nested too deeply"):
        go.as_object(deep)
    bad = tmp_path / "units.json"
    bad.write_text(json.dumps({"exterior": TRI, "holes": 5}))
    with pytest.raises(go.InvalidObjectError, match="holes"):
        go.as_object(bad)


@settings(max_examples=60, deadline=None)
@given(st.one_of(st.none(), st.integers(), st.floats(allow_nan=True), st.text(max_size=5),
                 st.lists(st.one_of(st.integers(), st.text(max_size=2), st.none()),
                          max_size=4),
                 st.dictionaries(st.sampled_from(["exterior", "holes", "units", "type",
                                                  "features", "name"]),
                                 st.one_of(st.integers(), st.text(max_size=3), st.none(),
                                           st.lists(st.integers(), max_size=3)),
                                 max_size=4)))
def test_random_junk_is_a_graspopt_error(x):
    try:
        go.as_object(x)
    except go.GraspOptError:
        pass


@pytest.mark.parametrize("opts", [{"delta_factor": 0}, {"delta_factor": -1},
                                  {"delta_factor": float("nan")}, {"delta_factor": 1e-9},
                                  {"delta_factor": "0.05"}, {"rel_tol": -1},
                                  {"max_iter": 0}])
def test_thesis_options_are_checked(opts):
    with pytest.raises(go.InvalidInputError, match=next(iter(opts))):
        go.maximal_inscribed_circle(TRI, "thesis", **opts)


@pytest.mark.parametrize("tol", [0, -1e-3, float("nan"), float("inf"), "x"])
def test_geos_tolerance_is_checked(tol):
    with pytest.raises(go.InvalidInputError, match="tolerance"):
        go.maximal_inscribed_circle(TRI, "geos", tolerance=tol)


def test_walk_wraps_by_the_perimeter_in_constant_time():
    sq = go.as_object([[0, 0], [1, 0], [1, 1], [0, 1]])
    p, n = sq.walk(0, 0.5, 4e12 + 0.7)  # 1e12 laps, then 0.7 m on
    np.testing.assert_allclose(p, [1.0, 0.2], atol=1e-3)
    np.testing.assert_allclose(n, [-1.0, 0.0])
    p, _ = sq.walk(0, 0.5, -4.0 * 10**6 - 0.7)
    np.testing.assert_allclose(p, [0.0, 0.2], atol=1e-6)
    for bad in (np.nan, np.inf, -np.inf):
        with pytest.raises(go.InvalidObjectError, match="ds"):
            sq.walk(0, 0.5, bad)
    with pytest.raises(go.InvalidObjectError, match="segment"):
        sq.walk(7, 0.5, 0.1)
    with pytest.raises(go.InvalidObjectError, match="t must"):
        sq.walk(0, 1.5, 0.1)


def test_walk_stays_on_a_hole():
    o = go.as_object({"exterior": [[0, 0], [4, 0], [4, 4], [0, 4]],
                      "holes": [[[1, 1], [1, 2], [2, 2], [2, 1]]]})
    j = int(np.flatnonzero(o.segments.ring == 1)[0])
    for ds in (0.3, 2.5, 17.0, -9.1):
        p, _ = o.walk(j, 0.0, ds)
        assert 1 - 1e-12 <= p[0] <= 2 + 1e-12 and 1 - 1e-12 <= p[1] <= 2 + 1e-12


@settings(max_examples=40, deadline=None)
@given(ds=st.floats(-50, 50), t=st.floats(0, 1), j=st.integers(0, 3))
def test_walk_matches_arc_length(ds, t, j):
    """Independent check: on a 2 x 1 rectangle, the point at arc length s."""
    o = go.as_object([[0, 0], [2, 0], [2, 1], [0, 1]])
    p, _ = o.walk(j, t, ds)
    start = [0.0, 2.0, 3.0, 5.0][j] + t * [2.0, 1.0, 2.0, 1.0][j]
    s = (start + ds) % 6.0
    corners = np.array([[0, 0], [2, 0], [2, 1], [0, 1], [0, 0]], dtype=float)
    cum = np.array([0, 2, 3, 5, 6.0])
    k = min(int(np.searchsorted(cum, s, side="right")) - 1, 3)
    q = corners[k] + (s - cum[k]) / (cum[k + 1] - cum[k]) * (corners[k + 1] - corners[k])
    np.testing.assert_allclose(p, q, atol=1e-9)


@pytest.mark.parametrize("opts", [{"global_tol": 0}, {"global_tol": float("nan")},
                                  {"global_tol": "x"}, {"prefer": [1.0]},
                                  {"prefer": [np.nan, 0]}, {"prefer": "ab"}])
def test_exact_options_are_checked(opts):
    with pytest.raises(go.InvalidInputError, match=next(iter(opts))):
        go.maximal_inscribed_circle(TRI, **opts)
