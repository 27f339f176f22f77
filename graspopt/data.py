"""The bundled libraries: objects, tasks and test sets, found from any folder.

The repository keeps them in ``problems/`` (``objects/*.json``, ``tasks/*.json``,
``ycb/sections.json``, ``procedural/sections.json``); a wheel built by
``pip install .`` carries a copy at ``graspopt/_problems/`` (see ``setup.py``).
:func:`data_root` finds them in this order:

1. the folder named by the environment variable ``GRASPOPT_DATA``;
2. the copy inside the installed package;
3. ``problems/`` of the repository checkout the package was imported from
   (an editable install, or running from the repository root).

``graspopt grasp triangle_345`` and ``--task lift_300g`` name bundled files
by their stem (:func:`resolve`).
"""

from __future__ import annotations

import os
from pathlib import Path

from .errors import InvalidInputError

__all__ = ["data_root", "object_path", "task_path", "resolve", "object_names", "task_names"]

_PKG = Path(__file__).resolve().parent


def _candidates() -> list[Path]:
    out = []
    env = os.environ.get("GRASPOPT_DATA")
    if env:
        out.append(Path(env).expanduser())
    out += [_PKG / "_problems", _PKG.parent / "problems"]
    return out


def data_root() -> Path:
    """The folder holding ``objects/``, ``tasks/``, ``ycb/`` and ``procedural/``.

    Raises
    ------
    InvalidInputError
        If no candidate folder holds ``objects/`` (the message lists where it looked).
    """
    cands = _candidates()
    for c in cands:
        if (c / "objects").is_dir():
            return c
    raise InvalidInputError(
        "the bundled libraries were not found (looked in " + ", ".join(map(str, cands))
        + "): reinstall graspopt with 'pip install .', or set GRASPOPT_DATA to a copy of "
        "the repository's problems/ folder")


def object_names() -> list[str]:
    """Names (file stems) of the bundled objects."""
    return sorted(p.stem for p in (data_root() / "objects").glob("*.json"))


def task_names() -> list[str]:
    """Names (file stems) of the bundled tasks."""
    return sorted(p.stem for p in (data_root() / "tasks").glob("*.json"))


def _named(kind: str, name: str, names) -> Path:
    p = data_root() / kind / f"{Path(name).stem}.json"
    if not p.is_file():
        raise InvalidInputError(f"no bundled {kind[:-1]} named {name!r}: use one of "
                                f"{', '.join(names())} or a file path")
    return p


def object_path(name: str) -> Path:
    """The file of a bundled object, by name (``"triangle_345"``)."""
    return _named("objects", name, object_names)


def task_path(name: str) -> Path:
    """The file of a bundled task, by name (``"lift_300g"``)."""
    return _named("tasks", name, task_names)


def resolve(arg: str, kind: str = "objects") -> str:
    """``arg`` itself when it is an existing file, else the bundled file of that name.

    Parameters
    ----------
    arg : str
        A path, or the name of a bundled object (``kind="objects"``) or task
        (``kind="tasks"``); ``problems/objects/x.json`` given from outside the
        repository also resolves to the bundled ``x``.

    Raises
    ------
    InvalidInputError
        If it is neither a file nor a bundled name (the message lists the names).
    """
    p = Path(arg)
    if p.is_file():
        return arg
    what = "object" if kind == "objects" else "task"
    if p.is_dir():
        raise InvalidInputError(f"{what} file {arg!r} is a folder: give a file")
    if p.suffix in ("", ".json") and (p.parent == Path(".") or p.parent.name == kind):
        try:
            return str(_named(kind, p.name, object_names if kind == "objects" else task_names))
        except InvalidInputError:
            pass
    names = object_names if kind == "objects" else task_names
    raise InvalidInputError(f"no such {what} file: {arg!r}; give a path, or one of the "
                            f"bundled {what}s: {', '.join(names())}")
