"""The overlap test of a mesh's bodies scales: a broad phase of boxes, then exact
edge-triangle tests on the candidates only (issue 31: only meshes of up to 32 bodies
and 4e6 edge-triangle pairs were checked; more were accepted unchecked)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import graspopt as go
from graspopt.geometry import overlap
from graspopt.geometry.overlap import box_pairs

CUBE = 0.01  # m


def _brute(lo, hi, lo2, hi2, same):
    """Every overlapping pair by the definition, one pair at a time."""
    out = set()
    for a in range(len(lo)):
        for b in range(len(lo2)):
            if same and b <= a:
                continue
            if all(lo[a][k] <= hi2[b][k] and lo2[b][k] <= hi[a][k] for k in range(3)):
                out.add((a, b))
    return out


def _found(it):
    pairs = [(a, b) for ia, ib in it for a, b in zip(ia.tolist(), ib.tolist(), strict=True)]
    assert len(pairs) == len(set(pairs)), "a pair was given twice"
    return set(pairs)


@pytest.mark.parametrize("seed", range(4))
def test_box_pairs_are_the_brute_force_pairs(seed, monkeypatch):
    """Random boxes of several sizes, some on a grid (ties of corners), self and
    bipartite, with chunks of 7 pairs so that chunking is exercised."""
    monkeypatch.setattr(overlap, "CHUNK", 7)
    rng = np.random.default_rng(seed)
    n, n2 = rng.integers(1, 40, size=2)
    scale = 10.0 ** rng.uniform(-3, 3)

    def boxes(k):
        lo = rng.uniform(0, 1, (k, 3))
        if seed % 2:
            lo = np.round(lo * 4) / 4
        return scale * lo, scale * (lo + rng.uniform(0, 0.4, (k, 3)) * (seed != 3))

    lo, hi = boxes(n)
    lo2, hi2 = boxes(n2)
    assert _found(box_pairs(lo, hi)) == _brute(lo, hi, lo, hi, True)
    assert _found(box_pairs(lo, hi, lo2, hi2)) == _brute(lo, hi, lo2, hi2, False)


def _cubes(n: int, extra: list[tuple[float, float, float]] = ()) -> tuple:
    k = int(np.ceil(n ** (1 / 3)))
    parts = []
    for i in range(n):
        b = trimesh.creation.box((CUBE,) * 3)
        b.apply_translation(3 * CUBE * np.array([i % k, (i // k) % k, i // (k * k)]))
        parts.append(b)
    for t in extra:
        b = trimesh.creation.box((CUBE,) * 3)
        b.apply_translation(t)
        parts.append(b)
    u = trimesh.util.concatenate(parts)
    return np.asarray(u.vertices), np.asarray(u.faces)


@pytest.mark.parametrize("shift", [(0.005, 0.004, 0.003), (0.0, 0.0, 0.006)])
def test_many_bodies_one_overlapping_pair_refused(shift):
    """200 disjoint cubes are a valid mesh of 200 bodies; one more cube overlapping the
    first (a corner inside it, or a face through it) is refused (each run ~0.3 s; no
    timing is asserted)."""
    V, F = _cubes(200)
    m = go.as_mesh((V, F))
    assert m.volume() == pytest.approx(200 * CUBE**3, rel=1e-9)
    V2, F2 = _cubes(200, [shift])
    with pytest.raises(go.InvalidObjectError, match="overlap"):
        go.as_mesh((V2, F2))


def test_cavity_is_found_among_many_bodies():
    """Beyond 32 bodies the nesting depth was not computed: a cavity (given inward) was
    turned outward and counted as solid. 40 cubes and a hollow box: the cavity stays."""
    outer = trimesh.creation.box((0.05, 0.05, 0.05))
    inner = trimesh.creation.box((0.02, 0.02, 0.02))
    V, F = _cubes(40)
    parts = [trimesh.Trimesh(V, F), outer, trimesh.Trimesh(inner.vertices,
                                                             inner.faces[:, ::-1])]
    for p in parts[1:]:
        p.apply_translation([-0.1, 0.0, 0.0])
    u = trimesh.util.concatenate(parts)
    want = 40 * CUBE**3 + 0.05**3 - 0.02**3
    m = go.as_mesh((u.vertices, u.faces))
    assert m.volume() == pytest.approx(want, rel=1e-9)
    assert not bool(m.contains([[-0.1, 0.0, 0.0]])[0])
    # turned inside out as a whole: the same solid
    m2 = go.as_mesh((u.vertices, u.faces[:, ::-1]))
    assert m2.volume() == pytest.approx(want, rel=1e-9)


def test_fine_crossing_cylinders_refused():
    """Two fine cylinders crossing as a plus sign: no vertex of either inside the other,
    and more than 4e6 edge-triangle pairs in their common box (accepted unchecked)."""
    a = trimesh.creation.cylinder(0.01, 0.1, sections=1200)
    b = a.copy()
    b.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    u = trimesh.util.concatenate([a, b])
    with pytest.raises(go.InvalidObjectError, match="overlap"):
        go.as_mesh((u.vertices, u.faces))
