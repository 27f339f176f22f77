"""``go.simulate(mesh, report=r)`` of a mesh-route report of any hand (a ``HandMeshReport``,
graspopt.sim.hand_mesh.simulate_hand_mesh_report): the parallel jaw on a box mesh turned
and moved by a random rigid motion about the vertical (the weight stays along -z). The
report is assembled here from its parts (placement, true contacts, the task's torques) so
the test stays cheap; the full route (``grasp_mesh(mesh, hand=...)``) runs in
benchmarks/hands.py."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import InvalidInputError
from graspopt.hand import place_contacts
from graspopt.pipeline.hand_forces import contact_forces
from graspopt.pipeline.hand_mesh import HandMeshReport
from graspopt.sim.hand_run import HandSimReport

MU, W, MASS, G = 0.5, 0.05, 0.2, 9.81  # friction; box width between the jaws (m); kg; m/s^2


def _motion(seed: int):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-np.pi, np.pi)
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), rng.uniform(-0.2, 0.2, 3)


def jaw_box_report(R: np.ndarray, t: np.ndarray):
    """A box between the parallel jaw's pads turned by ``R`` (3, 3) and moved by ``t`` (m),
    the jaw, and a live HandMeshReport of its grasp (lift task, safety 2)."""
    import trimesh

    tm = trimesh.creation.box((0.04, W, 0.06))
    tm.apply_transform(np.r_[np.c_[R, t], [[0.0, 0.0, 0.0, 1.0]]])
    box = go.as_mesh(tm, name="box")
    pts = np.array([[0.0, W / 2, 0.0], [0.0, -W / 2, 0.0]]) @ R.T + t
    nrm = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]]) @ R.T
    jaw = go.load_hand("parallel_jaw")
    p = place_contacts(jaw, (pts, nrm), seeds=2)[0]
    f = np.array([0.0, 0.0, -MASS * (G + 1.0)])  # the lift: weight and 1 m/s^2 up
    com = box.center_mass()
    hf = contact_forces(pts, nrm, MU, np.r_[f, np.cross(com, f)][None], jaw, p, safety=2.0,
                        f_min=0.5)
    two_d = SimpleNamespace(context=SimpleNamespace(hand=jaw, task=SimpleNamespace(mass=MASS)),
                            state=SimpleNamespace(grasp=SimpleNamespace(mu=np.full(2, MU))))
    rep = HandMeshReport("box", {"name": "parallel_jaw"}, True, "", report=two_d,
                         points=pts, normals=nrm, placement=p, forces=hf, seat_residual=0.0)
    return box, jaw, rep


@pytest.fixture(scope="module")
def case():
    """The moved box, the jaw, and a live HandMeshReport of its grasp (lift task, safety 2)."""
    return jaw_box_report(*_motion(7))


def test_go_simulate_runs_a_hand_mesh_report(case):
    """Dispatched to the mesh simulation with the report's torques; held under its weight;
    the +z push (which cancels the weight) is predicted to hold, the -z one (twice the
    weight) needs more friction than the +z one (reference: the load on the jaws)."""
    box, jaw, rep = case
    assert rep.forces.holds
    out = go.simulate(box, report=rep, pieces="hull")
    assert isinstance(out, HandSimReport) and out.success, out.message
    assert np.allclose(out.torques, rep.forces.torques[0])
    assert out.shake is not None and out.shake.gravity and len(out.shake.held) == 6
    assert out.shake.settled_translation < 5e-3  # m: held under its weight while closing
    assert out.shake.predicted[4]  # +z: no net load
    # every push the torque-limited capacity holds: the jaw's squeeze limit against 2 g
    fmax = float(np.min(jaw.torque_limits))  # N: the slides' force limit
    assert out.shake.predicted[5] == (2 * MASS * G <= 2 * MU * fmax)
    assert out.shake.held[4]  # no net load, held


def test_the_report_s_own_mesh_is_read(case):
    """A report that keeps its mesh (grasp_mesh(mesh, hand=...) sets it) needs none passed:
    the fields read are the report's mesh."""
    from graspopt.sim.hand_mesh import hand_mesh_report_fields

    box, _, rep = case
    assert hand_mesh_report_fields(replace(rep, mesh=box))["mesh"] is box


def test_hand_mesh_report_errors(case):
    box, _, rep = case
    with pytest.raises(InvalidInputError, match="holds no mesh"):
        go.simulate(None, report=rep)
    import trimesh

    moved = trimesh.Trimesh(np.asarray(box.vertices) + [0.05, 0.0, 0.0], np.asarray(box.faces))
    far = go.as_mesh(moved, name="moved")
    with pytest.raises(InvalidInputError, match="another mesh"):
        go.simulate(far, report=rep)
    with pytest.raises(InvalidInputError, match="live HandMeshReport"):
        go.simulate(box, report=replace(rep, report=None))
    with pytest.raises(InvalidInputError, match="no grasp"):
        go.simulate(box, report=replace(rep, success=False, message="none"))
