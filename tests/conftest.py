"""Shared fixtures and the hypothesis profiles.

Profiles (``HYPOTHESIS_PROFILE``):

- ``default`` (what ``python3 -m pytest`` runs): derandomised, so every run of the
  suite draws the same examples on every machine and a failure is reproducible;
- ``explore``: fresh random draws, three times as many examples, and a local example
  database, for ``HYPOTHESIS_PROFILE=explore python3 -m pytest -m property``. Run it
  before every stop; every failure it finds becomes a fixed regression example (an
  ``@example`` or a plain test) in the module that found it.

Every hypothesis test is marked ``property`` here, so ``-m property`` selects them all.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest
from hypothesis import settings
from hypothesis.database import DirectoryBasedExampleDatabase

settings.register_profile("default", derandomize=True, database=None, print_blob=True)
# "ci" is the name CI used before the default became derandomised; kept as an alias
settings.register_profile("ci", parent=settings.get_profile("default"))
settings.register_profile(
    "explore", derandomize=False, print_blob=True,
    max_examples=3 * settings.get_profile("default").max_examples,
    database=DirectoryBasedExampleDatabase(str(Path(__file__).resolve().parents[1]
                                               / ".hypothesis" / "examples")))
_profile = os.environ.get("HYPOTHESIS_PROFILE", "default")
if _profile not in ("default", "ci", "explore"):
    raise ValueError(f"HYPOTHESIS_PROFILE={_profile!r}: choose default, ci or explore")
settings.load_profile(_profile)

ROOT = Path(__file__).resolve().parents[1]
OBJECTS = sorted((ROOT / "problems" / "objects").glob("*.json"))


def pytest_collection_modifyitems(config, items):
    """Mark every hypothesis test ``property`` (selected by ``-m property``), and run the
    ``slow`` ones first, so that under pytest-xdist one worker starts the install test
    at once while the other runs the rest."""
    for item in items:
        fn = getattr(item, "obj", None)
        if getattr(fn, "is_hypothesis_test", False) or hasattr(fn, "hypothesis"):
            item.add_marker(pytest.mark.property)
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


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
