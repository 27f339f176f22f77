"""Shared fixtures: the built-in object library."""

from __future__ import annotations

import json
import os
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest
from hypothesis import settings

# CI (CI=true) draws hypothesis's examples from a fixed seed, so a run is reproducible;
# elsewhere every run draws new ones and keeps finding what the fixed draw cannot.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

ROOT = Path(__file__).resolve().parents[1]
OBJECTS = sorted((ROOT / "problems" / "objects").glob("*.json"))


def library(max_vertices: int | None = None) -> list[tuple[str, dict, Path]]:
    """(name, data, path) of every library object, optionally only small ones."""
    out = []
    for p in OBJECTS:
        d = json.loads(p.read_text())
        if max_vertices is None or len(d["exterior"]) <= max_vertices:
            out.append((d["name"], d, p))
    return out


@pytest.fixture(scope="session")
def objects_dir() -> Path:
    return ROOT / "problems" / "objects"
