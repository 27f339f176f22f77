"""Campaign 2: bad options of every public function (``go.__all__``, read with inspect).

Each option of each function's signature is fed the atoms NaN, inf, -1, 0, "x", True,
[] and None; whether an atom is allowed comes from the option's kind (the table
:data:`KINDS` below, written from the docstrings): a refused allowed atom is a ``refused
valid``, an answered disallowed one an ``accepted invalid``, any exception that is not a
GraspOptError a ``raw error``. Every option is also given its default explicitly and,
for numbers and flags, a second valid value as a numpy scalar (``np.float64``,
``np.int64``, ``np.bool_``), which must be accepted. The limits (``**limits``) get the
same atoms, ``f_min > f_max``, ``mu=1e300`` (valid: friction that never binds) and a
misspelt limit name.
"""

from __future__ import annotations

import functools
import inspect
import math
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
from campaign_common import Outcome, judge

import graspopt as go

ATOMS = {"nan": math.nan, "inf": math.inf, "-1": -1, "0": 0, "'x'": "x", "True": True,
         "[]": [], "None": None}

#: kind -> the atoms allowed (None is added where the default is None)
ALLOWED = {
    "pos": set(), "nonneg": {"0"}, "real": {"-1", "0"}, "count": set(), "count0": {"0"},
    "flag": {"True"}, "choice": set(), "str": {"'x'"}, "posinf": {"inf"},
    "object": set(), "array": set(), "needs_hand": set(), "label": set(),
    "picture": set(),  # a file path with an image suffix: 'x' has none
}
#: kind -> the atoms either answer is right for (an empty array: no rows, or refused;
#: a flag's 0: False, or refused as not a bool)
EITHER = {"array": {"[]"}, "flag": {"0"}, "label": set(ATOMS)}
#: (function, option, atom) -> why either answer is right (a documented refusal)
EITHER_CASES = {
    ("wrench_set", "mu", "0"): "frictionless 3 contacts: the set is flat, refused as such",
    ("wrench_set", "f_max", "inf"): "no hand: the set is unbounded, refused as such",
    ("wrench_set", "f_max", "None"): "no hand: the set is unbounded, refused as such",
    ("select_grasp", "mu", "0"): "3 frictional contacts need mu > 0 (documented)",
    ("run_pipeline", "mu", "0"): "3 frictional contacts need mu > 0 (documented)",
    ("simulate", "mu", "0"): "3 frictional contacts need mu > 0 (documented)",
    ("simulate", "directions", "0"): "no slip directions: no slip test",
}

#: the limits of a call without a hand (``tau_max`` needs one: refused alone)
_LIMITS = {"mu": "nonneg", "f_min": "nonneg", "f_max": "posinf", "tau_max": "needs_hand"}

#: function -> option -> kind (options not named: "object")
KINDS: dict[str, dict[str, str]] = {
    "score_grasps": {"candidates": "array", "directions": "array", "labelings": "choice",
                     "object_height": "nonneg", "tol": "nonneg", "solver": "choice",
                     **_LIMITS},
    "as_mesh": {"units": "choice", "name": "str", "watertight": "choice"},
    "grasp_mesh": {"mu": "nonneg", "directions": "array", "max_planes": "count",
                   # max_ik counts the solutions beyond the first: 0 ranks the first only
                   "verify_3d": "flag", "max_ik": "count0", "soft_finger": "flag",
                   "solver": "choice", "patch_depth": "nonneg", "safety": "pos",
                   "robust": "flag", "require_stable": "flag", "units": "choice"},
    "select_grasp_plane": {"directions": "array", "mu": "nonneg", "step": "pos",
                           "max_heights": "count", "tol": "nonneg", "n_evaluate": "count0",
                           "n_capacity": "count0", "distinct": "flag", "tolerance": "nonneg",
                           "solver": "choice"},
    "run_pipeline": {"mu": "nonneg", "start": "array", "force_method": "choice",
                     "planner": "choice", "path_metric": "choice", "solver": "choice",
                     "max_attempts": "count", "opening": "nonneg", "robust": "flag",
                     "safety": "pos", "robust_candidates": "count", "clean_search": "count0"},
    "plan_path": {"start": "array", "goal": "array", "method": "choice", "metric": "choice",
                  "objects": "array", "tau0": "pos", "tau1": "pos", "margin": "nonneg",
                  "optimize": "flag", "tol": "nonneg"},  # 0: every round, no early stop
    "self_collision_clearance": {"theta": "array"},
    "max_wrench_scale": {"directions": "array", "solver": "choice", **_LIMITS},
    "withstands": {"wrenches": "array", "solver": "choice", "method": "choice", **_LIMITS},
    "wrench_set": {"length": "pos", **_LIMITS},
    "distribute_forces": {"wrench": "array", "method": "choice", "solver": "choice",
                          **_LIMITS},
    "ferrari_canny": {"norm": "choice"},
    "force_closure": {"solver": "choice", "tol": "nonneg"},
    "form_closure": {"solver": "choice", "tol": "nonneg"},
    "select_grasp": {"mu": "nonneg", "fingers": "choice", "solver": "choice"},
    "MDH": {**{k: "pos" for k in ("axis_radius", "crank_length", "tube_height",
                                  "tip_radius", "torque_limit", "tube_radius")},
            "pin_occlusion": "nonneg"},
    "Grasp": {"points": "array", "normals": "array", "mu": "nonneg", "model": "choice",
              "torque_scale": "pos", "origin": "array"},
    "solve_ik": {"labelings": "choice", "object_height": "nonneg",
                 "keep_out_of_range": "flag", "keep_colliding": "flag"},
    "as_object": {"name": "str"},
    "maximal_inscribed_circle": {"method": "choice"},
    "maximal_inscribed_circles": {"polygons": "array", "counts": "array"},
    "load_hand": {"path_or_name": "object", "fingertips": "object"},
    "simulate": {"directions": "count", "mu": "nonneg", "laws": "choice", "image": "picture"},
}
#: options not fuzzed: a caller's objects of their own protocol (or a free dict)
SKIP = {"info", "pipeline_options", "stages", "generators", "selector", "search_policy",
        "roadmap", "settings", "planes", "report", "mic", "limits", "pipeline_kw"}
#: the expensive calls: in quick mode only these atoms, no explicit default and no
#: second valid value
EXPENSIVE = {"grasp_mesh", "run_pipeline", "simulate", "select_grasp_plane"}
QUICK_ATOMS = ("nan", "'x'")
#: function -> seconds its cases took (the last run)
TIMES: dict[str, float] = {}
#: the default of a limit (``**limits``): None is either refused or the default
_LIMIT = object()


@functools.cache
def fixtures() -> dict[str, Any]:
    """The valid inputs every base call shares."""
    import trimesh

    obj = go.as_object("problems/objects/triangle_345.json")
    g = go.select_grasp(obj, mu=0.5)
    H = go.MDH.thesis()
    ik = go.solve_ik(H, g, obj=obj)[0]
    box = trimesh.creation.box((0.04, 0.06, 0.1))
    mesh = go.as_mesh((box.vertices, box.faces))
    return {"obj": obj, "g": g, "H": H, "ik": ik, "mesh": mesh, "box": box}


def _bases() -> dict[str, tuple[Any, dict]]:
    """function name -> (the callable, its valid keyword arguments)."""
    f = fixtures()
    obj, g, H, ik, mesh = f["obj"], f["g"], f["H"], f["ik"], f["mesh"]
    th = np.asarray(ik.theta)
    W = np.array([[0.1, 0.2, 0.001], [1.0, 0.0, 0.0]])
    return {
        "score_grasps": (go.score_grasps, {"obj": obj, "candidates": [g],
                                           "directions": np.eye(3)}),
        "as_mesh": (go.as_mesh, {"x": (f["box"].vertices, f["box"].faces)}),
        "grasp_mesh": (go.grasp_mesh, {"mesh": mesh, "max_planes": 1}),
        "select_grasp_plane": (go.select_grasp_plane, {"mesh": mesh, "n_evaluate": 4}),
        "run_pipeline": (go.run_pipeline, {"obj": obj, "max_attempts": 4}),
        "plan_path": (go.plan_path, {"hand": H, "start": th, "goal": th + 0.05}),
        "self_collision_clearance": (go.self_collision_clearance, {"hand": H, "theta": th}),
        "max_wrench_scale": (go.max_wrench_scale, {"grasp": g, "directions": np.eye(3),
                                                   "f_max": 10.0}),
        "withstands": (go.withstands, {"grasp": g, "wrenches": W, "f_max": 10.0}),
        "wrench_set": (go.wrench_set, {"grasp": g, "f_max": 10.0}),
        "distribute_forces": (go.distribute_forces, {"grasp": g, "wrench": W[0],
                                                     "f_max": 10.0}),
        "ferrari_canny": (go.ferrari_canny, {"grasp": g}),
        "force_closure": (go.force_closure, {"grasp": g}),
        "form_closure": (go.form_closure, {"grasp": g}),
        "select_grasp": (go.select_grasp, {"obj": obj}),
        "MDH": (go.MDH, {}),
        "Grasp": (go.Grasp, {"points": g.points, "normals": g.normals}),
        "solve_ik": (go.solve_ik, {"hand": H, "grasp": g, "obj": obj}),
        "as_object": (go.as_object, {"x": obj.exterior}),
        "maximal_inscribed_circle": (go.maximal_inscribed_circle, {"obj": obj}),
        "maximal_inscribed_circles": (go.maximal_inscribed_circles,
                                      {"polygons": [obj.exterior]}),
        "load_hand": (go.load_hand, {"path_or_name": "parallel_jaw"}),
        "simulate": (go.simulate, {"obj": obj, "directions": 2, "laws": ("fixed",)}),
    }


def _second(kind: str, default: Any) -> Any:
    """A second valid value of a number or flag option, as a numpy scalar."""
    if kind == "flag":
        return np.bool_(not default)
    if kind in ("count", "count0") and isinstance(default, int):
        return np.int64(default + 1)
    if kind in ("pos", "nonneg", "posinf", "real") and isinstance(default, float) and \
            math.isfinite(default):
        return np.float64(default * 1.5 if default else 0.5)
    return inspect.Parameter.empty


def _options(name: str, fn: Any) -> list[tuple[str, Any, bool]]:
    """(option, default, whether None is allowed: the default or an ``X | None``
    annotation) of a function's signature, and its limits when it takes them."""
    sig = inspect.signature(fn)
    out = [(p.name, p.default, p.default is None or "None" in str(p.annotation))
           for p in sig.parameters.values()
           if p.kind is not p.VAR_POSITIONAL and p.name not in SKIP and
           p.kind is not p.VAR_KEYWORD]
    if any(p.kind is p.VAR_KEYWORD and p.name == "limits" for p in sig.parameters.values()):
        out += [(k, _LIMIT, False) for k in _LIMITS]
    return out


def _function_cases(name: str, fn: Any, base: dict, quick: bool) -> Iterator[Outcome]:
    kinds = KINDS.get(name, {})
    atoms = QUICK_ATOMS if quick and name in EXPENSIVE else tuple(ATOMS)
    for opt, default, none_ok in _options(name, fn):
        kind = kinds.get(opt, "object")
        allowed = set(ALLOWED[kind]) | ({"None"} if none_ok else set())
        either = EITHER.get(kind, set()) | ({"None"} if default is _LIMIT else set())
        for label in atoms:
            kw = {**base, opt: ATOMS[label]}
            ok = None if label in either or (name, opt, label) in EITHER_CASES else \
                label in allowed
            yield judge(f"{name}({opt}={label})", functools.partial(fn, **kw), ok)
        if default is not inspect.Parameter.empty and default is not _LIMIT and \
                opt not in base and not (quick and name in EXPENSIVE):
            yield judge(f"{name}({opt}=<its default {default!r}>)",
                        functools.partial(fn, **{**base, opt: default}), True)
        alt = _second(kind, default)
        if alt is not inspect.Parameter.empty and not (quick and name in EXPENSIVE):
            yield judge(f"{name}({opt}={type(alt).__name__}({alt}))",
                        functools.partial(fn, **{**base, opt: alt}), True)


def _limit_cases(bases: dict) -> Iterator[Outcome]:
    """f_min > f_max, mu=1e300 and a misspelt limit in every call that takes limits."""
    for name in ("distribute_forces", "withstands", "max_wrench_scale", "wrench_set",
                 "score_grasps"):
        fn, base = bases[name]
        yield judge(f"{name}(f_min=2, f_max=1)",
                    functools.partial(fn, **{**base, "f_min": 2.0, "f_max": 1.0}), False)
        yield judge(f"{name}(mu=1e300)", functools.partial(fn, **{**base, "mu": 1e300}),
                    True)
        yield judge(f"{name}(fmax=10)", functools.partial(fn, **{**base, "fmax": 10.0}),
                    False)


def _task_cases() -> Iterator[Outcome]:
    """``load_task`` fields: each fed the atoms (only ``com: null`` allowed), limits too."""
    from graspopt.forces import load_task

    good = {"mass": 0.3, "com": [0.0, 0.0, 0.0], "gravity": [0.0, 0.0, -1.0],
            "accel": [0.0, 0.0, 2.0], "limits": {"mu": 0.5, "f_max": 10.0}}
    yield judge("load_task(valid)", functools.partial(load_task, good), True)
    for key in ("mass", "com", "gravity", "accel", "ang_accel", "inertia", "disturbances",
                "box", "g"):
        for label, v in ATOMS.items():
            ok: bool | None = (key in ("com", "inertia", "box") and label == "None") or \
                (key == "mass" and label == "0")
            if key == "disturbances" and label == "[]":
                ok = None  # no disturbances
            yield judge(f"load_task({key}={label})",
                        functools.partial(load_task, {**good, key: v}), ok)
    for key, kind in _LIMITS.items():
        for label, v in ATOMS.items():
            ok = None if label == "None" else label in ALLOWED[kind] or \
                (key == "tau_max" and label == "inf")  # a task file's tau_max: no hand
            d = {**good, "limits": {**good["limits"], key: v}}
            yield judge(f"load_task(limits.{key}={label})",
                        functools.partial(load_task, d), ok)
    yield judge("load_task(limits f_min=5 > f_max=1)",
                functools.partial(load_task, {**good, "limits": {"f_min": 5, "f_max": 1}}),
                False)
    deep: Any = 0.3
    for _ in range(100_000):
        deep = [deep]
    yield judge("load_task(mass nested 1e5 deep)",
                functools.partial(load_task, {**good, "mass": deep}), False)


#: method option -> (its valid value on Object2D / Grasp, on Object3D, its kind)
METHOD_OPTIONS: dict[str, tuple[Any, Any, str]] = {
    "pts": ([[0.01, 0.01]], None, "array"), "points": (None, [[0.0, 0.0, 0.0]], "array"),
    "p": ([0.01, 0.01], None, "array"), "segment": (0, None, "count0"),
    "t": (0.5, None, "nonneg"), "ds": (0.001, None, "real"), "spacing": (0.005, None, "pos"),
    "distance": (0.001, None, "real"), "rotation": (0.1, np.eye(3), "real"),
    "translation": ((0.0, 0.0), (0.0, 0.0, 0.0), "array"), "scale": (1.0, None, "pos"),
    "forces": (np.ones((3, 2)), None, "array"), "scaled": (False, None, "flag"),
    "hull": (None, False, "flag"), "what": (None, "x", "label"), "name": (None, None, "str"),
}
#: (method, option, atom) -> why either answer is right
METHOD_EITHER = {("offset", "distance", "-1"): "shrunk by 1 m: nothing left, refused as such",
                 ("transformed", "rotation", "-1"): "Object3D: not a 3x3 rotation; 2-D: -1 rad",
                 ("transformed", "rotation", "0"): "Object3D: not a 3x3 rotation; 2-D: 0 rad",
                 ("walk", "ds", "-1"): "1 m backwards round the ring: valid, wraps",
                 ("require_watertight", "what", "'x'"): "a closed mesh: nothing to refuse"}


def _method_cases() -> Iterator[Outcome]:
    """The public methods of an Object2D, an Object3D and a Grasp, each option fed the
    atoms (its kind from :data:`METHOD_OPTIONS`)."""
    f = fixtures()
    for inst in (f["obj"], f["mesh"], f["g"]):
        three = inst is f["mesh"]
        for mname, fn in inspect.getmembers(inst, inspect.ismethod):
            params = [q for q in inspect.signature(fn).parameters.values()
                      if q.kind in (q.POSITIONAL_OR_KEYWORD, q.KEYWORD_ONLY)]
            if mname.startswith("_") or not params or mname == "with_":
                continue
            base = {q.name: METHOD_OPTIONS[q.name][1 if three else 0] for q in params
                    if q.default is inspect.Parameter.empty}
            for q in params:
                kind = METHOD_OPTIONS[q.name][2]
                allowed = set(ALLOWED[kind]) | ({"None"} if q.default is None else set())
                for label in ATOMS:
                    ok = None if label in EITHER.get(kind, set()) or \
                        (mname, q.name, label) in METHOD_EITHER else label in allowed
                    yield judge(f"{type(inst).__name__}.{mname}({q.name}={label})",
                                functools.partial(fn, **{**base, q.name: ATOMS[label]}), ok)


def _special_cases(bases: dict) -> Iterator[Outcome]:
    """Inputs of the issue's list that no atom gives: another mesh's plane ranking."""
    import trimesh

    f = fixtures()
    other = trimesh.creation.box((0.03, 0.08, 0.05))
    planes = go.select_grasp_plane(go.as_mesh((other.vertices, other.faces)), n_evaluate=2)
    yield judge("grasp_mesh(box, planes=<another mesh's ranking>)",
                functools.partial(go.grasp_mesh, f["mesh"], planes=planes, max_planes=1),
                False)
    yield judge("grasp_mesh(box, planes=[])",
                functools.partial(go.grasp_mesh, f["mesh"], planes=[], max_planes=1), None)


def _command(argv: list[str]) -> int:
    """``graspopt`` with ``argv``, its output swallowed: its exit code (argparse's
    refusals exit 2); a refusal (exit 2) raised as a GraspOptError so that it counts."""
    import contextlib
    import io

    from graspopt.cli import main

    try:
        with contextlib.redirect_stderr(io.StringIO()), \
                contextlib.redirect_stdout(io.StringIO()):
            rc = main(argv)
    except SystemExit as e:
        rc = e.code
    if rc == 2:
        raise go.InvalidInputError("the command refused it (exit 2)")
    return rc


def _cli_cases() -> Iterator[Outcome]:
    """The command's options (``graspopt grasp OBJECT --flag VALUE``): every atom a
    refusal (exit 2), before any work."""
    obj = "problems/objects/triangle_345.json"
    for flag in ("--mu", "--safety", "--f-max", "--solver", "--fingers", "--task"):
        for v in ("nan", "inf", "-1", "0", "x", "True", "", "1e400"):
            ok = None if (flag, v) in (("--mu", "0"), ("--safety", "0")) else False
            yield judge(f"graspopt grasp OBJECT {flag} {v!r}",
                        functools.partial(_command, ["grasp", obj, flag, v]), ok)


def option_cases(mode: str) -> Iterator[Outcome]:
    """Every public function's options, the limits and the task's fields."""
    quick = mode == "quick"
    bases = _bases()
    for name, (fn, base) in bases.items():
        t0 = time.perf_counter()
        yield from _function_cases(name, fn, base, quick)
        TIMES[name] = time.perf_counter() - t0
    yield from _limit_cases(bases)
    yield from _task_cases()
    yield from _method_cases()
    yield from _special_cases(bases)
    yield from _cli_cases()
