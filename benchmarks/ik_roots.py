"""The triangle IK's compiled root finder, today's against a git revision's, on 10^5+ triangles.

Issue 30 item 3 let the root finder change (``hand/_triangle_jit.py``: angle-sum
samples, Illinois instead of 26 bisections, a Lipschitz proof that skips the
golden-section searches that find nothing) on condition that over a large random family
every root the old finder finds is found by the new one, none other, every angle
within 1e-12 rad. This script runs both kernels (``roots_small`` then
``polish_small``; the before tree's module from ``git show REV:...``, compiled beside
today's) on the same triangles and compares the polished solutions per triangle:

- ``uniform``: side lengths uniform in ``[0.02, 2 rho + 2.2]`` (crank units), ``rho`` in
  {1, 0.7, 1.3} (``tests/hand/test_ik_fast.py``'s family);
- ``reachable``: the fingertip triangles of uniform joint angles (at least one root);
- ``near-tangent``: reachable triangles whose ``l12`` is set to an extremum of
  ``|c1 - c2|`` over ``theta_0`` (a tangency of ``g``: a double root), moved by 0 or
  +-1e-13 ... +-1e-4 (roots that merge, split or vanish);
- ``near-limit``: ``l01`` or ``l20`` within 1e-12 ... 1e-3 of a four-bar limit
  (``|w| - 2``, ``|w|``, ``|w| + 2``, 2, with ``|w| = rho sqrt 3``: arcs that close, open or merge),
  and the continuum ``l = rho sqrt 3`` moved slightly;
- ``candidates``: the 3,000 triangles of ``benchmarks/candidates.py``'s triangle case.

Per family: triangles, roots of each, roots missed (no root of the other within 1e-9
rad) and spurious, triangles whose root counts, double flags or continuum flags differ,
and over matched roots the largest wrapped angle difference and how many differ at all
(a continuum's representative included); and both kernels' time.

Run: ``python benchmarks/ik_roots.py [--n 25000] [--base-rev REV] [--out FILE]`` from the
repository root (``PYTHONPATH=$PWD``).
"""

from __future__ import annotations

import importlib.util
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import script_main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
KERNEL = "graspopt/hand/_triangle_jit.py"
TWO_PI = 2 * np.pi


def _old_kernel(rev: str):
    """The revision's kernel module, imported from a temporary file (numba's own njit)."""
    src = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:{KERNEL}"], check=True,
                         capture_output=True, text=True).stdout
    src = src.replace("from .._jit import njit", "from numba import njit")
    src = src.replace("from .._libm import", "from graspopt._libm import")
    path = Path(tempfile.mkdtemp()) / "old_triangle_jit.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("old_triangle_jit", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _solve(mod, L: np.ndarray, rho: float, k: int = 32):
    """Both kernels' steps as ``triangle._solve_compiled`` calls them."""
    roots, cont, full = mod.roots_small(L, rho, k, 64)
    if full:
        roots, cont, full = mod.roots_small(L, rho, k, 16 * 4 * 3 * k)
    return (*mod.polish_small(L, rho, roots), cont)


def _reachable(rng, n, rho):
    th = rng.uniform(0, TWO_PI, (n, 3))
    beta = np.pi / 2 + TWO_PI * np.arange(3) / 3
    c = rho * np.stack([np.cos(beta), np.sin(beta)], -1) + np.stack(
        [np.cos(beta + th), np.sin(beta + th)], -1)
    return np.stack([np.hypot(*(c[:, 0] - c[:, 1]).T), np.hypot(*(c[:, 1] - c[:, 2]).T),
                     np.hypot(*(c[:, 2] - c[:, 0]).T)], -1)


def _dist(th0, l0, l2, rho, br):
    """|c1 - c2| on four-bar branch ``br`` (vector form: circle-circle intersections),
    per ``theta_0`` (..., m); nan off the arcs."""
    beta = np.pi / 2 + TWO_PI * np.arange(3) / 3
    B = rho * np.c_[np.cos(beta), np.sin(beta)]
    c0x, c0y = B[0, 0] + np.cos(beta[0] + th0), B[0, 1] + np.sin(beta[0] + th0)
    tips = []
    for j, l, sg in ((1, l0, 1 - 2 * (br // 2)), (2, l2, 1 - 2 * (br % 2))):
        vx, vy = c0x - B[j, 0], c0y - B[j, 1]
        D = np.hypot(vx, vy)
        a = (D * D + 1.0 - l * l) / (2.0 * D)
        h = sg * np.sqrt(np.where(np.abs(a) <= 1, 1.0 - a * a, np.nan))
        tips.append((B[j, 0] + (a * vx - h * vy) / D, B[j, 1] + (a * vy + h * vx) / D))
    return np.hypot(tips[0][0] - tips[1][0], tips[0][1] - tips[1][1])


def _near_tangent(rng, n, rho):
    """Triangles whose ``l12`` is an extremum of ``|c1 - c2|`` over ``theta_0`` (a tangency
    of g: a double root) moved by 0 or +-10^-12 ... 10^-4: roots that merge, split or
    vanish. The extremum: a dense scan of every branch, then 80 golden-section steps."""
    out = []
    gr = (np.sqrt(5) - 1) / 2
    while sum(len(o) for o in out) < n:
        m = 2000
        L = _reachable(rng, m, rho)
        br = rng.integers(4, size=m)
        t = np.linspace(0, TWO_PI, 721)
        d = _dist(t[None, :], L[:, :1], L[:, 2:], rho, br[:, None])
        mid = d[:, 1:-1]
        ext = (((mid < d[:, :-2]) & (mid < d[:, 2:])) | ((mid > d[:, :-2]) & (mid > d[:, 2:])))
        ext &= np.isfinite(d[:, :-2]) & np.isfinite(d[:, 2:])
        r, c = np.nonzero(ext)
        if not len(r):
            continue
        pick = rng.permutation(len(r))[:m // 2]
        r, c = r[pick], c[pick]
        sgn = np.where(mid[r, c] < d[r, c], 1.0, -1.0)  # minimise sgn * d
        lo, hi = t[c], t[c + 2]
        for _ in range(80):
            x1, x2 = hi - gr * (hi - lo), lo + gr * (hi - lo)
            f1 = sgn * _dist(x1, L[r, 0], L[r, 2], rho, br[r])
            f2 = sgn * _dist(x2, L[r, 0], L[r, 2], rho, br[r])
            left = f1 < f2
            hi, lo = np.where(left, x2, hi), np.where(left, lo, x1)
        T = L[r].copy()
        T[:, 1] = _dist(0.5 * (lo + hi), T[:, 0], T[:, 2], rho, br[r])
        d = 10.0 ** -rng.integers(4, 14, len(T)) * rng.choice([-1, 1], len(T))
        d[rng.random(len(T)) < 0.1] = 0.0
        T[:, 1] += d
        out.append(T[np.isfinite(T[:, 1]) & (T[:, 1] > 0)])
    return np.concatenate(out)[:n]


def _near_limit(rng, n, rho):
    w = rho * np.sqrt(3)
    lim = np.array([w - 2, w, w + 2, 2.0, w])
    lim = lim[lim > 0.01]
    L = rng.uniform(0.02, 2 * rho + 2.2, (n, 3))
    d = 10.0 ** -rng.integers(3, 13, n) * rng.choice([-1, 1], n)
    col = rng.choice([0, 2], n)
    L[np.arange(n), col] = rng.choice(lim, n) + d
    both = rng.random(n) < 0.2  # the continuum l01 = l12 = l20 = rho sqrt 3, moved
    L[both] = w + d[both, None] * rng.choice([0.0, 1.0], (both.sum(), 3))
    return L


def _candidates():
    import candidates as C

    import graspopt as go
    from graspopt.hand.ik import labelled_sides, parse_labelings

    obj = C._objects(go)["tri"]
    g = C._cands(go, obj, C.N_CAND)
    H = go.MDH.thesis()
    perms, _ = parse_labelings("cyclic")
    P = np.stack([x.points for x in g]) - H.tip_radius * np.stack([x.normals for x in g])
    return labelled_sides(P, perms).reshape(-1, 3) / H.crank_length


# size: the comparison's per-triangle bookkeeping in one pass
def _compare(a, b, n):
    """Differences of two solves of ``n`` triangles (see the module doc)."""
    ta, tha, da, _, ca = a
    tb, thb, db, _, cb = b
    na, nb = np.bincount(ta, minlength=n), np.bincount(tb, minlength=n)
    out = {"roots_old": int(len(ta)), "roots_new": int(len(tb)),
           "count_diff": int((na != nb).sum()), "cont_diff": int((ca != cb).sum()),
           "missed": 0, "spurious": 0, "double_diff": 0, "max_diff": 0.0, "n_differ": 0,
           "matched": 0}
    fa, fb = np.r_[0, np.cumsum(na)], np.r_[0, np.cumsum(nb)]
    for t in range(n):
        A, B = tha[fa[t]:fa[t + 1]], thb[fb[t]:fb[t + 1]]
        if len(A) == len(B):
            d = np.abs(A - B)
            d = np.minimum(d, TWO_PI - d).max(axis=1) if len(A) else d
            if len(A) and d.max() < 1e-9:
                out["max_diff"] = max(out["max_diff"], float(d.max()))
                out["n_differ"] += int((d > 0).sum())
                out["matched"] += len(A)
                out["double_diff"] += int((da[fa[t]:fa[t + 1]] != db[fb[t]:fb[t + 1]]).sum())
                continue
        # match by nearest (wrapped) root
        if len(A) and len(B):
            D = np.abs(A[:, None, :] - B[None, :, :])
            D = np.minimum(D, TWO_PI - D).max(-1)
            near_a, near_b = D.min(1), D.min(0)
        else:
            near_a, near_b = np.full(len(A), np.inf), np.full(len(B), np.inf)
        out["missed"] += int((near_a > 1e-9).sum())
        out["spurious"] += int((near_b > 1e-9).sum())
        ok = near_a <= 1e-9
        if ok.any():
            out["max_diff"] = max(out["max_diff"], float(near_a[ok].max()))
            out["n_differ"] += int((near_a[ok] > 0).sum())
            out["matched"] += int(ok.sum())
    return out


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def run(n: int = 25000, base_rev: str | None = None, seed: int = 30) -> str:
    from graspopt.hand import _triangle_jit as new

    rev = base_rev or subprocess.run(["git", "-C", str(ROOT), "merge-base", "HEAD", "main"],
                                     check=True, capture_output=True,
                                     text=True).stdout.strip()
    old = _old_kernel(rev)
    rng = np.random.default_rng(seed)
    warm = np.array([[1.0, 1.2, 1.4]])
    for mod in (old, new):
        _solve(mod, warm, 1.0)
    fams = []
    for rho in (1.0, 0.7, 1.3):
        m = n // 3
        fams += [("uniform", rho, rng.uniform(0.02, 2 * rho + 2.2, (m, 3))),
                 ("reachable", rho, _reachable(rng, m, rho)),
                 ("near-tangent", rho, _near_tangent(rng, m, rho)),
                 ("near-limit", rho, _near_limit(rng, m, rho))]
    fams.append(("candidates", 1.0, _candidates()))
    lines = [
        "# The triangle IK's root finder: before and after on the same triangles",
        "",
        f"python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}, "
        f"2 cores shared with other jobs; before = `{KERNEL}` at `{rev[:12]}`, after = this "
        f"tree; `roots_small` then `polish_small` of each; angles compared after the polish "
        f"(wrapped, rad); seed {seed}.",
        "",
        "| family | rho | triangles | roots before | roots after | missed | spurious | "
        "count / double / continuum flags differ | matched roots | angles differing | "
        "max angle diff (rad) | before s | after s | speed-up |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    tot = {"n": 0, "missed": 0, "spurious": 0, "flags": 0, "matched": 0, "differ": 0,
           "max": 0.0, "tb": 0.0, "ta": 0.0}
    for name, rho, L in fams:
        L = np.ascontiguousarray(L, dtype=float)
        a, tb = _timed(lambda L=L, rho=rho: _solve(old, L, rho))
        b, ta = _timed(lambda L=L, rho=rho: _solve(new, L, rho))
        c = _compare(a, b, len(L))
        flags = f"{c['count_diff']} / {c['double_diff']} / {c['cont_diff']}"
        lines.append(f"| {name} | {rho} | {len(L):,} | {c['roots_old']:,} | {c['roots_new']:,} "
                     f"| {c['missed']} | {c['spurious']} | {flags} | {c['matched']:,} | "
                     f"{c['n_differ']:,} | {c['max_diff']:.1e} | {tb:.2f} | {ta:.2f} | "
                     f"{tb / ta:.1f}x |")
        tot["n"] += len(L)
        for k_, v in (("missed", c["missed"]), ("spurious", c["spurious"]),
                      ("flags", c["count_diff"] + c["double_diff"] + c["cont_diff"]),
                      ("matched", c["matched"]), ("differ", c["n_differ"])):
            tot[k_] += v
        tot["max"] = max(tot["max"], c["max_diff"])
        tot["tb"] += tb
        tot["ta"] += ta
    lines += ["",
              f"All: {tot['n']:,} triangles; {tot['missed']} roots missed, {tot['spurious']} "
              f"spurious, {tot['flags']} flags differing; of {tot['matched']:,} matched roots "
              f"{tot['differ']:,} differ at all, by at most {tot['max']:.1e} rad (the bound: "
              f"1e-12); {tot['tb']:.2f} s before, {tot['ta']:.2f} s after "
              f"({tot['tb'] / tot['ta']:.1f}x)."]
    return "\n".join(lines)


def main(argv=None) -> int:
    options = [("--n", {"type": int, "default": 25000, "help": "triangles per family "
                        "(over the three rho)"}),
               ("--base-rev", {"default": None, "help": "the before revision (default: the "
                               "merge-base of HEAD and main)"})]
    return script_main(__doc__, run, options, argv)


if __name__ == "__main__":
    sys.exit(main())
