"""A hand's kinematics straight from its MJCF file by MuJoCo's ``mj_forward``: the
independent reference of the hand tests (it shares no code with graspopt's hand layer).

:class:`MjcfFK` reads a report record's ``hand`` part (the file, the joint names, the
fingertip geoms' names) and gives the fingertip geoms' positions at joints ``q`` and the
Jacobian of any material point of a fingertip by central differences.
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = ["MjcfFK"]


class MjcfFK:
    """Forward kinematics of the hand a record names (its ``hand`` part)."""

    def __init__(self, hand: dict) -> None:
        self.m = mujoco.MjModel.from_xml_path(hand["path"])
        self.d = mujoco.MjData(self.m)
        self.adr = [self.m.jnt_qposadr[mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_JOINT, n)]
                    for n in hand["joint_names"]]
        self.tips = [mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_GEOM, n)
                     for n in hand["tip_names"]]

    def at(self, q: np.ndarray) -> None:
        """Every other joint at qpos0, the hand's at ``q`` (rad; m for slides)."""
        self.d.qpos[:] = self.m.qpos0
        self.d.qpos[self.adr] = q
        mujoco.mj_forward(self.m, self.d)

    def tip_centre(self, q: np.ndarray, finger: int) -> np.ndarray:
        """The fingertip geom's centre (m, hand frame)."""
        self.at(q)
        return self.d.geom_xpos[self.tips[finger]].copy()

    def tip_radius(self, finger: int) -> float:
        return float(self.m.geom_size[self.tips[finger], 0])

    def point_jacobian(self, q: np.ndarray, finger: int, p_hand: np.ndarray,
                       h: float = 1e-6) -> np.ndarray:
        """d p / d q (3, n) of the material point of the fingertip at ``p_hand`` (m)."""
        g = self.tips[finger]
        self.at(q)
        local = self.d.geom_xmat[g].reshape(3, 3).T @ (p_hand - self.d.geom_xpos[g])
        J = np.zeros((3, len(q)))
        for i in range(len(q)):
            pts = []
            for s in (1, -1):
                dq = np.array(q, float)
                dq[i] += s * h
                self.at(dq)
                pts.append(self.d.geom_xpos[g] + self.d.geom_xmat[g].reshape(3, 3) @ local)
            J[:, i] = (pts[0] - pts[1]) / (2 * h)
        return J
