"""Two threads calling the same public functions on different objects get the answers
they get alone (issue 20.5): no shared mutable state in the library's paths."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import graspopt as go

H = go.MDH.thesis()
NAMES = ("triangle_345", "regular_5gon")
ROUNDS = 6


def _answers(name: str, stage: str) -> list:
    """A planner's inner loop on one object: plain data out (floats, arrays, bools)."""
    obj = go.as_object(f"problems/objects/{name}.json")
    if stage == "geometry":
        m = go.maximal_inscribed_circle(obj)
        g = go.select_grasp(obj)
        g4 = go.select_grasp(obj, mu=0, fingers=4)
        return [m.center, m.radius, g.points, g4.points, go.force_closure(g).margin,
                go.force_closure(g4).margin, go.ferrari_canny(g)]
    g = go.select_grasp(obj)
    if stage == "ik":
        sols = go.solve_ik(H, g, obj=obj, labelings="all")
        P, N = obj.sample_boundary(obj.size / 40)
        rng = np.random.default_rng(len(name))
        cands = [go.Grasp(P[i], N[i]) for i in (rng.choice(len(P), 3, replace=False)
                                                for _ in range(30))]
        s = go.score_grasps(obj, cands + [g], hand=H)
        return [np.array([x.theta for x in sols]), s.margin, s.n_ik, s.advantage]
    ik = go.solve_ik(H, g, obj=obj)[0]
    if stage == "lp_closure":
        return [go.force_closure(g, solver="clarabel").margin,
                go.force_closure(g, solver="highs").margin]
    D = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.01]])
    d = go.distribute_forces(g, [0.0, -2.0, 0.0], hand=H, ik=ik)
    return [d.forces, d.torques, go.withstands(g, D, hand=H, ik=ik),
            go.max_wrench_scale(g, D, hand=H, ik=ik)]


def _equal(a: list, b: list) -> bool:
    return all(np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(a, b, strict=True))


def _run_parallel(stage: str) -> None:
    alone = {n: _answers(n, stage) for n in NAMES}
    barrier = threading.Barrier(len(NAMES))
    errors: list = []

    def work(name: str) -> None:
        try:
            barrier.wait()
            for r in range(ROUNDS):
                if not _equal(_answers(name, stage), alone[name]):
                    errors.append(f"{name}: round {r} differs from the answer alone")
                    return
        except Exception as e:  # reported below, with the thread's object
            errors.append(f"{name}: {type(e).__name__}: {e}")

    threads = [threading.Thread(target=work, args=(n,)) for n in NAMES]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=300)
    assert not any(t.is_alive() for t in threads), "a thread hung"
    assert not errors, errors


@pytest.mark.parametrize("stage", ["geometry", "ik"])
def test_threads_get_their_answers_alone(stage):
    _run_parallel(stage)


@pytest.mark.parametrize("stage", ["lp_closure", "forces"])
def test_threads_through_the_solver_layer(stage):
    _run_parallel(stage)
