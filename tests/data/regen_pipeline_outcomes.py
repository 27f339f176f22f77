"""Regenerate tests/data/pipeline_outcomes.json (from the repository root:
``python3 tests/data/regen_pipeline_outcomes.py NOTE``).

Only when an outcome changes deliberately; say why in the commit message. What is pinned
is what the geometry decides: per library object whether the process succeeds, the stage
where it stops, and the contact points of the chosen grasp (mm, to 0.01 mm; compared as a
set within ``tolerance_mm``, so configurations tied by the hand's symmetry pin the same).
Attempt counts, constructions and times depend on the installed solvers and go to
``benchmarks/results/pipeline_outcomes.md`` (``benchmarks/pipeline_outcomes.py``).

Each object's ``why`` is written by a person and kept across regenerations: it says why
the outcome is what it is, in terms a reader can check. A new object gets no ``why``, and
the test fails until one is written.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import graspopt as go  # noqa: E402

TASK = "problems/tasks/lift_300g.json"
PIN = ROOT / "tests" / "data" / "pipeline_outcomes.json"
TOLERANCE_MM = 1.0


def outcome(path: Path) -> dict:
    """What the geometry decides for one object (see the module docstring)."""
    r = go.run_pipeline(path, task=ROOT / TASK)
    out = {"success": bool(r.success), "failed_stage": r.failed_stage}
    if r.success:
        out["contacts_mm"] = [[round(1e3 * v, 2) for v in p] for p in r.grasp["points"]]
    return out


def main(note: str) -> None:
    old = json.loads(PIN.read_text())["objects"] if PIN.exists() else {}
    out = {"_about": ("Outcome of run_pipeline(obj, task='problems/tasks/lift_300g.json') per "
                      f"library object, pinned {note}: success, the stage where it stops and "
                      "the chosen contacts (mm; a set, within tolerance_mm). Each 'why' is "
                      "written by hand. Regenerate deliberately "
                      "(tests/data/regen_pipeline_outcomes.py) and say why in the commit."),
           "task": TASK, "tolerance_mm": TOLERANCE_MM, "objects": {}}
    for p in sorted((ROOT / "problems" / "objects").glob("*.json")):
        name = json.loads(p.read_text())["name"]
        o = outcome(p)
        o["why"] = old.get(name, {}).get("why", "")
        out["objects"][name] = o
    PIN.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main(" ".join(sys.argv[1:]) or "now")
