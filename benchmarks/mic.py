"""The exact MIC against GEOS at 1e-6 of the size, family by family, end to end.

Families: triangles, convex quadrilaterals, regular n-gons (8 to 10,000 sides),
convex hulls of 10 to 10,000 random points, noisy stars, non-convex polygons with
holes, and two real lake polygons with islands (polylabel's test fixtures, 3,000 to
4,000 vertices). Every route is timed from a vertex array to its result, object
construction and validation included on both sides (GEOS: ``Polygon`` +
``is_valid`` + ``maximum_inscribed_circle``), interleaved batch by batch; the
per-family figure that counts is the *worst* ratio. Accuracy: the exact radius
against GEOS's (GEOS is a lower bound within its tolerance), and the exact
method's self-check (spread of its contacts' distances and its centre's clearance).
Also: the first call's compile/load time on its own line, single-call latency on a
triangle, a 20-gon and a 100-gon, and the other methods (thesis, lp) on a few cases.

Run: ``python benchmarks/mic.py [--reps 7] [--out FILE]``.
"""

from __future__ import annotations

import gc
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import shapely
from common import script_main

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this checkout's graspopt, not an installed one


def _triangle(seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(0, 0.1, (3, 2))


def _quad(seed):
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 2 * np.pi, 4))
    return 0.05 * np.c_[np.cos(a), 0.7 * np.sin(a)] + rng.uniform(-0.01, 0.01, 2)


def _ngon(n):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return 0.05 * np.c_[np.cos(a), np.sin(a)]


def _hull(n, seed):
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(seed)
    p = rng.uniform(-1, 1, (4 * n, 2))
    p = p[np.hypot(*p.T) <= 1][:n] * [0.05, 0.03]
    return p[ConvexHull(p).vertices]


def _star(n, seed):
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = 0.04 * (1 + 0.3 * rng.uniform(-1, 1, n))
    return np.c_[r * np.cos(a), r * np.sin(a)]


def _holed(n, seed):
    """A noisy star of n vertices with three square holes."""
    ext = _star(n, seed) * 2.0
    holes = [np.array([[-1, -1], [-1, 1], [1, 1], [1, -1]]) * 0.006 + c
             for c in ((0.02, 0.0), (-0.015, 0.02), (-0.01, -0.025))]
    return {"exterior": ext, "holes": holes}


def _lake(name):
    rings = json.loads((ROOT / "tests/mic/data" / f"{name}.json").read_text())["rings"]
    return {"exterior": np.array(rings[0]), "holes": [np.array(h) for h in rings[1:]]}


def families():
    fam = {
        "triangle": [(f"seed {s}", _triangle(s)) for s in range(3)],
        "quadrilateral": [(f"seed {s}", _quad(s)) for s in range(3)],
        "regular n-gon": [(f"n={n}", _ngon(n)) for n in (8, 20, 100, 160, 1000, 10000)],
        "convex hull": [(f"{n} points", _hull(n, n)) for n in (10, 100, 1000, 10000)],
        "noisy star": [(f"n={n}", _star(n, n)) for n in (10, 14, 100, 1000, 10000)],
        "holed": [(f"n={n}+12", _holed(n, n)) for n in (20, 200, 2000)],
        "real (polylabel)": [(k, _lake(f"polylabel_{k}")) for k in ("water1", "water2")],
    }
    return fam


def _rings(x):
    if isinstance(x, dict):
        return x["exterior"], x["holes"]
    return x, []


def geos_route(x, rel_tol=1e-6):
    ext, holes = _rings(x)
    P = shapely.Polygon(ext, holes)
    if not P.is_valid:
        raise ValueError("invalid")
    b = P.bounds
    size = float(np.hypot(b[2] - b[0], b[3] - b[1]))
    return shapely.maximum_inscribed_circle(P, rel_tol * size).length


def _time(routes, x, reps, paired=None):
    """Median seconds per call of each route, interleaved batch by batch; with
    ``paired=(a, b)`` also the median over the batches of the ratio of route a's batch
    to route b's batch run right after it (the two share the machine's state: a slow
    spell of a shared machine moves both)."""
    for f in routes.values():
        f(x)
    t0 = time.perf_counter()
    routes["geos 1e-6"](x)
    one = max(time.perf_counter() - t0, 1e-6)
    batch = max(1, int(5e-3 / one))
    times = {k: [] for k in routes}
    gc.collect()
    gc.disable()  # as timeit does: a collection mid-batch would land on one route
    try:
        for _ in range(reps):
            for k, f in routes.items():
                t0 = time.perf_counter()
                for _ in range(batch):
                    f(x)
                times[k].append((time.perf_counter() - t0) / batch)
    finally:
        gc.enable()
    med = {k: statistics.median(v) for k, v in times.items()}
    if paired is not None:
        a, b = paired
        med["ratio"] = statistics.median(u / v for u, v in zip(times[a], times[b], strict=True))
    return med


def _radius_of(method):
    return lambda x: method(x).radius


def run(reps: int) -> str:
    t0 = time.perf_counter()
    import graspopt as go

    t_import = time.perf_counter() - t0
    t0 = time.perf_counter()
    for x in ([[0, 0], [1, 0], [0, 1]], _star(30, 1), _holed(20, 1)):
        go.maximal_inscribed_circle(go.as_object(x))
    t_first = time.perf_counter() - t0

    def exact(x):
        return go.maximal_inscribed_circle(x).radius

    routes = {"exact": exact, "geos 1e-6": geos_route}
    out = ["# MIC: the exact method against GEOS at 1e-6 of the size", "",
           f"python {platform.python_version()}, numpy {np.__version__}, shapely "
           f"{shapely.__version__} (GEOS {shapely.geos_version_string}); per case the median "
           f"of {reps} batches (each ~5 ms of back-to-back calls), the routes interleaved, and "
           "the ratio the median of the per-batch ratios (each exact batch over the GEOS "
           "batch right after it); "
           "times from a vertex array, object construction and validation included on both "
           "sides; the garbage collector paused while timing, as `timeit` does.", "",
           f"- load average at the start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} "
           "cores (a shared machine: absolute times scale with it, the interleaved ratios "
           "much less)",
           f"- import graspopt: {t_import:.2f} s; first calls (compile or load the kernels "
           f"from numba's cache: convex, star, holed): {t_first:.2f} s", ""]
    worst = {}
    out += ["| family | case | vertices | exact (ms) | GEOS 1e-6 (ms) | ratio | route | "
            "radius / GEOS - 1 | self-check | contacts |", "|---" * 10 + "|"]
    for fam, cases in families().items():
        for label, x in cases:
            obj = go.as_object(x)
            m = go.maximal_inscribed_circle(obj)
            d = np.hypot(*(m.points - m.center).T)
            clear = float(obj.segments.closest(m.center)[0].min())
            err = max(float(np.abs(d - m.radius).max()), abs(clear - m.radius)) / m.radius
            med = _time(routes, x, reps, paired=("exact", "geos 1e-6"))
            ratio = med["ratio"]
            if ratio > worst.get(fam, (0.0, ""))[0]:
                worst[fam] = (ratio, label)
            rel = m.radius / geos_route(x) - 1
            out.append(f"| {fam} | {label} | {obj.n_vertices} | {med['exact'] * 1e3:.4f} | "
                       f"{med['geos 1e-6'] * 1e3:.4f} | {ratio:.2f} | {m.info.get('global')} | "
                       f"{rel:+.1e} | {err:.1e} | {len(m.contacts)} ({m.separation}) |")
    out += ["", "## Worst ratio per family (exact / GEOS 1e-6, lower is faster)", "",
            "| family | worst ratio | at |", "|---|---|---|"]
    for fam, (r, label) in worst.items():
        out.append(f"| {fam} | {r:.2f} | {label} |")
    out += [f"| **all families** | **{max(r for r, _ in worst.values()):.2f}** | "
            f"{max(worst.items(), key=lambda kv: kv[1][0])[0]} |", ""]
    out += ["## Single-call latency (one call, not a batch; median of 201)", "",
            "| polygon | exact (us) | GEOS 1e-6 (us) | ratio |", "|---|---|---|---|"]
    for label, x in (("triangle", _triangle(0)), ("20-gon", _ngon(20)),
                     ("100-gon", _ngon(100))):
        ts = {k: [] for k in routes}
        for _ in range(201):
            for k, f in routes.items():
                t0 = time.perf_counter()
                f(x)
                ts[k].append(time.perf_counter() - t0)
        a, b = statistics.median(ts["exact"]) * 1e6, statistics.median(ts["geos 1e-6"]) * 1e6
        out.append(f"| {label} | {a:.1f} | {b:.1f} | {a / b:.2f} |")
    out += ["", "## Other methods (same timing; radius against the exact one)", "",
            "| case | method | ms | / GEOS 1e-6 | radius / exact - 1 | contacts |",
            "|---|---|---|---|---|---|"]
    others = {"thesis": lambda x: go.maximal_inscribed_circle(x, "thesis"),
              "lp (highs)": lambda x: go.maximal_inscribed_circle(x, "lp", solver="highs"),
              "lp (clarabel)": lambda x: go.maximal_inscribed_circle(x, "lp", solver="clarabel"),
              "geos 1e-4": lambda x: go.maximal_inscribed_circle(
                  x, "geos", tolerance=1e-4 * go.as_object(x).size)}
    for label, x in (("100-gon", _ngon(100)), ("hull of 1000", _hull(1000, 1000))):
        ex = go.maximal_inscribed_circle(x)
        rr = {k: _radius_of(g) for k, g in others.items()}
        med = _time({**rr, "geos 1e-6": geos_route}, x, reps)
        for k, f in others.items():
            m = f(x)
            out.append(f"| {label} | {k} | {med[k] * 1e3:.3f} | "
                       f"{med[k] / med['geos 1e-6']:.2f} | {m.radius / ex.radius - 1:+.1e} | "
                       f"{len(m.contacts)} ({m.separation}) |")
    out += ["", "GEOS returns a centre and a radius; `exact` returns every contact and the "
            "separation class as well. Route: `convex-lp` (the dense cutting-plane LP), "
            "`enumeration` (small non-convex), `branch-and-bound` (the compiled search).", ""]
    return "\n".join(out)


def main(argv=None) -> int:
    return script_main(__doc__, run, [("--reps", {"type": int, "default": 7})], argv)


if __name__ == "__main__":
    sys.exit(main())
