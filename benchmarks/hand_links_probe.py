"""Issue 29: whether a refused link clearance had a clear configuration, and how far the
simulated pieces stand out of the mesh.

1. **Brute force on the refused cases.** The robotiq3f hand's mesh route on each of
   ``--meshes`` (default the four YCB meshes it was refused on for its links,
   ``results/hands_ycb_reach.md`` before issue 29's steering fix;
   ``go.grasp_mesh(mesh, hand=h, max_planes=1)``): the first placement handed to
   :func:`graspopt.pipeline.hand_links.clear_links` (its seated contacts and fingers,
   recorded by wrapping the call), and what ``clear_links`` returns for it now. For
   every order of its fingers on those contacts, ``--palms`` random palm rotations
   (uniform, the fingertips' centroid at random joints put on the targets' centroid),
   each solved by
   :func:`graspopt.hand.place_contacts`, every reachable end state's link clearance
   (:func:`graspopt.pipeline.hand_links.link_clearance`), and the clearest three of each
   order steered by :func:`graspopt.hand.place.clear_placement` (20 gradients): the
   clearest link clearance found, against the one ``clear_links`` returns now (and the
   plane-0 refusal quoted from ``results/hands_ycb_reach.md`` before the fix,
   :data:`BEFORE`).
2. **The pieces' excess.** For each YCB mesh of ``benchmarks/hands.py``, CoACD's pieces
   (:func:`graspopt.sim.decompose.coacd_pieces`, the simulation's settings, cached): the
   distance outside the mesh of each piece's hull vertices and ``--samples`` points on
   its surface (the mesh's generalised winding number for inside; the distance to the
   nearest of 400,000 points sampled on the mesh and its vertices, an upper bound within
   the samples' spacing), its largest, 99th and 90th percentiles.

Run: ``PYTHONPATH=. nice python benchmarks/hand_links_probe.py [--palms 60] [--samples 200]
[--meshes a,b] [--out FILE]``.
"""

from __future__ import annotations

import itertools
import platform
import sys
import time
import warnings

import numpy as np

import graspopt as go
from graspopt.hand import place_contacts
from graspopt.hand.place import clear_placement
from graspopt.pipeline import hand_links, hand_mesh

YCB = ("005_tomato_soup_can", "009_gelatin_box", "003_cracker_box", "004_sugar_box",
       "010_potted_meat_can", "006_mustard_bottle")
#: The refused meshes and their plane-0 refusal before issue 29's steering fix (quoted from
#: ``results/hands_ycb_reach.md`` at commit 02b887e).
BEFORE = {"006_mustard_bottle": "within 1 mm, b_link2 +0.0851 mm",
          "005_tomato_soup_can": "c_link2 -2.98 mm", "003_cracker_box": "b_link2 -2.77 mm",
          "010_potted_meat_can": "b_link2 -5.3 mm"}


def _refused_case(hand, mesh) -> dict:
    """The first placement the route hands to ``clear_links`` and what it returns."""
    got: list = []
    orig = hand_mesh.clear_links

    def spy(m, h, p, contacts, *args):
        out = orig(m, h, p, contacts, *args)
        got.append({"p": p, "contacts": contacts, "out": out})
        return out

    hand_mesh.clear_links = spy
    try:
        go.grasp_mesh(mesh, hand=hand, max_planes=1)
    finally:
        hand_mesh.clear_links = orig
    return got[0]


def _brute(hand, mesh, case: dict, palms: int) -> list[dict]:
    from scipy.spatial.transform import Rotation

    pts, nrm = case["contacts"]
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    rng = np.random.default_rng(1)
    rows = []
    for fi in itertools.permutations(case["p"].fingers):
        t0 = time.perf_counter()
        T = pts - np.asarray(hand.tip_radii, dtype=float)[list(fi)][:, None] * nrm
        starts = []
        for R in Rotation.random(palms, random_state=int(rng.integers(1e9))).as_matrix():
            c0 = hand.fingertips(rng.uniform(lo, hi))[list(fi)].mean(axis=0)
            starts.append((R, T.mean(axis=0) - R @ c0))
        xs = [x for x in place_contacts(hand, (pts, nrm), fingers=fi, palms=starts)
              if x.reachable]
        cl = sorted(((hand_links.link_clearance(mesh, hand, x)[0], i) for i, x in
                     enumerate(xs)), reverse=True)
        best = cl[0][0] if cl else -np.inf
        steered = -np.inf

        def each(x):
            return np.r_[hand_links.link_clearances(mesh, hand, x, hand_links.STEER_SAMPLE)[0],
                         float(hand.self_clearance(x.q))]

        for _, i in cl[:3]:
            x2 = clear_placement(hand, xs[i], (pts, nrm), each, margin=3e-3, rounds=20)
            if x2.reachable:
                steered = max(steered, hand_links.link_clearance(mesh, hand, x2)[0])
        rows.append({"fingers": fi, "reachable": len(xs), "random": best, "steered": steered,
                     "s": time.perf_counter() - t0})
    return rows


def _excess(name: str, samples: int) -> dict:
    import trimesh
    from scipy.spatial import cKDTree

    from graspopt.sim.decompose import coacd_pieces

    m = go.as_mesh(f"ycb:{name}")
    P = coacd_pieces(np.asarray(m.vertices, dtype=float), np.asarray(m.faces))
    X = []
    for piece in P:
        hull = trimesh.points.PointCloud(np.asarray(piece, dtype=float)).convex_hull
        X.append(np.r_[hull.vertices, hull.sample(samples, seed=0)])
    X = np.concatenate(X)
    S = np.r_[m.trimesh.sample(400_000, seed=0), np.asarray(m.vertices, dtype=float)]
    d = cKDTree(S).query(X)[0]
    out = np.where(m.winding_number(X) > 0.5, 0.0, d)
    return {"name": name, "pieces": len(P), "points": len(X), "max": float(out.max()),
            "p99": float(np.percentile(out, 99)), "p90": float(np.percentile(out, 90))}


def _section(hand, name: str, palms: int) -> tuple[list[str], float]:
    """One refused mesh's brute force: its report lines and the clearest found (m)."""
    mesh = go.as_mesh(f"ycb:{name}")
    case = _refused_case(hand, mesh)
    now = case["out"]
    rows = _brute(hand, mesh, case, palms)
    best = max(max(r["random"], r["steered"]) for r in rows)
    lines = [f"## robotiq3f on {name}, plane 0: the first placement handed to clear_links", "",
             f"Fingers {list(case['p'].fingers)} on the seated contacts; before the fix "
             f"(`hands_ycb_reach.md`): refused, {BEFORE.get(name, 'not quoted')}. "
             f"clear_links now returns links {now[2] * 1e3:+.2f} mm ({now[3]}; "
             f"{now[4]['approaches']} approaches, {now[4]['steered']} steered); must exceed "
             f"{hand_links.LINK_CLEAR * 1e3:.3g} mm.", "",
             "| fingers on the contacts | reachable of the random palms | clearest random (mm) "
             "| clearest steered (mm) | s |", "|---|---|---|---|---|"]
    lines += [f"| {list(r['fingers'])} | {r['reachable']} / {palms} | {r['random'] * 1e3:+.2f} "
              f"| {r['steered'] * 1e3:+.2f} | {r['s']:.0f} |" for r in rows]
    verdict = ("a configuration clear of the margin exists" if best > hand_links.LINK_CLEAR
               else "clear, within the margin" if best > 0 else "none found clear")
    lines += ["", f"Clearest link clearance found by the brute force: {best * 1e3:+.2f} mm "
              f"({verdict}).", ""]
    return lines, best


def run(palms: int = 60, samples: int = 200, out: str | None = None,
        meshes: tuple = tuple(BEFORE)) -> str:
    warnings.simplefilter("ignore")
    t0 = time.perf_counter()
    hand = go.load_hand("robotiq3f")
    body = []
    for name in meshes:
        body += _section(hand, name, palms)[0]
    ex = [_excess(n, samples) for n in YCB]
    lines = ["# Issue 29: a refused link clearance brute-forced; the simulated pieces' excess "
             "over the mesh (benchmarks/hand_links_probe.py)", "",
             f"python {platform.python_version()}, {platform.machine()}, nice on 2 shared "
             f"cores; --palms {palms} --samples {samples}; whole run "
             f"{time.perf_counter() - t0:.0f} s.", "", *body,
             "## CoACD's pieces outside each YCB mesh", "",
             "| mesh | pieces | points | largest (mm) | 99 % (mm) | 90 % (mm) |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {e['name']} | {e['pieces']} | {e['points']} | {e['max'] * 1e3:.2f} | "
              f"{e['p99'] * 1e3:.2f} | {e['p90'] * 1e3:.2f} |" for e in ex]
    text = "\n".join(lines) + "\n"
    if out:
        with open(out, "w") as f:
            f.write(text)
    return text


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--palms", type=int, default=60)
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--meshes", default=",".join(BEFORE))
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    sys.stdout.write(run(a.palms, a.samples, a.out, tuple(x for x in a.meshes.split(",") if x)))
