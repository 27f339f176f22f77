"""Tip against tip (issue 27): the mesh route refuses a seating whose fingertip spheres end
under TIP_CLEARANCE apart, with one line naming the pair and their gap.

Constructed cases only (no mesh run): three fingertip centres about a triangle whose
closest pair has a chosen gap, under random rigid motions and scales of the tip radius;
the reference is a double loop over the pairs written here."""

from __future__ import annotations

import itertools
import types

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspopt.pipeline import mesh_stages as ms


def reference_gap(centers: np.ndarray, radius: float) -> tuple[float, tuple[int, int]]:
    """The smallest surface-to-surface gap (m) of spheres of ``radius`` at ``centers`` and
    its pair, by a double loop."""
    best, pair = np.inf, (-1, -1)
    for i, j in itertools.combinations(range(len(centers)), 2):
        d = float(np.sqrt(sum((centers[i][k] - centers[j][k]) ** 2 for k in range(3))))
        if d - 2 * radius < best:
            best, pair = d - 2 * radius, (i, j)
    return best, pair


def tips(seed: int, gap: float, radius: float) -> np.ndarray:
    """Three centres (m): tips 0 and 1 (in a random order) ``gap`` apart, the third far;
    turned and moved by a random rigid motion."""
    rng = np.random.default_rng(seed)
    C = np.array([[0.0, 0.0, 0.0], [2 * radius + gap, 0.0, 0.0],
                  [radius + gap / 2, 6 * radius, rng.uniform(-radius, radius)]])
    C = C[rng.permutation(3)]
    R = Rotation.random(random_state=seed).as_matrix()
    return C @ R.T + rng.uniform(-1.0, 1.0, 3)


@pytest.mark.parametrize("seed", range(6))
def test_tips_under_the_clearance_are_refused_with_their_pair(seed):
    rng = np.random.default_rng(100 + seed)
    radius = rng.uniform(0.005, 0.02)  # scales of the fingertip
    for gap in (-2e-4, 0.1e-3, 0.95 * ms.TIP_CLEARANCE, 1.05 * ms.TIP_CLEARANCE, 4e-3):
        C = tips(seed, gap, radius)
        ref, (i, j) = reference_gap(C, radius)
        why = ms.crowded_tips(C, radius)
        assert bool(why) == (ref < ms.TIP_CLEARANCE), (gap, why)
        if why:
            assert why.startswith(f"fingertips {i} and {j} seated {ref * 1e3:.2f} mm apart")
            assert "\n" not in why


def test_the_gap_is_an_option():
    C = tips(3, 2e-3, 0.01)
    assert ms.crowded_tips(C, 0.01) == ""
    assert "under 3 mm" in ms.crowded_tips(C, 0.01, gap=3e-3)


class _State(types.SimpleNamespace):
    def with_(self, **kw):
        return _State(**{**vars(self), **kw})


@pytest.mark.parametrize("gap, refused", [(0.1e-3, True), (3e-3, False)])
def test_the_seating_stage_refuses_touching_tips(monkeypatch, gap, refused):
    """SeatFingertips with the seating replaced by one giving ``gap`` between two tips:
    refused as a 3-D contacts failure (the 2-D search then moves to its next candidate),
    or passed on with the seated grasp."""
    radius = 0.0127
    C = tips(5, gap, radius)
    seated = types.SimpleNamespace(ok=True, reason="", centers=C, grasp2d="seated grasp")
    monkeypatch.setattr(ms, "seat_grasp", lambda *a, **kw: seated)
    setting = types.SimpleNamespace(mesh=None, frame=None, mu=0.5, model="point_friction",
                                    patch_depth=1e-3)
    ctx = types.SimpleNamespace(hand=types.SimpleNamespace(tip_radius=radius))
    state, why = ms.SeatFingertips(setting)(ctx, _State(grasp="candidate"))
    if refused:
        assert why.startswith("3-D contacts: fingertips ") and "mm apart" in why
        assert state.grasp == "candidate"
    else:
        assert why == "" and state.grasp == "seated grasp" and state.mesh.seated is seated
