"""Output a person can read: units on printed quantities, one unit per kind across the
subcommands, enums by value, short reprs, numbers as numbers in JSON (null when missing),
the help of every subcommand, and the files the commands write ignored by git."""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
from pathlib import Path

import pytest

import graspopt as go
from graspopt.cli import build_parser, main
from graspopt.cli.output import UNITS

ROOT = Path(__file__).resolve().parents[1]


def run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


OUTPUTS = [["mic", "triangle_345"], ["closure", "triangle_345"], ["ik", "triangle_345"],
           ["forces", "triangle_345"], ["withstand", "triangle_345", "--wrench", "0,-1,0"],
           ["plan", "1,2,3", "2,3,4"], ["grasp", "triangle_345", "--task", "lift_300g"]]


@pytest.mark.parametrize("argv", OUTPUTS, ids=[a[0] for a in OUTPUTS])
def test_no_enum_reprs_nor_trailing_spaces(argv, capsys):
    code, out, err = run(argv, capsys)
    assert code == 0, err
    assert "Status." not in out and "<" not in out
    assert all(ln == ln.rstrip() for ln in out.splitlines()), out


def test_lengths_are_millimetres_in_every_subcommand(capsys):
    _, mic, _ = run(["mic", "triangle_345"], capsys)
    _, grasp, _ = run(["grasp", "triangle_345", "--task", "lift_300g"], capsys)
    assert "radius 20.00 mm" in mic and "radius 20.00 mm" in grasp
    assert "centre (20.00, 20.00) mm" in mic
    assert not re.search(r"\d m\b(?! m)", mic.replace("N m", ""))  # no metres printed
    assert "deg" not in mic and re.search(r"largest gap \d+\.\d+ rad", mic)


def test_withstand_prints_its_units(capsys):
    _, out, _ = run(["withstand", "triangle_345", "--wrench", "0,-1,0"], capsys)
    head, row = out.splitlines()
    assert re.search(r"inscribed radius [\d.]+ N, volume [\d.e+]+ N\^3", head), head
    assert "L = 20.00 mm" in head
    assert re.search(r"held \(margin [\d.]+ N\)$", row), row


def test_forces_prints_the_status_by_value(capsys):
    _, out, _ = run(["forces", "triangle_345"], capsys)
    assert out.splitlines()[0] == "qp: feasible True (optimal)"


def test_closure_says_its_margins_are_dimensionless(capsys):
    _, out, _ = run(["closure", "triangle_345"], capsys)
    assert out.rstrip().endswith("(both dimensionless)")


def test_the_units_table_is_documented():
    text = (ROOT / "docs" / "cli_units.md").read_text()
    for kind, unit in UNITS.items():
        assert f"| {unit} |" in text, (kind, unit)
    assert "null" in text and "SI" in text


def test_every_subcommand_has_a_description():
    ap = build_parser()
    for name, p in ap._subparsers._group_actions[0].choices.items():
        assert p.description and len(p.description) > 20, name
    simulate = ap._subparsers._group_actions[0].choices["simulate"]
    assert "MuJoCo" in simulate.format_help() and "Exit 0" in simulate.format_help()


@pytest.fixture(scope="module")
def report():
    return go.run_pipeline(go.as_object(ROOT / "problems/objects/triangle_345.json"))


def test_the_report_repr_is_its_summary(report):
    text = repr(report)
    assert text.startswith("<GraspReport\n") and report.summary() in text
    assert len(text.splitlines()) <= 14  # the summary, not pages


def _values(x):
    if isinstance(x, dict):
        for v in x.values():
            yield from _values(v)
    elif isinstance(x, list):
        for v in x:
            yield from _values(v)
    else:
        yield x


def test_json_numbers_are_numbers_and_missing_ones_null(report):
    d = report.to_dict()
    text = json.dumps(d, allow_nan=False)  # no NaN or Infinity
    assert not [v for v in _values(d) if isinstance(v, str) and v in ("nan", "inf", "-inf")]
    assert report.forces["objective"] is None or math.isfinite(report.forces["objective"])
    assert isinstance(report.mic["radius"], float)
    again = go.GraspReport.from_dict(json.loads(text))
    assert again.to_dict() == d and again.summary() == report.summary()


def test_encode_maps_non_finite_numbers_to_null():
    import numpy as np

    from graspopt.pipeline import encode

    assert encode({"a": float("nan"), "b": np.inf, "c": [1.0, -np.inf], "d": np.float64(2)}) \
        == {"a": None, "b": None, "c": [1.0, None], "d": 2.0}


def test_a_summary_with_missing_numbers_reads_na(report):
    d = report.to_dict()
    d["closure"] = {**d["closure"], "margin": None}
    d["forces"] = {**d["forces"], "squeeze": None}
    text = go.GraspReport.from_dict(d).summary()
    assert "(margin n/a)" in text and "squeeze n/a N" in text


def test_a_mesh_made_in_python_has_a_name():
    trimesh = pytest.importorskip("trimesh")
    can = go.as_mesh(trimesh.creation.cylinder(radius=35, height=150), units="mm")
    r = go.grasp_mesh(can, max_planes=1)
    assert r.summary().startswith("mesh mesh: ")
    assert repr(r).startswith("<MeshGraspReport\nmesh mesh: ")


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
@pytest.mark.parametrize("path", ["grasp_report.png", "mesh_grasp.png", "bench-runs/x/a.csv",
                                  "my-run/ycb.csv", "report.json"])
def test_what_the_commands_write_is_ignored(path):
    r = subprocess.run(["git", "check-ignore", "-q", path], cwd=ROOT)
    assert r.returncode == 0, path
