"""Options that do not apply are refused when the command line gives them, whatever their
value: the default typed out (``--laws scheduled,fixed``, ``--planner best``) is refused
exactly as another value is (exit 2, one line naming the option, the same line).

Before, the refusals compared the value with the default, so the default given
explicitly passed silently.
"""

from __future__ import annotations

import os

import pytest

from graspopt.cli import build_parser, main
from graspopt.cli.inputs import GIVEN, given
from graspopt.cli.names import DEFAULT_METRIC

trimesh = pytest.importorskip("trimesh")

JAW = ["--hand", "parallel_jaw"]
CORES = str(os.cpu_count() or 1)

# (argv before the option, the option, its default as typed (None: a flag), another value);
# "MESH" is a box's STL file
CASES = [
    (["grasp", "triangle_345", *JAW], "--method", "qp", "lp"),
    (["grasp", "triangle_345", *JAW], "--planner", "best", "roadmap"),
    (["grasp", "triangle_345", *JAW], "--metric", DEFAULT_METRIC, "euclidean"),
    (["grasp", "triangle_345", *JAW], "--robust", None, None),
    (["grasp", "triangle_345", *JAW], "--plot", "report.png", "other.png"),
    (["grasp", "MESH", *JAW], "--require-stable", None, None),
    (["grasp", "triangle_345"], "--units", "m", "mm"),
    (["grasp", "triangle_345"], "--require-stable", None, None),
    (["grasp", "triangle_345"], "--method", "qp", "lp"),  # the default task leaves the plane
    (["simulate", "rectangle_4x1", *JAW], "--laws", "scheduled,fixed", "fixed"),
    (["simulate", "rectangle_4x1", *JAW], "--image", "x.png", "y.png"),
    (["simulate", "rectangle_4x1", *JAW], "--torques", "report", "shake"),
    (["simulate", "rectangle_4x1", *JAW], "--ramp", None, None),
    (["simulate", "MESH", *JAW], "--directions", "6", "3"),
    (["simulate", "rectangle_4x1"], "--torques", "report", "shake"),
    (["simulate", "rectangle_4x1"], "--ramp", None, None),
    (["simulate", "rectangle_4x1"], "--fingertips", "a,b", "c"),
    (["simulate", "MESH"], "--directions", "6", "3"),
    (["simulate", "MESH"], "--laws", "scheduled,fixed", "fixed"),
    (["simulate", "MESH"], "--image", "x.png", "y.png"),
    (["mic", "triangle_345"], "--solver", "clarabel", "highs"),  # --method exact
    (["forces", "triangle_345", "--method", "thesis"], "--solver", "clarabel", "highs"),
    (["bench", "builtin", "--scheduler", "tcp://nowhere:1"], "--workers", CORES, "2"),
]


@pytest.fixture(scope="module")
def mesh(tmp_path_factory):
    path = tmp_path_factory.mktemp("given") / "box.stl"
    trimesh.creation.box((0.07, 0.06, 0.15)).export(path)
    return str(path)


def _refusal(argv, capsys) -> str:
    assert main(argv) == 2, argv
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


@pytest.mark.parametrize(("head", "flag", "default", "other"), CASES,
                         ids=[f"{c[0][0]}-{c[0][1]}-{'hand-' if '--hand' in c[0] else ''}"
                              f"{c[1]}" for c in CASES])
def test_the_default_given_is_refused_as_another_value(head, flag, default, other, mesh,
                                                      capsys):
    if "--hand" in head:
        pytest.importorskip("mujoco")
    head = [mesh if a == "MESH" else a for a in head]
    line = _refusal([*head, flag] + ([] if default is None else [default]), capsys)
    assert flag in line
    if other is not None:
        assert _refusal([*head, flag, other], capsys) == line


def test_every_option_records_that_it_was_given():
    """Every option of every subcommand records its presence (the refusals rely on it);
    an option left out records nothing, whatever its default."""
    ap = build_parser()
    subs = ap._subparsers._group_actions[0].choices
    for name, p in subs.items():
        for a in p._actions:
            if a.option_strings and a.dest != "help":
                assert type(a).__name__.startswith("Recording"), (name, a.option_strings)
    args = ap.parse_args(["simulate", "x", "--laws", "scheduled,fixed", "--ramp"])
    assert given(args, "laws") and given(args, "ramp")
    assert not given(args, "directions") and args.directions == 6
    assert getattr(args, GIVEN) == {"laws", "ramp"}
    assert not hasattr(ap.parse_args(["simulate", "x"]), GIVEN)
