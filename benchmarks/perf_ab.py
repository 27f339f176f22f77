"""Main's code beside this tree's, interleaved in one run: the mesh route per YCB mesh and
``run_pipeline`` without its path per bundled object (issue 30, item 4).

The machine's speed drifts (2 cores shared with other jobs), so each side runs in its
own long-lived worker process (``--old``: a checkout of main, e.g. a ``git worktree``;
the worker's current directory picks which graspopt it imports), the two take turns
on every case (the order alternating from round to round), and the report gives each
case's time on both sides and their ratio. Every answer is compared: the JSON record
of each report (``to_dict()``, timings dropped) hashed on both sides; a case whose
hashes differ is marked.

- ``mesh``: :func:`graspopt.grasp_mesh` with its defaults (the lift task, the thesis's
  MDH) on each YCB mesh given (the mesh loaded before the clock starts, a new object
  each call, so that no value kept for a mesh (this tree's broad phase and plane memo)
  is reused from an earlier call); the plane selection's share and the whole call.
  Target: 0.1 s per mesh at the median.
- ``pipeline``: :func:`graspopt.run_pipeline` on every bundled object with
  ``lift_300g``, the path stage replaced by a pass (as
  ``benchmarks/pipeline_latency.py``). Targets: 5 ms at the median, 100 ms on any. Each
  case's CPU time (the worker's ``process_time``) is reported beside its wall time: on a
  machine whose cores are shared, the wall time also counts the waits for a core.
- ``withstands``: :func:`graspopt.withstands` of 10^6 planar wrenches on the grasp of
  ``candidates.py`` (triangle_345, its first IK configuration): uniform in a box around
  the set (``box``) and convex combinations of its vertices inside it (``inside``), the
  wrenches drawn before the clock starts; the answers hashed. Target: 0.1 s.

Run: ``python benchmarks/perf_ab.py --old /tmp/old-main [--mode mesh|pipeline|withstands]
[--names a,b,...] [--rounds 3] [--out FILE]``.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import statistics
import subprocess
import sys
import time
import warnings
from pathlib import Path

from common import script_main

TASK = "problems/tasks/lift_300g.json"
MESHES = ("002_master_chef_can", "003_cracker_box", "005_tomato_soup_can", "007_tuna_fish_can",
          "011_banana", "013_apple", "025_mug", "035_power_drill", "040_large_marker",
          "048_hammer", "055_baseball", "061_foam_brick")


def _digest(d: dict) -> str:
    """A hash of a report's record with every timing dropped."""
    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if k not in ("seconds", "time")}
        if isinstance(x, list):
            return [strip(v) for v in x]
        return x
    return hashlib.sha256(json.dumps(strip(d), sort_keys=True, default=str).encode()
                          ).hexdigest()[:16]


def _no_path(ctx, state):
    return state, ""


#: The withstands cases' inputs, drawn once per worker (not timed).
_SCENE: dict = {}


def _withstands(name: str) -> dict:
    """One timed ``withstands`` of 10^6 wrenches (``name``: ``box`` or ``inside``)."""
    import numpy as np

    import graspopt as go

    if not _SCENE:
        obj = go.as_object("problems/objects/triangle_345.json")
        H = go.MDH.thesis()
        g = go.select_grasp(obj)
        ik = go.solve_ik(H, g, obj=obj)[0]
        V = go.wrench_set(g, hand=H, ik=ik).vertices
        rng = np.random.default_rng(0)
        _SCENE.update(g=g, H=H, ik=ik, box=rng.uniform(-1, 1, (10**6, 3)) * [80, 80, 2.0],
                      inside=V[rng.integers(len(V), size=(10**6, 4))].mean(axis=1) * 0.9
                      + 0.1 * V.mean(0))
    sc = _SCENE
    c0, t0 = time.process_time(), time.perf_counter()
    out = go.withstands(sc["g"], sc[name], hand=sc["H"], ik=sc["ik"])
    dt, cpu = time.perf_counter() - t0, time.process_time() - c0
    return {"t": dt, "cpu": cpu, "ok": True, "tried": int(out.sum()),
            "digest": hashlib.sha256(np.packbits(out).tobytes()).hexdigest()[:16]}


def _case(mode: str, name: str) -> dict:
    """One timed case in this worker (the graspopt its current directory holds)."""
    import graspopt as go

    if mode == "withstands":
        return _withstands(name)
    if mode == "mesh":
        m = go.as_mesh(name)  # a fresh object every time: nothing kept for it from before
        t0 = time.perf_counter()
        r = go.grasp_mesh(m)
        dt = time.perf_counter() - t0
        return {"t": dt, "select": r.seconds.select, "ok": bool(r.success),
                "tried": len(r.attempts), "digest": _digest(r.to_dict())}
    from graspopt.pipeline import Stages

    c0, t0 = time.process_time(), time.perf_counter()
    r = go.run_pipeline(name, task=TASK, stages=Stages(plan=_no_path))
    dt, cpu = time.perf_counter() - t0, time.process_time() - c0
    return {"t": dt, "cpu": cpu, "ok": bool(r.success), "tried": len(r.attempts),
            "digest": _digest(r.to_dict())}


def worker() -> None:
    """Answer one JSON request per line on stdin: ``[mode, name]`` -> the case's dict."""
    warnings.simplefilter("ignore")
    import graspopt

    print(json.dumps({"file": graspopt.__file__}), flush=True)
    for line in sys.stdin:
        mode, name = json.loads(line)
        print(json.dumps(_case(mode, name)), flush=True)


class _Side:
    def __init__(self, tree: Path):
        env = {**os.environ, "PYTHONPATH": str(tree)}
        self.p = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), "--worker"],
                                  cwd=tree, env=env, stdin=subprocess.PIPE,
                                  stdout=subprocess.PIPE, text=True)
        self.file = json.loads(self.p.stdout.readline())["file"]

    def ask(self, mode: str, name: str) -> dict:
        self.p.stdin.write(json.dumps([mode, name]) + "\n")
        self.p.stdin.flush()
        return json.loads(self.p.stdout.readline())

    def close(self) -> None:
        self.p.stdin.close()
        self.p.wait()


def _names(mode: str, names: str | None) -> list[str]:
    if names:
        return [n.strip() for n in names.split(",") if n.strip()]
    if mode == "mesh":
        return list(MESHES)
    if mode == "withstands":
        return ["box", "inside"]
    return [str(p) for p in sorted(Path("problems/objects").glob("*.json"))]


# size: the run and its table in one place, a branch per mode
def run(old: str, mode: str = "mesh", names: str | None = None, rounds: int = 3) -> str:
    new_tree = Path(__file__).resolve().parent.parent
    sides = {"main": _Side(Path(old).resolve()), "this": _Side(new_tree)}
    cases = _names(mode, names)
    res: dict = {c: {"main": [], "this": []} for c in cases}
    try:
        # warm-up: kernels compiled or loaded, solvers imported (a mesh not timed)
        for c in (["013_apple"] if mode == "mesh" else cases):  # withstands: compiled too
            for s in sides.values():
                s.ask(mode, c)
        for k in range(rounds):
            for c in cases:
                order = ("main", "this") if k % 2 == 0 else ("this", "main")
                for side in order:
                    res[c][side].append(sides[side].ask(mode, c))
                print(f"round {k + 1} {c}: main {res[c]['main'][-1]['t']:.3f} s, this "
                      f"{res[c]['this'][-1]['t']:.3f} s", file=sys.stderr, flush=True)
    finally:
        for s in sides.values():
            s.close()
    return _table(mode, cases, res, rounds, sides)


def _table(mode: str, cases: list, res: dict, rounds: int, sides: dict) -> str:
    med = statistics.median
    unit, scale = ("s", 1.0) if mode == "mesh" else ("ms", 1e3)
    what = {"mesh": "grasp_mesh per YCB mesh",
            "withstands": "withstands of 10^6 planar wrenches (column tried: how many held)"
            }.get(mode, "run_pipeline without its path per bundled object")
    L = [f"# Main's code beside this tree's: {what}", "",
         f"python {platform.python_version()}, {platform.machine()}, 2 cores shared with "
         f"other jobs; each case's median of {rounds} interleaved rounds (main: "
         f"`{sides['main'].file}`, this: `{sides['this'].file}`).", "",
         f"| case | main {unit} | this {unit} | main / this | "
         + ("select main | select this | " if mode == "mesh" else
            "main CPU ms | this CPU ms | CPU main / this | ")
         + "grasped | tried | same answer |",
         "|---|---|---|---|---|---|" + ("" if mode == "mesh" else "---|") + "---|---|---|"]
    tm, tt, cm, ct, same_all = [], [], [], [], True
    for c in cases:
        a, b = res[c]["main"], res[c]["this"]
        ma, mb = med(x["t"] for x in a), med(x["t"] for x in b)
        tm.append(ma)
        tt.append(mb)
        same = {x["digest"] for x in a} == {x["digest"] for x in b} and \
            len({x["digest"] for x in a}) == 1
        same_all &= same
        if mode == "mesh":
            sel = f"{med(x['select'] for x in a):.3f} | {med(x['select'] for x in b):.3f} | "
        else:  # the CPU time of the worker: what the run itself costs, waits for a core left out
            ca, cb = med(x["cpu"] for x in a), med(x["cpu"] for x in b)
            cm.append(ca)
            ct.append(cb)
            sel = f"{ca * 1e3:.1f} | {cb * 1e3:.1f} | {ca / cb:.2f} | "
        L.append(f"| {Path(c).stem} | {ma * scale:.{3 if mode == 'mesh' else 1}f} | "
                 f"{mb * scale:.{3 if mode == 'mesh' else 1}f} | {ma / mb:.2f} | {sel}"
                 f"{b[0]['ok']} | {b[0]['tried']} | {'yes' if same else 'NO'} |")
    L += ["", f"Median over {len(cases)} cases: main {med(tm) * scale:.2f} {unit}, this "
          f"{med(tt) * scale:.2f} {unit} (ratio of the medians {med(tm) / med(tt):.2f}; "
          f"median of the per-case ratios "
          f"{med(a / b for a, b in zip(tm, tt, strict=True)):.2f}); largest: main "
          f"{max(tm) * scale:.2f} {unit}, this {max(tt) * scale:.2f} {unit}."
          + (f" CPU time: median main {med(cm) * 1e3:.2f} ms, this {med(ct) * 1e3:.2f} ms "
             f"(ratio of the medians {med(cm) / med(ct):.2f}; median of the per-case ratios "
             f"{med(a / b for a, b in zip(cm, ct, strict=True)):.2f}); largest: main "
             f"{max(cm) * 1e3:.2f} ms, this {max(ct) * 1e3:.2f} ms." if cm else ""),
          f"Every answer identical (the report's record, timings dropped): "
          f"{'yes' if same_all else 'NO'}."]
    return "\n".join(L)


if __name__ == "__main__":
    if "--worker" in sys.argv:
        worker()
        raise SystemExit(0)
    raise SystemExit(script_main(__doc__, run, [
        ("--old", {"required": True, "help": "a checkout of main to time beside this tree"}),
        ("--mode", {"choices": ("mesh", "pipeline", "withstands"), "default": "mesh"}),
        ("--names", {"default": None, "help": "comma-separated YCB names or object files"}),
        ("--rounds", {"type": int, "default": 3})]))
