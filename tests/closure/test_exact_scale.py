"""The exact closure test at any scale of the generators (issue: ``d = -inf`` at 1e6).

The closure LP ``max d s.t. W l = 0, 1'l = 1, l_i >= d, d <= 1`` keeps its feasible
set when ``W`` is replaced by ``T W`` for any invertible ``T`` (3, 3): so ``d*`` and the
verdict do not depend on the units of the forces (``s W``) nor on those of the moment
arm (the moment row alone scaled: an object in mm rather than m). ``d`` is scale-free
(homogeneous of degree 0), not linear in ``W``. Families of force-closed and not-closed
generator sets (3 and 4 frictional contacts on the bundled objects, random ones) are
scaled by ``s`` in 1e-6 ... 1e8 and their moment rows by 1e-3 ... 1e3; the enumeration
must give the same verdict and ``d`` at every scale, and the reference's: scipy's LP
(HiGHS) on the generators normalised to a largest entry of 1, sharing no code with
``graspopt/closure/_exact.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.closure import closure_from_wrenches
from graspopt.closure._exact import closure_lp_vertices, closure_lp_vertices_batch

SCALES = (1e-6, 1e-3, 1.0, 1e3, 1e6, 1e8)
ARMS = (1e-3, 1.0, 1e3)  # the moment row's own factor (m -> mm is 1e3)
OBJECTS = ("triangle_345", "L_shape", "notched_square")


def _grasp_wrenches(rng: np.random.Generator, k: int, n: int) -> list[np.ndarray]:
    """Scaled primitive wrenches (3, 2k) of ``n`` random ``k``-contact grasps (mu 0.5)
    on each of the bundled objects in ``OBJECTS``, the contacts on their boundaries."""
    out = []
    for name in OBJECTS:
        obj = go.as_object(f"problems/objects/{name}.json")
        P, N = obj.sample_boundary(obj.size / 100)
        for _ in range(n):
            i = rng.choice(len(P), k, replace=False)
            out.append(go.Grasp(P[i], N[i], mu=0.5).primitive_wrenches(scaled=True))
    return out


def _random_wrenches(rng: np.random.Generator, g: int, n: int) -> list[np.ndarray]:
    """Gaussian generators (3, g); every third in one half-space (not closed)."""
    W = rng.normal(size=(n, 3, g))
    W[::3, 0] = np.abs(W[::3, 0])  # every force with f_x >= 0: not closed
    return list(W)


def _reference_d(W: np.ndarray) -> float:
    """d* by scipy's LP on ``W / max |W|`` (the same feasible set), over ``(l, d)``."""
    from scipy.optimize import linprog

    g = W.shape[1]
    Wn = W / np.abs(W).max()
    A_eq = np.zeros((4, g + 1))
    A_eq[:3, :g], A_eq[3, :g] = Wn, 1.0
    A_ub = np.c_[-np.eye(g), np.ones(g)]  # d - l_i <= 0
    c = np.zeros(g + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(g), A_eq=A_eq, b_eq=[0, 0, 0, 1],
                  bounds=[(None, None)] * g + [(None, 1.0)], method="highs")
    return float(res.x[-1]) if res.status == 0 else -np.inf


@pytest.fixture(scope="module")
def family() -> tuple[np.ndarray, np.ndarray]:
    """Generator sets (n, 3, g) for g = 6 (three contacts) and 8 (four), the reference
    d* of each; sets within 1e-6 of the verdict's edge are left out."""
    rng = np.random.default_rng(7)
    sets = {6: _grasp_wrenches(rng, 3, 8) + _random_wrenches(rng, 6, 12),
            8: _grasp_wrenches(rng, 4, 6) + _random_wrenches(rng, 8, 9)}
    out = {}
    for g, Ws in sets.items():
        W = np.stack(Ws)
        ref = np.array([_reference_d(w) for w in W])
        keep = np.abs(ref) > 1e-6
        out[g] = (np.ascontiguousarray(W[keep]), ref[keep])
    return out


@pytest.mark.parametrize("g", [6, 8])
def test_family_has_both_verdicts(family, g):
    _, ref = family[g]
    assert (ref > 0).sum() >= 5 and (ref < 0).sum() >= 5


@pytest.mark.parametrize("arm", ARMS)
@pytest.mark.parametrize("g", [6, 8])
def test_verdict_and_margin_at_every_scale(family, g, arm):
    W, ref = family[g]
    D = np.array([1.0, 1.0, arm])[:, None]
    for s in SCALES:
        Ws = np.ascontiguousarray(s * D * W)
        status, d, rank = closure_lp_vertices_batch(Ws)
        assert np.all(status == 1), (s, arm)
        assert np.all(rank == 3), (s, arm)
        closed = d > 1e-9
        np.testing.assert_array_equal(closed, ref > 0, err_msg=f"s={s} arm={arm}")
        # d is scale-free: d(s D W) = d(W) = the reference's
        np.testing.assert_allclose(d, ref, rtol=1e-6, atol=1e-9, err_msg=f"s={s} arm={arm}")


@pytest.mark.parametrize("s", [1e-12, 1e-6, 1e6, 1e8])
def test_single_kernel_and_force_closure_agree_with_batch(family, s):
    """The one-grasp route (Gram fast path, else the full kernel) and the public
    ``closure_from_wrenches`` give the batch's answers at the extreme scales."""
    W, ref = family[6]
    Ws = np.ascontiguousarray(s * W)
    status, d, rank = closure_lp_vertices_batch(Ws)
    for i in range(len(Ws)):
        one = closure_lp_vertices(np.ascontiguousarray(Ws[i]))
        assert one[0] == 1 and one[2] == 3
        assert one[1] == pytest.approx(d[i], rel=1e-9, abs=1e-12)
        r = closure_from_wrenches(Ws[i])
        assert r.closed == (ref[i] > 0) and r.rank == 3
        assert r.margin == pytest.approx(ref[i], rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("s", SCALES)
def test_grasp_in_mm_is_the_grasp_in_m(s):
    """A bundled object's closed grasp, its contacts in mm (moment arm 1e3) and its
    forces scaled by s: force_closure's verdict and margin unchanged (the moment row
    divided by the torque scale, which is in the same unit)."""
    g = go.select_grasp("problems/objects/triangle_345.json", mu=0.5)
    W = g.primitive_wrenches(scaled=False)  # moments in N m with arms in m
    Wmm = np.ascontiguousarray(s * W * np.array([1.0, 1.0, 1e3])[:, None])
    r, rmm = closure_from_wrenches(W), closure_from_wrenches(Wmm)
    assert r.closed and rmm.closed and rmm.rank == 3
    assert rmm.margin == pytest.approx(r.margin, rel=1e-9)


@pytest.mark.parametrize("arm", ARMS)
def test_rank_deficient_at_every_scale(family, arm):
    """Moment rows at rounding level of the forces (1e-14 relative: collinear contacts)
    or a force row zero read rank 2 at every scale: the scaling amplifies no noise; the
    rank is numpy's on the unscaled matrix with a tolerance 1e-10 of its largest entry."""
    W, _ = family[6]
    R = W.copy()
    R[::2, 2] = 1e-14 * W[::2, 2]
    R[1::2, 1] = 0.0
    D = np.array([1.0, 1.0, arm])[:, None]
    _, d1, _ = closure_lp_vertices_batch(np.ascontiguousarray(D * R))
    for s in (1e-12,) + SCALES:
        Rs = np.ascontiguousarray(s * D * R)
        _, d, rank = closure_lp_vertices_batch(Rs)
        ref = [np.linalg.matrix_rank(r, tol=1e-10 * np.abs(r).max()) for r in Rs]
        np.testing.assert_array_equal(rank, ref, err_msg=f"s={s} arm={arm}")
        assert np.all(rank == 2), (s, arm)  # not closed, whatever d* (min(d*, 0) reported)
        np.testing.assert_allclose(d, d1, rtol=1e-6, atol=1e-9, err_msg=f"s={s} arm={arm}")
