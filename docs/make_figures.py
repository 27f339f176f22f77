"""Regenerate the figures of docs/ (run from the repository root).

- ``docs/grasp_report.png``: the README's main job (``graspopt grasp triangle_345
  --task lift_300g``), through :func:`graspopt.plot.report_figure`;
- ``docs/canonical_cspace.png``: the canonical pair (pin stop to pin stop) planned
  for time and by the thesis's planner, over the self-collision obstacle;
- ``docs/canonical_path.gif``: the fingers along the time-optimal canonical path.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS.parent))  # this repository's graspopt, installed or not

import numpy as np  # noqa: E402

import graspopt as go  # noqa: E402
from graspopt import plot  # noqa: E402
from graspopt.data import object_path, task_path  # noqa: E402


def main() -> None:
    r = go.run_pipeline(object_path("triangle_345"), task=str(task_path("lift_300g")))
    assert r.success, r.message
    plot.report_figure(r).savefig(DOCS / "grasp_report.png", dpi=110)
    hand = go.MDH.thesis()
    lo, hi = hand.joint_limits
    S, G = np.full(3, lo), np.full(3, hi)
    paths = {"time-optimal (default planner)": go.plan_path(hand, S, G, metric="time"),
             "thesis's planner": go.plan_path(hand, S, G, method="thesis")}
    fig = plot.plot_cspace_path(hand, paths, grid=24)
    fig.axes[0].set_title("canonical pair: pin stop to pin stop")
    fig.savefig(DOCS / "canonical_cspace.png", dpi=100)
    plot.animate_path(hand, paths["time-optimal (default planner)"],
                      DOCS / "canonical_path.gif")
    print("wrote", *(DOCS / n for n in ("grasp_report.png", "canonical_cspace.png",
                                        "canonical_path.gif")))


if __name__ == "__main__":
    main()
