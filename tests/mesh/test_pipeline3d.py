"""The 3-D pipeline: a prism reproduces the 2-D pipeline exactly; tilted contacts on a
frustum; the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

import graspopt as go
from graspopt.cli import main
from graspopt.closure.plane import task_in_plane
from graspopt.forces import Task

from .shapes import prism

XY = np.array([[0, 0], [0.05, 0], [0.055, 0.035], [0.02, 0.05], [-0.01, 0.03]])
H = 0.05


@pytest.fixture(scope="module")
def prism_run():
    m = go.as_mesh(prism(XY, H), name="prism")
    com = (*go.as_object(XY).centroid, H / 2)
    task = Task(mass=0.2, com=com, gravity=(0, 0, -1), accel=(0, 0, 1))
    r = go.grasp_mesh(m, task=task, directions=[[0, 0, 1]], max_planes=1)
    return m, task, r


def test_prism_reproduces_the_2d_pipeline_exactly(prism_run):
    m, task, r = prism_run
    assert r.success, r.summary()
    fr = r.plane.frame
    assert abs(fr.normal[2]) > 1 - 1e-12
    # the section is the polygon, mapped into the plane frame (built here independently)
    z = fr.origin[2]
    xy_plane = fr.to_plane(np.c_[XY, np.full(len(XY), z)])[:, :2]
    assert np.isclose(r.plane.section.obj.area, go.as_object(XY).area, rtol=1e-12)
    # selected as given: the mesh route's sections are in the mesh's canonical frame already
    r2 = go.run_pipeline(go.as_object(xy_plane), task=task_in_plane(task, fr), frame="given")
    a, b = r.report, r2
    assert b.success
    assert np.allclose(a.grasp["points"], b.grasp["points"], atol=1e-12)
    assert np.allclose(a.ik["theta"], b.ik["theta"], atol=1e-9)
    assert np.allclose(a.stability["margins"], b.stability["margins"], rtol=1e-9)
    # the true contacts: in the plane, untilted, unmoved; the 6-D margins are the 2-D ones
    c = r.contacts
    assert np.allclose(c.tilt, 0.0, atol=1e-9) and np.allclose(c.offsets, 0.0, atol=1e-9)
    assert np.allclose(c.ik.theta, b.ik["theta"], atol=1e-9)
    assert np.allclose(r.stability.margins, b.stability["margins"], rtol=1e-6, atol=1e-8)


def test_report_serialises(prism_run):
    _, _, r = prism_run
    d = json.loads(json.dumps(r.to_dict()))
    assert d["success"] and len(d["contacts"]["points"]) == 3
    assert "plane #0" in r.summary()


def test_frustum_gives_tilted_contacts_and_the_ik_follows():
    """On a frustum (no prismatic band) the seated tips move out and the normals tilt by
    the half-angle; the re-solved IK places the tips exactly at the seated centres."""
    prof = np.array([[0, 0], [0.05, 0], [0.026, 0.06], [0, 0.06]])  # radius 50 -> 26 mm
    m = go.as_mesh(trimesh.creation.revolve(prof, sections=48), watertight="require")
    psi = np.arctan(0.4)
    task = Task(mass=0.1, com=(0, 0, 0.02), gravity=(0, 0, -1))
    r = go.grasp_mesh(m, task=task, directions=[[0, 0, 1]], max_planes=4)
    assert r.success, r.summary()
    c = r.contacts
    assert np.all(c.offsets > 1e-4)
    assert np.allclose(np.abs(c.tilt), psi, atol=0.02)  # facets of a 48-gon
    hand = r.hand
    tips = r.plane.frame.to_mesh(c.ik.palm_to_object(hand.fingertip_centers(c.ik.theta)))
    assert np.allclose(np.sort(tips, axis=0), np.sort(c.centers, axis=0), atol=1e-9)
    assert np.allclose(c.grasp.info["gap"], 0.0, atol=1e-7)


def test_nothing_to_grasp_is_a_result():
    big = trimesh.creation.box((0.5, 0.5, 0.5))
    r = go.grasp_mesh((big.vertices, big.faces), directions=[[0, 0, 1]])
    assert not r.success and "plane" in r.message


def test_cli_grasp_mesh(tmp_path, capsys):
    p = tmp_path / "prism.stl"
    trimesh.Trimesh(*prism(XY, H)).export(p)
    png = tmp_path / "g.png"
    assert main(["grasp", str(p), "--plot", str(png)]) == 0
    assert png.exists() and "SUCCESS" in capsys.readouterr().out
    assert main(["grasp", str(tmp_path / "missing.stl")]) == 2


def test_soft_fingers_hold_at_least_as_much(prism_run):
    m, task, r = prism_run
    s = go.grasp_mesh(m, task=task, directions=[[0, 0, 1]], max_planes=1, soft_finger=True)
    assert s.success and s.contacts.grasp.model == "soft_finger"
    assert np.all(s.stability.margins >= r.stability.margins - 1e-7)
