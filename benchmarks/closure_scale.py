"""The exact closure test at any scale of the generators: before and after, in one run.

"before" is a clean export of a git revision (default: the merge-base of HEAD and
``main``), "after" this checkout; each runs in its own worker process:

- the answers (status, d, rank) of ``closure_lp_vertices_batch`` and of
  ``force_closure`` on the 2,000 candidates of ``benchmarks/candidates.py`` (triangle_345
  and the random 20-gon, three contacts, mu 0.5) and the grasps ``select_grasp`` picks
  on them: a hash of each and whether the trees agree bit for bit;
- a scale sweep: generator sets (grasps of 3 and 4 frictional contacts on three bundled
  objects, Gaussian ones) scaled by s in 1e-6 ... 1e8 and their moment rows by 1e-3 ...
  1e3, per (s, arm) the sets whose verdict is scipy's LP's (on ``W / max |W|``), those
  with ``d = -inf``, and the largest ``|d - d_ref|``.

Run: ``python benchmarks/closure_scale.py [--base-rev REV] [--out FILE]`` from the
repository root.
"""

from __future__ import annotations

import hashlib
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import export_tree, run_in_tree, script_main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SCALES = (1e-6, 1e-3, 1.0, 1e3, 1e6, 1e8)
ARMS = (1e-3, 1.0, 1e3)
OBJECTS = ("triangle_345", "L_shape", "notched_square")


def _hash(*arrays) -> str:
    return hashlib.sha256(b"".join(np.asarray(a).tobytes() for a in arrays)).hexdigest()[:16]


def _candidates(go) -> dict:
    """Hashes of the answers on candidates.py's 2,000 candidates and select_grasp's."""
    from candidates import N_CAND, _cands, _objects

    from graspopt.closure._exact import closure_lp_vertices_batch
    from graspopt.closure.closure import closure_frame

    Ws, fc = [], []
    for obj in _objects(go).values():
        for g in _cands(go, obj, N_CAND):
            c, s = closure_frame(g)
            Ws.append(g.with_(origin=c, torque_scale=s).primitive_wrenches(scaled=True))
            r = go.force_closure(g)
            fc.append((bool(r.closed), float(r.margin), int(r.rank)))
        for fingers, mu in ((3, 0.5), (4, 0.0)):
            r = go.select_grasp(obj, mu=mu, fingers=fingers).info["closure"]
            fc.append((bool(r.closed), float(r.margin), int(r.rank)))
    W = np.ascontiguousarray(np.stack(Ws))
    st, d, rk = closure_lp_vertices_batch(W)
    m = np.abs(W).max(axis=(1, 2))
    return {"n": len(W), "closed": int(((d > 1e-9) & (rk == 3)).sum()),
            "max_range": [float(m.min()), float(m.max())], "batch": _hash(st, d, rk),
            "force_closure": hashlib.sha256(repr(fc).encode()).hexdigest()[:16]}


def _reference_d(W: np.ndarray) -> float:
    from scipy.optimize import linprog

    g = W.shape[1]
    A_eq = np.zeros((4, g + 1))
    A_eq[:3, :g], A_eq[3, :g] = W / np.abs(W).max(), 1.0
    c = np.zeros(g + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=np.c_[-np.eye(g), np.ones(g)], b_ub=np.zeros(g), A_eq=A_eq,
                  b_eq=[0, 0, 0, 1], bounds=[(None, None)] * g + [(None, 1.0)],
                  method="highs")
    return float(res.x[-1]) if res.status == 0 else -np.inf


def _family(go, rng, k: int, n_obj: int, n_rand: int) -> np.ndarray:
    out = []
    for name in OBJECTS:
        obj = go.as_object(str(ROOT / f"problems/objects/{name}.json"))
        P, N = obj.sample_boundary(obj.size / 100)
        for _ in range(n_obj):
            i = rng.choice(len(P), k, replace=False)
            out.append(go.Grasp(P[i], N[i], mu=0.5).primitive_wrenches(scaled=True))
    R = rng.normal(size=(n_rand, 3, 2 * k))
    R[::3, 0] = np.abs(R[::3, 0])
    return np.stack(out + list(R))


def _sweep(go) -> list:
    from graspopt.closure._exact import closure_lp_vertices_batch

    rng = np.random.default_rng(11)
    rows = []
    for k in (3, 4):
        W = _family(go, rng, k, 20, 40)
        ref = np.array([_reference_d(w) for w in W])
        W, ref = W[np.abs(ref) > 1e-6], ref[np.abs(ref) > 1e-6]
        for arm in ARMS:
            for s in SCALES:
                Ws = np.ascontiguousarray(s * np.array([1.0, 1.0, arm])[:, None] * W)
                st, d, rk = closure_lp_vertices_batch(Ws)
                closed = (st == 1) & (rk == 3) & (d > 1e-9)
                fin = np.isfinite(ref)
                err = np.where(fin, np.abs(np.where(np.isfinite(d), d, 1e300) - ref), 0.0)
                bad_inf = int((~np.isfinite(d) & fin).sum())
                rows.append([k, arm, s, len(W), int((closed == (ref > 0)).sum()), bad_inf,
                             float(err.max())])
    return rows


def worker() -> dict:
    import graspopt as go

    return {"candidates": _candidates(go), "sweep": _sweep(go)}


def run(base_rev: str | None) -> str:
    rev = base_rev or subprocess.run(["git", "-C", str(ROOT), "merge-base", "HEAD", "main"],
                                     check=True, capture_output=True,
                                     text=True).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp:
        export_tree(rev, Path(tmp))
        before = run_in_tree(Path(tmp), "closure_scale", "worker()")
    after = run_in_tree(ROOT, "closure_scale", "worker()")
    cb, ca = before["candidates"], after["candidates"]
    out = ["# The exact closure test at any scale of the generators", "",
           f"{platform.python_version()}, numpy {np.__version__}, {platform.machine()}; "
           f"before = `git archive {rev[:10]}`, after = this checkout "
           "(`benchmarks/closure_scale.py`).", "",
           "## Ordinary grasps: answers before and after", "",
           "| answers | before | after | same |", "|---|---|---|---|"]
    for key in ("batch", "force_closure"):
        out.append(f"| {key} | {cb[key]} | {ca[key]} | {cb[key] == ca[key]} |")
    out += ["", f"{ca['n']} candidates (max |W| from {ca['max_range'][0]:.3f} to "
            f"{ca['max_range'][1]:.3f}), {ca['closed']} closed after, {cb['closed']} before; "
            "`force_closure` also on select_grasp's grasps (3 fingers mu 0.5, "
            "4 fingers mu 0).",
            "", "## Scale sweep: verdicts equal to scipy's LP (of n), d = -inf where the "
            "reference is finite, largest |d - d_ref|", "",
            "| contacts | arm | s | n | verdicts before | after | -inf before | after "
            "| max err before | after |", "|---|---|---|---|---|---|---|---|---|---|"]
    for b, a in zip(before["sweep"], after["sweep"], strict=True):
        out.append(f"| {a[0]} | {a[1]:g} | {a[2]:g} | {a[3]} | {b[4]} | {a[4]} | {b[5]} "
                   f"| {a[5]} | {b[6]:.1e} | {a[6]:.1e} |")
    tot = [sum(r[i] for r in rows) for rows in (before["sweep"], after["sweep"])
           for i in (3, 4)]
    out += ["", f"Verdicts equal to the reference: before {tot[1]} of {tot[0]}, "
            f"after {tot[3]} of {tot[2]}."]
    return "\n".join(out)


if __name__ == "__main__":
    sys.exit(script_main(__doc__, run, [("--base-rev", {"default": None,
                                                        "help": "the before revision"})]))
