"""The exact maximal inscribed circle of any polygon, holes included.

1. Convex polygons (``info["global"] == "convex-lp"``): the Chebyshev LP in
   ``(c, r)`` by the dense cutting-plane method of :mod:`._convex` (compiled;
   the bounding box and the edges extreme in 8 directions, then the most
   violated edge at a time, each optimum on its plane by vertex enumeration).
   The answer is the vertex of three edge lines, to machine precision; a
   hole-free ring takes it in one compiled call with its contacts.
2. Other polygons, global search (:mod:`.search`, compiled):

   - small ones (at most 10 edges and reflex vertices): every point
     equidistant from three features is computed in closed form (about a
     vertex of the triple: slivers keep their digits) and scored by its true
     clearance: global and exact, no search (``"enumeration"``);
   - larger ones: a branch and bound over squares of the bounding box to 1e-7
     of the size (``info["radius_bound"]`` is the proven upper bound on the
     radius; a cell's bound is the distance from its corners to its centre's
     nearest boundary point; clearances from a grid index of the segments from
     64 of them, :mod:`._grid`, and from per-cell segment lists in small cells;
     a cell decided by three features is solved in closed form, a listed cell
     also bounded by the mean distance to its two nearest segments, and the
     optimum found certifies a disc about it where no cell needs splitting),
     then the same closed-form solve on the features within a band of its
     answer (``"branch-and-bound"``). GEOS at 1e-6 of the size (or
     1e-4 of the radius for thin sections) is the fallback when the branch and
     bound runs out of its cell budget (``"geos"``).

3. Exact local solve where step 2 leaves one (crowded bands, the GEOS
   fallback, a failed convex LP): sequential linear programming in ``(c, r)``.
   The distance to a segment ``S`` is bounded below by its tangent plane at
   the current centre, ``dist(c', S) >= u . (c' - p)`` with ``p`` the closest
   point and ``u`` the unit direction from ``p`` (``S`` is convex), so each
   step's small LP (max r subject to these planes and a trust region) yields
   a circle that really is inscribed, the radius grows monotonically, and at
   the fixed point the planes are exact.
4. Ties: when the circle can slide between two antiparallel edges (a strip,
   a long rectangle), both ends of the slide are computed exactly and the
   documented rule picks one: prefer three contacts (the ends have them), then
   the centre nearest the area centroid. The other end is kept in ``ties``.
   A convex hole-free ring resolves its slide in one compiled call
   (:func:`.ring.slide_circle`); :func:`_resolve_slide` is the general route's.

Tolerances are tied to the coordinates' rounding (a few ulps of the largest
coordinate), never to the radius alone: far from the origin and on thin
slivers the radius is exact to the coordinates' own precision, and the
separation class uses the angle that rounding subtends at the radius.

Known limit: two *separate* local maxima whose radii differ by less than the
global search's tolerance (1e-7 of the size) are not told apart; the circle
returned is exact in its basin. ``info["global"]`` says which route ran.
"""

from __future__ import annotations

import itertools

import numpy as np
import shapely

from .._validate import as_array, as_scalar
from ..geometry import Object2D
from .result import (
    GAP_TOL,
    InscribedCircle,
    contact_arrays,
    gap_tolerance,
    make_circle,
    ring_result,
)
from .ring import SEPARATIONS, ring_solve, slide_circle
from .search import BNB_EPS, Route, Search, global_search

__all__ = ["exact_mic"]

EPS = float(np.finfo(float).eps)

#: Above this many rows the step LP goes to HiGHS instead of vertex enumeration.
ENUM_ROWS = 16


#: The cutting-plane step LP (:func:`_cuts`) gives up after this many rounds (to HiGHS).
CUT_ROUNDS = 60


def _triples(k: int) -> np.ndarray:
    return np.array(list(itertools.combinations(range(k), 3)), dtype=np.intp).reshape(-1, 3)


_TRIPLES = {k: _triples(k) for k in range(3, ENUM_ROWS + 1)}


def _vertex(A, b, rows):
    """The vertex defined by three rows, if it is feasible and optimal for max r."""
    M = A[rows]
    try:
        x = np.linalg.solve(M, b[rows])
        lam = np.linalg.solve(M.T, np.array([0.0, 0.0, 1.0]))
    except np.linalg.LinAlgError:
        return None
    tol = 1e-12 * (1.0 + np.abs(b).max())
    if (A @ x - b).max() > tol or lam.min() < -1e-12 * (1.0 + np.abs(lam).max()):
        return None
    return x


#: A triple of rows is dropped before the exact enumeration only when its determinant
#: (by cofactors) is at least this times the cube of its largest entry, so that its
#: condition number is at most ``18 / SURE_DET`` ...
SURE_DET = 1e-3
#: ... and its vertex by Cramer's rule violates a row by more than the feasibility
#: tolerance plus this times ``3 s |x| + max |b|`` (``s`` the triple's largest entry).
#: LU with partial pivoting and Cramer's rule on such a triple agree to about
#: ``1e-9 (s |x| + max |b|)`` at worst (forward error bounds, growth at most 4), so a
#: triple dropped is one the exact enumeration finds infeasible.
SURE_MARGIN = 1e-8
#: The prefilter runs on enumerations of at least this many rows (220 triples and more);
#: on fewer it costs more than the solves it saves.
PREFILTER_ROWS = 12


def _pair_index(k: int) -> np.ndarray:
    """For each triple (i, j, l) of ``_TRIPLES[k]``, the flat indices in a (k, k) table
    of the row pairs (j, l), (l, i), (i, j): the cross products of the adjugate."""
    T = _TRIPLES[k]
    return np.c_[T[:, 1] * k + T[:, 2], T[:, 2] * k + T[:, 0], T[:, 0] * k + T[:, 1]]


_PAIRS: dict = {}


def _plausible(A, b, T, tol):
    """Which triples ``T`` (``_TRIPLES[len(A)]``) of rows of ``A`` may give a feasible
    vertex: a superset of those :func:`_enumerate` keeps (every triple not well
    conditioned, and those whose vertex, by Cramer's rule, is feasible within a margin;
    see ``SURE_MARGIN``)."""
    k = A.shape[0]
    I = _PAIRS.get(k)
    if I is None:
        I = _PAIRS[k] = _pair_index(k)
    x, y, z = A[:, 0], A[:, 1], A[:, 2]
    # every pair's cross product A[j] x A[l], then the adjugate of each triple (its
    # columns); written out by components (numpy's reductions over an axis of 3 are slow)
    P = np.stack((np.multiply.outer(y, z) - np.multiply.outer(z, y),
                  np.multiply.outer(z, x) - np.multiply.outer(x, z),
                  np.multiply.outer(x, y) - np.multiply.outer(y, x)), axis=-1).reshape(k * k, 3)
    C = P[I]  # (n, 3, 3): C[:, m] is the adjugate's column m
    a = A[T[:, 0]]
    det = a[:, 0] * C[:, 0, 0] + a[:, 1] * C[:, 0, 1] + a[:, 2] * C[:, 0, 2]
    row = np.abs(A).max(axis=1)
    s = np.maximum(np.maximum(row[T[:, 0]], row[T[:, 1]]), row[T[:, 2]])
    well = np.abs(det) >= SURE_DET * s**3
    B = b[T]
    V = (B[:, 0, None] * C[:, 0] + B[:, 1, None] * C[:, 1] + B[:, 2, None] * C[:, 2]) \
        / np.where(well, det, 1.0)[:, None]
    viol = (A @ V.T - b[:, None]).max(axis=0)
    big = np.maximum(np.maximum(np.abs(V[:, 0]), np.abs(V[:, 1])), np.abs(V[:, 2]))
    margin = tol + SURE_MARGIN * (3.0 * s * big + np.abs(b).max())
    return ~well | ~(viol > margin)


def _enumerate(A, b, c_ref):
    """max r s.t. A @ (x, y, r) <= b by vertex enumeration; ties: nearest ``c_ref``.

    Of ``PREFILTER_ROWS`` rows or more, only the triples :func:`_plausible` keeps are
    solved: each triple's determinant, solve and feasibility are its own (LAPACK on each
    matrix), so the answer is the enumeration's over every triple."""
    k = A.shape[0]
    T = _TRIPLES.get(k)
    if T is None:
        T = _TRIPLES[k] = _triples(k)
    if k >= PREFILTER_ROWS:
        T = T[_plausible(A, b, T, 1e-12 * (1.0 + np.abs(b).max()))]
    M = A[T]
    det = np.linalg.det(M)
    ok = np.abs(det) > 1e-13 * np.abs(M).max(axis=(1, 2)) ** 3
    if not ok.any():
        return None, None
    T, M = T[ok], M[ok]
    sol = np.linalg.solve(M, b[T][..., None])[..., 0]
    feas = ((sol @ A.T - b) <= 1e-12 * (1.0 + np.abs(b).max())).all(axis=1)
    if not feas.any():
        return None, None
    sol, T = sol[feas], T[feas]
    rmax = sol[:, 2].max()
    near = np.flatnonzero(sol[:, 2] >= rmax - 1e-15 * (1.0 + abs(rmax)))
    j = near[np.argmin(np.hypot(*(sol[near, :2] - c_ref).T))]
    return sol[j], T[j]


def _highs(A, b):
    from ..solvers import ConicProblem, Status, solve

    res = solve(ConicProblem.from_blocks([0.0, 0.0, -1.0], ineq=(A, b)), solver="highs")
    if res.status is not Status.OPTIMAL:
        return None, None
    # HiGHS is feasible to ~1e-7 only: re-solve exactly on its most active rows
    near = np.argsort(b - A @ res.x)[: ENUM_ROWS - 4]
    x, rows = _enumerate(A[near], b[near], res.x[:2])
    if x is None or (A @ x - b).max() > 1e-12 * (1.0 + np.abs(b).max()):
        return None, None
    return x, near[rows]


def _cuts(A, b, c_ref):
    """The step LP of many rows by cutting planes on a working set of at most
    ``ENUM_ROWS`` rows: vertex enumeration on the nearest ``ENUM_ROWS - 4`` feature
    rows and the 4 box rows, then on the vertex's three rows, the box rows and the
    most violated rows, until the vertex meets every row to ``1e-12 (1 + max |b|)``.
    None after ``CUT_ROUNDS`` rounds or when the optimum is not a simple vertex
    (:func:`_simple`): HiGHS then decides.

    The rows of ``A`` are the features nearest first, then the 4 box rows
    (:func:`_slp`). Each round's vertex is optimal on its three rows (the
    enumeration's maximum, certified by their multipliers), so the next round's
    optimum, on those rows and rows the vertex violates, is lower: no working set
    comes back and the rounds end. The answer is the vertex that :func:`_highs`
    returns whenever the optimum is a simple vertex: both are the exact solve of its
    three rows (HiGHS's most active rows contain them), and the LU of a 3 x 3 system
    with partial pivoting does not depend on the order of its rows (short of ties
    between pivots' magnitudes).
    """
    m = A.shape[0]
    tol = 1e-12 * (1.0 + np.abs(b).max())
    box = np.arange(m - 4, m)
    W = np.r_[np.arange(ENUM_ROWS - 4), box]
    for _ in range(CUT_ROUNDS):
        x, rows = _enumerate(A[W], b[W], c_ref)
        if x is None:
            return None, None
        R = W[rows]
        viol = A @ x - b
        bad = np.flatnonzero(viol > tol)
        if not len(bad):
            return (x, R) if _simple(A, b, x, R) else (None, None)
        keep = np.unique(np.r_[R, box])
        W = np.r_[keep, bad[_most(-viol[bad], ENUM_ROWS - len(keep))]]
    return None, None


def _most(v, m):
    """``np.argsort(v, kind="stable")[:m]`` (m >= 1) without sorting all of ``v``: the
    values up to the m-th least (ties included) sorted."""
    if len(v) <= m:
        return np.argsort(v, kind="stable")
    cand = np.flatnonzero(v <= np.partition(v, m - 1)[m - 1])
    return cand[np.argsort(v[cand], kind="stable")[:m]]


def _simple(A, b, x, rows) -> bool:
    """Whether the vertex ``x`` of ``rows`` is the LP's only optimum, with a margin: no
    fourth row within ``1e-9 (1 + max |b|)`` of active, every multiplier of its three
    rows above ``1e-9`` of the largest, and at most ``ENUM_ROWS - 4`` rows within
    ``1e-5 (1 + max |b|)`` (so that the rows :func:`_highs` finds most active at
    HiGHS's point, feasible to ~1e-7, contain its three). Elsewhere (a degenerate
    vertex, an optimal edge, a crowd of nearly active rows) the optimum
    :func:`_highs` picks is HiGHS's, so HiGHS decides."""
    slack = b - A @ x
    scale = 1.0 + np.abs(b).max()
    if (slack <= 1e-9 * scale).sum() > 3 or (slack <= 1e-5 * scale).sum() > ENUM_ROWS - 4:
        return False
    try:
        lam = np.linalg.solve(A[rows].T, np.array([0.0, 0.0, 1.0]))
    except np.linalg.LinAlgError:
        return False
    return bool(lam.min() > 1e-9 * np.abs(lam).max())


def _step_lp(A, b, c_ref, warm_rows):
    if warm_rows is not None and len(warm_rows) == 3:
        x = _vertex(A, b, warm_rows)
        if x is not None:
            return x, warm_rows
    if A.shape[0] <= ENUM_ROWS:
        return _enumerate(A, b, c_ref)
    x, rows = _cuts(A, b, c_ref)
    if x is not None:
        return x, rows
    return _highs(A, b)


def _stable_order(x: np.ndarray) -> np.ndarray:
    """``np.argsort(x, kind="stable")`` of values ``x`` without NaN: on many values by
    numpy's default (unstable, faster) sort, then each value's rank among the distinct
    ones and its index as one integer key, which no two share, so that any sort of the
    keys gives the stable order."""
    n = len(x)
    if n < 256:
        return np.argsort(x, kind="stable")
    o = np.argsort(x)
    xs = x[o]
    rank = np.empty(n, dtype=np.int64)
    rank[0] = 0
    np.cumsum(xs[1:] != xs[:-1], out=rank[1:])
    return o[np.argsort(rank * n + o)]


def _select(d, t, nxt, r, band):
    """Features within ``band`` of the radius, nearest first, one per closest point
    (two edges whose closest point is their shared vertex give the same plane)."""
    idx = np.flatnonzero(d <= r + band)
    idx = idx[_stable_order(d[idx])]
    if len(idx) > 1:
        ti = t[idx]
        # key: the segment for interior points and starts; the next one for ends
        key = np.where(ti >= 1.0, nxt[idx], idx) * 2 + ((ti > 0.0) & (ti < 1.0))
        # the first of each key in this order (what np.unique's first indices keep),
        # without sorting the keys: each key's least position
        pos = np.arange(len(idx))
        first = np.full(2 * len(d) + 2, len(idx))
        np.minimum.at(first, key, pos)
        idx = idx[first[key] == pos]
    return idx


def _warm_rows(warm: list[int], J: np.ndarray, where: np.ndarray) -> np.ndarray | None:
    """The rows of this step's LP (features ``J``, then the 4 box rows) holding the last
    vertex's keys ``warm`` (segment ids; box k as -1 - k), or None when a segment of them
    is no longer selected. ``where`` (segment id -> row) is set on ``J`` here; a stale
    entry points past ``J`` or to a row holding another segment (``J`` holds distinct ids).
    """
    nJ = len(J)
    where[J] = np.arange(nJ)
    rows = []
    for w in warm:
        if w < 0:
            rows.append(nJ - 1 - w)
            continue
        i = int(where[w])
        if i >= nJ or J[i] != w:
            return None
        rows.append(i)
    return np.array(rows, dtype=np.intp)


# size: the sequential LP's iteration with its stopping rules in one loop
def _slp(obj: Object2D, c0: np.ndarray, rho0: float, max_iter: int = 100):
    seg = obj.segments
    L = obj.size
    c = np.asarray(c0, dtype=float).copy()
    d, px, py, t = seg.closest_columns(c)
    r = float(d.min())
    rho = rho0
    # the last vertex's rows as keys: segment ids, box k as -1 - k
    warm: list[int] | None = None
    where = np.zeros(len(seg.a), dtype=np.intp)  # segment id -> its row (valid on J)
    it = stall = 0
    while it < max_iter:
        it += 1  # noqa: B007 (returned)
        J = _select(d, t, seg.next, r, 3.0 * rho)
        pJ = np.column_stack((px[J], py[J]))
        u = (c - pJ) / d[J][:, None]
        nJ = len(J)
        A = np.zeros((nJ + 4, 3))
        b = np.zeros(nJ + 4)
        A[:nJ, :2] = -u
        A[:nJ, 2] = 1.0
        b[:nJ] = -(u * pJ).sum(axis=1)
        A[nJ:, :2] = [[1, 0], [-1, 0], [0, 1], [0, -1]]
        b[nJ:] = [c[0] + rho, rho - c[0], c[1] + rho, rho - c[1]]
        rows = None
        if warm is not None:
            rows = _warm_rows(warm, J, where)
        elif nJ >= 3:
            rows = np.arange(3)  # first guess: the three nearest features
        v, vrows = _step_lp(A, b, c, rows)
        if v is None:
            rho *= 0.25
            if rho < 1e-16 * L:
                break
            continue
        warm = None if vrows is None else \
            [int(J[i]) if i < nJ else nJ - 1 - i for i in map(int, vrows)]
        cn = v[:2]
        dn, pxn, pyn, tn = seg.closest_columns(cn)
        rn = float(dn.min())
        step = float(np.abs(cn - c).max())
        if rn < r - 1e-14 * L:  # numerical trouble: never go downhill
            rho *= 0.25
            warm = None
            if rho < 1e-16 * L:
                break
            continue
        hit_box = warm is not None and min(warm) < 0
        gain = rn - r
        c, d, px, py, t, r = cn, dn, pxn, pyn, tn, rn
        rho = 4.0 * rho if hit_box else max(4.0 * step, 1e-15 * L)
        if step <= 1e-15 * L and not hit_box:
            break
        # stalled at rounding level (the vertex sits inside a box of a few ulps)
        stall = stall + 1 if (gain <= 1e-16 * L and step <= 1e-13 * L) else 0
        if stall >= 3:
            break
    return c, r, it


def _slide_ends(obj: Object2D, c: np.ndarray, r: float, e: np.ndarray,
                slack: float | None = None) -> float:
    """Largest t >= 0 with the disc (c + t e, r - slack) still inside (analytic, all
    segments); ``slack`` (m) defaults to ``1e-10 r``."""
    seg = obj.segments
    # tangent edges stay at exactly r along the slide
    rr = r * (1 - 1e-10) if slack is None else r - slack
    t_hit = np.full(len(seg.a), np.inf)
    for end in (seg.a, seg.a + seg.d):  # discs at the endpoints
        w = c - end
        we = w @ e
        disc = we * we - ((w * w).sum(axis=1) - rr * rr)
        ok = disc >= 0
        t1 = -we - np.sqrt(np.where(ok, disc, 0.0))
        t2 = -we + np.sqrt(np.where(ok, disc, 0.0))
        t = np.where(t1 > 1e-15, t1, np.where(t2 > 1e-15, 0.0, np.inf))
        t_hit = np.minimum(t_hit, np.where(ok, t, np.inf))
    # the band |n . (x - a)| < rr over the segment's extent
    n = seg.normal
    ne = n @ e
    h = ((c - seg.a) * n).sum(axis=1)
    L = np.sqrt(seg.length2)
    dirs = seg.d / L[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        for target in (rr, -rr):
            t = (target - h) / ne
            x = c + t[:, None] * e
            s = ((x - seg.a) * dirs).sum(axis=1)
            inside_band = np.abs(h) < rr
            valid = (t > 1e-15) & (s >= 0) & (s <= L) & ~inside_band & np.isfinite(t)
            t_hit = np.minimum(t_hit, np.where(valid, t, np.inf))
    return float(t_hit.min())


def _check_options(global_tol: object, prefer: object) -> None:
    if global_tol is not None:
        as_scalar("exact MIC: global_tol", global_tol, low=0.0, strict_low=True, unit="m")
    if prefer is not None:
        as_array("exact MIC: prefer (a point x, y in metres)", prefer, (2,))


def exact_mic(obj: Object2D, global_tol: float | None = None,
              prefer: np.ndarray | None = None) -> InscribedCircle:
    """The maximal inscribed circle to machine precision, with all its contacts.

    Parameters
    ----------
    obj : Object2D
        Any valid polygon, holes allowed.
    global_tol : float, optional
        GEOS tolerance of the global search (m); default ``1e-2 * size`` for
        convex polygons, else ``min(1e-6 * size, 1e-4 * radius)``.
        The answer is global whenever no other local maximum is within this
        tolerance. Small polygons are enumerated instead (unless this is given).
    prefer : ndarray, shape (2,), optional
        Tie-break point (default: the area centroid).
    """
    if global_tol is not None or prefer is not None:
        _check_options(global_tol, prefer)
    L = obj.size
    iters, gtol = 0, 0.0
    slide = None
    if getattr(obj, "convex_ring", False) and global_tol is None:
        # the convex route in one compiled call (:mod:`.ring`)
        buf, k, r, max_gap, code = ring_solve(obj)
        if k > 0:
            return ring_result(buf, k, r, max_gap, SEPARATIONS[code])
        if k < 0:  # a slide along a gap of pi, resolved in one more compiled call
            m = slide_circle(obj, buf, k, None if prefer is None else np.asarray(prefer, float))
            if m is not None:
                return m
            slide = (buf[0, 0:2].copy(), r, None, {"global": "convex-lp",
                     "steps": int(buf[0, 3]), "iterations": 0, "global_tol": 0.0})
    if slide is not None:  # the convex LP's circle, to slide along its gap of pi
        found = Search(Route.FOUND, slide[0], slide[1], info=slide[3])
    elif global_tol is not None:  # the caller's tolerance: the GEOS route
        found = Search(Route.GEOS)
    else:
        found = global_search(obj)
    c, r, info = found.center, found.radius, dict(found.info)
    if found.route is Route.POLISH:  # the band was crowded: polish the search's point
        gtol = BNB_EPS * L
        c, r, iters = _slp(obj, found.start, rho0=max(1e3 * gtol, 1e-9 * L))
    elif found.route is Route.GEOS:
        info = {"global": "geos"}
        if obj.is_convex and global_tol is None:
            # the clearance of a convex polygon is concave: one basin, a rough start will do
            gtol = 1e-2 * L
        elif global_tol is None:
            # the compiled search ran out of budget: GEOS as fine as the baseline, 1e-6
            # of the size, or 1e-4 of a coarse radius when that is finer (thin sections)
            coarse = shapely.maximum_inscribed_circle(obj.polygon, 1e-2 * L).length
            gtol = min(1e-6 * L, 1e-4 * max(coarse, 1e-12 * L))
        else:
            gtol = float(global_tol)
        line = shapely.maximum_inscribed_circle(obj.polygon, gtol)
        c0, rho0 = np.asarray(line.coords[0], dtype=float), max(2.0 * gtol, 1e-9 * L)
        c, r, iters = _slp(obj, c0, rho0=rho0)
    arrays = contact_arrays(obj, c, r)
    c, r, arrays, ties, sorted_ = _resolve_slide(obj, c, r, arrays, prefer)
    info.update(iterations=iters, global_tol=gtol)
    return make_circle(c, r, arrays, "exact", ties=ties, info=info, sorted_=sorted_,
                       gap_tol=gap_tolerance(obj, r))


def _slide_end_points(obj: Object2D, c: np.ndarray, r: float, arrays) -> list[np.ndarray]:
    """The polished ends of every slide of the circle (c, r): one per gap of pi
    bounded by two edge contacts with antiparallel normals (shape (2,) each, m)."""
    L = obj.size
    P, Nrm, isv, gaps = arrays
    ends: list[np.ndarray] = []
    if len(P) < 2 or gaps.max() < np.pi - 1e3 * GAP_TOL:
        return ends
    k = len(P)
    for i in np.flatnonzero(np.abs(gaps - np.pi) <= 1e3 * GAP_TOL):
        ia, ib = i, (i + 1) % k
        if isv[ia] or isv[ib] or Nrm[ia] @ Nrm[ib] > -1 + 1e-12:
            continue
        # direction into the empty half: rotate a's outward direction by +90 deg
        ua = P[ia] - c
        e = np.array([-ua[1], ua[0]]) / np.hypot(*ua)
        t = _slide_ends(obj, c, r, e)
        if np.isfinite(t) and t > 1e-12 * L:
            # polish the end exactly: the LP's vertex there has the third contact
            end, _, _ = _slp(obj, c + t * e, rho0=1e-9 * L, max_iter=20)
            ends.append(end)
    return ends


# size: every sliding contact case, one branch each
def _resolve_slide(obj, c, r, arrays, prefer):
    """A circle that can slide (two edge contacts with antiparallel normals bound a gap
    of pi): both ends are computed and the tie rule picks one (module docstring)."""
    k = len(arrays[0])
    sorted_ = None
    ties = _slide_end_points(obj, c, r, arrays)
    if not ties:  # no gap of pi: no slide
        return c, r, arrays, ties, None
    cands = [c] + ties if k >= 3 else ties
    if k < 3 and len(ties) == 1:
        cands = ties
    ref = obj.centroid if prefer is None else np.asarray(prefer, dtype=float)
    best = int(np.argmin([np.hypot(*(q - ref)) for q in cands]))
    new_c = cands[best]
    others = [q for j, q in enumerate(cands) if j != best]
    if k < 3 and not np.allclose(new_c, c):
        others = [q for q in others if not np.allclose(q, c)]
    if not np.allclose(new_c, c):
        c = new_c
        r = float(obj.segments.closest(c)[0].min())
        arrays = contact_arrays(obj, c, r)
        sorted_ = None
    return c, r, arrays, others, sorted_
