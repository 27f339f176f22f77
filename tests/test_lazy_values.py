"""One mechanism for lazy values of frozen results: ``functools.cached_property`` on the
class that owns the value (frozen dataclasses without slots keep a ``__dict__``, where it
stores the value); a value the solver layer derives from a problem it does not own is kept
beside it in a weak-keyed table. Nothing writes onto a frozen object once it is built."""

from __future__ import annotations

import ast
import gc
from pathlib import Path

import numpy as np

import graspopt as go
from graspopt.closure.closure import closure_from_wrenches
from graspopt.planning import CSpace
from graspopt.solvers import ConicProblem, solve
from graspopt.solvers.certify import _ROW_SCALES, row_scale
from graspopt.solvers.result import _CHECKERS

PACKAGE = Path(__file__).resolve().parents[1] / "graspopt"
#: Functions that build an object may set its fields (``__post_init__``, ``__init__``);
#: ``with_data`` and ``_scaled`` fill a fresh copy of a problem, ``Path._made`` a fresh
#: ``object.__new__`` path (the compiled planner's constructor).
BUILDERS = {"__init__", "__post_init__", "with_data", "_scaled", "_made"}
#: Modules not under this rule (none: the test references left the package).
ELSEWHERE: set[str] = set()


def _setattr_sites():
    """(module, function, line) of every ``object.__setattr__`` call in the package."""
    for p in sorted(PACKAGE.rglob("*.py")):
        if p.relative_to(PACKAGE).as_posix() in ELSEWHERE:
            continue
        tree = ast.parse(p.read_text())
        for fn in ast.walk(tree):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                f = getattr(node, "func", None)
                if isinstance(f, ast.Attribute) and f.attr == "__setattr__" and \
                        isinstance(f.value, ast.Name) and f.value.id == "object":
                    yield p.relative_to(PACKAGE).as_posix(), fn.name, node.lineno


def test_nothing_writes_onto_a_frozen_object_once_built():
    late = [s for s in _setattr_sites() if s[1] not in BUILDERS]
    assert not late, f"lazy values are cached_property (or a weak-keyed table): {late}"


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
