"""From triangle solutions to placed hand configurations, vectorised over solutions and grasps.

:func:`graspopt.hand.solve_ik` and the planners' batch call
(:func:`graspopt.batch.score_grasps`) share this step: for every joint
solution of every (grasp, labelling) triangle, the rigid palm placement
(proper, else mirrored), the contact angles, the pin range, the clearance
against the object and the fingertips' mutual clearance, and the torque per
newton of squeeze, all as array operations over the whole set of solutions
(no Python loop per solution), then the same filters and ranking as the
one-solution-at-a-time construction this replaced.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mdh import MDH
from .triangle import TriangleSolutions

__all__ = ["PlacedSolutions", "place_solutions"]

_M = np.diag([1.0, -1.0])


@dataclass(frozen=True, eq=False)
class PlacedSolutions:
    """Kept solutions of a batch of grasps, in ranking order within each grasp.

    Attributes (``S`` kept solutions)
    ----------
    grasp : ndarray of int, shape (S,)
        Index of the grasp each solution realises (grouped, ascending).
    labeling : ndarray of int, shape (S, 3)
        ``labeling[s, i]`` is the contact finger ``i`` takes.
    theta, alpha : ndarray, shape (S, 3)
        Joint and contact angles (rad).
    pose : ndarray, shape (S, 3)
        Palm pose ``(x, y, phi)`` (m, m, rad).
    mirrored, in_range, double, continuum : ndarray of bool, shape (S,)
    residual, clearance : ndarray, shape (S,)
        Placement error and clearance (m).
    torque_per_newton : ndarray, shape (S, 3)
        N m / N.
    advantage : ndarray, shape (S,)
        ``max |torque_per_newton|`` (N m / N): the ranking key.
    """

    grasp: np.ndarray
    labeling: np.ndarray
    theta: np.ndarray
    alpha: np.ndarray
    pose: np.ndarray
    mirrored: np.ndarray
    in_range: np.ndarray
    double: np.ndarray
    continuum: np.ndarray
    residual: np.ndarray
    clearance: np.ndarray
    torque_per_newton: np.ndarray
    advantage: np.ndarray


def _fit(c: np.ndarray, Q: np.ndarray):
    """Rigid placements of palm points c (S, 3, 2) onto Q (S, 3, 2): pose, residual, R."""
    a = c - c.mean(axis=1, keepdims=True)
    qm = Q.mean(axis=1)
    b = Q - qm[:, None]
    H = np.einsum("ski,skj->sij", a, b)
    phi = np.arctan2(H[:, 0, 1] - H[:, 1, 0], H[:, 0, 0] + H[:, 1, 1])
    cs, sn = np.cos(phi), np.sin(phi)
    R = np.empty((len(phi), 2, 2))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1] = cs, -sn, sn, cs
    t = qm - np.einsum("sij,sj->si", R, c.mean(axis=1))
    placed = np.einsum("ski,sji->skj", c, R) + t[:, None]
    res = np.max(np.linalg.norm(placed - Q, axis=-1), axis=1)
    return np.concatenate([t, phi[:, None]], axis=1), res, R


def _object_clearance(hand: MDH, c, Rm, t, obj, object_height: float) -> np.ndarray:
    """Smallest clearance of fingertip discs (and cranks, for tall objects) (m), (S,);
    ``c`` the fingertip centres (S, 3, 2) in the palm frame."""
    tips = np.einsum("ski,sji->skj", c, Rm) + t[:, None]
    clear = np.min(-obj.clearance(tips) - hand.tip_radius, axis=1)
    if object_height >= hand.tube_height:
        axes = np.einsum("ki,sji->skj", hand.axes, Rm) + t[:, None]
        s = np.linspace(0.0, 1.0, 65)[:, None]
        pts = axes[:, :, None] + s * (tips - axes)[:, :, None]  # (S, 3, 65, 2)
        clear = np.minimum(clear, np.min(-obj.clearance(pts), axis=(1, 2)) - hand.tube_radius)
    return clear


def place_solutions(hand: MDH, targets: np.ndarray, normals: np.ndarray, perms: tuple,
                    S: TriangleSolutions, allow_mirror: bool, obj=None,
                    object_height: float = 0.0, keep_out_of_range: bool = False,
                    keep_colliding: bool = False) -> PlacedSolutions:
    """Place, check and rank the triangle solutions of a batch of grasps.

    Parameters
    ----------
    hand : MDH
    targets, normals : ndarray, shape (G, 3, 2)
        Fingertip-centre targets (m) and inward contact normals per grasp.
    perms : tuple of permutations
        Labellings tried; triangle ``G_index * len(perms) + j`` is grasp
        ``G_index`` under ``perms[j]``.
    S : TriangleSolutions
        Joint solutions of those triangles.
    allow_mirror, obj, object_height, keep_out_of_range, keep_colliding
        As in :func:`graspopt.hand.solve_ik` (``obj`` an Object2D or None).
    """
    lf = hand.crank_length
    P = np.asarray(perms, dtype=np.intp)
    gi, pj = np.divmod(S.triangle, len(perms))
    lab = P[pj]  # (S, 3)
    Q = targets[gi[:, None], lab]  # (S, 3, 2)
    th = S.theta
    c = hand.fingertip_centers(th) if len(th) else np.zeros((0, 3, 2))
    n = len(th)
    pose01, res01, R01 = _fit(np.concatenate([c, c @ _M]), np.concatenate([Q, Q]))
    pose0, res0, R0 = pose01[:n], res01[:n], R01[:n]
    pose1, res1, R1 = pose01[n:], res01[n:], R01[n:]
    tol = 1e-7 * lf
    proper = res0 <= tol
    mirrored = ~proper & (res1 <= tol)
    ok = proper | (mirrored & allow_mirror)
    pose = np.where(proper[:, None], pose0, pose1)
    res = np.where(proper, res0, res1)
    Rm = np.where(proper[:, None, None], R0, R1 @ _M)
    n_palm = np.einsum("ski,sij->skj", normals[gi[:, None], lab], Rm)
    T = np.arctan2(-n_palm[..., 0], n_palm[..., 1])
    alpha = np.mod(T - hand.beta - th + np.pi, 2 * np.pi) - np.pi
    in_range = hand.in_range(th) if len(th) else np.zeros(0, bool)
    # MDH.self_clearance and MDH.torque_per_newton, on the centres computed once
    clear = np.linalg.norm(c - c[..., [1, 2, 0], :], axis=-1).min(axis=-1) - 2 * hand.tip_radius
    if obj is not None and len(th):
        clear = np.minimum(_object_clearance(hand, c, Rm, pose[:, :2], obj, object_height),
                           clear)
    if not keep_out_of_range:
        ok &= in_range
    if not keep_colliding:
        ok &= ~(clear < -1e-7 * lf)
    k = np.flatnonzero(ok)
    T = hand.beta + th[k] + alpha[k]
    n = np.stack([-np.sin(T), np.cos(T)], axis=-1)  # MDH.contact_normals
    d = (c[k] + hand.tip_radius * n) - hand.axes  # contact points about the joint axes
    tpn = (np.stack([-d[..., 1], d[..., 0]], axis=-1) * n).sum(axis=-1)  # J_i . n_i
    adv = np.max(np.abs(tpn), axis=1) if k.size else np.zeros(0)
    order = np.lexsort((adv, gi[k]))  # by grasp, then advantage (stable: solver order)
    k, tpn, adv = k[order], tpn[order], adv[order]
    return PlacedSolutions(gi[k], lab[k], th[k], alpha[k], pose[k], mirrored[k], in_range[k],
                           S.double[k], S.continuum[S.triangle[k]], res[k], clear[k], tpn, adv)
