"""What a subcommand prints and writes: its summary, its JSON, one-line warnings.

Every subcommand ends in :func:`emit` (the human summary on standard output, and
with ``--json OUT`` the same results as JSON through :func:`graspopt.pipeline.encode`,
the report's one encoder); output files are checked by :func:`check_out` before
anything runs.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..errors import InvalidInputError

__all__ = ["FIGURE_TYPES", "UNITS", "emit", "check_out", "one_line_warning", "write_json",
           "mm", "plain"]

#: The unit the command prints for each kind of quantity (the same in every subcommand;
#: docs/cli_units.md is this table). JSON output stays SI: m, N, N m, rad.
UNITS = {"length": "mm", "force": "N", "torque": "N m", "angle": "rad",
         "torque per force": "N m/N", "scaled wrench (withstand)": "N",
         "volume of the scaled wrench set": "N^3", "mass": "kg", "time": "s",
         "friction, closure margin, epsilon, safety factor, capacity": "dimensionless"}


def mm(metres: float) -> str:
    """A length (m) as the command prints it: millimetres, two decimals."""
    return f"{float(metres) * 1e3:.2f}"


def plain(value) -> str:
    """An enum by its value (``Status.OPTIMAL`` -> ``optimal``), anything else by ``str``."""
    return str(getattr(value, "value", value))

#: the figure files ``--plot`` writes
FIGURE_TYPES = (".png", ".pdf", ".svg")


def write_json(args, text: str) -> bool:
    """Write JSON ``text`` where ``--json`` says; True when it went to standard output
    (``--json -``: JSON only)."""
    if args.json == "-":
        print(text)
        return True
    with open(args.json, "w") as f:
        f.write(text + "\n")
    return False


def emit(args, human: str, data: dict) -> None:
    """Print ``human``; with ``--json``, write ``data`` encoded (``-``: JSON only)."""
    if args.json:
        from ..pipeline import encode  # the one JSON encoder (report and CLI agree)

        if write_json(args, json.dumps(encode(data), indent=1)):
            return
    print(human)


def check_out(path: str | None, option: str, suffixes=None) -> None:
    """An output file: its folder exists, it is not a folder, the suffix is known."""
    if path is None or path == "-":
        return
    p = Path(path)
    if p.is_dir() or not p.name or p.name.lower() in (*FIGURE_TYPES, ".json"):
        raise InvalidInputError(f"{option}: {path!r} is a folder or has no file name; give a "
                                "file such as report" + (suffixes[0] if suffixes else ".json"))
    if not p.parent.is_dir() and str(p.parent) != "":
        raise InvalidInputError(f"{option}: the folder {str(p.parent)!r} does not exist")
    if suffixes and p.suffix.lower() not in suffixes:
        raise InvalidInputError(f"{option}: {path!r} must end in one of {', '.join(suffixes)}")


def one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings on the command line: one line, ``graspopt: warning: ...``."""
    text = " ".join(str(message).split())
    print(f"graspopt: warning: {text} ({category.__name__})", file=file or sys.stderr)
