"""Which boxes overlap and which mesh edges cross which triangles, for any mesh size.

The overlap test of :func:`~graspopt.geometry.mesh_repair.resolve_bodies` asks, for
every pair of a mesh's bodies, whether their surfaces cross. Testing every pair (of
bodies, then of an edge and a triangle) is quadratic; here a sort-and-sweep broad phase
(:func:`box_pairs`: the pairs of axis-aligned boxes that overlap, found along the axis
with the fewest overlaps, then filtered on the other two) gives the candidates, and
the exact segment-triangle test (Moller-Trumbore, :func:`edges_cross`) runs only on
them, in bounded chunks. The work grows with the number of candidate pairs, not the
product of the counts, and no mesh is left unchecked.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

__all__ = ["box_pairs", "edges_cross", "segment_hits"]

#: Candidate pairs expanded per chunk (bounds the memory of one step).
CHUNK = 1 << 20


def _ranges(start: np.ndarray, stop: np.ndarray, order: np.ndarray
            ) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """``(a, order[k])`` for every ``a`` and ``start[a] <= k < stop[a]``, in chunks of
    about :data:`CHUNK` pairs."""
    n = np.maximum(stop - start, 0)
    ends = np.cumsum(n)
    a0 = 0
    while a0 < len(n):
        base = ends[a0 - 1] if a0 else 0
        a1 = max(int(np.searchsorted(ends, base + CHUNK, side="right")), a0 + 1)
        a1 = min(a1, len(n))
        cnt = n[a0:a1]
        if cnt.sum():
            ia = np.repeat(np.arange(a0, a1), cnt)
            off = np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            yield ia, order[start[ia] + off]
        a0 = a1


def _axis_pairs(lo: np.ndarray, hi: np.ndarray, lo2: np.ndarray, hi2: np.ndarray,
                ax: int, count_only: bool = False):
    """The pairs whose intervals overlap along axis ``ax`` (closed intervals), as the two
    disjoint sweeps: ``lo[a] <= lo2[b] <= hi[a]`` and ``lo2[b] < lo[a] <= hi2[b]``."""
    ob, oa = np.argsort(lo2[:, ax], kind="stable"), np.argsort(lo[:, ax], kind="stable")
    sb, sa = lo2[ob, ax], lo[oa, ax]
    s1 = np.searchsorted(sb, lo[:, ax], side="left")
    e1 = np.searchsorted(sb, hi[:, ax], side="right")
    s2 = np.searchsorted(sa, lo2[:, ax], side="right")
    e2 = np.searchsorted(sa, hi2[:, ax], side="right")
    if count_only:
        return int(np.maximum(e1 - s1, 0).sum() + np.maximum(e2 - s2, 0).sum())
    return s1, e1, ob, s2, e2, oa


def box_pairs(lo: np.ndarray, hi: np.ndarray, lo2: np.ndarray | None = None,
              hi2: np.ndarray | None = None) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Every pair of overlapping axis-aligned boxes, in chunks.

    Parameters
    ----------
    lo, hi : (n, 3) array
        Lower and upper corners of the first set's boxes (m).
    lo2, hi2 : (n2, 3) array, optional
        Those of the second set; omitted, the first set against itself (each unordered
        pair of distinct boxes once, as ``a < b``).

    Yields
    ------
    (ia, ib) : two (p,) int arrays
        Indices of boxes that overlap (closed boxes: touching counts), every pair once
        over all chunks.
    """
    same = lo2 is None
    lo2, hi2 = (lo, hi) if same else (lo2, hi2)
    if len(lo) == 0 or len(lo2) == 0:
        return
    ax = min(range(3), key=lambda k: _axis_pairs(lo, hi, lo2, hi2, k, count_only=True))
    s1, e1, ob, s2, e2, oa = _axis_pairs(lo, hi, lo2, hi2, ax)
    # against itself the first sweep alone has every pair (lo[a] <= lo[b] for one order)
    sweeps = [_ranges(s1, e1, ob)] if same else \
        [_ranges(s1, e1, ob), ((a, b) for b, a in _ranges(s2, e2, oa))]
    for sweep in sweeps:
        for ia, ib in sweep:
            ok = np.all(lo[ia] <= hi2[ib], axis=1) & np.all(lo2[ib] <= hi[ia], axis=1)
            if same:  # each unordered pair once: ties of lo broken by the index
                la, lb = lo[ia, ax], lo[ib, ax]
                ok &= (la < lb) | ((la == lb) & (ia < ib))
                ia, ib = np.minimum(ia, ib), np.maximum(ia, ib)
            if ok.any():
                yield ia[ok], ib[ok]


def segment_hits(P0: np.ndarray, P1: np.ndarray, T: np.ndarray,
                 eps: float = 1e-9) -> np.ndarray:
    """Whether each segment ``P0[i] P1[i]`` crosses the triangle ``T[i]`` strictly
    inside both (Moller-Trumbore; touching, grazing and coplanar contact are not
    crossings).

    Parameters
    ----------
    P0, P1 : (p, 3) array
        Segment end points (m).
    T : (p, 3, 3) array
        Triangles (m).
    eps : float
        Relative margin (1) of the barycentric and segment parameters.

    Returns
    -------
    (p,) bool array
    """
    d = P1 - P0
    A, e1, e2 = T[:, 0], T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]
    h = np.cross(d, e2)
    a = np.einsum("ij,ij->i", h, e1)
    ok = np.abs(a) > eps * np.linalg.norm(d, axis=1) * np.linalg.norm(e1, axis=1) * \
        np.linalg.norm(e2, axis=1)
    f = np.where(ok, 1.0 / np.where(ok, a, 1.0), 0.0)
    s = P0 - A
    u = f * np.einsum("ij,ij->i", s, h)
    q = np.cross(s, e1)
    v = f * np.einsum("ij,ij->i", d, q)
    t = f * np.einsum("ij,ij->i", e2, q)
    return ok & (u > eps) & (v > eps) & (u + v < 1 - eps) & (t > eps) & (t < 1 - eps)


def edges_cross(V: np.ndarray, Fa: np.ndarray, Fb: np.ndarray) -> bool:
    """Whether an edge of surface ``Fa`` crosses a triangle of surface ``Fb`` strictly
    inside both; every edge-triangle pair whose boxes overlap is tested exactly.

    Parameters
    ----------
    V : (V, 3) array
        Vertices (m).
    Fa, Fb : (fa, 3), (fb, 3) int arrays
        Faces of the two surfaces (indices into ``V``).

    Returns
    -------
    bool
    """
    E = np.unique(np.sort(Fa[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
    P0, P1 = V[E[:, 0]], V[E[:, 1]]
    T = V[Fb]
    for ie, it in box_pairs(np.minimum(P0, P1), np.maximum(P0, P1), T.min(axis=1),
                            T.max(axis=1)):
        if segment_hits(P0[ie], P1[ie], T[it]).any():
            return True
    return False
