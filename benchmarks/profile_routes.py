"""Where the time goes: cProfile of the mesh route, of ``run_pipeline`` without its path
and of the YCB library benchmark (issue 30, items 4 and 5), as text.

- ``mesh``: :func:`graspopt.grasp_mesh` with its defaults on the YCB meshes given (after
  one warm-up call on another mesh);
- ``pipeline``: :func:`graspopt.run_pipeline` on every bundled object (or those
  ``--names`` gives) with ``lift_300g``, the path stage a pass, twice (after a warm-up
  round);
- ``bench``: :func:`graspopt.bench.stages.run_problem` (every stage, every installed
  solver) on every ``--every``-th section of the ``ycb`` set.

Each report: the wall time, then the functions by cumulative time and by own time
(graspopt's and the libraries'), restricted to the ``--top`` first.

Run: ``python benchmarks/profile_routes.py --what mesh|pipeline|bench [--names a,b]
[--every 100] [--top 40] [--out FILE]``.
"""

from __future__ import annotations

import cProfile
import io
import platform
import pstats
import time
import warnings
from pathlib import Path

from common import script_main

MESHES = "002_master_chef_can,007_tuna_fish_can,011_banana,025_mug"


def _no_path(ctx, state):
    return state, ""


def _work(what: str, names: str, every: int):
    """The warm-up done, the callable to profile and what it runs."""
    import graspopt as go

    if what == "mesh":
        ms = [go.as_mesh(n) for n in names.split(",")]
        go.grasp_mesh(go.as_mesh("013_apple"))
        return (lambda: [go.grasp_mesh(m) for m in ms]), f"grasp_mesh on {names}"
    if what == "pipeline":
        from graspopt.pipeline import Stages

        objs = sorted(Path("problems/objects").glob("*.json"))
        if names != MESHES:  # bundled objects by name (the default: every one)
            objs = [Path("problems/objects") / f"{n.strip()}.json" for n in names.split(",")]

        def rnd():
            for p in objs:
                go.run_pipeline(p, task="problems/tasks/lift_300g.json",
                                stages=Stages(plan=_no_path))
        rnd()
        return (lambda: [rnd() for _ in range(2)]), \
            f"run_pipeline without its path on {len(objs)} bundled objects " \
            f"({', '.join(p.stem for p in objs)}), twice"
    from graspopt.bench.sets import load_set
    from graspopt.bench.stages import run_problem, solvers_by_kind

    probs = load_set("ycb")[::every]
    sk = solvers_by_kind()
    run_problem(probs[0], solvers=sk)
    return (lambda: [run_problem(p, solvers=sk) for p in probs]), \
        f"the ycb set's run_problem (every stage and solver) on {len(probs)} sections"


def run(what: str = "mesh", names: str = MESHES, every: int = 100, top: int = 40) -> str:
    warnings.simplefilter("ignore")
    fn, desc = _work(what, names, every)
    pr = cProfile.Profile()
    t0 = time.perf_counter()
    pr.enable()
    fn()
    pr.disable()
    wall = time.perf_counter() - t0
    out = [f"# Profile: {desc}", "",
           f"python {platform.python_version()}, {platform.machine()}, 2 cores shared with "
           f"other jobs; wall time under the profiler {wall:.1f} s.", ""]
    for key, title in (("cumulative", "by cumulative time"), ("tottime", "by own time")):
        buf = io.StringIO()
        st = pstats.Stats(pr, stream=buf)
        st.sort_stats(key).print_stats(top)
        text = buf.getvalue().replace(str(Path.cwd()) + "/", "")
        body = text[text.index("ncalls"):] if "ncalls" in text else text
        out += [f"## {title}", "", "```", body.rstrip(), "```", ""]
    return "\n".join(out)


if __name__ == "__main__":
    raise SystemExit(script_main(__doc__, run, [
        ("--what", {"choices": ("mesh", "pipeline", "bench"), "default": "mesh"}),
        ("--names", {"default": MESHES, "help": "YCB meshes (mesh) or bundled objects "
                     "(pipeline; default every one)"}),
        ("--every", {"type": int, "default": 100, "help": "every N-th ycb section (bench)"}),
        ("--top", {"type": int, "default": 40})]))
