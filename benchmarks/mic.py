"""Accuracy and time of the four MIC methods, as ratios to GEOS.

Inputs: noisy stars and random convex polygons of 10 to 10,000 vertices.
Every route is timed from a vertex array to its result, object construction
and validation included on both sides (GEOS: ``Polygon`` + ``is_valid`` +
``maximum_inscribed_circle``). Accuracy: radius relative to the exact
method's, whose own error is checked as the spread of its contacts'
distances (equidistance) and its centre's true clearance.

Run: ``python benchmarks/mic.py [--reps 7] [--out FILE]``.
"""

from __future__ import annotations

import platform
import statistics
import sys
import time

import numpy as np
import shapely
from common import script_main

import graspopt as go


def noisy_star(n, seed):
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = 0.04 * (1 + 0.3 * rng.uniform(-1, 1, n))
    return np.c_[r * np.cos(a), r * np.sin(a)]


def convex(n, seed):
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    return np.c_[0.05 * np.cos(a), 0.03 * np.sin(a)]


def geos_route(verts, rel_tol):
    P = shapely.Polygon(verts)
    if not P.is_valid:
        raise ValueError("invalid")
    size = float(np.hypot(*np.ptp(verts, axis=0)))
    line = shapely.maximum_inscribed_circle(P, rel_tol * size)
    return line.length


ROUTES = {
    "exact": lambda v: go.maximal_inscribed_circle(v, "exact").radius,
    "thesis": lambda v: go.maximal_inscribed_circle(v, "thesis").radius,
    "lp (clarabel)": lambda v: go.maximal_inscribed_circle(v, "lp", solver="clarabel").radius,
    "lp (highs)": lambda v: go.maximal_inscribed_circle(v, "lp", solver="highs").radius,
    "geos 1e-4": lambda v: geos_route(v, 1e-4),
    "geos 1e-6": lambda v: geos_route(v, 1e-6),
}


def exact_self_error(verts):
    obj = go.as_object(verts)
    m = go.maximal_inscribed_circle(obj)
    d = [np.hypot(*(c.point - m.center)) for c in m.contacts]
    clear = float(obj.segments.closest(m.center)[0].min())
    return max(max(abs(x - m.radius) for x in d), abs(clear - m.radius)) / m.radius, m


def run(reps: int, sizes=(10, 100, 1000, 10000)) -> str:
    out = ["# MIC methods: time and accuracy, ratios to GEOS at 1e-6", "",
           f"python {platform.python_version()}, numpy {np.__version__}, shapely "
           f"{shapely.__version__} (GEOS {shapely.geos_version_string}); per cell the median "
           f"of {reps} batches (each of max(1, 2000 / n) back-to-back calls, the mean), routes "
           "interleaved batch by batch after one warm-up call each; times from a vertex "
           "array, validation included.", ""]
    for family, gen in (("noisy star", noisy_star), ("convex", convex)):
        out += [f"## {family}", "",
                "| n | route | median ms | time / geos 1e-6 | radius / exact - 1 | contacts |",
                "|---|---|---|---|---|---|"]
        for n in sizes:
            verts = gen(n, n)
            err, m = exact_self_error(verts)
            routes = {k: f for k, f in ROUTES.items()
                      if not (k.startswith("lp") and family != "convex")
                      and not (k.startswith("lp") and n > 1000)}
            times = {k: [] for k in routes}
            radius = {k: f(verts) for k, f in routes.items()}  # warm-up (and JIT load)
            batch = max(1, int(2000 / n))  # back-to-back calls per timed batch
            for _ in range(reps):
                for k, f in routes.items():
                    t0 = time.perf_counter()
                    for _ in range(batch):
                        f(verts)
                    times[k].append((time.perf_counter() - t0) / batch)
            med = {k: statistics.median(v) * 1e3 for k, v in times.items()}
            for k in routes:
                rel = radius[k] / m.radius - 1
                cts = f"{len(m.contacts)} ({m.separation})" if k == "exact" else ""
                if k == "exact":
                    rel_s = f"self-check {err:.1e}"
                else:
                    rel_s = f"{rel:+.1e}"
                out.append(f"| {n} | {k} | {med[k]:.3f} | {med[k] / med['geos 1e-6']:.2f} | "
                           f"{rel_s} | {cts} |")
        out.append("")
    out += ["## validation alone (noisy stars)", "",
            "| n | shapely Polygon + is_valid (ms) | graspopt as_object (ms) | ratio |",
            "|---|---|---|---|"]
    for n in sizes:
        verts = noisy_star(n, n)
        t_geos, t_ours = [], []
        for _ in range(reps):
            t0 = time.perf_counter()
            assert shapely.Polygon(verts).is_valid
            t_geos.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            go.as_object(verts)
            t_ours.append(time.perf_counter() - t0)
        g, o = statistics.median(t_geos) * 1e3, statistics.median(t_ours) * 1e3
        out.append(f"| {n} | {g:.3f} | {o:.3f} | {o / g:.2f} |")
    out += ["", "GEOS returns no contacts; `exact` returns all of them and the separation class.",
            "`lp` is for convex polygons only (refused otherwise) and is skipped above 1000 "
            "vertices.", ""]
    return "\n".join(out)


def main(argv=None) -> int:
    return script_main(__doc__, run, [("--reps", {"type": int, "default": 7})], argv)


if __name__ == "__main__":
    sys.exit(main())
