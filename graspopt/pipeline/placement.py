"""Where a fingertip can touch: fingertip-reachable contacts and the touch-once rule.

:func:`reachable` moves each contact to where the fingertip sphere can touch
the object; :func:`touch_once` then slides a contact whose fingertip would
also touch another feature, or sit too near a vertex of its edge
(:func:`contact_fault`), along the boundary to the nearest place without
either. The candidate generators of :mod:`graspopt.pipeline.candidates` end
every contact move here. Within one run every contact's check, reachable point
and slide is done once and remembered (:class:`PlacementMemo`, owned by the run's
``Setting``), and a slide's trials are evaluated in batches
(:mod:`graspopt.pipeline._slide`): the answers are those of one trial at a time,
to the last bit.
"""

from __future__ import annotations

import numpy as np

from .._validate import as_scalar
from ..contacts import Grasp
from ..errors import GraspOptError
from ..geometry import Object2D
from ..hand.touch import disc_touches
from ..mic import InscribedCircle
from ._slide import clear_candidates, reach_many, walk_many

__all__ = ["reachable", "touch_once", "contact_fault", "PlacementMemo", "reachable_memo",
           "touch_once_memo", "touch_lengths", "memo_fault", "CLEARANCE", "END_MARGIN",
           "SMOOTH_TURN", "TOUCH_SEPARATION", "MAX_SHIFT", "REACH_ITERATIONS", "REACH_TOL"]

#: Fixed-point iterations and relative step tolerance of :func:`reachable`.
REACH_ITERATIONS = 50
REACH_TOL = 1e-12
#: A fingertip at a contact must clear every other feature of the object by this (m):
#: twice the object's motion before the simulator calls it slip (graspopt.sim.slip's
#: slip_distance, 1 mm of translation plus the rotation's arc at the half-size; the arc at
#: a fingertip farther out is up to twice that), so the grasp cannot roll into a second
#: touch before it lets go. At 1 mm the cross's fingertips caught the other arm of their
#: reflex corner under load and held up to 47 % more than predicted.
CLEARANCE = 2e-3
#: A contact must lie this far (m) from both ends of its boundary edge: under load the
#: fingertip rolls on the object by up to the same motion before slip, and a contact
#: nearer a vertex rolls over it (073-c_lego_duplo's did, at 0.26 mm from a vertex where
#: the simulator's convex pieces meet: -11.4 % on one ramp). Waived at a convex-smooth
#: vertex (:data:`SMOOTH_TURN`) between two edges shorter than twice this: a finely
#: sampled curve, where rolling across a vertex turns the normal by less than that.
END_MARGIN = 2e-3
#: A convex vertex whose edges turn by less than this (rad) is smooth (10 degrees).
SMOOTH_TURN = float(np.radians(10.0))
#: Touches of one fingertip closer than this (m) are one (graspopt.hand.touch's default).
TOUCH_SEPARATION = 1e-3
#: The farthest :func:`touch_once` slides a contact along the boundary, in fingertip radii.
MAX_SHIFT = 1.0
#: Numerical margin (m) on the clearance, so a cleared contact is not a tie with the flag.
_CLEARANCE_EPS = 1e-6



class PlacementMemo:
    """Contact checks and slides already done for one object (one run's :class:`Setting`).

    Keys are a contact's exact bits and the parameters; the object is fixed by the
    owner (a Setting's ``obj``), so no entry can answer for another object.
    """

    def __init__(self) -> None:
        self.fault: dict[tuple, str] = {}
        self.slide: dict[tuple, tuple[np.ndarray, np.ndarray, float] | None] = {}
        self.reach: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        self.circles: list[InscribedCircle] | None = None
        self.selected: dict[int, Grasp | GraspOptError] = {}


def _key(p: np.ndarray, n: np.ndarray, *args: float) -> tuple:
    return (np.asarray(p, dtype=float).tobytes(), np.asarray(n, dtype=float).tobytes(), *args)


def reachable_memo(obj: Object2D, g: Grasp, tip_radius: float, memo: PlacementMemo | None) -> Grasp:
    """:func:`reachable`, each contact's fixed point looked up in ``memo`` when given."""
    P, N = g.points.copy(), g.normals.copy()
    keys = [_key(P[k], N[k], tip_radius) for k in range(g.k)]
    todo = [k for k in range(g.k) if memo is None or keys[k] not in memo.reach]
    if todo:
        Pr, Nr = reach_many(obj, P[todo], N[todo], tip_radius, REACH_ITERATIONS, REACH_TOL)
        for i, k in enumerate(todo):
            if memo is not None:
                memo.reach[keys[k]] = (Pr[i].copy(), Nr[i].copy())
            P[k], N[k] = Pr[i], Nr[i]
    for k in range(g.k):
        if k not in todo:
            P[k], N[k] = memo.reach[keys[k]]
    return Grasp(P, N, mu=g.mu, model=g.model, origin=g.origin, torque_scale=g.torque_scale,
                 info={**g.info, "construction": g.info.get("construction", "") +
                       " + fingertip-reachable contacts"})


def reachable(obj: Object2D, g: Grasp, tip_radius: float) -> Grasp:
    """Move each contact to where a fingertip sphere of ``tip_radius`` (m) can touch.

    A fingertip's centre must stay ``tip_radius`` away from the whole object.
    Starting from the ideal centre ``p - r_t n``, the centre is moved to the
    tip radius from its nearest boundary point until that point stops
    changing: a contact at a reflex vertex (or in a notch narrower than the
    tip) becomes the contact of the nearest admissible centre. The fingertip
    may then touch a second feature (a reflex corner's other side):
    :func:`touch_once` moves it clear.
    """
    return reachable_memo(obj, g, tip_radius, None)


def _turn(obj: Object2D, a: int) -> float:
    """Signed turn (rad) at the vertex where segment ``a`` ends: positive convex."""
    seg = obj.segments
    da, db = seg.d[a], seg.d[int(seg.next[a])]
    return float(np.arctan2(da[0] * db[1] - da[1] * db[0], da @ db))


def contact_fault(obj: Object2D, point: object, normal: object, tip_radius: float,
                  clearance: float = CLEARANCE, end_margin: float = END_MARGIN) -> str:
    """Why a fingertip at this contact would not touch the object once ("" when it does).

    The fingertip is the disc of ``tip_radius`` (m) centred at ``point - tip_radius
    normal``. It must not cut into the object, must clear every feature other than
    its contact by ``clearance`` (m; measured as :func:`graspopt.hand.touch.disc_touches`
    measures a touch), and its contact must lie ``end_margin`` (m) from both ends of
    its edge, except from a convex-smooth vertex (turn below :data:`SMOOTH_TURN`) both
    of whose edges are shorter than ``2 end_margin`` (a finely sampled curve).

    Parameters
    ----------
    obj : Object2D
    point, normal : array_like, shape (2,)
        The contact (m) and the object's inward unit normal there.
    tip_radius, clearance, end_margin : float
        Metres.
    """
    p = np.asarray(point, dtype=float)
    c = p - tip_radius * np.asarray(normal, dtype=float)
    seg = obj.segments
    d, _, _ = seg.closest(c)
    if bool(obj.contains(c)) or float(d.min()) < tip_radius * (1 - 1e-9):
        return "the fingertip would cut into the object"
    for q, gap, _ in disc_touches(obj, c, tip_radius, clearance + _CLEARANCE_EPS,
                                  TOUCH_SEPARATION):
        if np.hypot(*(q - p)) > TOUCH_SEPARATION:
            return (f"the fingertip would also touch the object "
                    f"{np.hypot(*(q - p)) * 1e3:.1f} mm from its contact, {gap * 1e3:.2f} mm "
                    f"away (clearance {clearance * 1e3:.1f} mm)")
    j, t = obj.locate(p)
    L = float(np.sqrt(seg.length2[j]))
    prev = int(np.flatnonzero(seg.next == j)[0])
    nxt = int(seg.next[j])
    for gap_end, (ea, eb) in ((t * L, (prev, j)), ((1 - t) * L, (j, nxt))):
        if gap_end >= end_margin:
            continue
        turn = _turn(obj, ea)  # the vertex where edge ea ends and eb starts
        longest = float(np.sqrt(max(seg.length2[ea], seg.length2[eb])))
        if longest < 2 * end_margin and 0.0 <= turn < SMOOTH_TURN:
            continue
        return (f"the contact is {gap_end * 1e3:.2f} mm from a vertex of its edge (turn "
                f"{np.degrees(turn):.1f} deg; at least {end_margin * 1e3:.1f} mm needed)")
    return ""


def _shifts(max_shift: float) -> np.ndarray:
    """Trial slides (m) along the boundary, smallest first, both ways."""
    a = np.concatenate((np.arange(1, 30) * 1e-4, np.arange(3e-3, max_shift + 1e-12, 5e-4)))
    a = a[a <= max_shift]
    return np.ravel(np.column_stack((a, -a)))


def touch_once(obj: Object2D, g: Grasp, tip_radius: float, clearance: float = CLEARANCE,
               end_margin: float = END_MARGIN, max_shift: float | None = None) -> Grasp:
    """The grasp with every contact where its fingertip touches the object once.

    A contact with a :func:`contact_fault` (a second touch within ``clearance``,
    or within ``end_margin`` of a vertex of its edge) is slid along the boundary
    (0.1 mm steps to 3 mm, then 0.5 mm, nearest first, either way), each trial
    made fingertip-reachable, to the first place without a fault.

    Parameters
    ----------
    obj : Object2D
    g : Grasp
    tip_radius, clearance, end_margin : float
        Metres.
    max_shift : float, optional
        Farthest slide (m); default :data:`MAX_SHIFT` fingertip radii.

    Returns
    -------
    Grasp
        Contacts moved where needed (``info["construction"]`` says which and how far).

    Raises
    ------
    GraspOptError
        A contact no place within ``max_shift`` frees (the reason names it).
    """
    return touch_once_memo(obj, g, *touch_lengths(tip_radius, clearance, end_margin, max_shift),
                       PlacementMemo())


def touch_lengths(tip_radius: float, clearance: float, end_margin: float,
                max_shift: float | None) -> tuple[float, float, float, float]:
    """:func:`touch_once`'s lengths (m), checked, the default ``max_shift`` filled in."""
    tip_radius = as_scalar("tip_radius", tip_radius, low=0.0, strict_low=True, unit="m")
    clearance = as_scalar("clearance", clearance, low=0.0, unit="m")
    end_margin = as_scalar("end_margin", end_margin, low=0.0, unit="m")
    max_shift = MAX_SHIFT * tip_radius if max_shift is None else \
        as_scalar("max_shift", max_shift, low=0.0, unit="m")
    return tip_radius, clearance, end_margin, max_shift


def memo_fault(obj: Object2D, p: np.ndarray, n: np.ndarray, tip_radius: float,
              clearance: float, end_margin: float, memo: PlacementMemo) -> str:
    """:func:`contact_fault`, looked up in (or added to) ``memo``."""
    key = _key(p, n, tip_radius, clearance, end_margin)
    why = memo.fault.get(key)
    if why is None:
        why = memo.fault[key] = contact_fault(obj, p, n, tip_radius, clearance, end_margin)
    return why


#: Trials of :func:`_slide` evaluated together: the nearest first (most contacts clear
#: within a few tenths of a millimetre), then the rest.
_BATCHES = (8, 32)


def _slide(obj: Object2D, p: np.ndarray, tip_radius: float, clearance: float,
           end_margin: float, max_shift: float) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The first trial of :func:`touch_once`'s slide from contact ``p`` without a fault:
    its contact, normal and slide (m), or None.

    The trials (:func:`_shifts`, in order) are walked, made reachable and prefiltered by
    a necessary condition for no fault in batches; the survivors are checked by
    :func:`contact_fault` in order, so the answer is the first trial it accepts.
    """
    j, t = obj.locate(p)
    shifts = _shifts(max_shift)
    edges = [0, *(b for b in _BATCHES if b < len(shifts)), len(shifts)]
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        if hi <= lo:
            continue
        ds = shifts[lo:hi]
        W, Nw = walk_many(obj, j, t, ds)
        P, N = reach_many(obj, W, Nw, tip_radius, REACH_ITERATIONS, REACH_TOL)
        ok = clear_candidates(obj, P, N, tip_radius, clearance + _CLEARANCE_EPS, end_margin,
                              TOUCH_SEPARATION, SMOOTH_TURN)
        for i in np.flatnonzero(ok):
            if not contact_fault(obj, P[i], N[i], tip_radius, clearance, end_margin):
                return P[i].copy(), N[i].copy(), float(ds[i])
    return None


def touch_once_memo(obj: Object2D, g: Grasp, tip_radius: float, clearance: float,
                end_margin: float, max_shift: float, memo: PlacementMemo) -> Grasp:
    """:func:`touch_once` on checked lengths, each contact's check and slide in ``memo``
    (a contact's slide depends only on it and the lengths)."""
    P, N = g.points.copy(), g.normals.copy()
    moved = []
    for k in range(g.k):
        why = memo_fault(obj, P[k], N[k], tip_radius, clearance, end_margin, memo)
        if not why:
            continue
        key = _key(P[k], N[k], tip_radius, clearance, end_margin, max_shift)
        if key not in memo.slide:
            memo.slide[key] = _slide(obj, P[k], tip_radius, clearance, end_margin, max_shift)
        found = memo.slide[key]
        if found is None:
            raise GraspOptError(f"contact {k}: {why}, and no place within "
                                f"{max_shift * 1e3:.1f} mm along the boundary is clear")
        P[k], N[k], ds = found
        moved.append(f"contact {k} slid {ds * 1e3:+.1f} mm")
    if not moved:
        return g
    return Grasp(P, N, mu=g.mu, model=g.model, origin=g.origin, torque_scale=g.torque_scale,
                 info={**g.info, "construction": g.info.get("construction", "") +
                       " + touch-once (" + ", ".join(moved) + ")"})
