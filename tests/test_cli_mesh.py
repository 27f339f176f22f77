"""``graspopt grasp MESH`` takes the options of ``grasp`` on polygons (issue 27): a bundled
task's name, --safety, --robust, --units, --require-stable; a mesh in millimetres gets the
hint; a mesh given to a polygon command, or --units to a polygon, is one line and exit 2."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from graspopt.cli import main
from graspopt.pipeline import mesh_run
from graspopt.pipeline.mesh_report import MeshGraspReport

from .mesh.shapes import prism

XY = np.array([[0, 0], [0.05, 0], [0.055, 0.035], [0.02, 0.05], [-0.01, 0.03]])


@pytest.fixture(scope="module")
def stl_mm(tmp_path_factory):
    """The prism of the mesh tests, written in millimetres."""
    V, F = prism(XY, 0.05)
    p = tmp_path_factory.mktemp("mesh") / "prism_mm.stl"
    trimesh.Trimesh(V * 1e3, F).export(p)
    return p


@pytest.fixture
def captured(monkeypatch):
    """run_pipeline_3d replaced by a recorder (the options reach it; nothing is solved)."""
    seen: dict = {}

    def fake(mesh, **kw):
        seen.update(kw, mesh=mesh)
        return MeshGraspReport("m", False, "recorded", None, -1, None, None, None, None, ())

    monkeypatch.setattr(mesh_run, "run_pipeline_3d", fake)
    return seen


def test_the_grasp_options_reach_the_mesh_route(stl_mm, captured, capsys):
    code = main(["grasp", str(stl_mm), "--units", "mm", "--task", "lift_300g", "--safety",
                 "1.5", "--robust", "--require-stable"])
    assert code == 1, capsys.readouterr()
    assert captured["safety"] == 1.5 and captured["robust"] and captured["require_stable"]
    assert captured["task"]["mass"] == 0.3 and len(captured["task"]["box"]) == 2
    assert captured["mesh"].size == pytest.approx(np.linalg.norm([0.065, 0.05, 0.05]),
                                                  rel=1e-9)  # read in mm, held in m
    main(["grasp", str(stl_mm), "--safety", "none"])
    assert captured["safety"] is None and not captured["robust"]


def test_a_mesh_in_millimetres_gets_the_hint(stl_mm, captured, capsys):
    """A failed run on the mesh read in metres (tens of metres across) ends with the hint; read with
    --units mm it reaches the route in metres (the test above) and gets none."""
    assert main(["grasp", str(stl_mm)]) == 1
    err = capsys.readouterr().err
    assert "did you mean --units mm" in err and len(err.strip().splitlines()) == 1
    assert main(["grasp", str(stl_mm), "--units", "mm"]) == 1
    assert "hint" not in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["mic", "{mesh}"], ["closure", "{mesh}"],
                                  ["grasp", "triangle_345", "--units", "mm"],
                                  ["grasp", "triangle_345", "--require-stable"],
                                  ["grasp", "triangle_345", "--hand", "barrett", "--units", "mm"],
                                  ["grasp", "triangle_345", "--hand", "barrett",
                                   "--require-stable"],
                                  ["grasp", "{mesh}", "--units", "furlong"],
                                  ["grasp", "{mesh}", "--task", "no_such_task"]])
def test_every_refusal_is_one_line_and_exit_2(stl_mm, capsys, argv):
    code = main([a.format(mesh=stl_mm) for a in argv])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and err.startswith("graspopt: error"), err
