"""Checked inputs of the command line: option values, object files and task files.

Every check raises :class:`~graspopt.errors.InvalidInputError` (or argparse's
``ArgumentTypeError`` for option values) with one line that names the option
or field and says what is expected; :func:`graspopt.cli.main` prints it and
exits 2. The task file's fields and limits are those of the task layer
(:data:`graspopt.forces.task.TASK_FIELDS`, :data:`graspopt.forces.task.LIMIT_FIELDS`).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from .._validate import as_array
from ..errors import GraspOptError, InvalidInputError

__all__ = ["GIVEN", "given", "recording", "add_hand_arguments", "fingertip_names",
           "positive_float", "nonneg_float", "positive_int", "solver_name", "check_solver",
           "solver_list", "numbers",
           "read_json", "load_object", "load_task_file", "safety_factor", "units_hint"]


# -- which options the command line gave ------------------------------------------

#: The parsed arguments' record of the options the command line gave (their ``dest``s):
#: an option that does not apply is refused when it is given, whatever its value (a
#: default typed out, ``--laws scheduled,fixed``, is refused as any other value is).
GIVEN = "given_options"

_RECORDING: dict[type, type] = {}


def recording(cls: type) -> type:
    """``cls`` (an argparse action class) that also records its ``dest`` in the
    namespace's :data:`GIVEN` set when the option appears on the command line (argparse
    calls an action only then; defaults are set without it). One subclass per class."""
    try:
        return _RECORDING[cls]
    except KeyError:
        pass

    def __call__(self, parser, namespace, values, option_string=None):
        namespace.__dict__.setdefault(GIVEN, set()).add(self.dest)
        cls.__call__(self, parser, namespace, values, option_string)

    out = _RECORDING[cls] = type(f"Recording{cls.__name__}", (cls,), {"__call__": __call__})
    return out


def given(args, dest: str) -> bool:
    """Whether the command line gave the option whose ``dest`` is ``dest`` (recorded by
    :func:`recording`'s actions; arguments made by hand record nothing: not given)."""
    return dest in getattr(args, GIVEN, ())


# -- option values (argparse types: their errors become "argument --x: ...") --

def _number(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def positive_float(text: str) -> float:
    v = _number(text)
    if v <= 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return v


def nonneg_float(text: str) -> float:
    v = _number(text)
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return v


def safety_factor(text: str) -> float | None:
    """``--safety``: a factor >= 1 on the task wrenches, or ``none`` (no margin)."""
    if text.strip().lower() == "none":
        return None
    v = _number(text)
    if not (v >= 1 and np.isfinite(v)):
        raise argparse.ArgumentTypeError(f"expected a finite factor >= 1 or 'none', got "
                                         f"{text!r}")
    return v


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return v


def solver_name(text: str) -> str:
    """A known and installed solver name."""
    from .. import solvers

    info = solvers.BACKENDS.get(text)
    if info is None:
        raise argparse.ArgumentTypeError(
            f"unknown solver {text!r}: choose one of {', '.join(solvers.available_solvers())} "
            "('graspopt solvers' lists all)")
    if not info.installed:
        raise argparse.ArgumentTypeError(f"solver {text!r} is not installed: {info.install}")
    return text


def check_solver(solver: str | None, kinds, what: str) -> None:
    """``--solver`` against the problem kinds (``"lp"``, ``"qp"``, ``"socp"``) a subcommand
    solves: InvalidInputError, one line listing the installed solvers that solve them all,
    when ``solver`` cannot solve one of them. ``what`` says which problems (for the line)."""
    from .. import solvers

    kinds = [k for k in dict.fromkeys(kinds) if k]
    if solver is None or not kinds:
        return
    info = solvers.BACKENDS[solver]
    missing = [k for k in kinds if k not in info.kinds]
    if missing:
        can = [s for s in solvers.available_solvers()
               if all(k in solvers.BACKENDS[s].kinds for k in kinds)]
        raise InvalidInputError(
            f"--solver {solver} cannot solve {'/'.join(k.upper() for k in missing)} problems; "
            f"{what} solves {'/'.join(k.upper() for k in kinds)} problems, which these "
            f"installed solvers can: {', '.join(can) or 'none'}")


def solver_list(text: str) -> list[str]:
    """``bench --solvers a,b``: comma-separated installed solver names (argparse type)."""
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise argparse.ArgumentTypeError("name at least one solver ('graspopt solvers' "
                                         "lists them)")
    return [solver_name(n) for n in names]


def numbers(text: str, n: int, what: str) -> np.ndarray:
    """``n`` comma-separated finite numbers, or InvalidInputError naming ``what``."""
    try:  # the text's numbers, then the normaliser's checks (shape, finite)
        return as_array(what, [float(x) for x in text.split(",")], (n,))
    except (ValueError, InvalidInputError):  # the message quotes the flag as typed
        raise InvalidInputError(f"{what}, got {text!r}") from None


# -- files --

def read_json(path: str, what: str):
    """The parsed JSON of ``path`` (a file), or one line saying why not."""
    p = Path(path)
    if not p.is_file():
        raise InvalidInputError(f"{what} {path!r} is not a file")
    try:
        return json.loads(p.read_text())
    except UnicodeDecodeError:
        raise InvalidInputError(f"{what} {path!r} is not a text (JSON) file") from None
    except json.JSONDecodeError as e:
        raise InvalidInputError(f"{what} {path!r} is not valid JSON ({e.msg} at line {e.lineno})"
                                ) from None
    except RecursionError:
        raise InvalidInputError(f"{what} {path!r} is nested too deeply to be read") from None
    except OSError as e:
        raise InvalidInputError(f"{what} {path!r} cannot be read ({e.strerror})") from None


def load_object(arg: str):
    """An :class:`~graspopt.geometry.Object2D` from a path or a bundled object's name.

    Any failure of the reader on a malformed file is reported as one line
    naming the file (the geometry layer's own errors pass through unchanged).
    """
    from ..data import resolve
    from ..geometry import as_object

    path = resolve(arg, "objects")
    if path.endswith((".json", ".geojson")):
        read_json(path, "object file")  # readable, parseable, not absurdly nested
    try:
        return as_object(path)
    except GraspOptError:
        raise
    except (TypeError, ValueError, KeyError, IndexError, AttributeError, OverflowError,
            RecursionError) as e:
        detail = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise InvalidInputError(f"object file {path!r} is malformed ({type(e).__name__}: "
                                f"{detail}): see the README's object format") from None


# -- task files, field by field --

def _shape_ok(a: np.ndarray, shape) -> bool:
    return a.ndim == len(shape) and all(s is None or s == n
                                        for s, n in zip(shape, a.shape, strict=True))


def _array(value, shape, where: str, what: str) -> np.ndarray:
    """``value`` as a finite float array of ``shape`` (None: any length), or one line."""
    if shape[:1] == (None,) and value == []:
        return np.zeros((0,) + tuple(shape[1:]))
    a = None
    if not isinstance(value, (str, bytes, bool)) and value is not None:
        try:  # the normaliser's checks (numbers, finite); the message names the field
            a = as_array(where, value)
        except InvalidInputError:
            a = None
    if a is None or not _shape_ok(a, shape):
        form = "a finite number" if shape == () else "an array of shape (" + ", ".join(
            "n" if s is None else str(s) for s in shape) + (",)" if len(shape) == 1 else ")") \
            + " of finite numbers"
        raise InvalidInputError(f"{where}: expected {form} ({what}), got "
                                f"{json.dumps(value)[:60]}")
    return a


def _check_task_values(d: dict, where: str) -> None:
    if "mass" in d and d["mass"] < 0:
        raise InvalidInputError(f"{where} \"mass\": must be >= 0 (kg), got {d['mass']}")
    if "g" in d and d["g"] <= 0:
        raise InvalidInputError(f"{where} \"g\": must be > 0 (m/s^2), got {d['g']}")
    if "gravity" in d and not np.any(d["gravity"]):
        raise InvalidInputError(f"{where} \"gravity\": the direction must be nonzero")
    if "inertia" in d:
        I = d["inertia"]
        if not np.allclose(I, I.T, atol=1e-12 * (1 + np.abs(I).max())) or \
                np.linalg.eigvalsh(0.5 * (I + I.T)).min() < -1e-12 * (1 + np.abs(I).max()):
            raise InvalidInputError(f"{where} \"inertia\": must be symmetric positive "
                                    "semidefinite (kg m^2)")
    if "box" in d and np.any(d["box"][0] > d["box"][1]):
        raise InvalidInputError(f"{where} \"box\": the lower corner (first) must be <= the "
                                "upper corner (second) in every coordinate")


def _check_limits(lim, where: str) -> dict:
    from ..forces.task import LIMIT_FIELDS

    if not isinstance(lim, dict):
        raise InvalidInputError(f"{where} \"limits\": expected an object such as "
                                '{"mu": 0.5, "f_max": 20}, got ' + json.dumps(lim)[:40])
    bad = sorted(set(lim) - set(LIMIT_FIELDS))
    if bad:
        raise InvalidInputError(f"{where} \"limits\": unknown {bad}; use "
                                f"{', '.join(LIMIT_FIELDS)}")
    out = {}
    for k, v in lim.items():
        x = float(_array(v, (), f"{where} \"limits.{k}\"", "N, N m or unitless"))
        lo, strict, _ = LIMIT_FIELDS[k]
        if x < lo or (strict and x == lo):
            raise InvalidInputError(f"{where} \"limits.{k}\": must be {'>' if strict else '>='} "
                                    f"{lo:g}, got {x:g}")
        out[k] = x
    if "f_min" in out and "f_max" in out and out["f_min"] > out["f_max"]:
        raise InvalidInputError(f"{where} \"limits\": f_min must be <= f_max")
    return out


# size: one task-file check, a branch per field kind, messages naming the field
def load_task_file(arg: str) -> dict:
    """A task file (path or bundled name) checked field by field; the dict for
    :func:`graspopt.run_pipeline`'s ``task`` (arrays as lists)."""
    from ..data import resolve
    from ..forces.task import LIMIT_FIELDS, TASK_FIELDS

    path = resolve(arg, "tasks")
    raw = read_json(path, "task file")
    where = f"task file {path!r}"
    if not isinstance(raw, dict):
        raise InvalidInputError(f"{where}: expected a JSON object of fields "
                                f"({', '.join(TASK_FIELDS)}, name, limits)")
    bad = sorted(set(raw) - set(TASK_FIELDS) - {"name", "limits"})
    if bad:
        lim = [b for b in bad if b in LIMIT_FIELDS]
        raise InvalidInputError(f"{where}: unknown fields {bad}; " + (
            f"{', '.join(lim)} go under \"limits\"" if lim else
            "known: " + ", ".join(list(TASK_FIELDS) + ["name", "limits"])))
    if "name" in raw and not isinstance(raw["name"], str):
        raise InvalidInputError(f"{where} \"name\": expected a string")
    # "com": null is the centroid of the object's section (graspopt.forces.Task.at)
    vals = {k: _array(v, TASK_FIELDS[k][0], f"{where} \"{k}\"", TASK_FIELDS[k][1])
            for k, v in raw.items() if k in TASK_FIELDS and not (k == "com" and v is None)}
    _check_task_values(vals, where)
    out = {k: (float(v) if v.ndim == 0 else v.tolist()) for k, v in vals.items()}
    if "com" in raw and raw["com"] is None:
        out["com"] = None
    if "name" in raw:
        out["name"] = raw["name"]
    if "limits" in raw:
        out["limits"] = _check_limits(raw["limits"], where)
    return out


def units_hint(obj, hand) -> str:
    """A hint when an object's size is far outside what the hand can hold (a file in
    millimetres, or not in metres); ``""`` otherwise."""
    reach = 2 * (hand.axis_radius + hand.crank_length)
    if obj.size > 3 * reach:
        return (f"object {obj.name} is {obj.size:.3g} m across, the hand spans {reach:.2g} m: "
                'if the file is in millimetres, add "units": "mm" to it')
    if obj.size < hand.tip_radius:
        return (f"object {obj.name} is {obj.size:.3g} m across, smaller than a fingertip "
                f"({hand.tip_radius:.3g} m): are its coordinates in metres?")
    return ""


def fingertip_names(args) -> list[str] | None:
    """``--fingertips A,B,C`` as names (None when not given); refused without ``--hand``."""
    text = getattr(args, "fingertips", None)
    if text is None:  # a value-taking option: None exactly when not given
        return None
    if not getattr(args, "hand", None):
        raise InvalidInputError("--fingertips names the fingertip geoms of a --hand MJCF file")
    names_ = [n.strip() for n in text.split(",") if n.strip()]
    if not names_:
        raise InvalidInputError("--fingertips must name at least one geom (A,B,...)")
    return names_


def add_hand_arguments(p, note: str) -> None:
    """``--hand NAME|FILE`` and ``--fingertips A,B,...`` on the parser ``p``; ``note`` ends
    ``--hand``'s help (what the command does with another hand)."""
    p.add_argument("--hand", default=None, metavar="NAME|FILE",
                   help="another hand than the MDH: a bundled one (parallel_jaw, barrett, "
                        "robotiq3f, allegro) or an MJCF/URDF file (needs mujoco: the sim "
                        f"extra); {note}")
    p.add_argument("--fingertips", default=None, metavar="A,B,...",
                   help="with --hand FILE: the fingertip geoms' names, in finger order")
