"""withstands on many wrenches: the input taken without its copy (a float array whose sum is
finite) gives the answers of the normaliser's copy, and anything else is still refused by the
normaliser with its message; the membership pass with each facet's factor folded in gives the
margin rule's sides (reference: the set's numpy margins, no shared code)."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import InvalidInputError
from graspopt.withstand.membership import ABOVE, BELOW, BETWEEN, classify

H = go.MDH.thesis()


@pytest.fixture(scope="module")
def scene():
    obj = go.as_object("problems/objects/triangle_345.json")
    g = go.select_grasp(obj)
    ik = go.solve_ik(H, g, obj=obj)[0]
    return g, ik, go.wrench_set(g, hand=H, ik=ik)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_views_lists_and_copies_agree(scene, seed):
    g, ik, S = scene
    rng = np.random.default_rng(seed)
    span = np.ptp(S.vertices, axis=0)
    W = rng.uniform(-1, 1, (600, 3)) * span + S.vertices.mean(0)
    got = go.withstands(g, W, hand=H, ik=ik)
    # a Fortran-ordered copy, a strided view and a list: the same answers
    assert np.array_equal(go.withstands(g, np.asfortranarray(W), hand=H, ik=ik), got)
    big = np.repeat(W, 2, axis=0)
    assert np.array_equal(go.withstands(g, big[::2], hand=H, ik=ik), got)
    assert np.array_equal(go.withstands(g, W.tolist(), hand=H, ik=ik), got)
    m = S.margin(W)  # the numpy margins, far from the boundary
    band = 1e-6 * (1 + np.abs(S.offsets).max())
    far = np.abs(m) > 2 * band
    assert np.array_equal(got[far], m[far] > 0) and got.any() and not got.all()
    side = classify(S, W, -band, band)
    ref = np.where(m > band, ABOVE, np.where(m < -band, BELOW, BETWEEN))
    assert np.array_equal(side[far], ref[far])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_refused_by_the_normaliser(scene, bad):
    g, ik, _ = scene
    W = np.zeros((300, 3))
    W[123, 2] = bad
    with pytest.raises(InvalidInputError, match="finite"):
        go.withstands(g, W, hand=H, ik=ik)


def test_huge_finite_values_still_taken(scene):
    g, ik, _ = scene
    W = np.zeros((300, 3))
    W[:2, 0] = 1e308  # their sum overflows: the normaliser decides (finite, taken)
    out = go.withstands(g, W, hand=H, ik=ik)
    assert not out[:2].any() and out[2:].all()
