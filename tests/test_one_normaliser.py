"""One input normaliser (#26): numbers and arrays from a caller are checked by
:mod:`graspopt._validate` (``as_scalar``, ``as_count``, ``as_array``, ``as_flag``, ...),
not by hand, and the task file has one table of fields (``forces/task.py``).

A *hand-made check* is an ``if`` whose test asks a value's numeric type (``isinstance``
with ``int``/``float``/``bool``/``numbers.*``/``np.integer``/``np.floating``/``np.bool_``)
or its finiteness (``isfinite``/``isnan``/``isinf``) and whose body raises an
``Invalid...Error``. The scan counts them per module: a module not in :data:`KNOWN`, or
with more than its known count, fails (a new hand-made check is found). ``KNOWN`` lists
what remains, each with its reason; lower a count when a module moves to the normaliser.
"""

from __future__ import annotations

import ast
import functools
from collections import Counter
from pathlib import Path

import pytest

from .source_trees import package_sources

ROOT = Path(__file__).resolve().parents[1] / "graspopt"
NUMERIC = {"isfinite", "isnan", "isinf", "integer", "floating", "Real", "Integral", "Number",
           "bool_", "int", "float", "bool"}
FINITE = {"isfinite", "isnan", "isinf"}

#: The solver layer sits below ``_validate`` (it imports nothing else of graspopt, so other
#: planners can use it alone; ``_validate.as_solver`` asks its registry): it keeps its own
#: checks of problem data and options.
BELOW_THE_NORMALISER = ("solvers/",)

#: Hand-made checks that remain, per module (files other engineers own this wave; the
#: kernels' and references' data checks). Lower a count when a module moves over.
KNOWN = {
    "batch.py": 1, "bench/runner.py": 1, "bench/sets.py": 1, "cli/inputs.py": 2,
    "contacts/contacts3d.py": 3, "contacts/spatial.py": 1, "forces/frames.py": 1,
    "forces/hand_torques.py": 1, "forces/thesis.py": 1, "forces/torques.py": 1,
    "geometry/closest3d.py": 1,
    "geometry/mesh_repair.py": 1, "geometry/slicing.py": 3, "hand/angles.py": 1,
    "hand/mdh.py": 1, "hand/protocol.py": 1, "mic/exact.py": 2,
    "mic/geos.py": 1,
    "mic/thesis.py": 2,
    "sim/mesh3d.py": 1, "sim/model.py": 2, "sim/simulate.py": 1, "sim/slip.py": 1,
    "withstand/robust.py": 1, "withstand/sensitivity.py": 1, "withstand/set6d.py": 1,
    "withstand/touching.py": 1,
}
#: Modules moved to the normaliser: none may come back.
CLEAN = ("pipeline/", "planning/", "hand/ik.py", "geometry/objects.py", "geometry/io.py",
         "geometry/mesh.py", "forces/task.py")


def _names(node: ast.AST):
    for n in ast.walk(node):
        if isinstance(n, ast.Attribute):
            yield n.attr
        elif isinstance(n, ast.Name):
            yield n.id


def _raises_invalid(body: list) -> bool:
    return any(isinstance(n, ast.Raise) and n.exc is not None and
               "Invalid" in ast.unparse(n.exc)[:40] for st in body for n in ast.walk(st))


def hand_made_checks(source: str, tree: ast.AST | None = None) -> list[int]:
    """Lines of the hand-made checks of a module's source (parsed as ``tree``)."""
    out = []
    for n in ast.walk(ast.parse(source) if tree is None else tree):
        if isinstance(n, ast.If):
            ns = set(_names(n.test))
            typed = "isinstance" in ns and bool(ns & NUMERIC)
            if (typed or ns & FINITE) and _raises_invalid(n.body):
                out.append(n.lineno)
    return out


@functools.lru_cache(maxsize=1)
def _counts() -> Counter:
    c: Counter = Counter()
    for rel, (text, tree) in package_sources().items():
        if rel == "_validate.py" or rel.startswith(BELOW_THE_NORMALISER):
            continue
        c[rel] = len(hand_made_checks(text, tree))
    return +c


def test_no_new_hand_made_check():
    c = _counts()
    new = {m: n for m, n in c.items() if n > KNOWN.get(m, 0)}
    assert not new, (f"hand-made option checks (use graspopt._validate): {new}; lines: "
                     + str({m: hand_made_checks((ROOT / m).read_text()) for m in new}))
    assert not [m for m in c if m.startswith(CLEAN)]


def test_known_counts_are_not_stale():
    c = _counts()
    stale = {m: (n, c.get(m, 0)) for m, n in KNOWN.items() if c.get(m, 0) < n}
    assert not stale, f"lower these KNOWN counts (known, found): {stale}"


@pytest.mark.parametrize(("src", "n"), [
    ("if isinstance(x, bool) or not isinstance(x, int):\n    raise InvalidInputError('x')\n", 1),
    ("if not np.isfinite(v):\n    raise InvalidObjectError('v')\n", 1),
    ("if not np.isfinite(v):\n    v = 0.0\n", 0),  # a fallback, not a check of input
    ("x = as_scalar('x', x, low=0.0)\n", 0),
])
def test_the_scan_finds_a_hand_made_check(src, n):
    assert len(hand_made_checks(src)) == n


#: Copies of the limits' names that remain (files other engineers own this wave; each
#: should read :data:`graspopt.forces.task.LIMIT_NAMES`): ``batch.LIMITS`` and
#: ``forces.model.Limits.keywords``'s tuple.
KNOWN_TABLES = {"batch.py", "forces/model.py"}


def test_one_table_of_task_file_fields():
    """Only forces/task.py spells the task file's limits out (``LIMIT_FIELDS``, and
    ``LIMIT_NAMES`` its names); every other module reads that table (but the known
    copies of :data:`KNOWN_TABLES`)."""
    from graspopt.forces.task import LIMIT_FIELDS, LIMIT_NAMES

    assert LIMIT_NAMES == tuple(LIMIT_FIELDS)
    want = set(LIMIT_NAMES)
    tables = []
    for rel, (_, tree) in package_sources().items():
        for n in ast.walk(tree):
            if isinstance(n, (ast.Dict, ast.Tuple, ast.List, ast.Set)):
                keys = n.keys if isinstance(n, ast.Dict) else n.elts
                strs = {k.value for k in keys if isinstance(k, ast.Constant)}
                if len(want & strs) >= 3:
                    tables.append(f"{rel}:{n.lineno}")
    task = [t for t in tables if t.startswith("forces/task.py:")]
    others = {t.split(":")[0] for t in tables} - {"forces/task.py"}
    assert len(task) == 1, tables
    assert others <= KNOWN_TABLES, f"a new copy of the task file's limits: {tables}"
