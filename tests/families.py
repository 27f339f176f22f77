"""Families of test inputs shared by several test files."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np

import graspopt as go

ROOT = Path(__file__).resolve().parents[1]
#: bundled objects whose selected grasp has several IK configurations
SEVERAL_IK = ("square", "regular_6gon", "triangle_345", "star_5")


def moved_objects(seed: int, names: tuple[str, ...] = SEVERAL_IK) -> Iterator[go.Object2D]:
    """Each bundled object ``names`` turned (rad), moved (m) and scaled at random (``seed``)."""
    rng = np.random.default_rng(seed)
    for name in names:
        yield go.as_object(ROOT / f"problems/objects/{name}.json").transformed(
            float(rng.uniform(-np.pi, np.pi)), tuple(rng.uniform(-0.05, 0.05, 2)),
            float(rng.uniform(0.8, 1.3)))
