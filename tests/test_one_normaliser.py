"""One input normaliser (#26): numbers and arrays from a caller are checked by
:mod:`graspopt._validate` (``as_scalar``, ``as_count``, ``as_array``, ``as_flag``, ...;
in the solver layer, below it, by the same checks of :mod:`graspopt._normalise`), not by
hand, and the task file has one table of fields (``forces/task.py``).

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

#: The normaliser itself: ``_normalise.py`` (registry-free, below the solver layer, which
#: checks its data and options through it) and ``_validate.py`` (its face for the layers
#: above the solver layer, adding ``as_solver``). Every other module, ``solvers/``
#: included, is scanned.
THE_NORMALISER = ("_normalise.py", "_validate.py")

#: Hand-made checks that remain, per module, each with its reason. Lower a count when a
#: module moves over:
#: - ``geometry/mesh_repair.py``: a mesh file's face indices must be whole numbers (the
#:   file's content, read by trimesh, not a caller's option);
#: - ``hand/protocol.py``: ``as_contact_points``' ``finger_of_point`` must be whole finger
#:   indices below ``n_fingers`` (a float array of whole numbers is taken, which
#:   ``as_count`` does not do for arrays);
#: - ``sim/simulate.py``: ``directions`` is a count or an (m, 3) array, and a boolean is
#:   neither (refused before either branch; the branches use the normaliser).
KNOWN = {
    "geometry/mesh_repair.py": 1, "hand/protocol.py": 1, "sim/simulate.py": 1,
}
#: Modules moved to the normaliser: none may come back.
CLEAN = ("solvers/", "pipeline/", "planning/", "bench/", "cli/", "contacts/", "hand/ik.py",
         "hand/angles.py", "hand/mdh.py", "geometry/objects.py", "geometry/io.py",
         "geometry/mesh.py", "geometry/slicing.py", "geometry/closest3d.py", "forces/task.py",
         "forces/frames.py", "forces/thesis.py", "forces/torques.py", "batch.py",
         "sim/mesh3d.py", "sim/model.py", "sim/slip.py", "withstand/robust.py",
         "withstand/sensitivity.py", "withstand/touching.py", "mic/", "withstand/set6d.py")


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
        if rel in THE_NORMALISER:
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


#: The limits' names, written out here (the reference the package's table is checked by).
NAMES = ("mu", "f_min", "f_max", "tau_max")


def limit_literals(tree: ast.AST) -> list[int]:
    """Lines of the dict, tuple, list or set literals of ``tree`` that hold three or more
    of the limits' names."""
    out = []
    for n in ast.walk(tree):
        if isinstance(n, (ast.Dict, ast.Tuple, ast.List, ast.Set)):
            keys = n.keys if isinstance(n, ast.Dict) else n.elts
            if len(set(NAMES) & {k.value for k in keys if isinstance(k, ast.Constant)}) >= 3:
                out.append(n.lineno)
    return out


def _limit_tables() -> list[str]:
    """Every literal of the package holding three or more of the limits' names, as
    ``module:line``."""
    return [f"{rel}:{line}" for rel, (_, tree) in package_sources().items()
            for line in limit_literals(tree)]


def test_one_table_of_task_file_fields():
    """Only forces/task.py spells the task file's limits out (``LIMIT_FIELDS``, and
    ``LIMIT_NAMES`` its names); every other module (``batch.LIMITS``,
    ``forces.model.Limits.keywords``, the command's task-file check) reads that table: a
    literal copy of three or more of the names anywhere else fails."""
    from graspopt.forces.task import LIMIT_FIELDS, LIMIT_NAMES

    assert LIMIT_NAMES == tuple(LIMIT_FIELDS)
    tables = _limit_tables()
    task = [t for t in tables if t.startswith("forces/task.py:")]
    others = [t for t in tables if not t.startswith("forces/task.py:")]
    assert len(task) == 1, tables
    assert not others, f"a copy of the task file's limits (read forces.task.LIMIT_NAMES): {others}"


def test_the_limits_read_the_one_table():
    """``Limits``' fields, ``batch.LIMITS`` and ``Limits.keywords`` are the table's names, in
    its order (a reference written out here, not read from the package)."""
    import dataclasses

    from graspopt import batch
    from graspopt.forces.model import Limits
    from graspopt.forces.task import LIMIT_NAMES

    names = ("mu", "f_min", "f_max", "tau_max")
    assert LIMIT_NAMES == names
    assert tuple(f.name for f in dataclasses.fields(Limits)) == names
    assert batch.LIMITS is LIMIT_NAMES
    lim = Limits(mu=0.5, f_min=None, f_max=3.0, tau_max=0.2)
    assert list(lim.keywords()) == ["mu", "f_max", "tau_max"]


@pytest.mark.parametrize(("src", "lines"), [
    ('X = ("mu", "f_min", "f_max")\nY = ("mu", "f_min")\n', [1]),
    ('def f():\n    return {"f_max": 1, "tau_max": 2, "f_min": 0}\n', [2]),
    ('for k in ["tau_max", "mu", "f_max", "f_min"]:\n    pass\n', [1]),
    ('X = LIMIT_NAMES\n', []),
])
def test_the_table_scan_finds_a_copy(src, lines):
    """The scan finds a literal copy of the names, wherever it stands (it can fail)."""
    assert limit_literals(ast.parse(src)) == lines
