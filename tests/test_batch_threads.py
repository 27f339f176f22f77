"""score_grasps(threads=N): every field the serial call's, to the bit, for N = 1, 2, 3
and 0 (one per core), on random candidate sets of moved and scaled objects."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import InvalidInputError

H = go.MDH.thesis()
BASE = {name: go.as_object(f"problems/objects/{name}.json")
        for name in ("triangle_345", "L_shape")}


def _scene(name: str, seed: int, n: int):
    """An object turned, moved and scaled at random, ``n`` random 3-contact candidates
    on its boundary (with the selected grasp, so that some are closed and reachable)."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-np.pi, np.pi)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    s = rng.uniform(0.8, 1.25)
    obj = BASE[name]
    ring = s * obj.exterior @ R.T + rng.uniform(-0.02, 0.02, 2)
    moved = go.as_object(ring)
    P, N = moved.sample_boundary(moved.size / 60)
    cands = [go.Grasp(P[i], N[i], mu=float(rng.uniform(0.3, 0.8)))
             for i in (rng.choice(len(P), 3, replace=False) for _ in range(n))]
    return moved, cands + [go.select_grasp(moved)]


def _same_ik(a, b) -> None:
    assert (a is None) == (b is None)
    if a is None:
        return
    for f in ("theta", "alpha", "palm_pose"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    assert (a.labeling, a.mirrored, a.clearance, a.advantage) == (b.labeling, b.mirrored,
                                                                  b.clearance, b.advantage)


def _same(a, b) -> None:
    """Every field of two GraspScores equal to the bit (nan where nan)."""
    for f in ("closed", "margin", "n_ik", "advantage", "scale", "task_stable",
              "task_margin"):
        x, y = getattr(a, f), getattr(b, f)
        assert (x is None) == (y is None), f
        if x is not None:
            assert x.dtype == y.dtype and x.shape == y.shape, f
            assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), f
    assert a.with_hand == b.with_hand
    assert len(a.closure) == len(b.closure) == len(a.best_ik) == len(b.best_ik)
    for c, d in zip(a.closure, b.closure, strict=True):
        assert (c.closed, c.margin, c.rank) == (d.closed, d.margin, d.rank)
    for p, q in zip(a.best_ik, b.best_ik, strict=True):
        _same_ik(p, q)
    assert np.array_equal(a.ranking(), b.ranking())


@pytest.mark.parametrize("name,seed,ik_for", [("triangle_345", 1, "all"),
                                              ("L_shape", 2, "all"),
                                              ("triangle_345", 3, "closed")])
def test_threads_give_the_serial_answers(name, seed, ik_for):
    obj, cands = _scene(name, seed, 40)
    D = np.random.default_rng(seed).normal(size=(6, 3))
    ref = go.score_grasps(obj, cands, hand=H, directions=D, ik_for=ik_for)
    assert ref.feasible.any() and not ref.closed.all()  # both kinds in every set
    for t in (1, 2, 3, 0):
        _same(go.score_grasps(obj, cands, hand=H, directions=D, ik_for=ik_for,
                              threads=t), ref)


def test_threads_with_a_task_and_without_a_hand():
    obj, cands = _scene("triangle_345", 4, 5)
    task = go.forces.Task(mass=0.1, gravity=(0.0, -1.0, 0.0))
    ref = go.score_grasps(obj, cands, hand=H, task=task)
    _same(go.score_grasps(obj, cands, hand=H, task=task, threads=2), ref)
    ref = go.score_grasps(obj, cands, directions=[1.0, 0.0, 0.0], f_max=10.0)
    _same(go.score_grasps(obj, cands, directions=[1.0, 0.0, 0.0], f_max=10.0, threads=3),
          ref)
    # fewer candidates than threads, one candidate, none
    for few in (cands[:2], cands[:1], []):
        _same(go.score_grasps(obj, few, hand=H, threads=4),
              go.score_grasps(obj, few, hand=H))


@pytest.mark.parametrize("bad", [-1, 1.5, "2", True, [2]])
def test_threads_refused_naming_it(bad):
    obj, cands = _scene("triangle_345", 5, 1)
    with pytest.raises(InvalidInputError, match="threads"):
        go.score_grasps(obj, cands, hand=H, threads=bad)


def test_the_kernels_score_grasps_calls_release_the_gil():
    from graspopt.closure import _exact
    from graspopt.hand import _place_jit, _triangle_jit
    from graspopt.withstand import scale_kernel

    kernels = (_triangle_jit.roots_small, _triangle_jit.polish_small,
               _exact.closure_lp_vertices_batch, _exact._lp_vertices_fast,
               _exact._lp_vertices_full, _place_jit.place_core, scale_kernel._all_grasps)
    if not hasattr(kernels[0], "targetoptions"):
        pytest.skip("kernels interpreted (GRASPOPT_JIT=interpret)")
    assert all(k.targetoptions.get("nogil") for k in kernels)
    assert not any(k.targetoptions.get("parallel") for k in kernels)
