"""Task wrenches: static load, dynamic load, disturbances; and the stability check.

The *external* wrench a task puts on the object (about the object origin,
object frame), which the contact forces must balance:

- static load: the weight ``m g`` along ``gravity`` at the centre of mass;
- dynamic load (d'Alembert): ``-m a`` at the centre of mass and ``-I alpha``
  for a planned linear acceleration ``a`` and angular acceleration
  ``alpha`` (gyroscopic terms ignored: slow rotations);
- disturbances: explicit wrenches, or a box of them (checked at its
  vertices, which suffices: the withstandable set is convex).

Every combination is listed: static + dynamic, plus each disturbance.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._validate import as_array, as_scalar
from ..errors import InvalidInputError
from ..geometry import Object2D

__all__ = ["Task", "task_wrenches", "prism_inertia", "planar", "load_task", "DEFAULT_TASK",
           "LIMIT_NAMES", "LIMIT_FIELDS", "TASK_FIELDS"]

G0 = 9.81
#: A wrench component below this (N, N m) counts as zero (in-plane test).
PLANE_TOL = 1e-12


#: The deepest nesting of lists and dicts a task may have (its deepest field, ``box``
#: in a dict, is 4 levels); deeper is refused before any field is read (a 1e5-deep
#: list overflowed the recursion of numpy and of the messages' repr).
MAX_DEPTH = 16


def _check_depth(x: Any, name: str = "the task") -> None:
    """Refuse ``x`` (a task, or one field ``name``) nested deeper than :data:`MAX_DEPTH`,
    naming the field (walked without recursion)."""
    stack = [(x, 1, name)]
    while stack:
        v, depth, where = stack.pop()
        if depth > MAX_DEPTH:
            raise InvalidInputError(f"{where} is nested more than {MAX_DEPTH} levels deep "
                                    "(lists in lists): no task field is")
        if isinstance(v, dict):
            stack.extend((c, depth + 1, str(k) if depth == 1 else where)
                         for k, c in v.items() if isinstance(c, (list, tuple, dict)))
        elif isinstance(v, (list, tuple)):
            stack.extend((c, depth + 1, where) for c in v if isinstance(c, (list, tuple, dict)))


def is_spatial(wrenches: np.ndarray) -> bool:
    """Whether any 6-D wrench (..., 6) leaves the grasp plane (f_z, m_x or m_y nonzero)."""
    return bool(np.any(np.abs(np.asarray(wrenches)[..., [2, 3, 4]]) > PLANE_TOL))


def _vec(v, n, name):
    return as_array(name, v, (n,))


def prism_inertia(obj: Object2D, thickness: float, mass: float) -> np.ndarray:
    """Inertia tensor (kg m^2, about the centre of mass) of a uniform prism of the
    cross-section ``obj`` (extruded symmetrically by ``thickness`` m) and ``mass`` kg."""
    if not (thickness > 0 and mass > 0):
        raise InvalidInputError("thickness (m) and mass (kg) must be positive")
    Ixx = Iyy = Ixy = 0.0
    c0 = np.asarray(obj.centroid, dtype=float)  # sums about it: no cancellation far out
    for r in obj.rings:  # exterior CCW, holes CW: signed sums subtract the holes
        x, y = r[:, 0] - c0[0], r[:, 1] - c0[1]
        x1, y1 = np.roll(x, -1), np.roll(y, -1)
        cr = x * y1 - x1 * y
        Ixx += np.sum((y * y + y * y1 + y1 * y1) * cr) / 12.0  # int y^2 dA
        Iyy += np.sum((x * x + x * x1 + x1 * x1) * cr) / 12.0  # int x^2 dA
        Ixy += np.sum((x * y1 + 2 * x * y + 2 * x1 * y1 + x1 * y) * cr) / 24.0
    A = obj.area
    cx, cy = np.asarray(obj.centroid, dtype=float) - c0  # 0 up to rounding
    Ixx -= A * cy * cy
    Iyy -= A * cx * cx
    Ixy -= A * cx * cy
    rho_t = mass / A  # mass per area
    T2 = mass * thickness**2 / 12.0
    return np.array([[rho_t * Ixx + T2, -rho_t * Ixy, 0.0],
                     [-rho_t * Ixy, rho_t * Iyy + T2, 0.0],
                     [0.0, 0.0, rho_t * (Ixx + Iyy)]])


@dataclass(frozen=True)
class Task:
    """What a task does to the object (SI, object frame).

    Parameters
    ----------
    mass : float
        Object mass (kg).
    com : array_like (3,) or (2,), or None
        Centre of mass (m, object frame); default the origin. ``None`` means the
        centroid of the object's cross-section (the centre of mass of a uniform
        prism), resolved by :meth:`at` (or ``task_wrenches(task, obj)``) where the
        object is known: :func:`graspopt.run_pipeline` and the simulator do, and
        :data:`DEFAULT_TASK` uses it.
    gravity : array_like (3,)
        Direction of gravity in the object frame (normalised); default
        ``(0, 0, -1)``: palm horizontal, weight along the finger tubes.
    accel, ang_accel : array_like (3,)
        Planned linear (m/s^2) and angular (rad/s^2) accelerations.
    inertia : array_like (3, 3), optional
        About the centre of mass (kg m^2); see :func:`prism_inertia`.
    disturbances : sequence of (6,)
        Explicit disturbance wrenches (N, N m).
    box : pair of (6,), optional
        Lower and upper corners of a box of disturbance wrenches.
    g : float
        Gravitational acceleration (m/s^2).
    """

    mass: float = 0.0
    com: object = (0.0, 0.0, 0.0)
    gravity: object = (0.0, 0.0, -1.0)
    accel: object = (0.0, 0.0, 0.0)
    ang_accel: object = (0.0, 0.0, 0.0)
    inertia: object = None
    disturbances: tuple = ()
    box: object = None
    g: float = G0
    name: str = ""
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key in ("mass", "com", "gravity", "accel", "ang_accel", "inertia", "disturbances",
                    "box", "g"):
            _check_depth(getattr(self, key), key)  # before it is read (1e5 deep: repr fails)
        object.__setattr__(self, "mass", as_scalar("mass", self.mass, low=0.0, unit="kg"))
        object.__setattr__(self, "g", as_scalar("g", self.g, low=0.0, strict_low=True,
                                                unit="m/s^2"))
        if self.com is not None:
            com = as_array("com (m)", self.com)
            if com.shape == (2,):
                com = np.r_[com, 0.0]
            object.__setattr__(self, "com", _vec(com, 3, "com (m)"))
        gv = _vec(self.gravity, 3, "gravity")
        if np.linalg.norm(gv) == 0:
            raise InvalidInputError("gravity direction must be nonzero")
        object.__setattr__(self, "gravity", gv / np.linalg.norm(gv))
        object.__setattr__(self, "accel", _vec(self.accel, 3, "accel"))
        object.__setattr__(self, "ang_accel", _vec(self.ang_accel, 3, "ang_accel"))
        if self.inertia is not None:
            I = as_array("inertia (kg m^2)", self.inertia, (3, 3))
            object.__setattr__(self, "inertia", I)
        dist = self.disturbances
        if isinstance(dist, (tuple, list)) and len(dist) == 0:
            dist = np.zeros((0, 6))
        dist = as_array("disturbances", dist, (None, 6))
        object.__setattr__(self, "disturbances", tuple(dist))
        if self.box is not None:
            box = as_array("box (two 6-D corners)", self.box, (2, 6))
            lo, hi = box[0], box[1]
            if np.any(lo > hi):
                raise InvalidInputError("box: lower corner above upper corner")
            object.__setattr__(self, "box", (lo, hi))

    def at(self, obj: Object2D) -> Task:
        """This task with a ``com`` of ``None`` resolved to the centroid of ``obj``'s
        section (m, in the grasp plane ``z = 0``); an explicit ``com`` is kept."""
        if self.com is not None:
            return self
        if not isinstance(obj, Object2D):
            raise InvalidInputError(f"obj must be an Object2D to resolve com=None (its "
                                    f"centroid), got {type(obj).__name__}")
        c = obj.centroid
        return dataclasses.replace(self, com=(float(c[0]), float(c[1]), 0.0))

    @classmethod
    def from_dict(cls, d: dict) -> Task:
        """From a JSON-style dict with the field names."""
        if not isinstance(d, dict):
            raise InvalidInputError(f"a task is a JSON object (dict) of Task fields, got "
                                    f"{type(d).__name__}")
        known = {f for f in cls.__dataclass_fields__}
        bad = set(d) - known
        if bad:
            raise InvalidInputError(f"unknown task fields {sorted(bad)}; known: {sorted(known)}")
        kw = dict(d)
        if isinstance(kw.get("disturbances"), list):
            kw["disturbances"] = tuple(kw["disturbances"])
        return cls(**kw)


def task_wrenches(task: Task, obj: Object2D | None = None) -> np.ndarray:
    """The external wrenches of a task (about the object origin), shape (m, 6).

    Row 0 is static + dynamic load; then that plus each disturbance and each
    vertex of the disturbance box. ``obj`` resolves a ``com`` of ``None`` (the
    centroid of its section, :meth:`Task.at`); without it such a task is refused.
    """
    if task.com is None:
        if obj is None:
            raise InvalidInputError(
                "task.com is None (the centroid of the object's section): pass the object, "
                "task_wrenches(task, obj), or resolve it with task.at(obj)")
        task = task.at(obj)
    F = task.mass * (task.g * task.gravity - task.accel)
    M = np.cross(task.com, F)
    if task.inertia is not None:
        M = M - task.inertia @ task.ang_accel
    base = np.r_[F, M]
    rows = [base[None]]
    if task.disturbances:
        rows.append(base + np.array([np.asarray(d, dtype=float) for d in task.disturbances]))
    if task.box is not None:  # the box's corners in itertools.product's order
        lo, hi = task.box
        rows.append(base + np.array(list(itertools.product(*zip(lo, hi, strict=True))),
                                    dtype=float))
    return np.concatenate(rows)


def planar(wrenches: np.ndarray) -> np.ndarray:
    """The in-plane part ``(fx, fy, mz)`` of 6-D wrenches (..., 6) -> (..., 3)."""
    w = np.asarray(wrenches, dtype=float)
    return w[..., [0, 1, 5]]


#: The default task: a 0.2 kg object lifted at 1 m/s^2 with the palm horizontal (weight
#: along the tubes), its centre of mass at the centroid of the section (``com=None``: a
#: uniform prism; resolved by :meth:`Task.at` where the object is known).
DEFAULT_TASK = Task(mass=0.2, com=None, gravity=(0.0, 0.0, -1.0), accel=(0.0, 0.0, 1.0),
                    name="lift")

#: The task file's fields: field -> (shape, what) (shape ``()`` a number, ``None`` any
#: length); a file may also carry ``"name"`` and ``"limits"`` (:data:`LIMIT_FIELDS`).
TASK_FIELDS = {"mass": ((), "kg, >= 0"), "com": ((3,), "m, or null: the section's centroid"),
               "gravity": ((3,), "a direction"),
               "accel": ((3,), "m/s^2"), "ang_accel": ((3,), "rad/s^2"),
               "inertia": ((3, 3), "kg m^2, symmetric positive semidefinite"),
               "disturbances": ((None, 6), "6-D wrenches, N and N m"),
               "box": ((2, 6), "two 6-D corners, lower <= upper"), "g": ((), "m/s^2, > 0")}

#: The force limits a task file may carry under ``"limits"``: limit -> (lower bound,
#: strict, unit). The one table of them: :func:`load_task` and the command's task-file
#: check (:func:`graspopt.cli.inputs.load_task_file`, which also asks ``f_max`` and
#: ``tau_max`` to be finite and above their bound) read it.
LIMIT_FIELDS = {"mu": (0.0, False, ""), "f_min": (0.0, False, "N"), "f_max": (0.0, True, "N"),
                "tau_max": (0.0, True, "N m")}

#: The names of :data:`LIMIT_FIELDS`.
LIMIT_NAMES = tuple(LIMIT_FIELDS)


def _check_limits(limits: dict) -> dict:
    """The limits of a task file, each a number in its range."""
    out = dict(limits)
    for key, (_, _, unit) in LIMIT_FIELDS.items():
        if key != "mu" and out.get(key) is not None:
            low, strict, _ = LIMIT_FIELDS[key]
            out[key] = as_scalar(f"limits.{key}", out[key], low=low, allow_inf=key != "f_min",
                                 strict_low=strict, unit=unit)
    if out.get("f_min") is not None and out.get("f_max") is not None and \
            not out["f_min"] < out["f_max"]:
        raise InvalidInputError(f"limits: need f_min < f_max (N), got f_min={out['f_min']:g}, "
                                f"f_max={out['f_max']:g}")
    if "mu" in out:
        if isinstance(out["mu"], (list, tuple)):
            mu = as_array("limits.mu (one friction coefficient per contact)", out["mu"],
                          (None,))
            if mu.size == 0 or np.any(mu < 0):
                raise InvalidInputError(f"limits.mu must be >= 0 (one number, or one per "
                                        f"contact), got {mu.tolist()}")
            out["mu"] = mu.tolist()
        else:
            out["mu"] = as_scalar("limits.mu", out["mu"], low=0.0)
    return out


def load_task(x: Any) -> tuple[Task, dict]:
    """A task and its limits from a path to a JSON file, a dict, or a Task.

    The JSON holds :class:`Task` fields and, optionally,
    ``"limits": {"mu": ..., "f_min": ..., "f_max": ..., "tau_max": ...}``
    (friction coefficient, N, N, N m). ``None`` gives :data:`DEFAULT_TASK`. An explicit
    ``"com"`` (m) is kept as given; ``"com": null`` is the centroid (:meth:`Task.at`).
    """
    if x is None:
        return DEFAULT_TASK, {}
    if isinstance(x, Task):
        return x, {}
    if isinstance(x, (str, Path)):
        p = Path(x)
        if not p.exists():  # a bundled task's name ("lift_300g"), or the message listing them
            from ..data import resolve

            p = Path(resolve(str(x), "tasks"))
        try:
            x = json.loads(p.read_text())
        except json.JSONDecodeError as e:
            raise InvalidInputError(f"{p}: not valid JSON ({e})") from e
        except RecursionError:
            raise InvalidInputError(f"{p}: JSON nested too deeply to be a task") from None
        except (UnicodeDecodeError, OSError) as e:
            raise InvalidInputError(f"{p}: cannot read it as a JSON task file ({e})") from e
    if not isinstance(x, dict):
        raise InvalidInputError(f"a task is a JSON object (dict) of Task fields and 'limits', "
                                f"got {type(x).__name__}")
    _check_depth(x)
    d = dict(x)
    limits = d.pop("limits", {}) or {}
    if not isinstance(limits, dict):
        raise InvalidInputError(f"task limits must be an object like {{\"mu\": 0.5, "
                                f"\"tau_max\": 1.0}}, got {limits!r}")
    bad = set(limits) - set(LIMIT_NAMES)
    if bad:
        raise InvalidInputError(f"unknown limits {sorted(bad)}; use {', '.join(LIMIT_NAMES)}")
    limits = _check_limits(limits)
    for key in ("com", "gravity", "accel", "ang_accel"):
        if key in d and not (key == "com" and d[key] is None):  # com None: the centroid
            d[key] = tuple(as_array(key, d[key], (None,)))
    return Task.from_dict(d), dict(limits)
