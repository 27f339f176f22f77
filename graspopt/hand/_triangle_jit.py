"""The triangle solver of :mod:`.triangle`, compiled (numba, cached).

The algorithm of the vectorised ``_solve_chunk``: arcs of ``theta_0`` from the two
four-bar problems, Chebyshev-Lobatto samples of the four branches of ``g``, sign
changes refined, extrema towards zero searched by 40 golden-section steps (double
roots, or a pair of close simple roots refined apart), one representative per
continuum stretch, Newton polish of the simple roots. numpy's version pays about 100
array operations of interpreter overhead per call however few the triangles; this one
runs the loops compiled (one grasp's three triangles in microseconds, 1,000 grasps'
in one call). Both return the roots before polishing and deduplication, which
:func:`.triangle.solve_triangles` does for both.

Four steps are faster here than in numpy's version, with the same roots (every
root of the trigonometric version found, none other, every angle within 1e-12 rad
after the polish, nearly all to the bit: ``benchmarks/ik_roots.py``):

- the samples and the refinement evaluate ``g`` by the angle-sum formulas
  (:func:`_tip`: one sine and cosine of ``theta_0``, no arccos or arctan2);
- a sign change is refined by the same 26 bisections, each side chosen by the sign of
  the angle-sum ``g`` (:func:`_bisect`; the trigonometric ``g`` where ``|g|`` is at the
  rounding level), so every bisection step is the trigonometric one's;
- a sampled dip of ``|g|`` is searched only where :func:`above` cannot prove (a
  branch and bound on the Lipschitz bound :func:`lipschitz`) that ``g`` keeps its
  sign and ``|g| > 2e-10 (1 + max l)`` on the dip's bracket: there the search finds
  nothing. Where it runs, each step compares the angle-sum ``g`` at its two points,
  the trigonometric ``g`` (:func:`_g`) where they differ by less than their rounding
  bound (:func:`_gf`):
  every step is the trigonometric search's, so a double root's angles are unchanged to
  the bit;
- the polish computes each Newton step's sines and cosines once (the same numbers).

Five more (issue 30 item 3, the same answers to the bit: ``benchmarks/ik_roots.py``
against the former kernel, ``benchmarks/results/ik_roots30.md``):

- :func:`_bisect` takes two steps at a time, its midpoint and both quarter points
  evaluated together, and each point's cosine and sine of ``beta_0 + theta_0`` is the
  unit vector halfway between its bracket ends' (:func:`_halfway`; libm's again every
  eight halvings): the side is decided as before wherever ``|g|`` exceeds the rounding
  bound, which these few ulps do not approach (:func:`_side`);
- the samples use the square root of the sum of squares, ``hypot`` only at the samples
  a decision compares near a threshold or a neighbour (:func:`_samples`);
- :func:`above` gives up at once where its first margin is hopeless (the search then
  runs: nothing found where the proof would have held);
- :func:`_extremum` reuses a golden-section point that is the previous step's to the bit;
- :func:`_newton` stops at a fixed point (a step that moves no angle: every further step
  would compute the same numbers).
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .._libm import acos, atan2

__all__ = ["roots_small", "polish_small", "lipschitz", "above"]

_BETA = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
_TWO_PI = 2 * np.pi
# numpy's values of the constant trigonometry (compile-time constants of the kernels)
_C0, _C1, _C2 = (float(v) for v in np.cos(_BETA))
_S0, _S1, _S2 = (float(v) for v in np.sin(_BETA))
_B0, _B1, _B2 = (float(v) for v in _BETA)
# rho = 1's |b_0 - b_j| and arg(b_0 - b_j) of the Lipschitz bound
_W = [(float(np.hypot(np.cos(_BETA[0]) - np.cos(_BETA[j]), np.sin(_BETA[0]) - np.sin(_BETA[j]))),
       float(np.arctan2(np.sin(_BETA[0]) - np.sin(_BETA[j]), np.cos(_BETA[0]) - np.cos(_BETA[j]))))
      for j in (1, 2)]
_W1, _P1 = _W[0]
_W2, _P2 = _W[1]
_B12X = float(np.cos(_BETA[1]) - np.cos(_BETA[2]))
_B12Y = float(np.sin(_BETA[1]) - np.sin(_BETA[2]))


@njit(cache=True, nogil=True)
def _arcs(l, j, rho, out):
    """theta_0 intervals of four-bar ``j`` into ``out`` (4, 2) (nan when empty)."""
    b0x, b0y = np.cos(_BETA[0]), np.sin(_BETA[0])
    wx = rho * (b0x - np.cos(_BETA[j]))
    wy = rho * (b0y - np.sin(_BETA[j]))
    wn = np.hypot(wx, wy)
    phi = atan2(wy, wx) - _BETA[0]
    lo = ((l - 1) ** 2 - wn**2 - 1) / (2 * wn)
    hi = ((l + 1) ** 2 - wn**2 - 1) / (2 * wn)
    a = acos(min(max(hi, -1.0), 1.0))
    b = acos(min(max(lo, -1.0), 1.0))
    empty = (lo > 1) or (hi < -1)
    st0, st1 = phi + a, phi - b
    ln0, ln1 = b - a, b - a
    m0 = a <= 0
    if m0:
        st0, st1 = phi - b, np.nan
        ln0 = 2 * b
    if (b >= np.pi) and not m0:
        st0, st1 = phi + a, np.nan
        ln0 = _TWO_PI - 2 * a
    if m0 and (b >= np.pi):
        st0, st1 = 0.0, np.nan
        ln0 = _TWO_PI
    if empty:
        st0, st1 = np.nan, np.nan
    if ln0 <= 0:
        st0 = np.nan
    if ln1 <= 0:
        st1 = np.nan
    starts = (st0, st1)
    lens = (ln0, ln1)
    for p in range(2):
        if np.isnan(starts[p]):  # numpy's nan propagation, spelled out
            out[p, 0] = out[p, 1] = out[p + 2, 0] = out[p + 2, 1] = np.nan
            continue
        s0 = np.mod(starts[p], _TWO_PI)
        e0 = s0 + lens[p]
        out[p, 0] = s0
        out[p, 1] = min(e0, _TWO_PI)
        if e0 > _TWO_PI:
            out[p + 2, 0] = 0.0
            out[p + 2, 1] = e0 - _TWO_PI
        else:
            out[p + 2, 0] = np.nan
            out[p + 2, 1] = np.nan


@njit(cache=True, nogil=True, inline="always")
def _branch(ca0, sa0, l, cj, sj, bj, rho, sign):
    """One four-bar solution theta_j from ``cos, sin`` of ``beta_0 + theta_0``."""
    cx = rho * _C0 + ca0 - rho * cj
    cy = rho * _S0 + sa0 - rho * sj
    d2 = cx * cx + cy * cy
    ca = min(max((d2 + 1 - l * l) / (2 * np.sqrt(d2) + 1e-300), -1.0), 1.0)
    return atan2(cy, cx) + sign * acos(ca) - bj


@njit(cache=True, nogil=True)
def _g(theta0, l0, l1, l2, rho, br):
    """g on branch ``br`` (s1 = br // 2, s2 = br % 2; 0: +, 1: -) and the partners."""
    s1, s2 = br // 2, br % 2
    a0 = _B0 + theta0
    ca0, sa0 = np.cos(a0), np.sin(a0)
    t1 = _branch(ca0, sa0, l0, _C1, _S1, _B1, rho, 1.0 - 2.0 * s1)
    t2 = _branch(ca0, sa0, l2, _C2, _S2, _B2, rho, 1.0 - 2.0 * s2)
    a1, a2 = _B1 + t1, _B2 + t2
    dx = rho * _B12X + np.cos(a1) - np.cos(a2)
    dy = rho * _B12Y + np.sin(a1) - np.sin(a2)
    return np.hypot(dx, dy) - l1, t1, t2


@njit(cache=True, nogil=True, inline="always")
def _tip(ca0, sa0, l, cj, sj, rho, sign):
    """``cos, sin`` of ``beta_j + theta_j`` on one four-bar branch, without trigonometry.

    ``beta_j + theta_j = arg(v) + sign arccos(ca)`` (:func:`_branch`), ``v = c0 - rho b_j``:
    the angle-sum formulas on ``v / |v|`` and ``(ca, sqrt(1 - ca^2))``; and
    ``sqrt(1 - ca^2)`` itself (the rounding of either form of g grows as its inverse).
    """
    cx = rho * _C0 + ca0 - rho * cj
    cy = rho * _S0 + sa0 - rho * sj
    d2 = cx * cx + cy * cy
    d = np.sqrt(d2)
    ca = min(max((d2 + 1 - l * l) / (2 * d + 1e-300), -1.0), 1.0)
    s = np.sqrt((1.0 - ca) * (1.0 + ca))
    sa = sign * s
    if d == 0.0:  # arctan2(0, 0) = 0
        return ca, sa, s
    ux, uy = cx / d, cy / d
    return ux * ca - uy * sa, uy * ca + ux * sa, s


@njit(cache=True, nogil=True, inline="always")
def _branch_gaps(theta0, l0, l2, rho):
    """The vectors ``b_12 + c_1 - c_2`` on the four branches (``++, +-, -+, --``) as
    ``x0, y0, ..., x3, y3`` (:func:`_tip`'s algebra): what :func:`_g_all` and
    :func:`_g_fast` take the length of."""
    a0 = _B0 + theta0
    ca0, sa0 = np.cos(a0), np.sin(a0)
    c1p, s1p, _ = _tip(ca0, sa0, l0, _C1, _S1, rho, 1.0)
    c1m, s1m, _ = _tip(ca0, sa0, l0, _C1, _S1, rho, -1.0)
    c2p, s2p, _ = _tip(ca0, sa0, l2, _C2, _S2, rho, 1.0)
    c2m, s2m, _ = _tip(ca0, sa0, l2, _C2, _S2, rho, -1.0)
    bx, by = rho * _B12X, rho * _B12Y
    return (bx + c1p - c2p, by + s1p - s2p, bx + c1p - c2m, by + s1p - s2m,
            bx + c1m - c2p, by + s1m - s2p, bx + c1m - c2m, by + s1m - s2m)


@njit(cache=True, nogil=True)
def _g_all(theta0, l0, l1, l2, rho, out):
    """g on the four branches into ``out`` (4,) (the samples; :func:`_branch_gaps`)."""
    x0, y0, x1, y1, x2, y2, x3, y3 = _branch_gaps(theta0, l0, l2, rho)
    out[0] = np.hypot(x0, y0) - l1
    out[1] = np.hypot(x1, y1) - l1
    out[2] = np.hypot(x2, y2) - l1
    out[3] = np.hypot(x3, y3) - l1


@njit(cache=True, nogil=True)
def _g_fast(theta0, l0, l1, l2, rho, out):
    """:func:`_g_all` with the square root of the sum of squares for ``hypot`` (the same
    vectors: within two ulps of ``|c1 - c2|`` of it; ``hypot`` was a tenth of the root
    finder's time)."""
    x0, y0, x1, y1, x2, y2, x3, y3 = _branch_gaps(theta0, l0, l2, rho)
    out[0] = _norm(x0, y0) - l1
    out[1] = _norm(x1, y1) - l1
    out[2] = _norm(x2, y2) - l1
    out[3] = _norm(x3, y3) - l1


@njit(cache=True, nogil=True, inline="always")
def _norm(x, y):
    """``sqrt(x^2 + y^2)`` (within an ulp of ``hypot``'s, here where nothing overflows)."""
    return np.sqrt(x * x + y * y)


@njit(cache=True, nogil=True)
def _samples(th0, l0, l1, l2, rho, sc, g):
    """The samples of g (k, 4) as :func:`_g_all` computes them, wherever a decision of
    :func:`_arc_roots` reads them. :func:`_g_fast` first; :func:`_g_all` at every sample
    one of whose values is within ``tol`` (a bound of the two's difference, with a
    hundredfold margin) of a threshold the roots compare ``|g|`` with (0, the continuum's
    ``1e-9 sc``, the dips' ``0.2 sc``) or within ``2 tol`` of a neighbour's ``|g|`` (the
    dips' comparisons): every other comparison, of a value of either kind with one of
    either, comes out as between :func:`_g_all`'s values."""
    k = th0.shape[0]
    for i in range(k):
        _g_fast(th0[i], l0, l1, l2, rho, g[i])
    tol = 1e-13 * (sc + 2.0 * rho + 2.0)
    zeroth = 1e-9 * sc
    redo = np.zeros(k, dtype=np.bool_)
    for i in range(k):
        for br in range(4):
            a = abs(g[i, br])
            if not (a > tol and abs(a - zeroth) > tol and abs(a - 0.2 * sc) > tol):
                redo[i] = True  # nan included
            if i + 1 < k and not abs(a - abs(g[i + 1, br])) > 2.0 * tol:
                redo[i] = True
                redo[i + 1] = True
    for i in range(k):
        if redo[i]:
            _g_all(th0[i], l0, l1, l2, rho, g[i])


@njit(cache=True, nogil=True)
def _gf(theta0, l0, l1, l2, rho, br):
    """g on branch ``br`` as :func:`_g_all` computes it, and a bound of how far either
    form of g (this or :func:`_g`) may be from the exact value: ``1e-12 sc (1 + sc / s)``,
    ``sc = 1 + max l``, ``s`` the smaller ``sqrt(1 - ca^2)`` of the two four-bars (the
    rounding of ``ca``, about ``1e-15 sc^2``, is amplified by ``1 / s`` near an arc end).
    Only the samples (:func:`_g_all`) must be bit for bit the former finder's (their signs
    bracket the roots); this value decides a step only where it is farther than ``err``
    from zero (or from the other point's, in :func:`_extremum`), and is a lower bound
    less ``err`` in :func:`above`."""
    a0 = _B0 + theta0
    ca0, sa0 = np.cos(a0), np.sin(a0)
    c1, s1, h1 = _tip(ca0, sa0, l0, _C1, _S1, rho, 1.0 - 2.0 * (br // 2))
    c2, s2, h2 = _tip(ca0, sa0, l2, _C2, _S2, rho, 1.0 - 2.0 * (br % 2))
    sc = 1.0 + max(l0, max(l1, l2))
    err = 1e-12 * sc * (1.0 + sc / max(min(h1, h2), 1e-300))
    # sqrt of the sum of squares, not hypot (a tenth of the root finder's time): within
    # an ulp of it, a thousandth of ``err``; every decision on this g is one where
    # |g| > err or one of the trigonometric g's
    dx, dy = rho * _B12X + c1 - c2, rho * _B12Y + s1 - s2
    return np.sqrt(dx * dx + dy * dy) - l1, err


@njit(cache=True, nogil=True, inline="always")
def _tip_r(ca0, sa0, l, cj, sj, rho, sign):
    """:func:`_tip` with one reciprocal of ``|v|`` for its three divisions (within an ulp
    of each: :func:`_sides`' test is a thousand times coarser)."""
    cx = rho * _C0 + ca0 - rho * cj
    cy = rho * _S0 + sa0 - rho * sj
    d2 = cx * cx + cy * cy
    d = np.sqrt(d2)
    r = 1.0 / (d + 1e-300)
    ca = min(max((d2 + 1 - l * l) * (0.5 * r), -1.0), 1.0)
    s = np.sqrt((1.0 - ca) * (1.0 + ca))
    sa = sign * s
    if d == 0.0:  # arctan2(0, 0) = 0
        return ca, sa, s
    ux, uy = cx * r, cy * r
    return ux * ca - uy * sa, uy * ca + ux * sa, s


@njit(cache=True, nogil=True, inline="always")
def _side(x, ca0, sa0, l0, l1, l2, rho, br):
    """The sign of g at ``x`` as :func:`_bisect` decides it: of the angle-sum g where
    ``|g|`` exceeds :func:`_gf`'s rounding bound ``err``, else of the trigonometric
    :func:`_g`. Computed without the last square root: ``|c1 - c2|^2 - l12^2`` against
    ``err (2 l12 + err)``, which holds wherever ``|g| <= err`` (and a little beyond where
    ``g < 0``: the trigonometric g there too, whose sign is g's wherever ``|g|`` is
    above its rounding, far below ``err``)."""
    c1, s1, h1 = _tip_r(ca0, sa0, l0, _C1, _S1, rho, 1.0 - 2.0 * (br // 2))
    c2, s2, h2 = _tip_r(ca0, sa0, l2, _C2, _S2, rho, 1.0 - 2.0 * (br % 2))
    sc = 1.0 + max(l0, max(l1, l2))
    err = 1e-12 * sc * (1.0 + sc / max(min(h1, h2), 1e-300))
    dx, dy = rho * _B12X + c1 - c2, rho * _B12Y + s1 - s2
    q = dx * dx + dy * dy - l1 * l1
    if not abs(q) > err * (2.0 * l1 + err):  # nan included, as |nan| <= err is False
        if q == q:
            return np.sign(_g(x, l0, l1, l2, rho, br)[0])
    return np.sign(q)


@njit(cache=True, nogil=True, inline="always")
def _halfway(c0, s0, c1, s1):
    """The unit vector halfway between two unit vectors less than pi apart."""
    x, y = c0 + c1, s0 + s1
    r = 1.0 / np.sqrt(x * x + y * y)
    return x * r, y * r


@njit(cache=True, nogil=True)
def _bisect(lo, hi, glo, l0, l1, l2, rho, br):
    """26 bisections of ``[lo, hi]`` (``glo``: the sign of g at ``lo``), each side chosen
    by the sign of :func:`_gf`, or of the trigonometric :func:`_g` where ``|g|`` is within
    :func:`_gf`'s rounding bound: both agree on the sign wherever ``|g|`` exceeds it, so
    every step is the trigonometric bisection's, to the bit, at a third of the cost.

    Two steps at a time: the midpoint and both quarter points are evaluated together
    (independent evaluations the processor overlaps, where one step's evaluation waits
    for the previous one's), the midpoint's side then picks the quarter point that is the
    next step's midpoint, the same number (``0.5 * (lo + mid)`` or ``0.5 * (mid + hi)``)
    and the same decision as one step at a time. The cosine and sine of each point's
    ``beta_0 + theta_0`` are the unit vector halfway between its bracket ends' (the
    bracket is under a radian wide), libm's at the ends every fourth double step: a few
    ulps from libm's values at the point (about ten, 2e-15, after eight halvings), a
    hundredth of the rounding bound :func:`_side` compares ``|g|`` with."""
    sg = np.sign(glo)  # every step's side keeps the sign of g at lo
    for step in range(13):
        mid = 0.5 * (lo + hi)
        q0 = 0.5 * (lo + mid)
        q1 = 0.5 * (mid + hi)
        if step % 4 == 0:
            clo, slo = np.cos(_B0 + lo), np.sin(_B0 + lo)
            chi, shi = np.cos(_B0 + hi), np.sin(_B0 + hi)
        cm, sm_ = _halfway(clo, slo, chi, shi)
        c0, s0_ = _halfway(clo, slo, cm, sm_)
        c1, s1_ = _halfway(cm, sm_, chi, shi)
        sm = _side(mid, cm, sm_, l0, l1, l2, rho, br)
        s0 = _side(q0, c0, s0_, l0, l1, l2, rho, br)
        s1 = _side(q1, c1, s1_, l0, l1, l2, rho, br)
        if sm == sg:
            lo, clo, slo = mid, cm, sm_
            if s1 == sg:
                lo, clo, slo = q1, c1, s1_
            else:
                hi, chi, shi = q1, c1, s1_
        else:
            hi, chi, shi = mid, cm, sm_
            if s0 == sg:
                lo, clo, slo = q0, c0, s0_
            else:
                hi, chi, shi = q0, c0, s0_
    return 0.5 * (lo + hi)


@njit(cache=True, nogil=True)
def _bisect2(a0, a1, ga, ba, b0, b1, gb, bb, l0, l1, l2, rho):
    """:func:`_bisect` of two brackets in lockstep (``[a0, a1]`` on branch ``ba``, g's
    sign ``ga`` at ``a0``; ``[b0, b1]``, ``bb``, ``gb``): one step of each at a time, two
    independent evaluations the processor overlaps, each the one-at-a-time step (the
    same midpoints, the same decisions, the same halved unit vectors, libm's every eight
    halvings)."""
    sa, sb = np.sign(ga), np.sign(gb)
    for step in range(26):
        if step % 8 == 0:
            ca0, sa0 = np.cos(_B0 + a0), np.sin(_B0 + a0)
            ca1, sa1 = np.cos(_B0 + a1), np.sin(_B0 + a1)
            cb0, sb0 = np.cos(_B0 + b0), np.sin(_B0 + b0)
            cb1, sb1 = np.cos(_B0 + b1), np.sin(_B0 + b1)
        ma, mb = 0.5 * (a0 + a1), 0.5 * (b0 + b1)
        cma, sma = _halfway(ca0, sa0, ca1, sa1)
        cmb, smb = _halfway(cb0, sb0, cb1, sb1)
        da = _side(ma, cma, sma, l0, l1, l2, rho, ba)
        db = _side(mb, cmb, smb, l0, l1, l2, rho, bb)
        if da == sa:
            a0, ca0, sa0 = ma, cma, sma
        else:
            a1, ca1, sa1 = ma, cma, sma
        if db == sb:
            b0, cb0, sb0 = mb, cmb, smb
        else:
            b1, cb1, sb1 = mb, cmb, smb
    return 0.5 * (a0 + a1), 0.5 * (b0 + b1)


@njit(cache=True, nogil=True)
def _bisect_all(brk, bbr, m, l0, l1, l2, rho):
    """The roots of the first ``m`` brackets ``brk`` rows ``(lo, hi, g(lo))`` on branches
    ``bbr``: two at a time (:func:`_bisect2`), an odd last one alone (:func:`_bisect`)."""
    r = np.empty(m)
    for j in range(0, m - 1, 2):
        r[j], r[j + 1] = _bisect2(brk[j, 0], brk[j, 1], brk[j, 2], bbr[j], brk[j + 1, 0],
                                  brk[j + 1, 1], brk[j + 1, 2], bbr[j + 1], l0, l1, l2, rho)
    if m % 2:
        r[m - 1] = _bisect(brk[m - 1, 0], brk[m - 1, 1], brk[m - 1, 2], l0, l1, l2, rho,
                           bbr[m - 1])
    return r


@njit(cache=True, nogil=True)
def _cos_range(x0, x1):
    """Bounds of ``cos`` on ``[x0, x1]`` (rad)."""
    c0, c1 = np.cos(x0), np.cos(x1)
    lo, hi = min(c0, c1), max(c0, c1)
    if np.ceil(x0 / _TWO_PI) * _TWO_PI <= x1:
        hi = 1.0
    if np.ceil((x0 - np.pi) / _TWO_PI) * _TWO_PI + np.pi <= x1:
        lo = -1.0
    return lo - 1e-15, hi + 1e-15


@njit(cache=True, nogil=True)
def _rate(t0, t1, wn, psi, rho, l):
    """Upper bound of ``|theta_j'|`` (rad/rad) for ``theta_0`` in ``[t0, t1]`` (inf if none)."""
    w = rho * wn
    cl, ch = _cos_range(_B0 + t0 - psi, _B0 + t1 - psi)
    d2lo = w * w + 1 + 2 * w * cl
    d2hi = w * w + 1 + 2 * w * ch
    if d2lo <= 0:
        return np.inf
    dlo, dhi = np.sqrt(d2lo), np.sqrt(d2hi)
    f1 = min(l * l - (dlo - 1) ** 2, l * l - (dhi - 1) ** 2)  # concave in D: ends
    f2 = (dlo + 1) ** 2 - l * l  # increasing in D
    q = f1 * f2
    if not q > 0:
        return np.inf
    num = max(abs(d2lo - 1 + l * l), abs(d2hi - 1 + l * l))
    return 1.0 / dlo + num / (dlo * np.sqrt(q))


@njit(cache=True, nogil=True)
def lipschitz(t0: float, t1: float, l0: float, l2: float, rho: float) -> float:
    r"""Upper bound of ``|g'|`` (crank units per rad) on ``[t0, t1]`` (rad), with slack.

    ``|g'(theta_0)| <= |theta_1'| + |theta_2'|`` (fingertips on unit circles), and for
    four-bar ``j`` with ``v = c0 - rho b_j``, ``D = |v|``,
    ``beta_j + theta_j = arg v +- arccos((D^2 + 1 - l^2) / (2 D))``:

    .. math::

        |\theta_j'| \le \frac{1}{D} + \frac{|D^2 - 1 + l^2|}
            {D \sqrt{(l^2 - (D - 1)^2)((D + 1)^2 - l^2)}}

    (``|d arg v| <= 1 / D``, ``|dD| <= 1`` per radian of ``theta_0``). ``D^2 = |w|^2 + 1
    + 2 |w| cos(beta_0 + theta_0 - arg w)``, ``w = rho (b_0 - b_j)``, is closed-form, so
    its range on the interval bounds every term; near an arc end the bound grows without
    limit (inf where the interval leaves the arc).
    """
    b = _rate(t0, t1, _W1, _P1, rho, l0) + _rate(t0, t1, _W2, _P2, rho, l2)
    return b * (1 + 1e-9) + 1e-12


#: evaluations of g one proof of :func:`above` may spend (the search it skips: 81)
BUDGET = 24


@njit(cache=True, nogil=True)
def above(a, b, sgn, thr, l0, l1, l2, rho, br):
    """True when ``sgn g > thr`` is proved on all of ``[a, b]`` (rad) for branch ``br``
    (a branch and bound on :func:`lipschitz`); False when not proved within
    :data:`BUDGET` evaluations of g, or at once when the first evaluation's margin
    ``sgn g - thr`` is below 0.05 of the bound's reach over the half interval: on the
    candidates benchmark's 3,000 triangles every proof that held had a ratio of at
    least 0.08 there, three quarters of those that failed (after up to 24 evaluations)
    below 0.04. A proof given up on only means the search it would skip runs (and finds
    what it finds: nothing, where the proof would have held)."""
    stack = np.empty((BUDGET + 2, 2))
    stack[0, 0], stack[0, 1] = a, b
    top, used = 1, 0
    while top > 0:
        top -= 1
        p, q = stack[top, 0], stack[top, 1]
        if used >= BUDGET:
            return False
        m = 0.5 * (p + q)
        v, err = _gf(m, l0, l1, l2, rho, br)
        v = sgn * v - err  # at most sgn g(m)
        used += 1
        if v <= thr:
            return False
        reach = lipschitz(p, q, l0, l2, rho) * 0.5 * (q - p)
        if v - reach > thr:
            continue
        if used == 1 and v - thr < 0.05 * reach:
            return False  # hopeless: the proofs that hold start above 0.08 (see the doc)
        stack[top, 0], stack[top, 1] = p, m
        stack[top + 1, 0], stack[top + 1, 1] = m, q
        top += 2
    return True


# size: a compiled (numba) kernel: the arc's root cases in one body
@njit(cache=True, nogil=True)
def _arc_roots(s, e, l0, l1, l2, rho, k, sc, x, out, n, tri, cont):
    """Roots of one arc [s, e] appended to ``out`` rows (tri, th0, th1, th2, double)."""
    th0 = 0.5 * (s + e) + 0.5 * (e - s) * x
    g = np.empty((k, 4))
    _samples(th0, l0, l1, l2, rho, sc, g)
    zeroth = 1e-9 * sc
    first = np.full(4, -1)
    for br in range(4):
        for i in range(k - 2):
            if abs(g[i, br]) < zeroth and abs(g[i + 1, br]) < zeroth \
                    and abs(g[i + 2, br]) < zeroth:
                first[br] = i
                break
    # every branch's sign changes (but a continuum's), bisected two at a time
    brk = np.empty((4 * k, 3))
    bbr = np.empty(4 * k, dtype=np.intp)
    m = 0
    for br in range(4):
        if first[br] >= 0:
            continue
        for i in range(k - 1):
            ga, gb = g[i, br], g[i + 1, br]
            if np.sign(ga) * np.sign(gb) < 0 or (gb == 0 and ga != 0):
                brk[m, 0], brk[m, 1], brk[m, 2], bbr[m] = th0[i], th0[i + 1], ga, br
                m += 1
    rts = _bisect_all(brk, bbr, m, l0, l1, l2, rho)
    j = 0
    for br in range(4):
        if first[br] >= 0:  # a continuum: one representative where the zero run starts
            cont[tri] = True
            r = th0[first[br] + 1]
            _, t1, t2 = _g(r, l0, l1, l2, rho, br)
            n = _put(out, n, tri, r, t1, t2, 0.0, 3)
            continue
        while j < m and bbr[j] == br:
            _, t1, t2 = _g(rts[j], l0, l1, l2, rho, br)
            n = _put(out, n, tri, rts[j], t1, t2, 0.0, 0)
            j += 1
        for i in range(1, k - 1):
            ab, sg = abs(g[i, br]), np.sign(g[i, br])
            if not (ab < abs(g[i - 1, br]) and ab <= abs(g[i + 1, br])):
                continue
            if not (np.sign(g[i - 1, br]) == sg and np.sign(g[i + 1, br]) == sg):
                continue
            if not ab < 0.2 * sc:
                continue
            if above(th0[i - 1], th0[i + 1], sg, 2e-10 * sc + 1e-12, l0, l1, l2, rho, br):
                continue  # proved: g keeps its sign and |g| > 1e-10 sc (nothing to find)
            n = _extremum(th0[i - 1], th0[i + 1], g[i - 1, br], g[i + 1, br], sg, l0, l1,
                          l2, rho, br, sc, out, n, tri)
    return n


@njit(cache=True, nogil=True)
def _extremum(a, b, glo, ghi, sgn, l0, l1, l2, rho, br, sc, out, n, tri):
    """40 golden-section steps towards the extremum of g on ``[a, b]``, then the double
    root, the close pair or nothing. Each step compares g at its two points: the angle-sum
    :func:`_gf`'s values, the trigonometric :func:`_g`'s where they differ by less than
    both's rounding bounds. A point that is the previous step's to the bit (about a third
    of them) reuses that step's values: the same numbers."""
    gr = (np.sqrt(5) - 1) / 2
    lo, hi = a, b
    # the previous step's two points: angle, _gf's value and bound, _g's value (nan: not yet)
    px0, pf0, pe0, pt0 = np.nan, 0.0, 0.0, np.nan
    px1, pf1, pe1, pt1 = np.nan, 0.0, 0.0, np.nan
    for _ in range(40):
        c = hi - gr * (hi - lo)
        d = lo + gr * (hi - lo)
        # the angle-sum g orders c and d as the trigonometric one wherever they differ by
        # more than both's rounding; the trigonometric g decides the rest (as before)
        if c == px0:
            fc, ec, tc = pf0, pe0, pt0
        elif c == px1:
            fc, ec, tc = pf1, pe1, pt1
        else:
            fc, ec = _gf(c, l0, l1, l2, rho, br)
            tc = np.nan
        if d == px0:
            fd, ed, td = pf0, pe0, pt0
        elif d == px1:
            fd, ed, td = pf1, pe1, pt1
        else:
            fd, ed = _gf(d, l0, l1, l2, rho, br)
            td = np.nan
        if abs(fc - fd) <= ec + ed:
            if tc != tc:
                tc = _g(c, l0, l1, l2, rho, br)[0]
            if td != td:
                td = _g(d, l0, l1, l2, rho, br)[0]
            lt = sgn * tc < sgn * td
        else:
            lt = sgn * fc < sgn * fd
        px0, pf0, pe0, pt0 = c, fc, ec, tc
        px1, pf1, pe1, pt1 = d, fd, ed, td
        if lt:
            hi = d
        else:
            lo = c
    tm = 0.5 * (lo + hi)
    gm, t1, t2 = _g(tm, l0, l1, l2, rho, br)
    tol = 1e-10 * sc
    if abs(gm) <= tol:
        n = _put(out, n, tri, tm, t1, t2, 1.0, 1)
    elif sgn * gm < -tol:
        r1 = _bisect(a, tm, glo, l0, l1, l2, rho, br)
        r2 = _bisect(b, tm, ghi, l0, l1, l2, rho, br)
        _, t1, t2 = _g(r1, l0, l1, l2, rho, br)
        n = _put(out, n, tri, r1, t1, t2, 0.0, 2)
        _, t1, t2 = _g(r2, l0, l1, l2, rho, br)
        n = _put(out, n, tri, r2, t1, t2, 0.0, 2)
    return n


@njit(cache=True, nogil=True)
def _put(out, n, tri, r, t1, t2, dbl, kind):
    if n >= out.shape[0]:
        return n  # full: reported, the caller retries with the bound
    out[n, 0] = tri
    out[n, 1] = r
    out[n, 2] = t1
    out[n, 3] = t2
    out[n, 4] = dbl
    out[n, 5] = kind
    return n + 1


@njit(cache=True, nogil=True)
def roots_small(L: np.ndarray, rho: float, k: int, cap: int) -> tuple[np.ndarray, np.ndarray,
                                                                      bool]:
    """Unpolished roots of triangles ``L`` (N, 3) in crank units.

    Returns
    -------
    roots : ndarray, shape (S, 6)
        ``(triangle, theta_0, theta_1, theta_2, double, kind)`` per root,
        kind 0 sign change, 1 double root, 2 one of a close pair, 3 continuum.
    continuum : ndarray of bool, shape (N,)
    full : bool
        The buffer of ``cap`` roots per triangle filled up (call again with
        ``cap = 16 * 4 * 3 * k``, the bound: at most 3 k roots per branch and arc).
    """
    N = L.shape[0]
    x = -np.cos(np.pi * np.arange(k) / (k - 1))
    out = np.empty((max(N, 1) * cap, 6))
    cont = np.zeros(N, dtype=np.bool_)
    A = np.empty((4, 2))
    B = np.empty((4, 2))
    # counters and branch indices as run-time integers, not constants: numba compiles
    # a callee once per literal argument value otherwise (cold start)
    n = cap - cap
    for t in range(N):
        l0, l1, l2 = L[t, 0], L[t, 1], L[t, 2]
        sc = 1.0 + max(l0, max(l1, l2))
        for j in range(1, 3):
            _arcs(l0 if j == 1 else l2, j, rho, A if j == 1 else B)
        for i in range(4):
            for j in range(4):
                if np.isnan(A[i, 0]) or np.isnan(B[j, 0]):
                    continue
                s = max(A[i, 0], B[j, 0])
                e = min(A[i, 1], B[j, 1])
                if e > s:
                    n = _arc_roots(s, e, l0, l1, l2, rho, k, sc, x, out, n, t, cont)
    return out[:n], cont, n >= out.shape[0]


@njit(cache=True, nogil=True)
def _tips(th, rho, c):
    """Fingertip centres (crank units) of ``th`` (3,) into ``c`` (3, 2)."""
    c[0, 0] = rho * _C0 + np.cos(_B0 + th[0])
    c[0, 1] = rho * _S0 + np.sin(_B0 + th[0])
    c[1, 0] = rho * _C1 + np.cos(_B1 + th[1])
    c[1, 1] = rho * _S1 + np.sin(_B1 + th[1])
    c[2, 0] = rho * _C2 + np.cos(_B2 + th[2])
    c[2, 1] = rho * _S2 + np.sin(_B2 + th[2])


@njit(cache=True, nogil=True)
def _newton(th, l, rho, w):
    """Four clipped Newton steps on |c_i - c_j|^2 = l_ij^2, in place (as ``triangle``);
    ``w`` (7, 3) scratch. Each step's sines and cosines of ``beta_i + theta_i`` once, for
    the tips and the Jacobian alike (the same numbers as computing them twice)."""
    cs, sn, F, x = w[0], w[1], w[2], w[3]
    J = w[4:7]
    beta = (_B0, _B1, _B2)
    base = ((_C0, _S0), (_C1, _S1), (_C2, _S2))
    for _ in range(4):
        for i in range(3):
            a = beta[i] + th[i]
            cs[i], sn[i] = np.cos(a), np.sin(a)
        J[:] = 0.0
        for row in range(3):
            i, j = row, (row + 1) % 3
            dx = (rho * base[i][0] + cs[i]) - (rho * base[j][0] + cs[j])
            dy = (rho * base[i][1] + sn[i]) - (rho * base[j][1] + sn[j])
            F[row] = dx * dx + dy * dy - l[row] ** 2
            J[row, i] = 2 * (dx * -sn[i] + dy * cs[i])
            J[row, j] = -2 * (dx * -sn[j] + dy * cs[j])
        det = (J[0, 0] * (J[1, 1] * J[2, 2] - J[1, 2] * J[2, 1])
               - J[0, 1] * (J[1, 0] * J[2, 2] - J[1, 2] * J[2, 0])
               + J[0, 2] * (J[1, 0] * J[2, 1] - J[1, 1] * J[2, 0]))
        if not (abs(det) > 1e-12 and _solve3(J, F, x)):
            continue
        moved = False
        for q in range(3):
            t = th[q] - min(max(x[q], -1e-3), 1e-3)
            moved |= t != th[q]
            th[q] = t
        if not moved:  # a fixed point: every further step computes the same numbers
            break


@njit(cache=True, nogil=True)
def _solve3(M, x, out):
    """3x3 solve by partial pivoting of ``M x = b`` (``M``, ``x`` = b overwritten; the
    solution into ``out``); False when singular."""
    for col in range(3):
        p = col
        for r in range(col + 1, 3):
            if abs(M[r, col]) > abs(M[p, col]):
                p = r
        if M[p, col] == 0.0:
            return False
        if p != col:
            for q in range(3):
                M[col, q], M[p, q] = M[p, q], M[col, q]
            x[col], x[p] = x[p], x[col]
        for r in range(col + 1, 3):
            f = M[r, col] / M[col, col]
            for q in range(col, 3):
                M[r, q] -= f * M[col, q]
            x[r] -= f * x[col]
    for col in range(2, -1, -1):
        acc = x[col]
        for q in range(col + 1, 3):
            acc -= M[col, q] * out[q]
        out[col] = acc / M[col, col]
    return True


@njit(cache=True, nogil=True)
def _before(a, b):
    """Lexicographic order on (triangle, theta_0, theta_1, theta_2)."""
    for q in range(4):
        if a[q] < b[q]:
            return True
        if a[q] > b[q]:
            return False
    return False


@njit(cache=True, nogil=True)
def polish_small(L: np.ndarray, rho: float, roots: np.ndarray):
    """Newton on the simple roots, wrap to [0, 2 pi), residuals, sort, deduplicate.

    The steps of :func:`.triangle._polish`; returns ``(triangle, theta, double,
    residual)`` arrays.
    """
    S = roots.shape[0]
    R = roots[:, :5].copy()  # tri, th0, th1, th2, double
    c = np.empty((3, 2))
    w = np.empty((7, 3))
    th = np.empty(3)
    resid = np.empty(S)
    for r in range(S):
        t = int(R[r, 0])
        th[:] = R[r, 1:4]
        if R[r, 4] < 0.5:
            _newton(th, L[t], rho, w)
        for q in range(3):
            th[q] = np.mod(th[q], _TWO_PI)
            R[r, 1 + q] = th[q]
        _tips(th, rho, c)
        e = 0.0
        for row in range(3):
            i, j = row, (row + 1) % 3
            e = max(e, abs(np.hypot(c[i, 0] - c[j, 0], c[i, 1] - c[j, 1]) - L[t, row]))
        resid[r] = e
    # stable insertion sort (numpy's lexsort is stable too)
    order = np.arange(S)
    for a in range(1, S):
        v = order[a]
        b = a - 1
        while b >= 0 and _before(R[v], R[order[b]]):
            order[b + 1] = order[b]
            b -= 1
        order[b + 1] = v
    keep = np.ones(S, dtype=np.bool_)
    for a in range(1, S):
        p, q = order[a - 1], order[a]
        if R[p, 0] != R[q, 0]:
            continue
        d = 0.0
        for z in range(1, 4):
            dz = abs(R[q, z] - R[p, z])
            d = max(d, min(dz, _TWO_PI - dz))
        if d < 1e-7:
            keep[a] = False
    idx = order[keep]
    return (R[idx, 0].astype(np.intp), R[idx, 1:4].copy(), R[idx, 4] > 0.5, resid[idx])
