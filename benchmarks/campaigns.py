"""Hardening campaigns (issue 31): rigid motions, bad options and bad files, counted.

Three kinds of input, each case judged against what it should give:

1. ``motions``: rigid motions (rotations, translations up to 1e12 m, 1e7 m with the
   hand) and unit scales of every public call's input, the answer compared with the
   untouched one's, moved the same way, within a tolerance relative to the object's size
   (``1e-6`` plus ``64 eps |t| / L``, as ``tests/test_invariance.py``).
2. ``options``: every public function of ``go.__all__`` (its signature read with
   :mod:`inspect`), each option fed NaN, inf, -1, 0, "x", True, [] and None where not
   allowed, and its default (and a second valid value, as a numpy scalar) where allowed.
3. ``files``: task JSON, polygon files and mesh files (STL, PLY, OBJ) with NaN, inf,
   missing indices, reversed and duplicated faces, overlapping bodies, garbage.

Outcomes per case: ``ok``; ``silent wrong`` (an answer that differs from the moved
reference, or a repaired file's wrong volume); ``raw error`` (an exception that is not a
:class:`graspopt.GraspOptError`); ``accepted invalid`` (an invalid input answered);
``refused valid`` (a valid input refused). ``--mode quick`` runs a few cases of the
expensive calls (pipeline, mesh route, simulation) and takes about two minutes;
``--mode full`` runs more of everything.

Run from the repository root: ``PYTHONPATH=$PWD nice python benchmarks/campaigns.py
--mode quick --out benchmarks/results/campaigns.md``.
"""

from __future__ import annotations

import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from campaign_common import Outcome  # noqa: E402
from campaign_files import file_cases  # noqa: E402
from campaign_motions import motion_cases  # noqa: E402
from campaign_options import option_cases  # noqa: E402
from campaign_osqp import osqp_cases  # noqa: E402
from common import script_main  # noqa: E402

#: campaign -> its cases (a generator of :class:`Outcome` given the mode)
CAMPAIGNS = {"motions": motion_cases, "options": option_cases, "files": file_cases,
             "osqp": osqp_cases}

KINDS = ("ok", "silent wrong", "raw error", "accepted invalid", "refused valid")

#: findings in modules this branch does not own: case prefix -> the module and the cause
#: (reported to their owners; the campaign still counts them)
ELSEWHERE = {
    "force_closure (origin (0, 0))": "closure/closure.py: the margin is taken about the "
    "grasp's origin; a grasp built 1e9 m out with the default origin (0, 0) has its scaled "
    "moment row flattened (torque_scale = |p - o|), margin 0, closed=False",
    "score_grasps": "batch.py: _primitive_wrenches/_closures take the moments about "
    "g.origin; force_closure now decides about closure.closure.closure_frame(g) (the "
    "contacts' centroid when they lie > FAR_FRAME spreads away): batch.py should build its "
    "generators about that frame too",
    "select_grasp_plane |t|": "closure/plane.py: the candidate planes change with a "
    "translation of the mesh (a plane of the untouched box is missing)",
    "run_pipeline(force_method=None)": "pipeline/: None taken as the default method",
    "run_pipeline(robust_candidates=0)": "pipeline/: 0 robust candidates accepted",
    "grasp_mesh(max_ik=0)": "pipeline/mesh_run.py: 0 IK solutions per plane accepted",
    "self_collision_clearance(hand=": "planning/: the hand is not checked (AttributeError)",
    "maximal_inscribed_circle(method=[])": "mic/: the method name is looked up unchecked",
    "load_hand(fingertips=": "hand/mjcf.py: fingertips iterated unchecked",
    "simulate(image=": "sim/: the image path's extension reaches the image writer",
    "distribute_forces(fmax": "forces/model.py: force_model(**limits) takes unknown names as "
    "Python's TypeError",
    "withstands(fmax": "forces/model.py (the same)",
    "max_wrench_scale(fmax": "forces/model.py (the same)",
    "wrench_set(fmax": "forces/model.py (the same)",
    "graspopt grasp OBJECT --task ''": "cli/grasp.py: an empty --task is taken as no task "
    "(`if args.task`) and the run goes on with the default",
}


def _where(case: str) -> str:
    if "(mu=True)" in case:
        return " [_validate.as_per_contact takes booleans: mu=True is friction 1]"
    for prefix, note in ELSEWHERE.items():
        if case.startswith(prefix):
            return f" [{note}]"
    return ""


def _table(results: dict[str, list[Outcome]], times: dict[str, float]) -> list[str]:
    lines = ["| campaign | cases | silent wrong | raw errors | accepted invalid | "
             "refused valid | time (s) |", "|---|---|---|---|---|---|---|"]
    total: Counter = Counter()
    for name, cases in results.items():
        c = Counter(o.kind for o in cases)
        total.update(c)
        total["cases"] += len(cases)
        lines.append(f"| {name} | {len(cases)} | {c['silent wrong']} | {c['raw error']} | "
                     f"{c['accepted invalid']} | {c['refused valid']} | {times[name]:.1f} |")
    lines.append(f"| all | {total['cases']} | {total['silent wrong']} | {total['raw error']} "
                 f"| {total['accepted invalid']} | {total['refused valid']} | "
                 f"{sum(times.values()):.1f} |")
    return lines


def run(mode: str = "quick", only: str = "") -> str:
    """Run the campaigns (``only``: a comma-separated subset) and return the report."""
    import platform
    import warnings

    import numpy as np

    import graspopt

    warnings.simplefilter("ignore")
    names = [n for n in CAMPAIGNS if not only or n in only.split(",")]
    results, times = {}, {}
    for name in names:
        t0 = time.perf_counter()
        results[name] = list(CAMPAIGNS[name](mode))
        times[name] = time.perf_counter() - t0
    out = [f"# Hardening campaigns ({mode} mode)", "",
           f"Python {platform.python_version()}, numpy {np.__version__}, graspopt "
           f"{graspopt.__version__}; `benchmarks/campaigns.py --mode {mode}`. Cases per "
           "campaign and what went wrong (see the script's docstring for the judging).",
           "", *_table(results, times), "", "## Findings", "",
           "Each finding with, in brackets, the module it lies in when this branch does not "
           "own it (reported, not fixed here).", ""]
    bad = [(n, o) for n, cases in results.items() for o in cases if o.kind != "ok"]
    if not bad:
        out.append("None: every case gave what it should.")
    for n, o in bad:
        out.append(f"- {n}: **{o.kind}**: `{o.case}`: {o.detail}{_where(o.case)}")
    return "\n".join(out)


if __name__ == "__main__":
    raise SystemExit(script_main(__doc__, run, [
        ("--mode", {"choices": ["quick", "full"], "default": "quick"}),
        ("--only", {"default": "", "help": "comma-separated campaigns"})]))
