"""What the hand-ramp diagnosis scripts share: one (hand, YCB mesh) pair routed.

``hand_ramp_diag.py`` and ``hand_ramp_checks.py`` start each pair the same way: the
hand's own mesh route (``go.grasp_mesh(mesh, hand=..., max_planes=3)``), the report's
fields for MuJoCo, the centre of mass and the shake's squeeze (``shake_torques``).
"""

from __future__ import annotations

from types import SimpleNamespace

import graspopt as go
from graspopt.sim.hand_mesh import hand_mesh_report_fields
from graspopt.sim.hand_servo import shake_torques
from graspopt.sim.shake import SHAKE_DEFAULTS, G


def route_pair(hand_name: str, mesh_name: str, title: str) -> SimpleNamespace | None:
    """Route ``hand_name`` on ``ycb:mesh_name``, printing the section's heading ``title``
    and opening its code block; None (the block closed) where the route grasps nothing.

    Returns the mesh ``m``, the report's ``hand``, ``placement``, ``grasp``, ``mass`` (kg)
    and ``torques`` (N m), the centre of mass ``com`` (m) and the shake's squeeze ``st``.
    """
    m = go.as_mesh(f"ycb:{mesh_name}")
    r = go.grasp_mesh(m, hand=hand_name, max_planes=3)
    print(f"## {title}\n\n```")
    if not r.success:
        print(f"not grasped: {r.message}\n```\n")
        return None
    f = hand_mesh_report_fields(r, m)
    com = m.center_mass(hull=not m.watertight)
    st = shake_torques(f["hand"], f["placement"], f["grasp"], f["mass"], com,
                       SHAKE_DEFAULTS["accel"], f["mass"] * G)
    return SimpleNamespace(m=m, hand=f["hand"], placement=f["placement"], grasp=f["grasp"],
                           mass=f["mass"], torques=f["torques"], com=com, st=st)
