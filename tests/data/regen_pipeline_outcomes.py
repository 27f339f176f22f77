"""Regenerate tests/data/pipeline_outcomes.json (run from the repository root:
``python3 tests/data/regen_pipeline_outcomes.py NOTE``). Only when an outcome changes
deliberately; say why in the commit message."""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import graspopt as go  # noqa: E402

TASK = "problems/tasks/lift_300g.json"


def main(note: str) -> None:
    out = {"_about": ("Outcome of run_pipeline(obj, task='problems/tasks/lift_300g.json') per "
                      f"library object, pinned {note}; tests/test_pipeline.py fails when any "
                      "changes. Regenerate deliberately (tests/data/regen_pipeline_outcomes.py) "
                      "and say why in the commit."),
           "task": TASK, "objects": {}}
    for p in sorted((ROOT / "problems" / "objects").glob("*.json")):
        name = json.loads(p.read_text())["name"]
        r = go.run_pipeline(p, task=ROOT / TASK)
        out["objects"][name] = {"success": r.success, "failed_stage": r.failed_stage,
                                "construction": r.grasp.get("construction", ""),
                                "attempts": len(r.attempts)}
    path = ROOT / "tests" / "data" / "pipeline_outcomes.json"
    path.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main(" ".join(sys.argv[1:]) or "now")
