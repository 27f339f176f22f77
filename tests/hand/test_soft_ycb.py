"""The parallel jaw's soft pads end to end (issue 29, item 3): the mesh route grasps a YCB
can and a procedural cylinder with certified, torque-limited forces, and the same jaw with
point pads (its XML with ``condim="3"``) does not grasp the cylinder (two point contacts
hold no moment about the line through them; the lift has one). Several seconds each:
``GRASPOPT_MESH_SIM=1`` runs them (as ``tests/test_mesh_sim_flags.py``'s)."""

from __future__ import annotations

import os

import numpy as np
import pytest

import graspopt as go
from graspopt.hand.mjcf import hand_path

pytest.importorskip("mujoco")
trimesh = pytest.importorskip("trimesh")
SLOW = pytest.mark.skipif(os.environ.get("GRASPOPT_MESH_SIM") != "1",
                          reason="a few seconds a mesh: GRASPOPT_MESH_SIM=1 runs it")
MU = 0.5


def _certified(r) -> None:
    assert r.success, r.message
    f = r.forces
    assert f.contact == "soft_finger" and f.status == "achieved" and f.holds
    assert np.all(np.abs(f.torques) <= f.torque_limits * (1 + 1e-6) + 1e-9)
    # every task wrench balanced by the forces and the torsions about the normals
    P, N = np.asarray(r.points, float), np.asarray(r.normals, float)
    for w, F, M in zip(f.wrenches, f.forces, f.torsion, strict=True):
        assert np.allclose(F.sum(axis=0), -f.achieved * w[:3], atol=1e-6)
        assert np.allclose(np.cross(P, F).sum(axis=0) + M @ N, -f.achieved * w[3:], atol=1e-7)


@pytest.mark.slow
@SLOW
def test_the_jaw_grasps_the_tomato_soup_can():
    _certified(go.grasp_mesh(go.as_mesh("ycb:005_tomato_soup_can"), hand="parallel_jaw",
                             mu=MU, max_planes=3))


@pytest.mark.slow
@SLOW
def test_soft_pads_grasp_a_cylinder_point_pads_do_not(tmp_path):
    tm = trimesh.creation.cylinder(radius=0.033, height=0.1, sections=48)
    _certified(go.grasp_mesh(tm, hand="parallel_jaw", mu=MU, max_planes=1))
    pt = tmp_path / "jaw_point.xml"
    pt.write_text(hand_path("parallel_jaw").read_text().replace('condim="4"', 'condim="3"'))
    r = go.grasp_mesh(tm, hand=str(pt), mu=MU, max_planes=1)
    assert not r.success
