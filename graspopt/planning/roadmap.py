"""A precomputed roadmap of the joint cube, for fast certified queries.

The self-collision obstacle depends on the hand only, so a roadmap is built
once per hand (and cached in memory): quasi-random configurations with
clearance above ``tau`` (a Halton sequence), each linked to its nearest
neighbours by certified segments. A query connects start and goal to their
nearest certified nodes, runs Dijkstra in the chosen metric and shortens the
result by certified line of sight. It answers in milliseconds, a few percent
longer than the optimised planner.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from ..hand import MDH
from .certify import certify_segments
from .cspace import CSpace
from .thesis import line_of_sight

__all__ = ["Roadmap", "roadmap"]


def _halton(n: int, dim: int = 3) -> np.ndarray:
    primes = [2, 3, 5, 7, 11][:dim]
    out = np.empty((n, dim))
    for d, b in enumerate(primes):
        i = np.arange(1, n + 1)
        f = np.ones(n)
        r = np.zeros(n)
        while np.any(i > 0):
            f = f / b
            r = r + f * (i % b)
            i = i // b
        out[:, d] = r
    return out


class Roadmap:
    """Nodes (k, 3) rad, and certified edges with Euclidean and L-infinity weights."""

    def __init__(self, hand: MDH, n: int = 3000, k: int = 16, tau: float = 1e-3,
                 margin: float = 1e-4, lattice: int | None = None) -> None:
        self.cs = CSpace(hand)
        lo, hi = self.cs.lower, self.cs.upper
        if lattice is None:  # quasi-random nodes, k nearest neighbours
            P = lo + (hi - lo) * _halton(4 * n)
            P = P[self.cs.clearance(P) > tau][:n]
            _, nb = cKDTree(P).query(P, k=k + 1)
            a = np.repeat(np.arange(len(P)), k)
            b = nb[:, 1:].reshape(-1)
        else:  # a lattice with its 26 neighbours: the L-infinity metric's natural graph
            g = np.linspace(lo[0], hi[0], lattice)
            P = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
            idx = np.arange(lattice**3).reshape((lattice,) * 3)
            a_, b_ = [], []
            for d in [(i, j, k_) for i in (-1, 0, 1) for j in (-1, 0, 1) for k_ in (-1, 0, 1)
                      if (i, j, k_) > (0, 0, 0)]:
                sa = tuple(slice(max(0, -x), lattice - max(0, x)) for x in d)
                sb = tuple(slice(max(0, x), lattice - max(0, -x)) for x in d)
                a_.append(idx[sa].ravel())
                b_.append(idx[sb].ravel())
            a, b = np.concatenate(a_), np.concatenate(b_)
            free = self.cs.clearance(P) > tau
            keep_nodes = np.flatnonzero(free)
            remap = -np.ones(len(P), dtype=np.intp)
            remap[keep_nodes] = np.arange(len(keep_nodes))
            ok_e = free[a] & free[b]
            a, b = remap[a[ok_e]], remap[b[ok_e]]
            P = P[keep_nodes]
        self.nodes = P
        self.tree = cKDTree(P)
        keep = a < b if lattice is None else np.ones(len(a), dtype=bool)
        a, b = a[keep], b[keep]
        ok = certify_segments(self.cs, P[a], P[b], margin)
        a, b = a[ok], b[ok]
        D = P[b] - P[a]
        self.margin = margin
        self.graphs = {}
        for metric, w in (("euclidean", np.linalg.norm(D, axis=1)),
                          ("time", np.abs(D).max(axis=1))):
            self.graphs[metric] = (a, b, w)

    def query(self, S: np.ndarray, G: np.ndarray, metric: str, k: int = 16,
              shorten: bool = True):
        """Waypoints from S to G (certified) or None; ``shorten`` applies certified line
        of sight (which favours the Euclidean length)."""
        n = len(self.nodes)
        ends = []
        for p in (S, G):
            _, idx = self.tree.query(p, k=k)
            ok = certify_segments(self.cs, np.repeat(p[None], k, 0), self.nodes[idx],
                                  self.margin)
            if not ok.any():
                return None
            ends.append(idx[ok])
        a, b, w = self.graphs[metric]
        cost = (lambda d: np.linalg.norm(d, axis=-1)) if metric == "euclidean" else \
            (lambda d: np.abs(d).max(axis=-1))
        s_idx, g_idx = n, n + 1
        ea = np.r_[a, np.full(len(ends[0]), s_idx), np.full(len(ends[1]), g_idx)]
        eb = np.r_[b, ends[0], ends[1]]
        ew = np.r_[w, cost(self.nodes[ends[0]] - S), cost(self.nodes[ends[1]] - G)]
        M = coo_matrix((ew, (ea, eb)), shape=(n + 2, n + 2)).tocsr()
        dist, pred = dijkstra(M, directed=False, indices=s_idx, return_predecessors=True)
        if not np.isfinite(dist[g_idx]):
            return None
        path = [g_idx]
        while path[-1] != s_idx:
            path.append(pred[path[-1]])
        pts = np.vstack([self.nodes, S, G])
        W = [pts[i] for i in path[::-1]]
        return line_of_sight(self.cs, W, self.margin) if shorten else W


@lru_cache(maxsize=4)
def roadmap(hand: MDH) -> Roadmap:
    """The cached roadmap of a hand (built on first use)."""
    return Roadmap(hand)


@lru_cache(maxsize=4)
def lattice_roadmap(hand: MDH, n: int = 20) -> Roadmap:
    """The cached 26-neighbour lattice roadmap of a hand (seeds time-optimal paths)."""
    return Roadmap(hand, lattice=n)
