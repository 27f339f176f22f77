"""The per-solution arithmetic of :mod:`.assemble`, compiled (numba, cached on disk).

For each joint solution: the rigid fit of the palm-frame fingertip centres
onto the targets, proper and mirrored (2-D Kabsch: ``phi = atan2(H01 - H10,
H00 + H11)``), the placement residual, the contact angles from the normals
in the palm frame, the fingertips' mutual clearance and the joint torque per
newton of squeeze (``J_i . n_i``, ``J_i = rot90(r_i - b_i)``). numpy pays its
per-call overhead on each of some sixty small array operations; here it is
one loop.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .._libm import atan2

__all__ = ["place_core"]


@njit(cache=True, nogil=True)
def _fit(c, Q, mirror):
    """(x, y, phi), residual and R (2x2) placing c (3, 2) (mirrored: (x, -y)) onto Q.

    The centres in scalars, not two arrays per call; their means summed as numba's
    ``mean`` sums (from 0.0, in order: the same numbers)."""
    cx0, cx1, cx2 = c[0, 0], c[1, 0], c[2, 0]
    sy = -1.0 if mirror else 1.0
    cy0, cy1, cy2 = sy * c[0, 1], sy * c[1, 1], sy * c[2, 1]
    cx = (cx0, cx1, cx2)
    cy = (cy0, cy1, cy2)
    cmx = (((0.0 + cx0) + cx1) + cx2) / 3
    cmy = (((0.0 + cy0) + cy1) + cy2) / 3
    qmx = (Q[0, 0] + Q[1, 0] + Q[2, 0]) / 3.0
    qmy = (Q[0, 1] + Q[1, 1] + Q[2, 1]) / 3.0
    h00 = h01 = h10 = h11 = 0.0
    for k in range(3):
        ax, ay = cx[k] - cmx, cy[k] - cmy
        bx, by = Q[k, 0] - qmx, Q[k, 1] - qmy
        h00 += ax * bx
        h01 += ax * by
        h10 += ay * bx
        h11 += ay * by
    phi = atan2(h01 - h10, h00 + h11)
    cs, sn = np.cos(phi), np.sin(phi)
    tx = qmx - (cs * cmx - sn * cmy)
    ty = qmy - (sn * cmx + cs * cmy)
    res = 0.0
    for k in range(3):
        px = cs * cx[k] - sn * cy[k] + tx - Q[k, 0]
        py = sn * cx[k] + cs * cy[k] + ty - Q[k, 1]
        res = max(res, np.sqrt(px * px + py * py))
    return tx, ty, phi, res, cs, sn


@njit(cache=True, nogil=True)
def place_core(c, Q, N, th, beta, axes, tip_radius, tol):
    """Placement of S solutions.

    Parameters
    ----------
    c : (S, 3, 2) fingertip centres in the palm frame (m)
    Q, N : (S, 3, 2) targets and inward normals in the object frame, in finger order
    th : (S, 3) joint angles (rad); beta (3,); axes (3, 2) (m)
    tip_radius, tol : float (m)

    Returns
    -------
    fits : (S,) int8, 0 proper, 1 mirrored, -1 no rigid placement within ``tol``
    pose : (S, 3); residual : (S,); Rm : (S, 2, 2) the palm-to-object map
    alpha : (S, 3); self_clear : (S,); tpn : (S, 3)
    """
    S = c.shape[0]
    fits = np.full(S, -1, dtype=np.int8)
    pose = np.zeros((S, 3))
    resid = np.zeros(S)
    Rm = np.zeros((S, 2, 2))
    alpha = np.zeros((S, 3))
    clear = np.zeros(S)
    tpn = np.zeros((S, 3))
    plain = S < 0  # False as a run-time value: one compiled _fit, not one per literal
    for s in range(S):
        tx, ty, phi, res, cs, sn = _fit(c[s], Q[s], plain)
        if res <= tol:
            fits[s] = 0
            Rm[s, 0, 0], Rm[s, 0, 1], Rm[s, 1, 0], Rm[s, 1, 1] = cs, -sn, sn, cs
        else:
            tx, ty, phi, res, cs, sn = _fit(c[s], Q[s], not plain)
            if res <= tol:
                fits[s] = 1
            Rm[s, 0, 0], Rm[s, 0, 1], Rm[s, 1, 0], Rm[s, 1, 1] = cs, sn, sn, -cs  # R M
        pose[s, 0], pose[s, 1], pose[s, 2] = tx, ty, phi
        resid[s] = res
        best = np.inf
        for i in range(3):
            j = (i + 1) % 3
            dx, dy = c[s, i, 0] - c[s, j, 0], c[s, i, 1] - c[s, j, 1]
            best = min(best, np.sqrt(dx * dx + dy * dy))
        clear[s] = best - 2 * tip_radius
        for i in range(3):
            npx = N[s, i, 0] * Rm[s, 0, 0] + N[s, i, 1] * Rm[s, 1, 0]
            npy = N[s, i, 0] * Rm[s, 0, 1] + N[s, i, 1] * Rm[s, 1, 1]
            T = atan2(-npx, npy)
            a = np.mod(T - beta[i] - th[s, i] + np.pi, 2 * np.pi) - np.pi
            alpha[s, i] = a
            T2 = beta[i] + th[s, i] + a
            nx, ny = -np.sin(T2), np.cos(T2)
            dx = c[s, i, 0] + tip_radius * nx - axes[i, 0]
            dy = c[s, i, 1] + tip_radius * ny - axes[i, 1]
            tpn[s, i] = -dy * nx + dx * ny
    return fits, pose, resid, Rm, alpha, clear, tpn
