"""A second plane selection on the same mesh (the mesh route's wider pass) reuses the
first's slices and closure evaluations: its ranking is the one a fresh mesh gives."""

from __future__ import annotations

import numpy as np

import graspopt as go
from tests.mesh.shapes import banded

HAND = go.MDH.thesis()


def _summary(planes):
    return [(p.describe(), p.palm_side, round(p.mic_radius, 12), p.closed,
             None if np.isnan(p.closure_margin) else round(p.closure_margin, 12),
             np.round(p.frame.axes, 12).tolist(), round(p.section.height, 12))
            for p in planes]


def test_second_selection_equals_a_fresh_one():
    V, F = banded(sections=16)
    kw = {"directions": "principal", "max_heights": 4}
    m = go.as_mesh((V, F))
    first = go.select_grasp_plane(m, HAND, n_evaluate=2, **kw)
    again = go.select_grasp_plane(m, HAND, n_evaluate=6, **kw)  # from the memo
    fresh = go.select_grasp_plane(go.as_mesh((V, F)), HAND, n_evaluate=6, **kw)
    assert _summary(again) == _summary(fresh)
    assert sum(p.closed for p in again) > sum(p.closed for p in first)  # more evaluated
