"""The exact MIC against GEOS per call on prebuilt objects: the peer suites' own polygons,
the families of ``benchmarks/mic.py``, and the batched call.

Peer cases: the polygons of GEOS's and JTS's ``MaximumInscribedCircleTest``, shapely's
``test_maximum_inscribed_circle``, and polylabel's tests (its two lakes, its rotated thin
rectangles and chamfered polygons, the rectangle with a hole, the narrow elbow), the
far-offset thin quad at (1.16e6, 6.14e6) included. Both sides get a prebuilt object:
``go.as_object(x)`` then ``go.maximal_inscribed_circle(obj)`` against a prebuilt
``shapely.Polygon`` and ``shapely.maximum_inscribed_circle(P, 1e-6 * size)``; each call
reads the centre and the radius (``m.center``, ``m.radius``; ``line.coords[0]``,
``line.length``), since graspopt's convex route fills its arrays on first use. Per case:
the median over interleaved batches (each ~2 ms of back-to-back calls) and the ratio
the median of the per-batch ratios; the worst ratio per family; then the batched call
(:func:`graspopt.mic.maximal_inscribed_circles`) on 10^5 random convex polygons of 3
to 20 vertices and on 20-gons only, checked against the one-at-a-time calls bit for bit.
Also ``benchmarks/latency.md``'s MIC rows timed the same way, and a profile of the cases
that miss their target (GEOS's time; half of it for holed polygons and lakes).

Run: ``python benchmarks/mic_geos.py [--reps 15] [--out FILE]``.
"""

from __future__ import annotations

import gc
import json
import os
import platform
import statistics
import sys
import time
import timeit
from pathlib import Path

import numpy as np
import shapely
from common import script_main
from mic import families

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this checkout's graspopt, not an installed one

FAR = [[1158415.1, 6142668.8001], [1158415.0999843003, 6142668.800147668],
       [1158416.4403733865, 6142679.523159596], [1158416.4404, 6142679.5232]]


def _rot(ring, c, s, reverse):
    r = [[c * x - s * y, s * x + c * y] for x, y in ring]
    return r[::-1] if reverse else r


def peer_cases() -> list[tuple[str, str, object]]:
    """(suite, case, polygon) of the peer suites' MIC tests."""
    jts = [
        ("triangle right", [[1, 1], [1, 9], [9, 1]]),
        ("triangle obtuse", [[1, 1], [1, 9], [2, 2]]),
        ("square", [[100, 200], [200, 200], [200, 100], [100, 100]]),
        ("thin quad", [[1, 2], [9, 3], [9, 1], [1, 1]]),
        ("diamond", [[150, 250], [50, 150], [150, 50], [250, 150]]),
        ("chevron", [[1, 1], [6, 9], [3.7, 2.5], [9, 1]]),
        ("chevron fat", [[1, 1], [6, 9], [5.9, 5], [9, 1]]),
        ("kite", [[100, 0], [200, 200], [300, 200], [300, 100]]),
        ("kite with hole", {"exterior": [[100, 0], [200, 200], [300, 200], [300, 100]],
                            "holes": [[[200, 150], [200, 100], [260, 100]]]}),
        ("double kite (its larger kite)", [[400, 250], [300, 150], [400, 50], [560, 150]]),
        ("very thin", [[100, 100], [200, 300], [300, 100], [450, 250], [300, 99.999999],
                       [200, 299.99999]]),
        ("circle (buffer 100, 20)",
         np.asarray(shapely.Point(100, 100).buffer(100, 20).exterior.coords)[:-1]),
        ("far thin quad", FAR),
        ("thin quad moved far", (np.array([[1, 2], [9, 3], [9, 1], [1, 1]], float)
                                 + FAR[0]).tolist()),
    ]
    out = [("GEOS/JTS", k, v) for k, v in jts]
    out.append(("shapely", "diamond", [[0, 5], [5, 10], [10, 5], [5, 0]]))
    for name in ("water1", "water2"):
        path = ROOT / "tests/mic/data" / f"polylabel_{name}.json"
        rings = json.loads(path.read_text())["rings"]
        out.append(("polylabel", name, {"exterior": rings[0], "holes": rings[1:]}))
    rect = [[0, 0], [100, 0], [100, 1], [0, 1]]
    chamf = [[0.25, 0], [99.75, 0], [100, 0.25], [100, 0.75], [99.75, 1], [0.25, 1],
             [0, 0.75], [0, 0.25]]
    for label, shape in (("thin rectangle", rect), ("chamfered", chamf)):
        for ang, (c, s) in (("0", (1.0, 0.0)), ("53 deg", (0.6, 0.8)),
                            ("0.37 rad", (np.cos(0.37), np.sin(0.37)))):
            for rev in (False, True):
                out.append(("polylabel", f"{label} {ang}{' reversed' if rev else ''}",
                            _rot(shape, c, s, rev)))
    out.append(("polylabel", "rectangle with a hole", {"exterior": rect, "holes": [
        [[49, 0.25], [51, 0.25], [51, 0.75], [49, 0.75]]]}))
    out.append(("polylabel", "narrow elbow", [[0, 0], [20, 0], [20, 1], [1, 1], [1, 10],
                                              [0, 10]]))
    return out


def _shapely(x) -> shapely.Polygon:
    if isinstance(x, dict):
        return shapely.Polygon(x["exterior"], x["holes"])
    return shapely.Polygon(x)


def time_pair(a, b, reps: int) -> tuple[float, float, float]:
    """Median seconds per call of ``a`` and ``b`` over ``reps`` interleaved batches of
    ~2 ms each, and the median of the per-batch ratios (a's batch over b's right
    after it); the garbage collector paused while timing, as ``timeit`` does."""
    a(), b()
    t0 = time.perf_counter()
    for _ in range(5):
        b()
    one = max((time.perf_counter() - t0) / 5, 1e-7)
    batch = max(1, int(2e-3 / one))
    ta, tb = [], []
    gc.collect()
    gc.disable()
    try:
        for _ in range(reps):
            for f, ts in ((a, ta), (b, tb)):
                t0 = time.perf_counter()
                for _ in range(batch):
                    f()
                ts.append((time.perf_counter() - t0) / batch)
    finally:
        gc.enable()
    return (statistics.median(ta), statistics.median(tb),
            statistics.median(u / v for u, v in zip(ta, tb, strict=True)))


def _row(go, suite: str, label: str, x, reps: int) -> tuple[str, float]:
    obj = go.as_object(x)
    P = _shapely(x)
    tol = 1e-6 * obj.size
    m = go.maximal_inscribed_circle(obj)

    def ours(o=obj):
        c = go.maximal_inscribed_circle(o)
        return c.center, c.radius

    def geos(P=P, tol=tol):
        line = shapely.maximum_inscribed_circle(P, tol)
        return line.coords[0], line.length

    a, b, ratio = time_pair(ours, geos, reps)
    n = len(obj.exterior) + sum(len(h) for h in obj.holes)
    return (f"| {suite} | {label} | {n} | {a * 1e6:.2f} | {b * 1e6:.2f} | {ratio:.2f} | "
            f"{m.info.get('global')} |"), ratio


def _random_convex(rng, count: int, nmin: int, nmax: int) -> list[np.ndarray]:
    out = []
    for _ in range(count):
        n = int(rng.integers(nmin, nmax + 1))
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
        out.append(np.c_[np.cos(a), rng.uniform(0.2, 1) * np.sin(a)]
                   * rng.uniform(0.01, 1) + rng.uniform(-1, 1, 2))
    return out


def batch_rows(go) -> list[str]:
    """The batched call's rate, against the one-at-a-time call, checked bit for bit."""
    from graspopt.mic import maximal_inscribed_circles

    rng = np.random.default_rng(7)
    out = ["## The batched call (`graspopt.mic.maximal_inscribed_circles`)", "",
           "Rates in polygons per second: the whole call once on 10^5 prebuilt objects "
           "(wall time on the shared machine), and the best of 300 calls on 200 of them "
           "(a quiet slice: the machine's own rate); one-at-a-time the same way; "
           "`identical`: every centre and radius equal, bit for bit, to the one-at-a-time "
           "call's.", "",
           "| polygons | whole call (per s) | best slice (per s) | one at a time, best slice "
           "(per s) | batch / one at a time | identical |", "|---|---|---|---|---|---|"]
    for label, lo, hi in (("10^5 convex, 3-20 vertices", 3, 20), ("10^5 convex 20-gons", 20, 20)):
        objs = [go.as_object(v) for v in _random_convex(rng, 100_000, lo, hi)]
        maximal_inscribed_circles(objs[:10])
        gc.collect()
        t0 = time.perf_counter()
        C, R = maximal_inscribed_circles(objs)
        whole = len(objs) / (time.perf_counter() - t0)
        sub = objs[:200]
        best = len(sub) / min(timeit.repeat(lambda s=sub: maximal_inscribed_circles(s),
                                            number=1, repeat=300))
        one = len(sub) / min(timeit.repeat(
            lambda s=sub: [go.maximal_inscribed_circle(o).radius for o in s],
            number=1, repeat=100))
        ms = [go.maximal_inscribed_circle(o) for o in objs]
        same = bool(np.array_equal(np.array([c.center for c in ms]), C)
                    and np.array_equal(np.array([c.radius for c in ms]), R))
        out.append(f"| {label} | {whole:,.0f} | {best:,.0f} | {one:,.0f} | {best / one:.1f} "
                   f"| {same} |")
    return out


#: The holed polygons and lakes (their target: at most half of GEOS's time).
HOLED = {"kite with hole", "rectangle with a hole", "water1", "water2", "holed",
         "real (polylabel)"}


def profile_rows(go, cases: list[tuple[str, object]], top: int = 8) -> list[str]:
    """Where the time goes on the cases that miss their target: the functions with the
    most own time over up to 200 calls (about half a second of them; cProfile, whose
    overhead inflates Python's share)."""
    import cProfile
    import pstats

    from graspopt.mic import search

    out = ["## Where the time goes on the cases that miss their target (cProfile)", ""]
    if not cases:
        return out + ["Every case meets its target.", ""]
    for label, x in cases:
        obj = go.as_object(x)
        t0 = time.perf_counter()
        go.maximal_inscribed_circle(obj)
        calls = int(min(200, max(3, 0.5 / max(time.perf_counter() - t0, 1e-9))))
        pr = cProfile.Profile()
        pr.enable()
        for _ in range(calls):
            go.maximal_inscribed_circle(obj)
        pr.disable()
        st = pstats.Stats(pr)
        total = sum(v[2] for v in st.stats.values()) or 1.0
        rows = sorted(st.stats.items(), key=lambda kv: -kv[1][2])[:top]
        m = go.maximal_inscribed_circle(obj)
        out += [f"**{label}** (route `{m.info['global']}`, "
                f"{total / calls * 1e6:.0f} us per call under the profiler, {calls} calls)", ""]
        if "cells" in m.info:
            out += [f"The branch and bound evaluated {m.info['cells']:,} cells (its budget "
                    f"{search.MAX_CELLS:,})" + (
                        f"; the circle slides (radius {m.radius:g}, {len(m.ties)} other end "
                        "in `ties`): on a plateau of the clearance no cell can be pruned "
                        "until it is as small as the search's tolerance, 1e-7 of the size, "
                        "so the cells along the slide are split down to it" if m.ties
                        else "") + ".", ""]
        out += ["| own time | calls per call | function |", "|---|---|---|"]
        for (file, line, name), (_cc, nc, tt, _ct, _) in rows:
            where = file.split("/graspopt/")[-1] if "/graspopt/" in file else \
                os.path.basename(file)
            out.append(f"| {100 * tt / total:.0f}% | {nc // calls} | `{where}:{line}({name})` |")
        out.append("")
    return out


def latency_rows(go, reps: int) -> list[str]:
    """``benchmarks/latency.md``'s MIC rows timed the same way here: the call on a vertex
    array (``as_object``'s validation included on graspopt's side only), GEOS on a
    prebuilt polygon, latency.py's polygons (a triangle, then star-shaped n-gons)."""
    from latency import SIZES, polygon

    out = ["## `latency.md`'s MIC rows, re-measured", "",
           "`go.maximal_inscribed_circle(vertex array)` (validation included) against "
           "GEOS on a prebuilt polygon, as `benchmarks/latency.py` times them (its "
           "polygons, seed 0); same interleaved batches.", "",
           "| vertices | graspopt from a vertex array (us) | GEOS prebuilt (us) | ratio | route |",
           "|---|---|---|---|---|"]
    for n in SIZES:
        V = polygon(n, 0)
        P = shapely.Polygon(V)
        tol = 1e-6 * float(np.hypot(*np.ptp(V, axis=0)))

        def ours(V=V):
            c = go.maximal_inscribed_circle(V)
            return c.center, c.radius

        def geos(P=P, tol=tol):
            line = shapely.maximum_inscribed_circle(P, tol)
            return line.coords[0], line.length

        a, b, ratio = time_pair(ours, geos, reps)
        route = go.maximal_inscribed_circle(V).info.get("global")
        out.append(f"| {n} | {a * 1e6:.2f} | {b * 1e6:.2f} | {ratio:.2f} | {route} |")
    return out


def run(reps: int) -> str:
    import graspopt as go

    out = ["# MIC per call against GEOS, prebuilt objects on both sides", "",
           f"python {platform.python_version()}, numpy {np.__version__}, shapely "
           f"{shapely.__version__} (GEOS {shapely.geos_version_string}); {reps} interleaved "
           "batches per case; GEOS at 1e-6 of the size; times in microseconds per call "
           "(the centre and radius read on both sides); ratio = graspopt / GEOS, lower is "
           "faster.", "",
           f"- load average at the start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores "
           "(a shared machine: absolute times scale with it, the interleaved ratios much "
           "less)", "",
           "## The peer suites' polygons", "",
           "| suite | case | vertices | graspopt (us) | GEOS (us) | ratio | route |",
           "|---|---|---|---|---|---|---|"]
    worst: dict[str, tuple[float, str]] = {}
    ratios = []
    misses: list[tuple[str, str, float, float, object]] = []  # group, case, ratio, target, x

    def target(group: str, label: str) -> float:
        return 0.5 if group in HOLED or label in HOLED else 1.0

    for suite, label, x in peer_cases():
        row, ratio = _row(go, suite, label, x, reps)
        out.append(row)
        ratios.append(ratio)
        if ratio > target(suite, label):
            misses.append((suite, label, ratio, target(suite, label), x))
        if ratio > worst.get(suite, (0.0, ""))[0]:
            worst[suite] = (ratio, label)
    out += ["", f"Median ratio over the {len(ratios)} peer cases: "
            f"{statistics.median(ratios):.2f}; cases at most GEOS's time: "
            f"{sum(r <= 1.0 for r in ratios)} of {len(ratios)}.", "",
            "## The families of `benchmarks/mic.py`", "",
            "| family | case | vertices | graspopt (us) | GEOS (us) | ratio | route |",
            "|---|---|---|---|---|---|---|"]
    for fam, cases in families().items():
        for label, x in cases:
            row, ratio = _row(go, fam, label, x, reps)
            out.append(row)
            if ratio > target(fam, label):
                misses.append((fam, label, ratio, target(fam, label), x))
            if ratio > worst.get(fam, (0.0, ""))[0]:
                worst[fam] = (ratio, label)
    out += ["", "## Worst ratio per suite and family", "", "| suite or family | worst ratio | at |",
            "|---|---|---|"]
    out += [f"| {k} | {r:.2f} | {label} |" for k, (r, label) in worst.items()]
    out += ["", "## Targets", "",
            "At most GEOS's time on every case; holed polygons and lakes (`kite with hole`, "
            "`rectangle with a hole`, the lakes `water1` and `water2`, the `holed` and "
            "`real (polylabel)` families) at most half of it.", "",
            f"Cases that miss their target: {len(misses)}."]
    out += [f"- {g}, {label}: ratio {r:.2f} (target {t:.1f})" for g, label, r, t, _ in misses]
    out += [""] + latency_rows(go, reps) + [""] + batch_rows(go) + [""]
    out += profile_rows(go, [(f"{g}: {label}", x) for g, label, _, _, x in misses])
    return "\n".join(out)


if __name__ == "__main__":
    sys.exit(script_main(__doc__, run, [("--reps", {"type": int, "default": 15})]))
