"""Test sets: named problems from the object libraries of ``problems/``."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..errors import InvalidInputError

__all__ = ["Problem", "load_set", "SETS"]

ROOT = Path(__file__).resolve().parents[2] / "problems"


@dataclass(frozen=True)
class Problem:
    """One benchmark problem: an object cross-section and its class."""

    name: str
    klass: str
    exterior: tuple
    holes: tuple = ()

    def obj(self):
        from ..geometry import as_object

        return as_object({"exterior": self.exterior, "holes": self.holes}, name=self.name)


def _builtin(root: Path) -> list[Problem]:
    out = []
    for p in sorted((root / "objects").glob("*.json")):
        d = json.loads(p.read_text())
        klass = d["name"].split("_")[0]
        out.append(Problem(d["name"], f"builtin:{klass}", tuple(map(tuple, d["exterior"])),
                           tuple(tuple(map(tuple, h)) for h in d.get("holes", []))))
    return out


def _sections(root: Path, lib: str, klass: str, sample: int | None = None) -> list[Problem]:
    f = root / lib / "sections.json"
    if not f.exists():
        raise InvalidInputError(f"{f} is missing: run problems/make_libraries.py")
    secs = json.loads(f.read_text())["sections"]
    if sample is not None and sample < len(secs):
        import numpy as np

        idx = np.sort(np.random.default_rng(0).choice(len(secs), sample, replace=False))
        secs = [secs[i] for i in idx]
    return [Problem(s["name"], klass, tuple(map(tuple, s["exterior"])),
                    tuple(tuple(map(tuple, h)) for h in s["holes"])) for s in secs]


def _ycb(root: Path, prismatic: bool) -> list[Problem]:
    f = root / "ycb" / "sections.json"
    if not f.exists():
        raise InvalidInputError(f"{f} is missing: run problems/make_libraries.py")
    d = json.loads(f.read_text())
    return [Problem(s["name"], "ycb:prismatic" if s.get("prismatic") else "ycb",
                    tuple(map(tuple, s["exterior"])),
                    tuple(tuple(map(tuple, h)) for h in s["holes"]))
            for s in d["sections"] if s.get("prismatic") or not prismatic]


SETS = {"builtin": lambda r: _builtin(r), "ycb": lambda r: _ycb(r, False),
        "ycb-prismatic": lambda r: _ycb(r, True),
        "procedural": lambda r: _sections(r, "procedural", "procedural"),
        "procedural-sample": lambda r: _sections(r, "procedural", "procedural", sample=500)}


def load_set(name: str, root: Path | None = None, limit: int | None = None) -> list[Problem]:
    """The problems of a named set (``builtin``, ``ycb``, ``ycb-prismatic``) or of a
    JSON file holding ``{"sections": [...]}`` or a list of objects."""
    r = ROOT if root is None else Path(root)
    if name in SETS:
        probs = SETS[name](r)
    else:
        p = Path(name)
        if not p.exists():
            raise InvalidInputError(f"unknown test set {name!r}: use one of {sorted(SETS)} or a "
                                    "JSON file")
        d = json.loads(p.read_text())
        items = d["sections"] if isinstance(d, dict) else d
        probs = [Problem(s["name"], s.get("klass", p.stem), tuple(map(tuple, s["exterior"])),
                         tuple(tuple(map(tuple, h)) for h in s.get("holes", [])))
                 for s in items]
    return probs[:limit] if limit else probs
