"""Today's (pre-compiled) solve_ik, one solution at a time: the reference the vectorised
and compiled path is tested identical to. A frozen copy; do not import from the package."""

from __future__ import annotations

import numpy as np

from graspopt.errors import InvalidInputError
from graspopt.hand.ik import LABELINGS, IKSolution, fingertip_targets
from graspopt.hand.mdh import MDH
from graspopt.hand.triangle import solve_triangles

_M = np.diag([1.0, -1.0])


def _pose(c: np.ndarray, P: np.ndarray, mirrored: bool):
    """Rigid placement of palm points c (3, 2) onto P (3, 2): (x, y, phi), residual."""
    cc = c @ _M if mirrored else c
    a, b = cc - cc.mean(0), P - P.mean(0)
    H = a.T @ b
    phi = np.arctan2(H[0, 1] - H[1, 0], H[0, 0] + H[1, 1])
    R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    t = P.mean(0) - R @ cc.mean(0)
    res = float(np.max(np.linalg.norm(cc @ R.T + t - P, axis=1)))
    return np.array([t[0], t[1], phi]), res, R


def _self_clearance(hand: MDH, theta) -> float:
    """Smallest fingertip-to-fingertip distance minus 2 r_t (m)."""
    c = hand.fingertip_centers(theta)
    d = [np.linalg.norm(c[i] - c[j]) for i, j in ((0, 1), (1, 2), (2, 0))]
    return float(min(d) - 2 * hand.tip_radius)


def _clearance(hand: MDH, sol_theta, pose_R, pose_t, obj,
               object_height: float) -> float:
    """Smallest clearance of the fingers' footprints to the object (m).

    Fingertip spheres (their tubes stand inside the same footprint) at the
    grasp plane; the cranks, ``tube_height`` above it, only when the object
    reaches that high (``object_height >= tube_height``).
    """
    tips = hand.fingertip_centers(sol_theta) @ pose_R.T + pose_t  # object frame
    # a fingertip touches the object from outside: disc clearance = -(signed distance) - r_t
    clear = float(np.min(-obj.clearance(tips) - hand.tip_radius))
    clear = min(clear, _self_clearance(hand, sol_theta))
    if object_height >= hand.tube_height:
        axes = hand.axes @ pose_R.T + pose_t
        s = np.linspace(0.0, 1.0, 65)[:, None]
        for i in range(3):
            pts = axes[i] + s * (tips[i] - axes[i])
            clear = min(clear, float(np.min(-obj.clearance(pts))) - hand.tube_radius)
    return clear


def solve_ik_reference(hand: MDH, grasp, labelings: str | tuple = "cyclic", obj: object = None,
             object_height: float = 0.0, keep_out_of_range: bool = False,
             keep_colliding: bool = False) -> list[IKSolution]:
    """Every hand configuration that places the fingertips on a 3-contact grasp.

    Parameters
    ----------
    hand : MDH
        The hand.
    grasp : Grasp
        Three contacts (points in m, inward normals).
    labelings : {"cyclic", "all"} or sequence of permutations
        Which finger-to-contact assignments to try (see the module docstring).
    obj : Object2D or anything :func:`graspopt.as_object` takes, optional
        The object's cross-section, for the clearance check of the fingers
        (fingertip spheres and tubes as footprints in the grasp plane).
    object_height : float
        How far the object extends from the grasp plane towards the palm
        (m); when it reaches the cranks (``hand.tube_height``) their
        footprints are checked too.
    keep_out_of_range, keep_colliding : bool
        Keep solutions behind the index pin, or whose links hit the object
        (marked by ``in_range`` and ``clearance``).

    Returns
    -------
    list of IKSolution
        Ranked by :attr:`IKSolution.advantage` (smallest torque per newton of
        squeeze first).
    """
    if grasp.k != 3:
        raise InvalidInputError(f"the MDH has three fingers; the grasp has {grasp.k} contacts")
    if isinstance(labelings, str):
        if labelings not in LABELINGS:
            raise InvalidInputError(f"labelings must be one of {sorted(LABELINGS)} or a list of "
                                    f"permutations, got {labelings!r}")
        perms = LABELINGS[labelings]
        allow_mirror = labelings == "all"
    else:
        perms = tuple(tuple(int(i) for i in p) for p in labelings)
        if any(sorted(p) != [0, 1, 2] for p in perms):
            raise InvalidInputError(f"each labeling must be a permutation of (0, 1, 2): {perms}")
        allow_mirror = True
    if obj is not None:
        from graspopt.geometry import as_object

        obj = as_object(obj)
    P = fingertip_targets(hand, grasp)
    lf = hand.crank_length
    rho = hand.axis_radius / lf
    Ls = []
    for sg in perms:
        Q = P[list(sg)]
        Ls.append([np.hypot(*(Q[0] - Q[1])), np.hypot(*(Q[1] - Q[2])), np.hypot(*(Q[2] - Q[0]))])
    S = solve_triangles(np.array(Ls) / lf, rho=rho, compiled=False)
    out: list[IKSolution] = []
    for j, th, dbl in zip(S.triangle, S.theta, S.double, strict=True):
        sg = perms[j]
        Q = P[list(sg)]
        c = hand.fingertip_centers(th)
        for mirrored in (False, True):
            pose, res, R = _pose(c, Q, mirrored)
            if res <= 1e-7 * lf:
                break
        else:
            continue
        if mirrored and not allow_mirror:
            continue
        Rm = R @ _M if mirrored else R
        n_palm = grasp.normals[list(sg)] @ Rm  # object-frame normal -> palm frame
        T = np.arctan2(-n_palm[:, 0], n_palm[:, 1])
        alpha = np.mod(T - hand.beta - th + np.pi, 2 * np.pi) - np.pi
        in_range = bool(hand.in_range(th))
        clear = (_clearance(hand, th, Rm, pose[:2], obj, object_height) if obj is not None
                 else _self_clearance(hand, th))
        if not keep_out_of_range and not in_range:
            continue
        if not keep_colliding and clear < -1e-7 * lf:
            continue
        tpn = hand.torque_per_newton(th, alpha)
        out.append(IKSolution(th, alpha, tuple(sg), pose, mirrored, in_range, bool(dbl),
                              bool(S.continuum[j]), res, clear, tpn))
    out.sort(key=lambda s: s.advantage)
    return out
