"""grasp_mesh(mesh, hand=...) with a hand other than the MDH: the parallel jaw on a box
tilted 25 deg about x (its faces tilt the true normals out of the horizontal). (The
Barrett-like hand on a cone, this test's case before, is refused since the route checks
the links: its proximal links were 28 mm inside the cone; tests/pipeline/
test_hand_mesh_links.py checks that check against MuJoCo.)

Independent checks: the contacts on the surface and the fingertip spheres not cutting
into it by trimesh's own proximity queries, the fingertips by MuJoCo's mj_forward on the
MJCF (tests/references/mjcf_fk.py), the task's wrench written here from the mass, the
gravity and trimesh's centre of mass, the joint torques by finite differences of
mj_forward.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
trimesh = pytest.importorskip("trimesh")

import graspopt as go  # noqa: E402
from graspopt.pipeline.hand_mesh import HandMeshReport  # noqa: E402

from ..references.mjcf_fk import MjcfFK  # noqa: E402

MU = 0.5


def _closest(tm, points: np.ndarray) -> np.ndarray:
    """Distance (m) from each point to the triangle mesh, brute force over its faces: the
    projection onto each face's plane when it falls inside, else the nearest point of its
    three edges."""
    T = tm.triangles  # (f, 3, 3)
    out = []
    for p in np.asarray(points, dtype=float):
        a, b, c = T[:, 0], T[:, 1], T[:, 2]
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n, axis=1)[:, None]
        proj = p - np.einsum("fi,fi->f", p - a, n)[:, None] * n
        inside = np.ones(len(T), bool)
        for u, v in ((a, b), (b, c), (c, a)):
            inside &= np.einsum("fi,fi->f", np.cross(v - u, proj - u), n) >= 0
        best = np.where(inside, np.linalg.norm(p - proj, axis=1), np.inf)
        for u, v in ((a, b), (b, c), (c, a)):
            e = v - u
            s = np.clip(np.einsum("fi,fi->f", p - u, e) / np.einsum("fi,fi->f", e, e), 0, 1)
            best = np.minimum(best, np.linalg.norm(p - (u + s[:, None] * e), axis=1))
        out.append(best.min())
    return np.array(out)


@pytest.fixture(scope="module")
def cone():
    """The tilted box (the fixture's name kept from the cone it replaced)."""
    tm = trimesh.creation.box((0.04, 0.05, 0.06))
    tm.apply_transform(trimesh.transformations.rotation_matrix(np.radians(25), [1, 0, 0]))
    r = go.grasp_mesh(tm, hand="parallel_jaw", mu=MU, max_planes=2)
    return tm, r, json.loads(json.dumps(r.to_dict()))


def test_the_mesh_route_dispatches_and_succeeds(cone):
    _tm, r, rec = cone
    assert isinstance(r, HandMeshReport) and r.success, r.message
    assert rec["hand"]["name"] == "parallel_jaw" and rec["section"]["path"]["status"] == "skipped"
    back = HandMeshReport.from_dict(json.loads(json.dumps(rec)))
    assert back.to_dict() == rec and "SUCCESS" in back.summary()
    # the live report keeps its mesh (for go.simulate(None, report=r)); the record does not
    assert r.mesh is not None and "mesh" not in rec and back.mesh is None


def test_fingertips_seated_on_the_mesh(cone):
    tm, _r, rec = cone
    P = np.array(rec["contacts"]["points"])
    N = np.array(rec["contacts"]["normals"])
    assert np.all(_closest(tm, P) < 1e-7)
    pl = rec["placement"]
    R, t, q = np.array(pl["rotation"]), np.array(pl["translation"]), np.array(pl["q"])
    fk = MjcfFK(rec["hand"])
    centres = []
    for j, f in enumerate(pl["fingers"]):
        c = R @ fk.tip_centre(q, f) + t
        r = fk.tip_radius(f)
        assert np.linalg.norm(c - (P[j] - r * N[j])) < 2e-4  # seated within SEAT_TOL (1e-4)
        centres.append((c, r))
    # every sphere touches the box without cutting into it (0.1 mm)
    d = _closest(tm, np.array([c for c, _ in centres]))
    radii = np.array([r for _, r in centres])
    assert np.all(d >= radii - 1.5e-4) and np.all(np.abs(d - radii) <= 1.5e-4)
    # the tilted faces tilt the true normals off the horizontal: the seated contacts are
    # the true ones
    assert np.max(np.abs(N[:, 2])) > 0.2


def test_torques_hold_the_lift_with_the_true_contacts(cone):
    tm, _r, rec = cone
    P = np.array(rec["contacts"]["points"])
    N = np.array(rec["contacts"]["normals"])
    f = rec["forces"]
    s = f["achieved_safety"]
    assert f["torque_status"] == "achieved" and s == 2.0
    weight = np.array([0.0, 0.0, -0.2 * (9.81 + 1.0)])  # lift 0.2 kg at 1 m/s^2, mesh z up
    w = np.r_[weight, np.cross(tm.center_mass, weight)]
    assert np.allclose(f["wrenches"][0], w, atol=2e-3)
    F = np.array(f["forces"][0])
    assert np.allclose(F.sum(axis=0), -s * w[:3], atol=1e-5)
    assert np.allclose(np.cross(P, F).sum(axis=0), -s * w[3:], atol=1e-6)
    fn = np.einsum("kc,kc->k", F, N)
    tang = np.linalg.norm(F - fn[:, None] * N, axis=1)
    assert np.all(fn >= 0.5 - 1e-6) and np.all(tang <= MU * fn * (1 + 1e-5) + 1e-7)
    pl = rec["placement"]
    R, t, q = np.array(pl["rotation"]), np.array(pl["translation"]), np.array(pl["q"])
    fk = MjcfFK(rec["hand"])
    ref = sum(fk.point_jacobian(q, fi, R.T @ (P[j] - t)).T @ (R.T @ F[j])
              for j, fi in enumerate(pl["fingers"]))
    tau = np.array(f["torques"])
    assert np.allclose(tau, ref, atol=1e-4 * max(1.0, np.abs(ref).max()))
    assert np.all(np.abs(tau) <= np.array(rec["hand"]["torque_limits"]) * (1 + 1e-6))


def test_mdh_only_options_refused_with_another_hand():
    with pytest.raises(go.InvalidInputError, match="soft_finger"):
        go.grasp_mesh(trimesh.creation.box((0.05, 0.05, 0.05)), hand="barrett",
                      soft_finger=True)
