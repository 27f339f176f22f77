"""References shared by the hand tests: random rotations, reachable fingertip targets of
the Barrett-like hand, its closing grasp, and MuJoCo's own signed distances between a
hand's link geoms and a box written into its MJCF (independent of graspopt's sampling of
the links)."""

from __future__ import annotations

import numpy as np


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A rotation matrix (3, 3), uniform over SO(3) (QR of a Gaussian, signs fixed)."""
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


def barrett_targets(rng: np.random.Generator):
    """The Barrett-like hand and contacts it reaches by construction, moved rigidly.

    Returns ``hand, (pts, nrm), R, p``: contact points (3, 3) (m) and inward normals of
    the fingertip spheres at a fixed configuration, under the random rotation ``R`` and a
    translation, and the first reachable placement of them.
    """
    import graspopt as go
    from graspopt.hand import place_contacts

    hand = go.load_hand("barrett")
    R, t = random_rotation(rng), rng.uniform(-0.2, 0.2, 3)
    q = np.array([1.0, 0.5, 0.8, 0.3, 1.2, 0.6])
    c = hand.fingertips(q)  # hand frame: a reachable set of fingertip centres
    nrm = c.mean(axis=0) - c
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    pts = (c + hand.tip_radii[:, None] * nrm) @ R.T + t
    nrm = nrm @ R.T
    p = next(x for x in place_contacts(hand, (pts, nrm), seeds=2) if x.reachable)
    return hand, (pts, nrm), R, p


def barrett_closing_grasp(hand, R: np.ndarray, t: np.ndarray):
    """Three fingertips of the Barrett-like ``hand`` at a closing pose, each pressing
    towards a point 30 mm above their centroid (palm frame): normals off the tips' plane,
    so one sliding contact leaves the object determinate; moved by ``R`` (3, 3), ``t``
    (3,) m. Returns ``placement, points (3, 3) m, inward normals (3, 3)``."""
    from graspopt.hand import Placement

    q = np.array([1.0, 0.5, 0.8, 0.3, 1.2, 0.6])  # not symmetric: a determinate model
    p = Placement(q=q, rotation=R, translation=t, fingers=(0, 1, 2), residual=0.0,
                  at_limit=(), self_clearance=np.nan, reachable=True, reason="")
    tips = hand.fingertips(q) @ R.T + t
    n = tips.mean(axis=0) + R @ [0.0, 0.0, 0.03] - tips  # off the tips' plane
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return p, tips + hand.tip_radii[:, None] * n, n


def box_distances(hand, q: np.ndarray, centre: np.ndarray, Rb: np.ndarray,
                  size: np.ndarray) -> dict[str, float]:
    """Each collidable geom off the fingertip bodies -> MuJoCo's signed distance (m, at
    most 1 m) to a box geom of full sizes ``size`` at ``centre``, ``Rb`` (hand frame)."""
    import mujoco

    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.asarray(Rb, dtype=float).ravel())
    spec = mujoco.MjSpec.from_file(str(hand.path))
    spec.worldbody.add_body(name="ref_box", pos=list(centre)).add_geom(
        name="ref_box", type=mujoco.mjtGeom.mjGEOM_BOX, size=list(np.asarray(size) / 2),
        quat=list(quat))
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
