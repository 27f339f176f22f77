"""The compiled triangle root finder (issue 30.3): batch equals one-at-a-time bit for bit,
its Lipschitz proof against an independent g, its root counts against a dense scan.

References written here or in ``tests/references/ik_count.py``, sharing no code with
``graspopt/hand/_triangle_jit.py``: g from circle-circle intersections in vector form,
its derivative by central differences, roots counted by a uniform scan.
"""

from __future__ import annotations

import types

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graspopt.hand import _triangle_jit as tj
from graspopt.hand import solve_triangles

from ..references.ik_count import crank_bases, dense_scan_count

_DEG = np.deg2rad([90.0, 210.0, 330.0])


def _interpreted(names):
    """The kernels ``names`` of ``_triangle_jit`` as plain Python calling each other (the
    same source, no compile: entry points the suite's warm-up does not reach cost seconds
    to compile on a fresh machine)."""
    ns = dict(vars(tj))
    for n in names:
        f = getattr(tj, n).py_func
        ns[n] = types.FunctionType(f.__code__, ns, n, f.__defaults__, f.__closure__)
    return [ns[n] for n in names]


_KERNELS = ("_tip", "_gf", "_cos_range", "_rate", "lipschitz", "above")
_K = dict(zip(_KERNELS, _interpreted(_KERNELS), strict=True))
above, lipschitz = _K["above"], _K["lipschitz"]


def _g_ref(th0: np.ndarray, L, rho: float, br: int) -> np.ndarray:
    """|c1 - c2| - l12 on branch ``br`` (0: ++, 1: +-, 2: -+, 3: --), NaN off the arcs."""
    B = crank_bases(rho)
    c0 = B[0] + np.c_[np.cos(_DEG[0] + th0), np.sin(_DEG[0] + th0)]
    tips = []
    for j, l, s in ((1, L[0], 1 - 2 * (br // 2)), (2, L[2], 1 - 2 * (br % 2))):
        v = c0 - B[j]
        D = np.linalg.norm(v, axis=1)
        u = v / D[:, None]
        a = (D * D + 1.0 - l * l) / (2.0 * D)
        h = np.sqrt(np.where(np.abs(a) <= 1, 1.0 - a * a, np.nan))
        # the tip sits at angle arg(v) + s arccos(a) about the base: counter-clockwise for +
        tips.append(B[j] + a[:, None] * u + (s * h)[:, None] * np.c_[-u[:, 1], u[:, 0]])
    return np.linalg.norm(tips[0] - tips[1], axis=1) - L[1]


def _reachable(rng, n, rho):
    th = rng.uniform(0, 2 * np.pi, (n, 3))
    c = crank_bases(rho) + np.stack([np.cos(_DEG + th), np.sin(_DEG + th)], -1)
    return np.stack([np.linalg.norm(c[:, i] - c[:, (i + 1) % 3], axis=1) for i in range(3)], -1)


@settings(max_examples=5, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([1.0, 0.7, 1.3]), st.integers(2, 30))
def test_a_batch_of_triangles_is_each_triangle_alone_bit_for_bit(seed, rho, n):
    rng = np.random.default_rng(seed)
    L = np.r_[_reachable(rng, n // 2 + 1, rho), rng.uniform(0.02, 2 * rho + 2.2, (n, 3))]
    L[rng.integers(len(L))] = np.sqrt(3) * rho + 10.0 ** -rng.integers(6, 13)  # near a continuum
    S = solve_triangles(L, rho=rho, compiled=True)
    for i in rng.permutation(len(L))[:6]:
        one = solve_triangles(L[i:i + 1], rho=rho, compiled=True)
        at = S.triangle == i
        np.testing.assert_array_equal(one.theta, S.theta[at])
        np.testing.assert_array_equal(one.double, S.double[at])
        np.testing.assert_array_equal(one.residual, S.residual[at])
        assert one.continuum[0] == S.continuum[i]


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([1.0, 0.7, 1.3]))
def test_lipschitz_bound_holds_and_proofs_are_sound(seed, rho):
    rng = np.random.default_rng(seed)
    L = rng.uniform(0.3, 2 * rho + 1.5, 3)
    t0 = rng.uniform(0, 2 * np.pi)
    w = 10.0 ** rng.uniform(-3, -0.5)
    t = np.linspace(t0, t0 + w, 801)
    h = 1e-7
    for br in range(4):
        g = _g_ref(t, L, rho, br)
        if np.isnan(g).any():  # the interval leaves an arc: the bound must say so or hold
            continue
        slope = np.abs(_g_ref(t + h, L, rho, br) - _g_ref(t - h, L, rho, br)) / (2 * h)
        bound = lipschitz(t0, t0 + w, L[0], L[2], rho)
        assert np.nanmax(slope) <= bound * (1 + 1e-6) + 1e-6
        for sgn in (1.0, -1.0):
            thr = float(np.min(sgn * g)) * rng.uniform(0.3, 1.2)  # sometimes too high
            if above(t0, t0 + w, sgn, thr, L[0], L[1], L[2], rho, br):
                assert np.all(sgn * g > thr)


@settings(max_examples=4, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([1.0, 0.7]))
def test_root_counts_equal_a_dense_scan(seed, rho):
    rng = np.random.default_rng(seed)
    L = np.r_[_reachable(rng, 1, rho), rng.uniform(0.2, 2 * rho + 2.0, (1, 3))]
    counts = solve_triangles(L, rho=rho, compiled=True).counts(len(L))
    for i in range(len(L)):
        assert counts[i] == dense_scan_count(L[i], rho=rho), L[i]
