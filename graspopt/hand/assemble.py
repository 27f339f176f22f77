"""From triangle solutions to placed hand configurations, vectorised over solutions and grasps.

:func:`graspopt.hand.solve_ik` and the planners' batch call
(:func:`graspopt.batch.score_grasps`) share this step: for every joint
solution of every (grasp, labelling) triangle, the rigid palm placement
(proper, else mirrored), the contact angles, the pin range, the clearance
against the object and the fingertips' mutual clearance, and the torque per
newton of squeeze, in one compiled loop over the whole set of solutions
(:mod:`._place_jit`; the clearance against the object vectorised), then
the same filters and ranking as the one-solution-at-a-time construction
this replaced.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._place_jit import place_core
from .mdh import MDH
from .triangle import TriangleSolutions

__all__ = ["PlacedSolutions", "place_solutions"]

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
    fits, pose, res, Rm, alpha, clear, tpn_all = place_core(
        np.ascontiguousarray(c), np.ascontiguousarray(Q),
        np.ascontiguousarray(normals[gi[:, None], lab]), np.array(th, order="C"),
        hand.beta, np.array(hand.axes), float(hand.tip_radius), 1e-7 * lf)
    mirrored = fits == 1
    ok = (fits == 0) | (mirrored & allow_mirror)
    in_range = hand.in_range(th) if len(th) else np.zeros(0, bool)
    if not keep_out_of_range:
        ok &= in_range
    if obj is not None and len(th):  # the object clearance of the rows still kept only
        r = np.flatnonzero(ok)
        clear[r] = np.minimum(_object_clearance(hand, c[r], Rm[r], pose[r, :2], obj,
                                                object_height), clear[r])
    if not keep_colliding:
        ok &= ~(clear < -1e-7 * lf)
    k = np.flatnonzero(ok)
    tpn = tpn_all[k]
    adv = np.max(np.abs(tpn), axis=1) if k.size else np.zeros(0)
    order = np.lexsort((adv, gi[k]))  # by grasp, then advantage (stable: solver order)
    k, tpn, adv = k[order], tpn[order], adv[order]
    return PlacedSolutions(gi[k], lab[k], th[k], alpha[k], pose[k], mirrored[k], in_range[k],
                           S.double[k], S.continuum[S.triangle[k]], res[k], clear[k], tpn, adv)
