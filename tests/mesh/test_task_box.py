"""The mesh route keeps every task wrench: a disturbance box is checked on every plane
(issue 31: the box was dropped on stable-pose planes, SUCCESS "stable" with 1 of 65
wrenches checked, and the command line's task reader never copied it)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

import graspopt as go
from graspopt.closure.plane import task_for_plane, task_in_plane
from graspopt.forces import Task, task_wrenches
from graspopt.pipeline3d import lift_task

BOX = [[-0.3, -0.2, 0.0, 0.0, 0.0, -0.005], [0.3, 0.2, 0.0, 0.0, 0.0, 0.005]]


@pytest.fixture(scope="module")
def box_mesh():
    b = trimesh.creation.box((0.06, 0.05, 0.08))
    return go.as_mesh((b.vertices, b.faces), name="box")


def _task(m):
    return Task(mass=0.2, com=lift_task(m).com, accel=(0, 0, 1), box=BOX, name="boxed")


@pytest.mark.parametrize("directions", ["stable", None])
def test_every_box_corner_is_checked(box_mesh, directions):
    task = _task(box_mesh)
    r = go.run_pipeline_3d(box_mesh, task=task, directions=directions, max_planes=2)
    assert r.success, r.message
    assert len(r.stability.wrenches) == len(task_wrenches(task)) == 65


def test_rotated_box_corners_are_the_rotated_wrenches(box_mesh):
    """task_for_plane / task_in_plane list the box's corners, turned, in task order."""
    task = _task(box_mesh)
    p = go.select_grasp_plane(box_mesh, directions="stable", n_evaluate=2)[0]
    W = task_wrenches(task)
    tp = task_for_plane(task, p)
    Rt = np.asarray(p.info["pose"]).T
    assert np.allclose(task_wrenches(tp), np.c_[W[:, :3] @ Rt.T, W[:, 3:] @ Rt.T])
    assert len(task_wrenches(task_in_plane(tp, p.frame))) == len(W)


def test_cli_task_file_keeps_the_box(box_mesh, tmp_path, capsys):
    from graspopt.cli import main

    stl = tmp_path / "box.stl"
    box_mesh.trimesh.export(stl)
    tf = tmp_path / "task.json"
    tf.write_text(json.dumps({"mass": 0.2, "accel": [0, 0, 1], "box": BOX}))
    code = main(["grasp", str(stl), "--task", str(tf), "--json", "-"])
    out = capsys.readouterr().out
    assert code == 0, out
    d = json.loads(out[out.index("{"):])
    assert len(d["stability"]["margins"]) == 65
