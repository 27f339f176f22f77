"""Stepping the model: applied loads, object pose, contacts, slip detection."""

from __future__ import annotations

import numpy as np

__all__ = ["object_pose", "apply_wrench", "contacts", "tip_sliding_speed", "settle"]


def _origin(sm) -> np.ndarray:
    """The model's local origin in the object frame (m, (3,)); see :func:`build_model`."""
    return np.asarray(sm.info.get("origin", np.zeros(3)), dtype=float)


def object_pose(sm, d) -> np.ndarray:
    """The object's centre of mass (m, (3,), object frame) and its orientation as a
    rotation vector (rad, (3,)), shape (6,): motion measured there (and by the rotation's
    angle) reads the same wherever the object is placed, where the object frame's origin
    moves by the rotation times its distance from the object."""
    if sm.object_qpos < 0:
        return np.zeros(6)
    import mujoco
    from scipy.spatial.transform import Rotation

    b = mujoco.mj_name2id(sm.model, mujoco.mjtObj.mjOBJ_BODY, "object")
    w, x, y, z = d.qpos[sm.object_qpos + 3:sm.object_qpos + 7]
    return np.r_[d.xipos[b] + _origin(sm), Rotation.from_quat([x, y, z, w]).as_rotvec()]


def apply_wrench(sm, d, wrench: np.ndarray, extra_force: np.ndarray | None = None) -> None:
    """Put the planar wrench ``(fx, fy, mz)`` about the object frame's origin where the
    object started (a point fixed in the world; world axes) and an optional extra 3-D
    force at the centre of mass on the object.

    About a point fixed in the world, not one moving with the object: a load's moment
    about a point of the object 30 m from it would turn with the object's rotation (a
    rotation of 1e-4 rad and 50 N: 0.15 N m), and the answer would depend on placement.
    """
    import mujoco

    b = mujoco.mj_name2id(sm.model, mujoco.mjtObj.mjOBJ_BODY, "object")
    f = np.array([wrench[0], wrench[1], 0.0])
    if extra_force is not None:
        f = f + extra_force
    r = d.xipos[b] + _origin(sm)  # com relative to the object origin (object frame)
    mz = wrench[2] - (r[0] * wrench[1] - r[1] * wrench[0])
    d.xfrc_applied[b] = np.r_[f, 0.0, 0.0, mz]


def contacts(sm, d) -> list[dict]:
    """Every active contact: kind, finger, position (``pos``, m, object frame; ``pos_model``
    in the model's world), normal force (N), tangential force (N), its friction
    coefficient ``mu``, distance (m)."""
    import mujoco

    out = []
    tips = {int(g): i for i, g in enumerate(sm.tip_geoms)}
    links = {int(g): i // 2 for i, g in enumerate(sm.link_geoms)}
    objg = set(int(g) for g in sm.object_geoms)
    f6 = np.zeros(6)
    for c in range(d.ncon):
        con = d.contact[c]
        g1, g2 = int(con.geom1), int(con.geom2)
        pair = {g1, g2}
        if pair & objg and pair & set(tips):
            kind, finger = "tip-object", tips[(pair & set(tips)).pop()]
        elif pair & objg and pair & set(links):
            kind, finger = "link-object", links[(pair & set(links)).pop()]
        elif not pair & objg:
            kind, finger = "hand-hand", -1
        else:
            kind, finger = "other", -1
        mujoco.mj_contactForce(sm.model, d, c, f6)
        out.append({"kind": kind, "finger": finger, "pos": np.array(con.pos) + _origin(sm),
                    "pos_model": np.array(con.pos),
                    "normal": np.array(con.frame[:3]), "force": float(f6[0]),
                    "tangential": float(np.hypot(f6[1], f6[2])), "mu": float(con.friction[0]),
                    "dist": float(con.dist),
                    "geoms": (g1, g2)})
    return out


def tip_sliding_speed(sm, d, cons: list[dict]) -> float:
    """Largest tangential speed (m/s) of a fingertip relative to the object at a contact."""
    import mujoco

    m = sm.model
    ob = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
    jp = np.zeros((3, m.nv))
    best = 0.0
    for c in cons:
        if c["kind"] != "tip-object":
            continue
        fb = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"finger{c['finger']}")
        mujoco.mj_jac(m, d, jp, None, c["pos_model"], fb)
        v1 = jp @ d.qvel
        mujoco.mj_jac(m, d, jp, None, c["pos_model"], ob)
        v = v1 - jp @ d.qvel
        v = v - (v @ c["normal"]) * c["normal"]
        best = max(best, float(np.linalg.norm(v)))
    return best


def settle(sm, d, seconds: float) -> None:
    """Step ``seconds`` with the current controls and loads."""
    import mujoco

    for _ in range(int(round(seconds / sm.model.opt.timestep))):
        mujoco.mj_step(sm.model, d)
