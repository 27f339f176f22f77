"""A precomputed roadmap of the joint cube, for fast certified queries.

The self-collision obstacle depends on the hand only, so a roadmap is built
once per hand (and cached in memory): quasi-random configurations with
clearance above ``tau`` (a Halton sequence), each linked to its nearest
neighbours by certified segments, with an all-pairs table of shortest
distances and predecessors per metric (computed on first use). A query
connects start and goal to their nearest nodes by certified segments and
reads the cheapest combination from the table: about 0.2 ms. The table is
built at a roadmap's 8th query in a metric (or by :meth:`Roadmap.precompute`),
so that one-off callers do not pay its 2 s; before that, and on lattice
roadmaps (too large for a table), queries run Dijkstra.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra, shortest_path
from scipy.spatial import cKDTree

from ..errors import InvalidInputError
from ..hand import MDH
from .certify import certify_segments, screen_segments
from .cspace import CSpace
from .path import SEGMENT_COST
from .thesis import line_of_sight

__all__ = ["Roadmap", "roadmap", "lattice_roadmap", "APSP_LIMIT"]

APSP_LIMIT = 4000  # roadmaps up to this many nodes answer from an all-pairs table...
TABLE_AFTER = 8  # ...built at their 8th query in a metric (Dijkstra per query before)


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
        self._tables: dict = {}
        self._queries: dict = {}
        self.graphs = {}
        for metric, w in (("euclidean", np.linalg.norm(D, axis=1)),
                          ("time", np.abs(D).max(axis=1))):
            self.graphs[metric] = (a, b, w)

    def _table(self, metric: str):
        """All-pairs shortest distances and predecessors in ``metric`` (computed on
        first use: about 2 s and 54 MB for 3,000 nodes, float32 and int16)."""
        if metric not in self._tables:
            a, b, w = self.graphs[metric]
            n = len(self.nodes)
            M = coo_matrix((w, (a, b)), shape=(n, n)).tocsr()
            D, P = shortest_path(M, method="D", directed=False, return_predecessors=True)
            self._tables[metric] = (D.astype(np.float32), P.astype(np.int16))
        return self._tables[metric]

    def precompute(self, metric: str) -> None:
        """Build the all-pairs table of ``metric`` now (about 2 s), so that every later
        query reads it; planners in loops call this once up front."""
        if metric not in self.graphs:
            raise InvalidInputError(f"metric must be one of {tuple(self.graphs)}, got {metric!r}")
        self._table(metric)

    def _ends(self, S: np.ndarray, G: np.ndarray, k: int, certify: bool):
        """Connections of S and G to their k nearest nodes, certified (or, with
        ``certify=False``, only screened by sampling), or None."""
        _, idx = self.tree.query(np.array([S, G]), k=k)
        A = np.repeat(np.array([S, G]), k, 0)
        B = self.nodes[idx.ravel()]
        if certify:
            ok = certify_segments(self.cs, A, B, self.margin)
        else:
            ok = screen_segments(self.cs, A, B, 2 * self.margin)
        ok = ok.reshape(2, k)
        if not (ok[0].any() and ok[1].any()):
            return None
        return idx[0][ok[0]], idx[1][ok[1]]

    def query(self, S: np.ndarray, G: np.ndarray, metric: str, k: int = 16,
              shorten: bool = True, certify: bool = True):
        """Waypoints (p, 3) from S to G, or None.

        S and G connect to their ``k`` nearest nodes by certified segments; the
        cheapest combination comes from the all-pairs table (Halton roadmaps of up
        to ``APSP_LIMIT`` nodes, from their ``TABLE_AFTER``-th query in a metric on,
        or after :meth:`precompute`) or else a Dijkstra search (a few ms). ``shorten``
        applies certified line of sight (which favours the Euclidean length). With
        ``certify=False`` the connections are only screened by sampling and the
        caller must certify the first and last segments (the roadmap's own edges
        are certified at its margin).
        """
        ends = self._ends(S, G, k, certify)
        if ends is None:
            return None
        iS, iG = ends
        cost = SEGMENT_COST[metric]
        cS, cG = cost(self.nodes[iS] - S), cost(self.nodes[iG] - G)
        self._queries[metric] = self._queries.get(metric, 0) + 1
        if metric in self._tables or (len(self.nodes) <= APSP_LIMIT and
                                      self._queries[metric] >= TABLE_AFTER):
            D, P = self._table(metric)
            tot = cS[:, None] + D[np.ix_(iS, iG)] + cG[None, :]
            u, v = np.unravel_index(int(np.argmin(tot)), tot.shape)
            if not np.isfinite(tot[u, v]):
                return None
            u, v = int(iS[u]), int(iG[v])
            path = [v]
            while path[-1] != u:
                path.append(int(P[u, path[-1]]))
            W = np.vstack([S, self.nodes[path[::-1]], G])
        else:
            n = len(self.nodes)
            a, b, w = self.graphs[metric]
            ea = np.concatenate([a, np.full(len(iS), n), np.full(len(iG), n + 1)])
            eb = np.concatenate([b, iS, iG])
            M = coo_matrix((np.concatenate([w, cS, cG]), (ea, eb)),
                           shape=(n + 2, n + 2)).tocsr()
            dist, pred = dijkstra(M, directed=False, indices=n, return_predecessors=True)
            if not np.isfinite(dist[n + 1]):
                return None
            path = [n + 1]
            while path[-1] != n:
                path.append(pred[path[-1]])
            W = np.vstack([self.nodes, S, G])[path[::-1]]
        return np.array(line_of_sight(self.cs, W, self.margin)) if shorten else W


@lru_cache(maxsize=4)
def roadmap(hand: MDH) -> Roadmap:
    """The cached roadmap of a hand (built on first use)."""
    return Roadmap(hand)


@lru_cache(maxsize=4)
def lattice_roadmap(hand: MDH, n: int = 20) -> Roadmap:
    """The cached 26-neighbour lattice roadmap of a hand (seeds time-optimal paths)."""
    return Roadmap(hand, lattice=n)
