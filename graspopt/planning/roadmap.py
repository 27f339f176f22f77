"""A precomputed roadmap of the joint cube, for fast certified queries.

The self-collision obstacle depends on the hand only, so a roadmap is built
once per hand: quasi-random configurations with clearance above ``tau`` (a
Halton sequence), each linked to its nearest neighbours by certified
segments. A query connects start and goal to their nearest nodes by
certified segments and picks the cheapest combination ``c(S, u) + D(u, v)
+ c(v, G)`` over the start's nodes ``u`` and the goal's nodes ``v``, with
``D`` the graph distances from ``u``: rows of an all-pairs table (float32
distances, int16 predecessors), each row computed by one Dijkstra search
the first time a query needs it and kept (:meth:`Roadmap.precompute` fills
the table up front, about 2 s per metric for 3,000 nodes; the
``TABLE_AFTER``-th query in a metric that needs new rows does the same, so
that frequent callers stop paying for rows). A row is the same whenever it
is computed, so a query's answer does not depend on which queries came
before: only its time does (about 10 ms with cold rows, 0.1 ms warm).
Lattice roadmaps (too large for a table) run one Dijkstra search per query.

:class:`RoadmapCache` keeps one roadmap per hand (by value) for callers that
do not own one; :data:`DEFAULT_ROADMAPS` is the cache :func:`graspopt.plan_path`
uses when it is given no ``roadmap``. Dropping it (``DEFAULT_ROADMAPS.clear()``)
frees the memory and changes no answer.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from ..errors import InvalidInputError
from ..hand import MDH
from . import _kernels
from .certify import certify_segments, screen_segments
from .cspace import CSpace
from .path import SEGMENT_COST
from .shorten import line_of_sight

__all__ = ["Roadmap", "RoadmapCache", "DEFAULT_ROADMAPS", "roadmap", "lattice_roadmap",
           "APSP_LIMIT", "TABLE_AFTER"]

APSP_LIMIT = 4000  # roadmaps up to this many nodes answer from all-pairs rows
TABLE_AFTER = 8  # the 8th query in a metric that needs new rows fills the whole table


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


def _lattice_graph(cs: CSpace, lattice: int, tau: float):
    """Nodes of a lattice^3 grid of the cube out of ``O'`` and their 26-neighbour edges."""
    lo, hi = cs.lower, cs.upper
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
    free = cs.clearance(P) > tau
    keep_nodes = np.flatnonzero(free)
    remap = -np.ones(len(P), dtype=np.intp)
    remap[keep_nodes] = np.arange(len(keep_nodes))
    ok_e = free[a] & free[b]
    return P[keep_nodes], remap[a[ok_e]], remap[b[ok_e]]


class Roadmap:
    """Nodes (k, 3) rad, and certified edges with Euclidean and L-infinity weights.

    Parameters
    ----------
    hand : MDH
    n : int
        Halton nodes kept (those with clearance above ``tau``).
    k : int
        Nearest neighbours each node is linked to.
    tau : float
        Clearance (m) a node must have.
    margin : float
        Clearance (m) every edge is certified to keep.
    lattice : int, optional
        Instead of Halton nodes, a ``lattice^3`` grid with 26-neighbour edges (the
        L-infinity metric's natural graph).
    """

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
            keep = a < b
            a, b = a[keep], b[keep]
        else:
            P, a, b = _lattice_graph(self.cs, lattice, tau)
        self.nodes = P
        self.tree = cKDTree(P)
        ok = certify_segments(self.cs, P[a], P[b], margin)
        a, b = a[ok], b[ok]
        D = P[b] - P[a]
        self.margin = margin
        self.tabled = lattice is None and len(P) <= APSP_LIMIT
        self.graphs = {}
        self._csr = {}
        self._rows: dict = {}
        self._cold: dict = {}  # queries per metric that needed new rows (timing only)
        self._lattices: dict = {}
        m = len(P)
        for metric, w in (("euclidean", np.linalg.norm(D, axis=1)),
                          ("time", np.abs(D).max(axis=1))):
            self.graphs[metric] = (a, b, w)
            M = coo_matrix((np.r_[w, w], (np.r_[a, b], np.r_[b, a])), shape=(m, m))
            self._csr[metric] = M.tocsr()

    @property
    def hand(self) -> MDH:
        return self.cs.hand

    def _check_metric(self, metric: str) -> None:
        if metric not in self.graphs:
            raise InvalidInputError(f"metric must be one of {tuple(self.graphs)}, got {metric!r}")

    def rows(self, metric: str, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Graph distances (float32) and predecessors (int16) from nodes ``idx``, shapes
        ``(len(idx), n)``: rows of the all-pairs table, computed (one Dijkstra search
        per row) where not yet known."""
        D, P = self._table_with(metric, idx)
        idx = np.asarray(idx, dtype=np.intp)
        return D[idx], P[idx]

    def _table_with(self, metric: str, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The all-pairs table ``(D, P)`` (n, n) with at least the rows ``idx`` filled."""
        self._check_metric(metric)
        if metric not in self._rows:
            n = len(self.nodes)
            self._rows[metric] = (np.zeros((n, n), np.float32), np.zeros((n, n), np.int16),
                                  np.zeros(n, dtype=bool))
        D, P, have = self._rows[metric]
        miss = ~have[idx]
        if miss.any():
            self._cold[metric] = self._cold.get(metric, 0) + 1
            if self._cold[metric] >= TABLE_AFTER:  # frequent caller: fill the table now
                todo = np.flatnonzero(~have)
            else:
                todo = np.unique(np.asarray(idx, dtype=np.intp)[miss])
            for chunk in np.array_split(todo, max(1, len(todo) // 256)):
                d, p = dijkstra(self._csr[metric], directed=True, indices=chunk,
                                return_predecessors=True)
                D[chunk], P[chunk] = d, p
                have[chunk] = True
        return D, P

    def precompute(self, metric: str) -> None:
        """Fill the all-pairs table of ``metric`` now (about 2 s for 3,000 nodes), so
        that no later query waits for a row; it changes no answer."""
        self._check_metric(metric)
        if self.tabled:
            self.rows(metric, np.arange(len(self.nodes)))

    def table(self, metric: str) -> tuple[np.ndarray, np.ndarray]:
        """The full all-pairs table ``(D, P)`` of ``metric`` (computed as needed)."""
        self.precompute(metric)
        D, P, _ = self._rows[metric]
        return D, P

    def lattice(self, n: int) -> Roadmap:
        """The ``n^3`` lattice roadmap of the same hand (built on first use, kept)."""
        if n not in self._lattices:
            self._lattices[n] = Roadmap(self.hand, lattice=n)
        return self._lattices[n]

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

    def _route_table(self, S, G, iS, iG, cS, cG, metric):
        D, P = self._table_with(metric, iS)
        path = _kernels.best_route(D, P, np.asarray(iS, np.int64), np.asarray(iG, np.int64),
                                   cS, cG)
        if not len(path):
            return None
        return np.vstack([S, self.nodes[path], G])

    def _route_dijkstra(self, S, G, iS, iG, cS, cG, metric):
        n = len(self.nodes)
        a, b, w = self.graphs[metric]
        ea = np.concatenate([a, np.full(len(iS), n), np.full(len(iG), n + 1)])
        eb = np.concatenate([b, iS, iG])
        M = coo_matrix((np.concatenate([w, cS, cG]), (ea, eb)), shape=(n + 2, n + 2)).tocsr()
        dist, pred = dijkstra(M, directed=False, indices=n, return_predecessors=True)
        if not np.isfinite(dist[n + 1]):
            return None
        path = [n + 1]
        while path[-1] != n:
            path.append(pred[path[-1]])
        return np.vstack([self.nodes, S, G])[path[::-1]]

    def query(self, S: np.ndarray, G: np.ndarray, metric: str, k: int = 16,
              shorten: bool = True, certify: bool = True):
        """Waypoints (p, 3) from S to G, or None.

        S and G connect to their ``k`` nearest nodes by certified segments; the
        cheapest combination comes from the all-pairs rows of the start's nodes
        (Halton roadmaps of up to ``APSP_LIMIT`` nodes) or else one Dijkstra search
        (lattices). ``shorten`` applies certified line of sight (which favours the
        Euclidean length). With ``certify=False`` the connections are only screened
        by sampling and the caller must certify the first and last segments (the
        roadmap's own edges are certified at its margin).
        """
        self._check_metric(metric)
        ends = self._ends(S, G, k, certify)
        if ends is None:
            return None
        iS, iG = ends
        cost = SEGMENT_COST[metric]
        cS, cG = cost(self.nodes[iS] - S), cost(self.nodes[iG] - G)
        route = self._route_table if self.tabled else self._route_dijkstra
        W = route(S, G, iS, iG, cS, cG, metric)
        if W is None:
            return None
        return np.array(line_of_sight(self.cs, W, self.margin)) if shorten else W


class RoadmapCache:
    """One Halton roadmap per hand (keyed by the hand's parameters), built on first use.

    The cache only saves time: a roadmap's answers do not depend on its history.
    """

    def __init__(self, maxsize: int = 4) -> None:
        self.maxsize = maxsize
        self._maps: dict = {}
        self._last: tuple = (None, None)  # the last hand object asked for and its roadmap
        self.memo: dict = {}  # what callers derive from the cached roadmaps (emptied with them)

    def get(self, hand: MDH) -> Roadmap:
        """The roadmap of ``hand`` (built now if not cached)."""
        last, road = self._last
        if hand is last:  # the same (frozen) hand object: no hashing of its parameters
            return road
        if hand not in self._maps:
            if len(self._maps) >= self.maxsize:
                self._maps.pop(next(iter(self._maps)))
                self._last = (None, None)
                self.memo.clear()
            self._maps[hand] = Roadmap(hand)
        road = self._maps[hand]
        self._last = (hand, road)
        return road

    def clear(self) -> None:
        self._maps.clear()
        self._last = (None, None)
        self.memo.clear()


#: The cache :func:`graspopt.plan_path` uses when it is not given a ``roadmap``.
DEFAULT_ROADMAPS = RoadmapCache()


def roadmap(hand: MDH) -> Roadmap:
    """The roadmap of a hand in :data:`DEFAULT_ROADMAPS` (built on first use)."""
    return DEFAULT_ROADMAPS.get(hand)


def lattice_roadmap(hand: MDH, n: int = 20) -> Roadmap:
    """The 26-neighbour lattice roadmap of a hand (seeds time-optimal paths), kept by
    the hand's roadmap in :data:`DEFAULT_ROADMAPS`."""
    return roadmap(hand).lattice(n)
