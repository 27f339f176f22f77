"""simulate_hand_mesh refuses, saying why, a placement whose palm or links start inside the
mesh (issue 29: such grasps were settled, the object thrown out, and reported only as
"fingers off the object"). The parallel jaw on a box long along the jaw's approach, so
the palm (0.1 m behind the fingertips) is inside it, against the same jaw on a short box
(simulated, no such message); boxes moved by random rigid motions about the vertical."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")
trimesh = pytest.importorskip("trimesh")

import graspopt as go  # noqa: E402
from graspopt.contacts.contacts3d import Grasp3D  # noqa: E402
from graspopt.hand import place_contacts  # noqa: E402
from graspopt.sim.hand_mesh import simulate_hand_mesh  # noqa: E402

W = 0.05  # box width between the jaws (m)


def _case(seed: int, length: float):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-np.pi, np.pi)
    R = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0, 0, 1.0]])
    t = rng.uniform(-0.1, 0.1, 3)
    pts = np.array([[0.0, W / 2, 0.0], [0.0, -W / 2, 0.0]]) @ R.T + t
    nrm = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]]) @ R.T
    jaw = go.load_hand("parallel_jaw")
    p = place_contacts(jaw, (pts, nrm), seeds=2)[0]
    app = p.rotation[:, 2]  # the jaw's approach (hand +z) in the object frame
    side = np.cross(app, nrm[0])
    # the box: W across the jaws, 0.03 m wide, ``length`` along the approach, its far end
    # 10 mm past the contacts (so the fingertips grip it and, when long, the palm is in it)
    A = np.c_[app, nrm[0], side]
    centre = 0.5 * (pts[0] + pts[1]) + app * (0.01 - length / 2)
    tm = trimesh.creation.box((length, W, 0.03))
    tm.apply_transform(np.r_[np.c_[A, centre], [[0.0, 0.0, 0.0, 1.0]]])
    return jaw, p, go.as_mesh(tm, name="box"), Grasp3D(points=pts, normals=nrm, mu=0.5)


@pytest.mark.parametrize("seed", [1, 2])
def test_a_palm_inside_the_mesh_is_refused_with_its_reason(seed):
    jaw, p, box, g = _case(seed, 0.30)
    r = simulate_hand_mesh(jaw, p, box, g, np.array([-5.0, -5.0]), shake=False, pieces="hull")
    assert not r.success
    assert "not the analysed one" in r.message and "palm" in r.message, r.message
    jaw, p, box, g = _case(seed, 0.04)  # short: the palm clear, simulated
    r = simulate_hand_mesh(jaw, p, box, g, np.array([-5.0, -5.0]), shake=False, pieces="hull")
    assert "inside the mesh's pieces" not in r.message, r.message
