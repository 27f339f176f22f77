"""All inverse-kinematics solutions of the MDH for a three-contact grasp.

The targets are the fingertip centres: each contact pushed out of the
object by the fingertip radius, ``P_k = p_k - r_t n_k`` (``n_k`` inward).
Only the triangle's side lengths matter to the joints
(:mod:`graspopt.hand.triangle`); the palm pose then places the fingertips
on the targets by a rigid motion of the grasp plane.

Labellings: finger ``i`` takes contact ``sigma(i)``. ``"cyclic"`` tries the
three cyclic permutations and keeps the solutions placed by a proper
rotation (palm on its nominal side of the grasp plane); ``"all"`` tries all
six permutations and also keeps solutions that need the mirrored hand
(palm on the other side: a reflection), flagged ``mirrored``. The thesis
counts up to 8 solutions per labelling, 24 or 48 in all.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ..contacts import Grasp
from ..errors import InvalidInputError
from ..geometry import Object2D
from .clearance import self_collision_clearance
from .mdh import MDH
from .triangle import solve_triangles

__all__ = ["IKSolution", "solve_ik", "fingertip_targets", "LABELINGS"]

CYCLIC = ((0, 1, 2), (1, 2, 0), (2, 0, 1))
LABELINGS = {"cyclic": CYCLIC, "all": tuple(itertools.permutations(range(3)))}
_M = np.diag([1.0, -1.0])


@dataclass(frozen=True, eq=False)
class IKSolution:
    """One hand configuration realising a grasp.

    Attributes
    ----------
    theta : ndarray, shape (3,)
        Joint angles (rad), in [0, 2 pi).
    alpha : ndarray, shape (3,)
        Contact angles on the fingertips (rad), in (-pi, pi].
    labeling : tuple of int
        ``labeling[i]`` is the contact finger ``i`` takes.
    palm_pose : ndarray, shape (3,)
        ``(x, y, phi)`` (m, m, rad): the palm frame in the object frame,
        ``p_obj = R(phi) (M p_palm) + (x, y)`` with ``M`` the reflection
        ``diag(1, -1)`` when ``mirrored`` and the identity otherwise.
    mirrored : bool
        The palm is on the other side of the grasp plane.
    in_range : bool
        Every joint is inside its range (not behind the index pin).
    double : bool
        Found as a double root (a tangency: degenerate, sensitive).
    continuum : bool
        A representative of a continuum of solutions (equilateral triangle of
        side sqrt(3) crank lengths, or coincident fingertips).
    residual : float
        Largest fingertip-centre placement error (m).
    clearance : float
        Smallest clearance of the fingers' footprints to the object and of
        the fingertips to each other (m); 0 for fingertips touching at their
        contacts, negative when a link passes through the object or two
        fingertips overlap (such solutions are dropped unless asked for).
    torque_per_newton : ndarray, shape (3,)
        Joint torque per newton of pure squeeze at each contact (N m / N).
    """

    theta: np.ndarray
    alpha: np.ndarray
    labeling: tuple[int, int, int]
    palm_pose: np.ndarray
    mirrored: bool
    in_range: bool
    double: bool
    continuum: bool
    residual: float
    clearance: float
    torque_per_newton: np.ndarray

    @property
    def advantage(self) -> float:
        """Ranking measure: largest |joint torque| per newton of squeeze (N m / N); lower
        is better."""
        return float(np.max(np.abs(self.torque_per_newton)))

    @property
    def rotation(self) -> np.ndarray:
        """The 2x2 map of palm-frame directions to the object frame, ``R(phi) M``."""
        c, s = np.cos(self.palm_pose[2]), np.sin(self.palm_pose[2])
        R = np.array([[c, -s], [s, c]])
        return R @ _M if self.mirrored else R

    def palm_to_object(self, pts: object) -> np.ndarray:
        """Map palm-frame points ``(..., 2)`` to the object frame (m)."""
        return np.asarray(pts, dtype=float) @ self.rotation.T + self.palm_pose[:2]

    def object_to_palm(self, pts: object) -> np.ndarray:
        """Map object-frame points ``(..., 2)`` to the palm frame (m)."""
        return (np.asarray(pts, dtype=float) - self.palm_pose[:2]) @ self.rotation


def fingertip_targets(hand: MDH, grasp: Grasp) -> np.ndarray:
    """Contacts pushed out by the fingertip radius: ``p_k - r_t n_k`` (m), shape (3, 2)."""
    return grasp.points - hand.tip_radius * grasp.normals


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
    return float(self_collision_clearance(hand, theta))


def _clearance(hand: MDH, sol_theta, pose_R, pose_t, obj: Object2D,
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


def solve_ik(hand: MDH, grasp: Grasp, labelings: str | tuple = "cyclic", obj: object = None,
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
        from ..geometry import as_object

        obj = as_object(obj)
    P = fingertip_targets(hand, grasp)
    lf = hand.crank_length
    rho = hand.axis_radius / lf
    Ls = []
    for sg in perms:
        Q = P[list(sg)]
        Ls.append([np.hypot(*(Q[0] - Q[1])), np.hypot(*(Q[1] - Q[2])), np.hypot(*(Q[2] - Q[0]))])
    S = solve_triangles(np.array(Ls) / lf, rho=rho)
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
