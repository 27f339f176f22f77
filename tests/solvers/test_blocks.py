"""Named constraint blocks: the row map, reading results by name, re-solves keep it."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspopt as go
from graspopt.solvers import Block, ConicProblem, Status, prepare, solve


def _named_problem():
    # min x0 + x1 + x2 s.t. x0 + x1 + x2 = 3 (balance), x >= 0 (lower), x0 <= 0.5 (torque),
    # ||(x1, x2)|| <= 2 (cone) : optimum 3 at any feasible point, slack of torque row known
    eye = np.eye(3)
    return ConicProblem.from_blocks(
        [0.0, 1.0, 1.0],
        eq={"balance": ([[1.0, 1.0, 1.0]], [3.0])},
        ineq={"lower": (-eye, np.zeros(3)), "torque": ([[1.0, 0.0, 0.0]], [0.5])},
        soc={"cone": ([[0, 0, 0], [0, -1, 0], [0, 0, -1]], [2.0, 0.0, 0.0])},
    )


def test_rows_and_names_follow_the_given_order():
    p = _named_problem()
    assert p.block_names == ("balance", "lower", "torque", "cone")
    assert p.rows("balance") == slice(0, 1)
    assert p.rows("lower") == slice(1, 4)
    assert p.rows("torque") == slice(4, 5)
    assert p.rows("cone") == slice(5, 8)
    assert p.block("cone") == Block("cone", "soc", 5, 8, (3,))
    assert p.cones.zero == 1 and p.cones.nonneg == 4 and p.cones.soc == (3,)
    # the rows of each block are the block's own matrix
    np.testing.assert_array_equal(p.A.toarray()[p.rows("torque")], [[1.0, 0.0, 0.0]])
    np.testing.assert_array_equal(p.b[p.rows("cone")], [2.0, 0.0, 0.0])


def test_read_duals_and_slacks_by_name():
    p = _named_problem()
    r = solve(p, solver="clarabel")
    assert r.status is Status.OPTIMAL
    # x0 is pushed to its torque limit 0.5 (x0 costs 0): slack 0, positive dual
    assert r.x[0] == pytest.approx(0.5, abs=1e-6)
    np.testing.assert_allclose(r.slack("torque"), [0.0], atol=1e-6)
    np.testing.assert_allclose(r.slack("torque"), p.b[4:5] - p.A.toarray()[4:5] @ r.x)
    # stationarity: d/dx0 of the cost is 0 = z_balance + z_torque - z_lower0 ... sign by hand
    z = r.z
    np.testing.assert_allclose(r.dual("balance"), z[0:1])
    np.testing.assert_allclose(r.dual("torque"), z[4:5])
    assert r.dual("torque")[0] > 1e-3  # the limit is binding: 1 (x1+x2 cost) - 0 (x0 cost)
    assert r.dual("torque")[0] == pytest.approx(1.0, abs=1e-5)
    v = r.block("cone")
    assert v.kind == "soc" and v.rows == slice(5, 8) and v.dual.shape == (3,)
    assert p.dual(r, "lower") is not None and p.slack(r, "lower").shape == (3,)


def test_resolve_keeps_the_map():
    p = _named_problem()
    prep = prepare(p, solver="clarabel")
    prep.solve()
    b = p.b.copy()
    b[p.rows("torque")] = 0.25
    r = prep.solve(b=b)
    assert r.problem.block_names == p.block_names
    assert r.x[0] == pytest.approx(0.25, abs=1e-6)
    np.testing.assert_allclose(r.slack("torque"), [0.0], atol=1e-6)  # against the new b
    q = p.with_data(b=b)
    assert q.block_names == p.block_names and q.rows("cone") == p.rows("cone")


def test_backward_compatible_pairs_get_default_names():
    p = ConicProblem.from_blocks([1.0, 1.0], eq=([[1, 1]], [1]), ineq=(-np.eye(2), [0, 0]),
                                 soc=[([[0, 0], [-1, 0]], [1, 0]), ([[0, 0], [0, -1]], [1, 0])])
    assert p.block_names == ("eq", "ineq", "soc_0", "soc_1")
    assert p.rows("soc_1") == slice(5, 7)
    direct = ConicProblem(q=p.q, A=p.A, b=p.b, cones=p.cones)
    assert direct.block_names == p.block_names


def test_a_soc_block_may_group_several_cones():
    cones = [([[0, 0], [-1, 0], [0, -1]], [1.0, 0, 0]), ([[0, 0], [-1, 0]], [1.5, -2.0])]
    p = ConicProblem.from_blocks([-3.0, 0.0], P=np.eye(2), soc={"friction": cones})
    assert p.cones.soc == (3, 2) and p.block("friction").soc == (3, 2)
    r = solve(p)
    np.testing.assert_allclose(r.x, [1.0, 0.0], atol=1e-6)
    assert r.dual("friction").shape == (5,)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"ineq": {"a": (np.eye(2), [0, 0])}, "soc": {"a": ([[0, 0], [-1, 0]], [1, 0])}},
         "twice"),
        ({"ineq": {"": (np.eye(2), [0, 0])}}, "non-empty"),
        ({"ineq": {"a": np.eye(2)}}, "pair"),
        ({"ineq": 5}, "pair"),
        ({"soc": 5}, "list"),
        ({"ineq": {"a": (np.eye(3), [0, 0, 0])}}, "shape"),
    ],
)
def test_bad_blocks(kwargs, match):
    with pytest.raises(go.InvalidProblemError, match=match):
        ConicProblem.from_blocks([1.0, 1.0], **kwargs)


def test_unknown_block_names_the_known_ones():
    with pytest.raises(go.InvalidProblemError, match="'torque'"):
        _named_problem().rows("nope")


@settings(max_examples=30, deadline=None)
@given(sizes=st.lists(st.tuples(st.sampled_from(["eq", "ineq", "soc"]),
                                st.integers(1, 3)), min_size=1, max_size=6),
       seed=st.integers(0, 2**16))
def test_row_map_tiles_the_rows(sizes, seed):
    """Blocks of random kinds and sizes: every block's rows hold exactly its own data."""
    rng = np.random.default_rng(seed)
    n = 3
    args = {"eq": {}, "ineq": {}, "soc": {}}
    data = {}
    for i, (kind, k) in enumerate(sizes):
        M, v = rng.normal(size=(k, n)), rng.normal(size=k)
        args[kind][f"b{i}"] = (M, v)
        data[f"b{i}"] = (kind, M, v)
    p = ConicProblem.from_blocks(np.ones(n), **args)
    A = p.A.toarray()
    covered = np.zeros(p.m, dtype=int)
    for name in p.block_names:
        kind, M, v = data[name]
        rows = p.rows(name)
        assert p.block(name).kind == kind
        np.testing.assert_array_equal(A[rows], M)
        np.testing.assert_array_equal(p.b[rows], v)
        covered[rows] += 1
    assert (covered == 1).all()
    # kinds come in cone order: eq rows, then ineq, then soc
    kinds = [p.block(nm).kind for nm in p.block_names]
    assert kinds == sorted(kinds, key=["eq", "ineq", "soc"].index)


def test_readme_solver_snippet_runs():
    """The solver-layer example (moved from the README to docs/guide/solvers.md) runs as
    written and says what it claims."""
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "guide" / "solvers.md").read_text()
    section = text[text.index("## The solver layer"):]
    code = section[section.index("```python") + len("```python"):]
    code = code[: code.index("```")]
    ns: dict = {}
    exec(compile(code, "docs/guide/solvers.md", "exec"), ns)  # noqa: S102 - the page's code
    p, r = ns["p"], ns["r"]
    assert p.block_names == ("balance", "lower", "torque", "cone")
    assert p.rows("torque") == slice(4, 5)
    assert r.dual("torque")[0] == pytest.approx(1.0, abs=1e-5)
    np.testing.assert_allclose(r.slack("torque"), [0.0], atol=1e-6)
