"""Contact placement for any hand: joint angles and a palm pose that put the fingertips on
target contacts (:func:`place_contacts`).

Targets are contact points ``p_j`` (m, object frame) with inward normals ``n_j`` (the
direction finger ``f_j`` pushes); the fingertip sphere of radius ``r`` touches ``p_j``
when its centre is at ``c_j = p_j - r n_j``. The unknowns are the joints ``q`` and, unless
``palm=`` fixes it, the palm pose ``(R, t)``: the hand frame in the object frame, a point
``x`` of the hand frame is ``R x + t`` in the object frame.

**The method** (graspopt's, on the hand's own Jacobians; for an MJCF hand MuJoCo's
``mj_jac``): damped least squares (Levenberg-Marquardt) on the residual
``e = R c_f(q) + t - c`` ``(3 k,)``, whose Jacobian is ``[R J_c(q) | -[R c_f]_x | I]``
(``J_c`` the fingertip centres' Jacobian; a palm rotation ``exp([w]_x) R`` about the
object origin), with the step ``(A^T A + lambda^2 I) dx = -A^T e`` (``lambda`` halved after
a step that lowers ``|e|``, quadrupled after one that does not) and the joints projected
onto their ranges after every step (a joint at a limit that the gradient pushes
outwards is held there for the step: the projected method's active set). Each of
``seeds`` starts (the range's middle, then uniform draws in the ranges; unlimited joints
in ``[-pi, pi]``) begins with the palm pose that best fits the fingertips there to the
targets (Kabsch). A placed hand whose fingers overlap is then moved along the null space
of its fingertip task (the self-clearance's gradient by central differences, projected
with ``I - A^+ A``, the fingertips restored after each step) until it is
:data:`CLEAR_MARGIN` clear, for at most :data:`CLEAR_ROUNDS` rounds (a hand with no
redundancy cannot move). Every distinct end state is reported as a :class:`Placement`,
reachable ones first (by residual); each says why it is not reachable: the residual (m)
above :data:`PLACE_TOL`, the joints at a limit, a self-collision left (``self_clearance
<= TOUCH_TOL``). Contact between the hand and the object is not checked here (the object is not
given).

The MDH keeps its exact inverse kinematics: for the :class:`~graspopt.hand.MDH` and a
planar :class:`~graspopt.contacts.Grasp`, :func:`place_contacts` returns every
:func:`~graspopt.hand.solve_ik` solution as a :class:`Placement`. (With a fixed palm or
3-D targets it takes the general method, whose free 6-D palm search is no match for the
exact IK on the planar MDH.)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import as_array, as_count, as_scalar, as_solver
from ..contacts import Grasp
from ..errors import InvalidInputError
from ..solvers import Cones, ConicProblem, solve
from .ik import solve_ik
from .mdh import MDH
from .protocol import Hand

__all__ = ["Placement", "place_contacts", "clear_placement", "place_sliding", "PLACE_TOL",
           "LIMIT_TOL", "DISTINCT_TOL", "TOUCH_TOL", "CLEAR_MARGIN", "CLEAR_ROUNDS",
           "SLIDE_STEP", "STEER_STEP"]

#: Largest distance (m) between a fingertip centre and its target for a reachable placement.
PLACE_TOL = 1e-6
#: Fingers closer than this (m) touch: a self-collision.
TOUCH_TOL = 1e-6
#: A joint within this (rad; m for slides) of a limit is "at its limit".
LIMIT_TOL = 1e-7
#: A placement in self-collision is pushed along its task's null space until its
#: self-clearance is this (m), for at most CLEAR_ROUNDS rounds.
CLEAR_MARGIN = 1e-3
CLEAR_ROUNDS = 10
#: Two end states are the same solution when no joint differs by more than this (rad) and
#: the palm by no more than this (m, rad).
DISTINCT_TOL = 1e-4
#: Central-difference step (m) of a sliding target's derivative (:func:`place_sliding`).
SLIDE_STEP = 1e-5
#: The first trust region of :func:`clear_placement`'s steps (the largest move of any
#: unknown along the null space's orthonormal basis: rad for joints and the palm's
#: rotation, m for its translation); doubled after an accepted step, up to four times
#: this, halved after a refused one, down to a 64th.
STEER_STEP = 2e-2
#: The grid (m) the targets' coordinates in their own frame are rounded to
#: (:func:`_local_frame`): a turned or moved copy of the targets gives the same start,
#: the same steps and the same end states, bit for bit (1 nm, far inside
#: :data:`PLACE_TOL`).
LOCAL_QUANTUM = 1e-9


@dataclass(frozen=True, eq=False)
class Placement:
    """One hand configuration placed on target contacts.

    Attributes
    ----------
    q : ndarray (n_joints,)
        Joint positions (rad; m for slides).
    rotation : ndarray (3, 3)
        The palm's rotation ``R`` (hand frame to object frame).
    translation : ndarray (3,)
        The palm's translation ``t`` (m): hand-frame points ``x`` are ``R x + t``.
    fingers : tuple of int
        ``fingers[j]`` is the finger on contact ``j``.
    residual : float
        Largest distance between a fingertip centre and its target (m).
    at_limit : tuple of int
        The joints within :data:`LIMIT_TOL` of a limit.
    self_clearance : float
        The hand's self-clearance at ``q`` (m; ``nan`` where not modelled).
    reachable : bool
        ``residual <= PLACE_TOL`` and no self-collision (``self_clearance > TOUCH_TOL``).
    reason : str
        Why not reachable (empty when reachable).
    info : dict
        ``seed``, ``iterations`` (or ``ik``: the MDH's IKSolution).
    """

    q: np.ndarray
    rotation: np.ndarray
    translation: np.ndarray
    fingers: tuple
    residual: float
    at_limit: tuple
    self_clearance: float
    reachable: bool
    reason: str
    info: dict = field(default_factory=dict)

    def to_object(self, x: object) -> np.ndarray:
        """Hand-frame points ``(..., 3)`` (m) in the object frame."""
        return np.asarray(x, dtype=float) @ self.rotation.T + self.translation


def _skew(v: np.ndarray) -> np.ndarray:
    """``[v]_x`` of each row ``(k, 3)``: ``(k, 3, 3)``."""
    K = np.zeros((len(v), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = v[:, 2], -v[:, 1], v[:, 0]
    return K


def _rodrigues(w: np.ndarray) -> np.ndarray:
    a = float(np.linalg.norm(w))
    K = _skew(w[None])[0]
    if a < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + np.sin(a) / a * K + (1 - np.cos(a)) / a ** 2 * K @ K


def _kabsch(src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rotation and translation that best map ``src`` (k, 3) onto ``dst``."""
    cs, cd = src.mean(axis=0), dst.mean(axis=0)
    U, _, Vt = np.linalg.svd((src - cs).T @ (dst - cd))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0])
    R = Vt.T @ D @ U.T
    return R, cd - R @ cs


def _targets(hand: Hand, contacts: object, fingers: object) -> tuple[np.ndarray, tuple]:
    """Fingertip-centre targets ``(k, 3)`` (m) and the finger of each contact."""
    if isinstance(contacts, Grasp):
        pts = np.c_[contacts.points, np.zeros(contacts.k)]
        nrm = np.c_[contacts.normals, np.zeros(contacts.k)]
    else:
        try:
            pts, nrm = contacts
        except (TypeError, ValueError):
            raise InvalidInputError("contacts must be a Grasp or a pair (points (k, 3) m, "
                                    "inward normals (k, 3))") from None
        pts = as_array("contacts points (m)", pts)
        nrm = as_array("contacts normals", nrm)
    k = len(pts)
    if pts.shape != (k, 3) or nrm.shape != (k, 3) or k == 0:
        raise InvalidInputError(f"contacts: points and normals must both have shape (k, 3), "
                                f"got {pts.shape} and {nrm.shape}")
    norm = np.linalg.norm(nrm, axis=1)
    if not np.all(norm > 0):
        raise InvalidInputError("contacts: every normal must be nonzero")
    if k > hand.n_fingers:
        raise InvalidInputError(f"{k} contacts for a hand of {hand.n_fingers} fingers")
    fi = tuple(range(k)) if fingers is None else tuple(
        as_count("fingers", f, 0, hand.n_fingers - 1) for f in fingers)
    if len(fi) != k or len(set(fi)) != k:
        raise InvalidInputError(f"fingers must name {k} distinct fingers (one per contact), "
                                f"got {fingers!r}")
    r = np.asarray(hand.tip_radii, dtype=float)[list(fi)]
    return pts - r[:, None] * (nrm / norm[:, None]), fi


def _box(hand: Hand) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    return np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)


def _damped_step(H: np.ndarray, g: np.ndarray, free: np.ndarray, lam: float) -> np.ndarray:
    """The damped Gauss-Newton step ``-(H_ff + lam^2 I)^-1 g_f`` over the ``free``
    unknowns (boolean mask), zero on the others (held at their bounds)."""
    dx = np.zeros(len(g))
    Hf = H[np.ix_(free, free)]
    dx[free] = -np.linalg.solve(Hf + lam ** 2 * np.eye(len(Hf)), g[free])
    return dx


def _task_jacobian(hand: Hand, fi: tuple, q: np.ndarray, R: np.ndarray, c: np.ndarray,
                   free_palm: bool) -> np.ndarray:
    """``d e / d (q, w, t)`` ``(3 k, n [+ 6])`` of the residual at fingertip centres ``c``."""
    k, n = len(fi), hand.n_joints
    Jq = hand.contact_jacobian(q, c, list(fi))  # (3k, n), hand frame
    A = np.einsum("ij,kjn->kin", R, Jq.reshape(k, 3, n)).reshape(3 * k, n)
    if free_palm:
        A = np.hstack([A, (-_skew(c @ R.T)).reshape(3 * k, 3), np.tile(np.eye(3), (k, 1))])
    return A


def _perturbed(q, R, t, dx, n, free_palm, lo, hi):
    """The placement ``(q, R, t)`` moved by ``dx`` over ``(q, w, t)`` (joints clipped)."""
    q2 = np.clip(q + dx[:n], lo, hi)
    if free_palm:
        return q2, _rodrigues(dx[n:n + 3]) @ R, t + dx[n + 3:]
    return q2, R, t


def _unclash(hand: Hand, target: np.ndarray, fi: tuple, q: np.ndarray, R: np.ndarray,
             t: np.ndarray, free_palm: bool, max_iter: int) -> tuple:
    """Raise a placed hand's self-clearance along the null space of its fingertip task
    (the clearance's gradient by central differences, projected with ``I - A^+ A``),
    restoring the fingertips after each step; at most :data:`CLEAR_ROUNDS` rounds."""
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    n, rounds = hand.n_joints, 0
    while rounds < CLEAR_ROUNDS:
        rounds += 1
        c0 = float(hand.self_clearance(q))
        if not c0 <= CLEAR_MARGIN:  # clear (or not modelled)
            break
        grad = np.zeros(n)
        for i in range(n):
            e = np.zeros(n)
            e[i] = 1e-5
            grad[i] = (hand.self_clearance(np.clip(q + e, lo, hi))
                       - hand.self_clearance(np.clip(q - e, lo, hi))) / 2e-5
        A = _task_jacobian(hand, fi, q, R, hand.fingertips(q)[list(fi)], free_palm)
        d = (np.eye(A.shape[1]) - np.linalg.pinv(A) @ A) @ np.r_[grad, np.zeros(A.shape[1] - n)]
        gain = float(grad @ d[:n])
        if not gain > 1e-12:
            break  # no motion that keeps the fingertips raises the clearance
        a = min((2 * CLEAR_MARGIN - c0) / gain, 0.1 / float(np.max(np.abs(d[:n]))))
        q = np.clip(q + a * d[:n], lo, hi)
        if free_palm:
            R, t = _rodrigues(a * d[n:n + 3]) @ R, t + a * d[n + 3:]
        q, R, t, _ = _solve(hand, target, fi, q, R, t, free_palm, max_iter)
    return q, R, t, rounds


def _steer_direction(G: np.ndarray, c: np.ndarray, delta: float, cap: float,
                     solver: str | None, B: np.ndarray | None = None,
                     room: np.ndarray | None = None) -> np.ndarray | None:
    """The trust-region step ``y`` ``(r,)`` of the max-min steering: the LP
    ``max s  s.t.  c_i + (G y)_i >= s,  s <= cap,  |y|_inf <= delta,  B y <= room`` over
    the clearances ``c`` ``(m,)`` (m) and their derivatives ``G`` ``(m, r)`` along the null
    space's basis (``B``, ``room``: hard limits on the step, e.g. the joints' distances to
    their range's ends; none by default); ``None`` when the LP has no solution."""
    m, r = G.shape
    B = np.zeros((0, r)) if B is None else np.asarray(B, dtype=float)
    room = np.zeros(0) if room is None else np.asarray(room, dtype=float)
    h = len(room)
    A = np.zeros((m + 1 + 2 * r + h, r + 1))
    A[:m, :r], A[:m, r] = -G, 1.0  # s - G_i y <= c_i
    A[m, r] = 1.0  # s <= cap
    A[m + 1:m + 1 + r, :r], A[m + 1 + r:m + 1 + 2 * r, :r] = np.eye(r), -np.eye(r)
    A[m + 1 + 2 * r:, :r] = B
    b = np.r_[c, cap, np.full(2 * r, delta), room]
    q = np.zeros(r + 1)
    q[r] = -1.0
    res = solve(ConicProblem(q, A, b, Cones(nonneg=len(b)), name="steer"), solver=solver)
    return None if res.x is None else np.asarray(res.x[:r], dtype=float)


# size: one trust-region loop (gradient, LP step, re-placement, accept or shrink), kept
# together so the iteration reads as the docstring states it
def _clear(hand: Hand, target: np.ndarray, fi: tuple, q: np.ndarray, R: np.ndarray,
           t: np.ndarray, free_palm: bool, max_iter: int, clearance,
           margin: float = CLEAR_MARGIN, rounds: int = CLEAR_ROUNDS,
           solver: str | None = None) -> tuple:
    """Raise a placed hand's clearances along the null space of its fingertip task, the
    fingertips restored after each step: ``clearance(q, R, t)`` (m) is one value or
    several (e.g. one per link), and their least is raised to ``margin``, for at most
    ``rounds`` gradients (forward differences along the space's basis, over the joints
    and, with a free palm, its pose). Each step is the trust-region LP of
    :func:`_steer_direction` (every clearance's linear model at least the raised least:
    a max-min, so the step does not trade one link for another; the joints' linear model
    within their ranges, so no step is bent by clipping a joint); a step whose re-placed
    end state does not raise the least clearance, or leaves a fingertip off its target,
    is refused and the region halved, an accepted one doubles it (from
    :data:`STEER_STEP`). The best end state is the one returned."""
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    n, done, delta = hand.n_joints, 0, STEER_STEP
    c = np.atleast_1d(np.asarray(clearance(q, R, t), dtype=float))
    G = None
    while done < rounds and not np.min(c) > margin and delta >= STEER_STEP / 64:
        if G is None:  # the gradient at the current state
            done += 1
            A = _task_jacobian(hand, fi, q, R, hand.fingertips(q)[list(fi)], free_palm)
            _, sv, Vt = np.linalg.svd(A)
            N = Vt[int(np.sum(sv > 1e-9 * sv[0])):].T  # the task's null space, (nx, r)
            if N.shape[1] == 0:
                break  # no redundancy: nothing moves with the fingertips kept
            with np.errstate(invalid="ignore"):  # inf - inf: a clearance that never binds
                G = np.column_stack([
                    (np.atleast_1d(np.asarray(clearance(*_perturbed(
                        q, R, t, 1e-5 * b, n, free_palm, lo, hi)), dtype=float)) - c) / 1e-5
                    for b in N.T])
        fin = np.isfinite(c)  # an infinite clearance (nothing to clear) never binds
        # the joints stay in their ranges to first order (issue 29: without these rows a
        # step pushing a joint at its limit outwards was clipped, its end state not the
        # LP's, refused, and the region halved until the steering stopped)
        lim = np.r_[hi - q, q - lo]
        keep = np.isfinite(lim)
        B = np.r_[N[:n], -N[:n]][keep]
        y = _steer_direction(np.nan_to_num(G[fin]), c[fin], delta, 2 * margin, solver,
                             B, np.maximum(lim[keep], 0.0))
        if y is None or not np.max(np.abs(y)) > 0:
            break  # no motion that keeps the fingertips raises the clearance
        q2, R2, t2 = _perturbed(q, R, t, N @ y, n, free_palm, lo, hi)
        q2, R2, t2, _ = _solve(hand, target, fi, q2, R2, t2, free_palm, max_iter)
        c2 = np.atleast_1d(np.asarray(clearance(q2, R2, t2), dtype=float))
        tips = hand.fingertips(q2)[list(fi)] @ R2.T + t2
        if np.min(c2) > np.min(c) and \
                np.max(np.linalg.norm(tips - target, axis=1)) <= PLACE_TOL:
            q, R, t, c, G, delta = q2, R2, t2, c2, None, min(2 * delta, 4 * STEER_STEP)
        else:
            delta /= 2
    return q, R, t, done


def clear_placement(hand: Hand, placement: Placement, contacts: object, clearance,
                    margin: float = CLEAR_MARGIN, rounds: int = CLEAR_ROUNDS,
                    max_iter: int = 200, solver: str | None = None) -> Placement:
    """``placement`` moved along the null space of its fingertip task (the joints and the
    palm pose; the fingertips kept on ``contacts``, :func:`place_contacts`' targets) until
    ``clearance(placement)`` (m, e.g. the links' from an object: one value, or one per
    link, shape ``(m,)``, whose least is raised) is ``margin``, for at most ``rounds``
    gradients (a trust-region max-min ascent, :func:`_clear`; ``solver`` its LPs'). The
    clearest end state reached is returned.

    Returns
    -------
    Placement
        The end state (``info["clear_rounds"]``; its ``reachable`` and ``reason`` anew:
        the fingertips on the targets, no self-collision); ``placement`` unchanged when
        no motion raises the clearance.
    """
    target, fi = _targets(hand, contacts, placement.fingers)

    def c(q, R, t):
        return clearance(Placement(q, R, t, fi, 0.0, (), float("nan"), True, ""))

    q, R, t, done = _clear(hand, target, fi, np.asarray(placement.q, dtype=float),
                            placement.rotation, placement.translation, True,
                            as_count("max_iter", max_iter, 1), c,
                            as_scalar("margin (m)", margin), as_count("rounds", rounds, 1),
                            as_solver("solver", solver, "lp"))
    return _placement(hand, target, fi, q, R, t, {**placement.info, "clear_rounds": done})


# One LM loop: each branch is one of the method's cases (free or fixed palm, accepted or
# rejected step), kept together so the iteration reads as written in the module docstring.
def _solve(hand: Hand, target: np.ndarray, fi: tuple, q: np.ndarray, R: np.ndarray,
           t: np.ndarray, free_palm: bool, max_iter: int) -> tuple:
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    n = hand.n_joints

    def err(q, R, t):
        c = hand.fingertips(q)[list(fi)]
        return (c @ R.T + t - target).ravel(), c

    e, c = err(q, R, t)
    lam, it = 1e-2, 0
    while it < max_iter:
        it += 1
        if np.max(np.abs(e)) < 1e-12:
            break
        A = _task_jacobian(hand, fi, q, R, c, free_palm)
        H, g = A.T @ A, A.T @ e
        # joints at a limit that the descent direction pushes outwards stay there (the
        # projected method's active set): the step is solved for the other unknowns
        free = np.ones(len(g), dtype=bool)
        free[:n] = ~(((q <= lo + LIMIT_TOL) & (g[:n] > 0)) | ((q >= hi - LIMIT_TOL) & (g[:n] < 0)))
        dx = _damped_step(H, g, free, lam)
        q2 = np.clip(q + dx[:n], lo, hi)
        R2, t2 = (_rodrigues(dx[n:n + 3]) @ R, t + dx[n + 3:]) if free_palm else (R, t)
        e2, c2 = err(q2, R2, t2)
        if e2 @ e2 < e @ e:
            q, R, t, e, c = q2, R2, t2, e2, c2
            lam = max(lam / 2, 1e-4)  # a floor: a redundant palm (two contacts) stays solvable
            if np.max(np.abs(dx)) < 1e-14:
                break
        else:
            lam *= 4
            if lam > 1e6:
                break
    U, _, Vt = np.linalg.svd(R)  # re-orthonormalise the accumulated rotation
    return q, U @ Vt, t, it


def _placement(hand: Hand, target, fi, q, R, t, info) -> Placement:
    c = hand.fingertips(q)[list(fi)] @ R.T + t
    res = float(np.max(np.linalg.norm(c - target, axis=1)))
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    lim = tuple(int(i) for i in np.flatnonzero((q <= lo + LIMIT_TOL) | (q >= hi - LIMIT_TOL)))
    clear = float(hand.self_clearance(q))
    why = []
    if not res <= PLACE_TOL:
        why.append(f"unreachable: the fingertips stay {res * 1e3:.3g} mm from the targets"
                   + (f" with joints {list(lim)} at their limits" if lim else ""))
    if clear <= TOUCH_TOL:
        why.append(f"self-collision: the fingers touch or overlap (clearance {clear * 1e3:.3g} "
                   "mm)")
    return Placement(q, R, t, fi, res, lim, clear, not why, "; ".join(why), info)


def _mdh_placements(hand: MDH, grasp: Grasp, fingers: object) -> list[Placement]:
    """The MDH's exact IK as placements (every labelling unless ``fingers`` fixes one)."""
    labelings = "all" if fingers is None else (tuple(int(np.argsort(fingers)[i])
                                                    for i in range(3)),)
    out = []
    for s in solve_ik(hand, grasp, labelings=labelings, keep_out_of_range=True,
                      keep_colliding=True):
        R2 = s.rotation
        R = np.eye(3)
        R[:2, :2] = R2
        R[2, 2] = np.sign(np.linalg.det(R2))
        fi = tuple(int(np.flatnonzero(np.array(s.labeling) == j)[0]) for j in range(3))
        clear = float(hand.self_clearance(s.theta))
        why = [] if s.in_range else ["a joint is outside the index pin's range"]
        if clear <= 0:
            why.append(f"self-collision: the fingertips overlap (clearance {clear * 1e3:.3g} mm)")
        lo, hi = hand.joint_limits
        th = np.mod(s.theta, 2 * np.pi)
        lim = tuple(int(i) for i in np.flatnonzero((th <= lo + LIMIT_TOL) | (th >= hi - LIMIT_TOL)))
        out.append(Placement(np.asarray(s.theta, dtype=float), R, np.r_[s.palm_pose[:2], 0.0],
                             fi, float(s.residual), lim, clear, not why, "; ".join(why),
                             {"ik": s}))
    out.sort(key=lambda p: (not p.reachable, p.residual))
    return out


# size: every input form (MDH exact IK, planar Grasp, 3-D targets, palm given or free) here
def place_contacts(hand: Hand, contacts: object, palm: object = None, fingers: object = None,
                   seeds: int = 8, seed: int = 0, max_iter: int = 200,
                   palms: object = None) -> list[Placement]:
    """Joint angles (and a palm pose) that put the fingertips on target contacts.

    Parameters
    ----------
    hand : Hand
        Any hand (:func:`~graspopt.hand.load_hand`); the MDH with a planar ``Grasp``
        uses its exact IK (module docstring).
    contacts : Grasp or (points, normals)
        Target contact points ``(k, 3)`` (m, object frame) and the inward normals
        ``(k, 3)`` along which the fingers push (a planar ``Grasp`` is the plane
        ``z = 0``).
    palm : (rotation (3, 3), translation (3,)), optional
        A fixed palm pose (the hand frame in the object frame, m); default: free.
    fingers : sequence of int, optional
        The finger on each contact; default ``0 .. k - 1``.
    seeds : int
        Number of starts (>= 1).
    seed : int
        Seed of the random starts.
    max_iter : int
        Iterations per start.
    palms : sequence of (rotation (3, 3), translation (3,)), optional
        Starting palm poses (the palm free): one start per pose, the joints at the
        middle of their ranges, in place of ``seeds``' starts (e.g. approaches from
        several directions).

    Returns
    -------
    list of Placement
        Every distinct end state, reachable ones first (by residual); each with the
        reason it is not reachable.
    """
    if not isinstance(hand, Hand):
        raise InvalidInputError(f"hand must be a graspopt Hand (MDH or load_hand(...)), got "
                                f"{type(hand).__name__}")
    if isinstance(hand, MDH) and isinstance(contacts, Grasp) and palm is None:
        return _mdh_placements(hand, contacts, fingers)
    target, fi = _targets(hand, contacts, fingers)
    ns = as_count("seeds", seeds, 1)
    iters = as_count("max_iter", max_iter, 1)
    if palm is not None:
        try:
            R0, t0 = (as_array("palm rotation", palm[0], (3, 3)),
                      as_array("palm translation (m)", palm[1], (3,)))
        except (TypeError, IndexError):
            raise InvalidInputError("palm must be (rotation (3, 3), translation (3,))") from None
        if not np.allclose(R0.T @ R0, np.eye(3), atol=1e-9) or np.linalg.det(R0) <= 0:
            raise InvalidInputError("palm rotation must be a proper rotation matrix")
    lo, hi = _box(hand)
    rng = np.random.default_rng(as_count("seed", seed, 0))
    if palms is not None and palm is not None:
        raise InvalidInputError("give palm (a fixed pose) or palms (starting poses), not both")
    starts = None if palms is None else [
        (as_array("palms rotation", a, (3, 3)), as_array("palms translation (m)", b, (3,)))
        for a, b in palms]
    # solved in the targets' own frame (:func:`_local_frame`), turned back at the end
    o, F = _local_frame(target)
    tgt = np.round(((target - o) @ F) / LOCAL_QUANTUM) * LOCAL_QUANTUM
    if palm is not None:
        R0, t0 = F.T @ R0, (t0 - o) @ F
    if starts is not None:
        starts = [(F.T @ a, (b - o) @ F) for a, b in starts]
    found: list[Placement] = []
    for s in range(ns if starts is None else len(starts)):
        q0 = (lo + hi) / 2 if s == 0 or starts is not None else rng.uniform(lo, hi)
        if starts is not None:
            R, t = starts[s]
        elif palm is None:
            c0 = hand.fingertips(q0)[list(fi)]
            R, t = _kabsch(c0, tgt) if len(fi) > 1 else (np.eye(3), tgt[0] - c0[0])
        else:
            R, t = R0, t0
        q, R, t, it = _solve(hand, tgt, fi, q0, R, t, palm is None, iters)
        info = {"seed": s, "iterations": it}
        c = hand.fingertips(q)[list(fi)] @ R.T + t
        if (np.max(np.linalg.norm(c - tgt, axis=1)) <= PLACE_TOL
                and hand.self_clearance(q) <= TOUCH_TOL):
            q, R, t, info["unclash_rounds"] = _unclash(hand, tgt, fi, q, R, t,
                                                        palm is None, iters)
        p = _placement(hand, tgt, fi, q, R, t, info)
        if not any(np.max(np.abs(p.q - f.q)) <= DISTINCT_TOL
                   and np.max(np.abs(p.rotation - f.rotation)) <= DISTINCT_TOL
                   and np.max(np.abs(p.translation - f.translation)) <= DISTINCT_TOL
                   for f in found):
            found.append(p)
    out = [_placement(hand, target, fi, p.q, F @ p.rotation, F @ p.translation + o, p.info)
           for p in found]
    # residuals below the grid are rounding, not a rank: ties keep the starts' order
    out.sort(key=lambda p: (not p.reachable, residual_rank(p.residual)))
    return out


def residual_rank(residual: float) -> float:
    """A placement's residual (m) as a sort key: in steps of :data:`LOCAL_QUANTUM` (below
    it, rounding, not a rank: ties keep their order), NaN last."""
    return float(round(residual / LOCAL_QUANTUM)) if np.isfinite(residual) else np.inf


def _local_frame(target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The targets' own frame: origin ``o`` (3,) (m) their centroid, axes ``F`` (3, 3)
    (columns): the first target's direction from it, the next target's made orthogonal to
    it, and their cross product; for collinear targets (a pair), the first target's
    direction, then the object frame's z (or x) axis made orthogonal to it as the *third*
    axis, the second completing a right-handed frame (a pair's targets then lie on the
    first axis with nothing on the other two, as a pair in the plane z = 0 does in the
    object frame, and the start's fit keeps the palm's normal on the plane's); one
    target: the object's axes. Congruent targets in the same order have the same
    coordinates ``(target - o) @ F`` to rounding, wherever they sit (the palm turns about
    ``o``, not about an object origin 10 km away)."""
    o = target.mean(axis=0)
    if len(target) == 1:  # one target: moved to it, the object's axes kept
        return o, np.eye(3)
    X = target - o
    size = float(np.max(np.linalg.norm(X, axis=1)))
    tiny = 1e-9 * size if size > 0 else 1.0
    e1 = next((v / np.linalg.norm(v) for v in X if np.linalg.norm(v) > tiny), np.eye(3)[0])
    for v in X:
        w = v - (v @ e1) * e1
        if np.linalg.norm(w) > tiny:
            e2 = w / np.linalg.norm(w)
            return o, np.column_stack([e1, e2, np.cross(e1, e2)])
    # collinear: the object's z third, or its x where the targets lie along z
    v = np.eye(3)[2] if abs(e1[2]) < 1.0 - 1e-6 else np.eye(3)[0]
    e3 = (v - (v @ e1) * e1) / np.linalg.norm(v - (v @ e1) * e1)
    return o, np.column_stack([e1, np.cross(e3, e1), e3])


def _slide_targets(hand: Hand, slide, fi: tuple, s: np.ndarray, bound: float
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sliding targets at offsets ``s`` (k,) (m): the contacts (k, 3), their inward unit
    normals (k, 3) and the fingertip-centre targets' derivatives ``d c_j / d s_j`` (k, 3)
    (central differences of ``slide``, :data:`SLIDE_STEP`, kept within ``bound``)."""
    r = np.asarray(hand.tip_radii, dtype=float)[list(fi)][:, None]

    def centres(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        p, n = slide(x)
        p, n = np.asarray(p, dtype=float), np.asarray(n, dtype=float)
        n = n / np.linalg.norm(n, axis=1, keepdims=True)
        return p - r * n, p, n

    _, p, n = centres(s)
    hp, hm = np.minimum(s + SLIDE_STEP, bound), np.maximum(s - SLIDE_STEP, -bound)
    d = (centres(hp)[0] - centres(hm)[0]) / np.maximum(hp - hm, 1e-300)[:, None]
    return p, n, d


# One LM loop over the joints, the palm and the slides: the branches are _solve's cases
# (accepted or rejected step, the active set of the joints' and the slides' bounds).
def _solve_sliding(hand: Hand, slide, fi: tuple, q: np.ndarray, R: np.ndarray,
                   t: np.ndarray, bound: float, max_iter: int) -> tuple:
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    n, k = hand.n_joints, len(fi)
    s = np.zeros(k)
    xlo = np.r_[lo, np.full(6, -np.inf), np.full(k, -bound)]
    xhi = np.r_[hi, np.full(6, np.inf), np.full(k, bound)]

    def err(q, R, t, s):
        c = hand.fingertips(q)[list(fi)]
        p, nn, dc = _slide_targets(hand, slide, fi, s, bound)
        return (c @ R.T + t - (p - np.asarray(hand.tip_radii, float)[list(fi)][:, None]
                               * nn)).ravel(), c, dc

    e, c, dc = err(q, R, t, s)
    lam, it = 1e-2, 0
    while it < max_iter and np.max(np.abs(e)) >= 1e-12:
        it += 1
        Ds = np.zeros((3 * k, k))
        for j in range(k):
            Ds[3 * j:3 * j + 3, j] = -dc[j]
        A = np.hstack([_task_jacobian(hand, fi, q, R, c, True), Ds])
        H, g = A.T @ A, A.T @ e
        x = np.r_[q, np.zeros(6), s]
        free = ~(((x <= xlo + LIMIT_TOL) & (g > 0)) | ((x >= xhi - LIMIT_TOL) & (g < 0)))
        dx = _damped_step(H, g, free, lam)
        q2 = np.clip(q + dx[:n], lo, hi)
        R2, t2 = _rodrigues(dx[n:n + 3]) @ R, t + dx[n + 3:n + 6]
        s2 = np.clip(s + dx[n + 6:], -bound, bound)
        e2, c2, dc2 = err(q2, R2, t2, s2)
        if e2 @ e2 < e @ e:
            q, R, t, s, e, c, dc = q2, R2, t2, s2, e2, c2, dc2
            lam = max(lam / 2, 1e-4)
            if np.max(np.abs(dx)) < 1e-14:
                break
        else:
            lam *= 4
            if lam > 1e6:
                break
    U, _, Vt = np.linalg.svd(R)
    return q, U @ Vt, t, s, it


def place_sliding(hand: Hand, slide, start: Placement, bound: float,
                  max_iter: int = 200) -> tuple[Placement, np.ndarray, np.ndarray, np.ndarray]:
    """``start`` moved so its fingertips reach targets that may slide: contact ``j`` at
    offset ``s_j`` (m, ``|s_j| <= bound``) is ``slide(s)``'s row ``j`` (e.g. the point an
    arc length ``s_j`` along an object's boundary from the given contact, with the
    boundary's inward normal there).

    The unknowns are the joints, the palm pose and the offsets ``s`` (from 0), solved by
    :func:`place_contacts`' damped least squares with the targets' derivatives along the
    slides (central differences, :data:`SLIDE_STEP`) as ``s``'s columns, the joints and
    the offsets projected onto their bounds. The fingertips reach targets that are no
    longer the given contacts: whether the slid contacts still close the grasp and hold
    the task is the caller's to check.

    Parameters
    ----------
    hand : Hand
    slide : callable
        ``slide(s)`` with ``s`` ``(k,)`` (m) returns ``(points (k, 3) m, inward normals
        (k, 3))`` in the object frame; ``slide(0)`` are the given contacts.
    start : Placement
        Where to start (its ``fingers`` are kept), e.g. the best unreachable placement
        of :func:`place_contacts`.
    bound : float
        The farthest slide of each contact (m, >= 0).
    max_iter : int
        Iterations (>= 1).

    Returns
    -------
    placement : Placement
        Its ``reachable`` and ``reason`` for the slid targets; ``info["slide"]`` the
        offsets (m).
    s : ndarray (k,)
        The offsets (m).
    points, normals : ndarray (k, 3)
        The slid contacts (m) and inward unit normals.
    """
    bound = as_scalar("bound (m)", bound, low=0.0)
    fi = tuple(start.fingers)
    q, R, t, s, it = _solve_sliding(hand, slide, fi, np.asarray(start.q, dtype=float),
                                    start.rotation, start.translation, bound,
                                    as_count("max_iter", max_iter, 1))
    p, nn, _ = _slide_targets(hand, slide, fi, s, bound)
    target = p - np.asarray(hand.tip_radii, dtype=float)[list(fi)][:, None] * nn
    info = {**start.info, "slide": s.copy(), "slide_iterations": it}
    return _placement(hand, target, fi, q, R, t, info), s, p, nn
