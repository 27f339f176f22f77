"""Test sets: named problems from the object libraries of ``problems/``."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from .._validate import as_count
from ..data import data_root
from ..errors import InvalidInputError

__all__ = ["Problem", "load_set", "SETS"]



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
        raise InvalidInputError(f"{f} is missing: run problems/make_libraries.py in the "
                                "repository, or reinstall graspopt")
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
        raise InvalidInputError(f"{f} is missing: run problems/make_libraries.py in the "
                                "repository, or reinstall graspopt")
    d = json.loads(f.read_text())
    return [Problem(s["name"], "ycb:prismatic" if s.get("prismatic") else "ycb",
                    tuple(map(tuple, s["exterior"])),
                    tuple(tuple(map(tuple, h)) for h in s["holes"]))
            for s in d["sections"] if s.get("prismatic") or not prismatic]


SETS = {"builtin": lambda r: _builtin(r), "ycb": lambda r: _ycb(r, False),
        "ycb-prismatic": lambda r: _ycb(r, True),
        "procedural": lambda r: _sections(r, "procedural", "procedural"),
        "procedural-sample": lambda r: _sections(r, "procedural", "procedural", sample=500)}


def _ring(v, what: str) -> tuple:
    """A ring as a tuple of (x, y) float pairs, or InvalidInputError naming ``what``."""
    try:
        pts = tuple((float(x), float(y)) for x, y in v)
    except (TypeError, ValueError):
        pts = ()
    if len(pts) < 3:
        raise InvalidInputError(f"{what} must be a list of at least 3 [x, y] number pairs")
    return pts


def _file_set(p: Path) -> list[Problem]:
    """The problems of a JSON set file, checked entry by entry."""
    try:
        d = json.loads(p.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as e:
        raise InvalidInputError(f"test set {str(p)!r} is not readable JSON "
                                f"({type(e).__name__}): give a JSON file of sections") from None
    items = d.get("sections") if isinstance(d, dict) else d
    if not isinstance(items, list) or not items:
        raise InvalidInputError(f"test set {str(p)!r} must hold a non-empty list of objects, or "
                                '{"sections": [...]}')
    probs, seen = [], set()
    for i, s in enumerate(items):
        where = f"test set {str(p)!r}, entry {i}"
        if not isinstance(s, dict) or not isinstance(s.get("name"), str) or not s["name"]:
            raise InvalidInputError(f"{where}: each entry is an object with a string \"name\" "
                                    'and an "exterior" ring')
        if s["name"] in seen:
            raise InvalidInputError(f"{where}: the name {s['name']!r} is used twice (names "
                                    "identify rows when a run resumes)")
        seen.add(s["name"])
        holes = s.get("holes", [])
        if not isinstance(holes, list):
            raise InvalidInputError(f"{where}: \"holes\" must be a list of rings")
        probs.append(Problem(s["name"], str(s.get("klass", p.stem)),
                             _ring(s.get("exterior"), f"{where}: \"exterior\""),
                             tuple(_ring(h, f"{where}: hole {j}") for j, h in enumerate(holes))))
    return probs


def load_set(name: str, root: Path | None = None, limit: int | None = None) -> list[Problem]:
    """The problems of a named set (``builtin``, ``ycb``, ``ycb-prismatic``,
    ``procedural``, ``procedural-sample``) or of a JSON file holding
    ``{"sections": [...]}`` or a list of objects (each with ``name``, ``exterior``
    and optionally ``holes`` and ``klass``).

    Parameters
    ----------
    name : str
        A set name or a file path.
    root : path, optional
        The libraries' folder (default :func:`graspopt.data.data_root`).
    limit : int, optional
        The first ``limit`` problems only (>= 1).
    """
    if limit is not None:
        limit = as_count("limit", limit, low=1)
    if name in SETS:
        probs = SETS[name](data_root() if root is None else Path(root))
    else:
        p = Path(name)
        if not p.is_file():
            raise InvalidInputError(f"unknown test set {name!r}: use one of "
                                    f"{', '.join(sorted(SETS))} or a JSON file")
        probs = _file_set(p)
    return probs[:limit] if limit else probs
