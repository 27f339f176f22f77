"""One mechanism for lazy values of frozen results: ``functools.cached_property`` on the
class that owns the value (frozen dataclasses without slots keep a ``__dict__``, where it
stores the value); a value the solver layer derives from a problem it does not own is kept
beside it in a weak-keyed table. Nothing writes onto a frozen object once it is built.

What the rule tests tell apart: *field initialisation* (a builder, ``__init__`` or
``__post_init__``, setting a declared field or slot of the object it builds, with
``object.__setattr__`` because the class is frozen: checked, normalised values) is
allowed; a *hand-made cache* is not: a write onto a frozen object after it is built, a
builder setting a name that is no field (hidden state), a dict of values filled in by a
method (``self._cache[key] = ...``, ``self.__dict__[key] = ...``), or an attribute
named like a cache. Each has a planted example below that the rule must catch."""

from __future__ import annotations

import ast
import gc
from pathlib import Path

import numpy as np
import pytest

import graspopt as go
from graspopt.closure.closure import closure_from_wrenches
from graspopt.planning import CSpace
from graspopt.solvers import ConicProblem, solve
from graspopt.solvers.certify import _ROW_SCALES, row_scale
from graspopt.solvers.result import _CHECKERS

from .source_trees import package_sources

PACKAGE = Path(__file__).resolve().parents[1] / "graspopt"
#: Functions that build an object may set its fields (``__post_init__``, ``__init__``);
#: ``with_data`` and ``_scaled`` fill a fresh copy of a problem, ``Path._made`` a fresh
#: ``object.__new__`` path (the compiled planner's constructor), ``from_arrays`` a fresh
#: ``object.__new__`` circle (the MIC kernels' constructor), ``forces.optimal._with_b`` a
#: fresh ``object.__new__`` copy of a kept force problem with a new right-hand side,
#: ``with_A`` a fresh copy of a problem with a re-filled matrix (``forces.problem.refill``).
BUILDERS = {"__init__", "__post_init__", "with_data", "_scaled", "_made", "from_arrays",
            "_with_b", "with_A"}
#: Modules not under this rule (none: the test references left the package).
ELSEWHERE: set[str] = set()


def _setattr_sites():
    """(module, function, line) of every ``object.__setattr__`` call in the package."""
    for rel, (_, tree) in package_sources().items():
        if rel in ELSEWHERE:
            continue
        for fn in ast.walk(tree):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                f = getattr(node, "func", None)
                if isinstance(f, ast.Attribute) and f.attr == "__setattr__" and \
                        isinstance(f.value, ast.Name) and f.value.id == "object":
                    yield rel, fn.name, node.lineno


def test_nothing_writes_onto_a_frozen_object_once_built():
    late = [s for s in _setattr_sites() if s[1] not in BUILDERS]
    assert not late, f"lazy values are cached_property (or a weak-keyed table): {late}"


def _declared(cls: ast.ClassDef) -> set[str]:
    """The fields (annotated names) and slots a class body declares."""
    names = {n.target.id for n in cls.body
             if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)}
    for n in cls.body:
        if isinstance(n, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__slots__"
                                             for t in n.targets):
            names |= {e.value for e in getattr(n.value, "elts", ())
                      if isinstance(e, ast.Constant)}
    return names


def _is_self_attr(node: ast.AST) -> bool:
    return isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and \
        node.value.id == "self"


def _frozen(cls: ast.ClassDef) -> bool:
    """A ``@dataclass(frozen=True)`` class, or one with ``__slots__`` and a
    ``__setattr__`` that refuses (a hand-written frozen class)."""
    for d in cls.decorator_list:
        if isinstance(d, ast.Call) and any(k.arg == "frozen" and getattr(k.value, "value", 0)
                                           for k in d.keywords):
            return True
    return any(isinstance(n, ast.FunctionDef) and n.name == "__setattr__" for n in cls.body)


def hand_made_caches(source: str, where: str = "", tree: ast.AST | None = None) -> list[str]:
    """The hand-made caches of a module's frozen classes (see the module docstring;
    mutable objects, a roadmap or a prepared solver, keep what state they like)."""
    found = []
    for cls in ast.walk(ast.parse(source) if tree is None else tree):
        if not isinstance(cls, ast.ClassDef) or not _frozen(cls):
            continue
        fields = _declared(cls)
        found += [f"{where}{cls.name}.{f}: a field named like a cache" for f in fields
                  if "cache" in f.lower()]
        for fn in cls.body:
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                f = getattr(node, "func", None)
                if isinstance(f, ast.Attribute) and f.attr == "__setattr__" and \
                        isinstance(f.value, ast.Name) and f.value.id == "object" and \
                        fn.name in {"__init__", "__post_init__"} and len(node.args) >= 2:
                    target, name = node.args[0], node.args[1]
                    if isinstance(target, ast.Name) and target.id == "self" and \
                            isinstance(name, ast.Constant) and name.value not in fields:
                        found.append(f"{where}{cls.name}.{fn.name}: sets {name.value!r}, "
                                     f"no field of {cls.name}")
                if fn.name in BUILDERS:
                    continue
                for t in getattr(node, "targets", [getattr(node, "target", None)]):
                    if isinstance(t, ast.Subscript) and (
                            _is_self_attr(t.value) or (isinstance(t.value, ast.Call) and
                                                       getattr(t.value.func, "id", "") == "vars")):
                        found.append(f"{where}{cls.name}.{fn.name}: fills "
                                     f"{ast.unparse(t.value)}[...]")
                if isinstance(f, ast.Attribute) and f.attr in {"setdefault", "update"} and \
                        _is_self_attr(f.value) and f.value.attr.startswith("_"):
                    found.append(f"{where}{cls.name}.{fn.name}: fills {ast.unparse(f.value)}")
    return found


def test_no_hand_made_cache_in_the_package():
    found = [c for rel, (text, tree) in package_sources().items() if rel not in ELSEWHERE
             for c in hand_made_caches(text, f"{rel}: ", tree)]
    assert not found, ("lazy values go through functools.cached_property (or a weak-keyed "
                       f"table beside an object the layer does not own): {found}")


PLANTED = {
    "a cache dict filled by a property": (
        "@dataclass(frozen=True)\nclass M:\n    v: int\n"
        "    _cache: dict = field(default_factory=dict)\n"
        "    @property\n    def tm(self):\n        if 'tm' not in self._cache:\n"
        "            self._cache['tm'] = build(self.v)\n        return self._cache['tm']\n"),
    "a memo under another name": (
        "@dataclass(frozen=True)\nclass M:\n    v: int\n    _memo: dict = None\n"
        "    def tm(self):\n        self._memo['tm'] = 1\n"),
    "the instance dict written by hand": (
        "@dataclass(frozen=True)\nclass M:\n    v: int\n"
        "    @property\n    def tm(self):\n        self.__dict__['tm'] = 1\n"),
    "vars() written by hand": (
        "@dataclass(frozen=True)\nclass M:\n    v: int\n"
        "    def tm(self):\n        vars(self)['tm'] = 1\n"),
    "setdefault on a private dict": (
        "@dataclass(frozen=True)\nclass M:\n    v: int\n    _d: dict = None\n"
        "    def tm(self):\n        return self._d.setdefault('tm', 1)\n"),
    "hidden state set in __post_init__": (
        "@dataclass(frozen=True)\nclass M:\n    v: int\n"
        "    def __post_init__(self):\n        object.__setattr__(self, '_tm', None)\n"),
}


@pytest.mark.parametrize("name", sorted(PLANTED))
def test_the_rule_catches_a_planted_cache(name):
    assert hand_made_caches(PLANTED[name]), name


def test_field_initialisation_is_not_a_cache():
    src = ("@dataclass(frozen=True)\nclass M:\n    v: float\n    w: tuple = ()\n"
           "    def __post_init__(self):\n"
           "        object.__setattr__(self, 'v', float(self.v))\n"
           "        for name in ('w',):\n"
           "            object.__setattr__(self, name, tuple(getattr(self, name)))\n"
           "    @cached_property\n    def tm(self):\n        return build(self.v)\n")
    assert hand_made_caches(src) == []


def test_a_mesh_builds_its_trimesh_once_on_first_access():
    m = go.as_mesh({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                    "faces": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]})
    assert "trimesh" not in vars(m)
    tm = m.trimesh
    assert m.trimesh is tm and vars(m)["trimesh"] is tm
    assert m.volume() == pytest.approx(1 / 6)


def test_an_exact_closures_lp_is_solved_once_on_first_access():
    W = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1], [-1, -1, -1]]).T  # spans R^3 positively
    r = closure_from_wrenches(W)
    assert r.closed and r.exact and "solver_result" not in vars(r)
    first = r.solver_result
    assert first is not None and first.found and r.solver_result is first  # solved once
    assert vars(r)["solver_result"] is first  # kept by cached_property in the instance dict


def test_the_cspace_derives_its_kernel_once():
    cs = CSpace(go.MDH.thesis())
    assert cs.kernel is cs.kernel and cs._lim == tuple(map(float, cs.hand.joint_limits))
    np.testing.assert_array_equal(cs._off, np.full(3, cs.kernel.contact))


def _problem(scale: float = 1.0) -> ConicProblem:
    A = np.array([[1.0, 1.0], [scale, 0.0], [0.0, 1.0]])
    return ConicProblem.from_blocks(np.array([1.0, 1.0]), ineq=(-A, -np.array([1.0, 0, 0])))


def test_the_solver_layers_derived_values_live_beside_the_problem():
    p = _problem(1e-6)  # a row scaled by orders of magnitude: a row scaling exists
    D = row_scale(p)
    assert D is not None and row_scale(p) is D and _ROW_SCALES[p] is D
    assert "_row_scale" not in vars(p)
    res = solve(p)
    assert res.found and p in _CHECKERS
    n = len(_ROW_SCALES), len(_CHECKERS)
    del p, res
    gc.collect()
    assert (len(_ROW_SCALES), len(_CHECKERS)) == (n[0] - 1, n[1] - 1)  # gone with it
