"""Issue 29: the links' clearance per geom (graspopt.pipeline.hand_links.link_clearances)
and the max-min steering of clear_placement over several clearances at once.

The references are independent of the code they check: each link's clearance from a box
is MuJoCo's own signed distance (``mj_geomDistance``) between that geom of the hand's
MJCF and a box geom written into the same model, under random rigid motions of hand and
box together; the steering's clearances are heights of the palm above two planes through
the contacts, computed here from the placement's pose, and its fingertips are checked
against the targets by the hand's forward kinematics.
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
trimesh = pytest.importorskip("trimesh")

import graspopt as go  # noqa: E402
from graspopt.hand import Placement, place_contacts  # noqa: E402
from graspopt.hand.place import PLACE_TOL, clear_placement  # noqa: E402
from graspopt.pipeline.hand_links import link_clearance, link_clearances  # noqa: E402

BOX = np.array([0.03, 0.05, 0.02])  # full sizes (m)


def _rotation(rng) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


def _quat(R: np.ndarray) -> list[float]:
    """(w, x, y, z) of a rotation matrix, by the axis and angle."""
    ang = np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0))
    if ang < 1e-9:
        return [1.0, 0.0, 0.0, 0.0]
    w, V = np.linalg.eig(R)
    axis = np.real(V[:, np.argmin(np.abs(w - 1))])
    if np.dot([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]], axis) < 0:
        axis = -axis
    return [float(np.cos(ang / 2)), *(np.sin(ang / 2) * axis / np.linalg.norm(axis))]


def _reference(hand, q: np.ndarray, centre: np.ndarray, Rb: np.ndarray) -> dict:
    """Each collidable geom off the fingertip bodies -> MuJoCo's signed distance (m) to a
    box geom at ``centre``, ``Rb`` (hand frame)."""
    spec = mujoco.MjSpec.from_file(str(hand.path))
    spec.worldbody.add_body(name="ref_box", pos=list(centre)).add_geom(
        name="ref_box", type=mujoco.mjtGeom.mjGEOM_BOX, size=list(BOX / 2), quat=_quat(Rb))
    m = spec.compile()
    d = mujoco.MjData(m)
    for name, v in zip(hand.joint_names, q, strict=True):
        d.qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]] = v
    mujoco.mj_forward(m, d)
    box = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ref_box")
    tips = {int(m.geom_bodyid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)])
            for n in hand.tip_names}
    return {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g):
            mujoco.mj_geomDistance(m, d, g, box, 1.0, None)
            for g in range(m.ngeom) if g != box and int(m.geom_bodyid[g]) not in tips
            and (m.geom_contype[g] or m.geom_conaffinity[g])}


def test_each_link_clearance_matches_mujoco_under_rigid_motions():
    hand = go.load_hand("robotiq3f")
    rng = np.random.default_rng(11)
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    q = lo + 0.3 * (hi - lo)
    base = hand.fingertips(q).mean(axis=0)
    seen = {"in": 0, "out": 0}
    for _ in range(4):
        centre, Rb = base + rng.uniform(-0.05, 0.05, 3), _rotation(rng)
        ref = _reference(hand, q, centre, Rb)
        R, t = _rotation(rng), rng.uniform(-0.3, 0.3, 3)  # the rigid motion of both
        tm = trimesh.creation.box(BOX)
        tm.apply_transform(np.r_[np.c_[R @ Rb, R @ centre + t], [[0.0, 0.0, 0.0, 1.0]]])
        p = Placement(q, R, t, (), 0.0, (), float("nan"), True, "", {})
        mesh = go.as_mesh(tm)
        got, names = link_clearances(mesh, hand, p)
        assert sorted(names) == sorted(ref)  # the same geoms, each once
        for c, name in zip(got, names, strict=True):
            r = ref[name] if ref[name] < 1.0 else np.inf  # beyond the query's 1 m cutoff
            if r < -2e-3:  # well inside: found, about as deep (spheres 2 mm apart)
                assert c == pytest.approx(r, abs=2.5e-3), (name, r, c)
                seen["in"] += 1
            elif r > 2e-3:  # clear: a lower bound, never a false collision
                assert 0 < c <= r + 1e-6, (name, r, c)
                seen["out"] += 1
        least = link_clearance(mesh, hand, p)
        assert least == (float(np.min(got)), names[int(np.argmin(got))])
    assert seen["in"] and seen["out"], seen  # the family has both kinds


@pytest.mark.parametrize("seed", [5, 6])
def test_the_steering_raises_the_least_of_several_clearances(seed):
    """Two clearances that pull the palm two ways (its height above two planes through the
    contacts, tilted against each other): the least of them is raised, not traded, and
    the fingertips stay on their targets, under random rigid motions of the targets."""
    hand = go.load_hand("barrett")
    rng = np.random.default_rng(seed)
    R, t = _rotation(rng), rng.uniform(-0.2, 0.2, 3)
    q = np.array([1.0, 0.5, 0.8, 0.3, 1.2, 0.6])
    c = hand.fingertips(q)  # hand frame: a reachable set of fingertip centres
    nrm = c.mean(axis=0) - c
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    pts = (c + hand.tip_radii[:, None] * nrm) @ R.T + t
    nrm = nrm @ R.T
    p = next(x for x in place_contacts(hand, (pts, nrm), seeds=2) if x.reachable)
    back = R @ [0.0, 0.0, -1.0]  # away from the palm's side of the contacts
    side = R @ [1.0, 0.0, 0.0]
    ups = [back + 0.8 * side, back - 0.8 * side]
    ups = [u / np.linalg.norm(u) for u in ups]
    want = [float(p.translation @ u) + 3e-3 for u in ups]  # both 3 mm short at the start

    def heights(x):
        return np.array([float(x.translation @ u) - w for u, w in zip(ups, want, strict=True)])

    p2 = clear_placement(hand, p, (pts, nrm), heights, margin=1e-3, rounds=6)
    assert p2.reachable, p2.reason
    h0, h2 = heights(p), heights(p2)
    assert np.min(h2) > np.min(h0) + 1e-3  # the least raised by more than a millimetre
    tips = hand.fingertips(p2.q) @ p2.rotation.T + p2.translation
    assert np.max(np.linalg.norm(tips - (pts - hand.tip_radii[:, None] * nrm), axis=1)) \
        <= PLACE_TOL
