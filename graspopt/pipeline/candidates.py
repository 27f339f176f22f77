"""Candidate grasps of the Fig 4.1 loop, each from a small generator.

Every generator takes the :class:`Setting` of a run and yields
:class:`Candidate` objects, in the order the thesis tries them: the MIC
grasp, its fingertip-reachable version, closure by couples with the
fingertips apart, marginal moves of each contact along the boundary, other
locally maximal inscribed circles, and the other end of the MIC's slide.
A construction that fails (a walk off a short boundary, a circle with too
few contacts) yields a candidate with ``grasp=None`` and the reason, so it
is recorded, not hidden. :func:`labellings` varies the finger labelling of
one candidate.

Every contact move ends in :func:`touch_once`: a fingertip must touch the
object at its contact only, clearing every other feature by
:data:`CLEARANCE`, and stay :data:`END_MARGIN` from the ends of its edge
(the rolling before slip must not carry it over a vertex); a contact that
breaks either is slid along the boundary to the nearest place that keeps
both, and a candidate with a contact no such place exists for is dropped,
recorded with the reason. Only when every touch-once candidate fails are the
same constructions tried without the rule (:func:`touching_fallbacks`): their
second touches are then measured, modelled
(:mod:`graspopt.withstand.touching`) and flagged as before.

Within one run (one :class:`Setting`) every contact's check, reachable point and
slide is done once and remembered, and a slide's trials are evaluated in batches
(:mod:`graspopt.pipeline._slide`): the answers are those of one trial at a time, to
the last bit.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

from .._validate import as_scalar
from ..closure import select_grasp
from ..closure.select import couple_contacts
from ..contacts import Grasp
from ..errors import GraspOptError
from ..geometry import Object2D
from ..hand import MDH
from ..hand.touch import disc_touches
from ..mic import InscribedCircle, contacts_at
from ..mic.exact import local_circles
from ._slide import clear_candidates, reach_many, walk_many

__all__ = ["Candidate", "Setting", "reachable", "touch_once", "contact_fault", "mic_grasp",
           "reachable_contacts", "couples", "marginal_moves", "other_local_circles",
           "slide_ends", "touching_fallbacks", "labellings", "DEFAULT_GENERATORS",
           "CLEARANCE", "END_MARGIN", "SMOOTH_TURN", "FALLBACK"]

#: Offsets of the couples either side of the antipodal partner, in fingertip radii.
COUPLE_OFFSETS = (1.1, 1.5, 2.2)
#: Two MIC contact pairs whose normals' dot products differ by less than this are tied.
TIE_TOL = 1e-9
#: Marginal moves along the boundary, as fractions of the MIC radius.
MOVE_FRACTIONS = (0.1, 0.2, 0.35)
#: Fixed-point iterations and relative step tolerance of :func:`reachable`.
REACH_ITERATIONS = 50
REACH_TOL = 1e-12
#: A local circle whose centre is within this (relative to the object size) is the MIC.
SAME_CIRCLE_TOL = 1e-6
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
#: How :func:`touching_fallbacks` marks its candidates' provenance.
FALLBACK = "reachable only (last resort: a fingertip may touch twice)"
#: Numerical margin (m) on the clearance, so a cleared contact is not a tie with the flag.
_CLEARANCE_EPS = 1e-6


@dataclass(frozen=True, eq=False)
class Candidate:
    """One grasp to try, and where it came from.

    Attributes
    ----------
    grasp : Grasp or None
        ``None`` when the construction failed (``error`` says why).
    provenance : str
        How it was made, as the report's attempt records it.
    labelings : str
        Which finger labellings the IK stage tries (``"cyclic"`` or ``"all"``).
    error : str
    """

    grasp: Grasp | None
    provenance: str
    labelings: str = "cyclic"
    error: str = ""


class _Memo:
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


@dataclass(frozen=True, eq=False)
class Setting:
    """What every generator may look at: the object, its MIC, the selected grasp."""

    obj: Object2D
    hand: MDH
    mic: InscribedCircle
    selected: Grasp
    mu: float
    solver: str | None = None
    info: dict = field(default_factory=dict)
    #: The run's memo of contact checks and slides (:class:`_Memo`): every generator
    #: shares it, and it lives and dies with this Setting (so with its object).
    _memo: _Memo = field(init=False, repr=False, default_factory=lambda: _Memo())


def _reachable(obj: Object2D, g: Grasp, tip_radius: float, memo: _Memo | None) -> Grasp:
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
    return _reachable(obj, g, tip_radius, None)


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
            return (f"the fingertip would also touch the object at ({q[0]:.4f}, {q[1]:.4f}) "
                    f"m, {gap * 1e3:.2f} mm away (clearance {clearance * 1e3:.1f} mm)")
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
    return _touch_once(obj, g, *_touch_args(tip_radius, clearance, end_margin, max_shift),
                       _Memo())


def _touch_args(tip_radius: float, clearance: float, end_margin: float,
                max_shift: float | None) -> tuple[float, float, float, float]:
    """:func:`touch_once`'s lengths (m), checked, the default ``max_shift`` filled in."""
    tip_radius = as_scalar("tip_radius", tip_radius, low=0.0, strict_low=True, unit="m")
    clearance = as_scalar("clearance", clearance, low=0.0, unit="m")
    end_margin = as_scalar("end_margin", end_margin, low=0.0, unit="m")
    max_shift = MAX_SHIFT * tip_radius if max_shift is None else \
        as_scalar("max_shift", max_shift, low=0.0, unit="m")
    return tip_radius, clearance, end_margin, max_shift


def _fault_of(obj: Object2D, p: np.ndarray, n: np.ndarray, tip_radius: float,
              clearance: float, end_margin: float, memo: _Memo) -> str:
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


def _touch_once(obj: Object2D, g: Grasp, tip_radius: float, clearance: float,
                end_margin: float, max_shift: float, memo: _Memo) -> Grasp:
    """:func:`touch_once` on checked lengths, each contact's check and slide in ``memo``
    (a contact's slide depends only on it and the lengths)."""
    P, N = g.points.copy(), g.normals.copy()
    moved = []
    for k in range(g.k):
        why = _fault_of(obj, P[k], N[k], tip_radius, clearance, end_margin, memo)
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


def _built(desc: str, build: Callable[[], Grasp]) -> Candidate:
    """A candidate from ``build()``, or the reason it could not be built."""
    try:
        return Candidate(build(), desc)
    except GraspOptError as e:
        return Candidate(None, desc, error=str(e))


def _fault(s: Setting, g: Grasp) -> str:
    """The first contact of ``g`` whose fingertip would not touch once, and why ("")."""
    for k in range(g.k):
        why = _fault_of(s.obj, g.points[k], g.normals[k], s.hand.tip_radius, CLEARANCE,
                        END_MARGIN, s._memo)
        if why:
            return f"contact {k}: {why}"
    return ""


def _once(s: Setting) -> Callable[[Grasp], Grasp]:
    """Made fingertip-reachable, then touch-once (the default placement of a move)."""
    args = _touch_args(s.hand.tip_radius, CLEARANCE, END_MARGIN, None)
    return lambda g: _touch_once(s.obj, _reachable(s.obj, g, args[0], s._memo), *args, s._memo)


def _reach(s: Setting) -> Callable[[Grasp], Grasp]:
    """Made fingertip-reachable only (:func:`touching_fallbacks`)."""
    return lambda g: _reachable(s.obj, g, s.hand.tip_radius, s._memo)


def mic_grasp(s: Setting) -> Iterator[Candidate]:
    """The selected grasp itself, when every fingertip touches it once (else the reason is
    recorded and the next candidates move its contacts)."""
    desc = s.selected.info.get("construction", "selected")
    why = _fault(s, s.selected)
    yield Candidate(None, desc, error=why) if why else Candidate(s.selected, desc)


def _reachable_contacts(s: Setting, place: Callable[[Grasp], Grasp]) -> Iterator[Candidate]:
    try:
        g = place(s.selected)
    except GraspOptError as e:
        yield Candidate(None, "fingertip-reachable contacts", error=str(e))
        return
    yield Candidate(g, g.info.get("construction", "reachable"))


def reachable_contacts(s: Setting) -> Iterator[Candidate]:
    """The selected grasp with every contact moved to where a fingertip can touch, once."""
    yield from _reachable_contacts(s, _once(s))


def _couple_pair(obj: Object2D, m: InscribedCircle) -> tuple[int, int]:
    """(kept, split): the most nearly antipodal pair of MIC contacts, not decided by rounding.

    Pairs within ``TIE_TOL`` of the most antipodal are ties (the L's reflex corner is
    equally antipodal to both outer sides); of those the contact at a reflex vertex is
    the one split (a fingertip cannot sit on the corner, so keeping it would only move it
    off), then the pair first in the MIC's contact order (by angle about the centre).
    """
    dots = m.normals @ m.normals.T
    k = len(m.normals)
    best = float(min(dots[i, j] for i in range(k) for j in range(i + 1, k)))
    reflex = obj.reflex_vertices
    tol = 1e-9 * obj.size

    def at_reflex(i: int) -> bool:
        return bool(reflex.size) and float(np.min(np.hypot(*(reflex - m.points[i]).T))) <= tol

    ties = [(a, b) for i in range(k) for j in range(i + 1, k) if dots[i, j] <= best + TIE_TOL
            for a, b in ((i, j), (j, i))]
    return min(ties, key=lambda ab: (not at_reflex(ab[1]), at_reflex(ab[0])))


def _couples(s: Setting, place: Callable[[Grasp], Grasp]) -> Iterator[Candidate]:
    m = s.mic
    if len(m.normals) < 2:
        return
    ia, ib = _couple_pair(s.obj, m)
    for f in COUPLE_OFFSETS:
        ds = f * s.hand.tip_radius

        def build(ds=ds):
            P, N = couple_contacts(s.obj, m, ia, ib, ds)
            g = Grasp(P, N, mu=s.mu, origin=m.center, torque_scale=m.radius,
                      info={"construction": "closure by couples"})
            return place(g)

        yield _built(f"closure by couples, contacts {ds * 1e3:.1f} mm either side", build)


def couples(s: Setting) -> Iterator[Candidate]:
    """Closure by couples with fingertips apart: one contact of the most nearly antipodal
    MIC pair, and two either side of its partner, at least a fingertip diameter apart."""
    yield from _couples(s, _once(s))


def _moved(obj: Object2D, g: Grasp, k: int, ds: float) -> Grasp:
    j, t = obj.locate(g.points[k])
    p, n = obj.walk(j, t, ds)
    P, N = g.points.copy(), g.normals.copy()
    P[k], N[k] = p, n
    return Grasp(P, N, mu=g.mu, model=g.model, origin=g.origin, torque_scale=g.torque_scale,
                 info={**g.info, "construction": g.info.get("construction", "") +
                       f" + contact {k} moved {ds * 1e3:+.1f} mm"})


def _marginal_moves(s: Setting, place: Callable[[Grasp], Grasp]) -> Iterator[Candidate]:
    g0 = s.selected
    for frac in MOVE_FRACTIONS:
        for k in range(g0.k):
            for sgn in (1, -1):
                ds = sgn * frac * s.mic.radius
                yield _built(f"move contact {k} by {ds * 1e3:+.1f} mm, fingertip-reachable",
                             lambda k=k, ds=ds: place(_moved(s.obj, g0, k, ds)))


def marginal_moves(s: Setting) -> Iterator[Candidate]:
    """Each contact of the selected grasp moved along the boundary, both ways, by growing
    fractions of the MIC radius, then made fingertip-reachable and touch-once."""
    yield from _marginal_moves(s, _once(s))


def _other_local_circles(s: Setting, place: Callable[[Grasp], Grasp]
                         ) -> Iterator[Candidate]:
    m, o = s.mic, s.obj
    if s._memo.circles is None:
        s._memo.circles = local_circles(o)
    for i, c in enumerate(s._memo.circles):
        if np.hypot(*(c.center - m.center)) <= SAME_CIRCLE_TOL * o.size or len(c.contacts) < 2:
            continue
        desc = (f"inscribed circle of radius {c.radius * 1e3:.1f} mm at "
                f"({c.center[0]:.4f}, {c.center[1]:.4f})")
        yield _built(desc, lambda i=i, c=c: place(_selected_at(s, i, c)))


def _selected_at(s: Setting, i: int, c: InscribedCircle) -> Grasp:
    """``select_grasp`` at local circle ``i`` (``c``), once per run (the fallbacks ask again)."""
    got = s._memo.selected.get(i)
    if got is None:
        try:
            got = select_grasp(s.obj, mu=s.mu, mic=c, solver=s.solver)
        except GraspOptError as e:
            got = e
        s._memo.selected[i] = got
    if isinstance(got, GraspOptError):
        raise got
    return got


def other_local_circles(s: Setting) -> Iterator[Candidate]:
    """The other local maxima of the clearance (one growth per piece of a triangulation,
    the thesis's section 3.3.1), each selected as a grasp of its own, touch-once."""
    yield from _other_local_circles(s, _once(s))


def slide_ends(s: Setting) -> Iterator[Candidate]:
    """The MIC's contacts at the other end(s) of its slide (tied centres), touch-once."""
    m = s.mic
    for tie in m.ties:
        cs = contacts_at(s.obj, tie, m.radius)
        if len(cs) >= 3:
            g = Grasp(np.array([c.point for c in cs[:3]]), np.array([c.normal for c in cs[:3]]),
                      mu=s.mu, origin=tie, torque_scale=m.radius,
                      info={"construction": "MIC slide end"})
            why = _fault(s, g)
            yield _built("MIC slide end",
                         lambda g=g, why=why: _touch_once(
                             s.obj, g, *_touch_args(s.hand.tip_radius, CLEARANCE, END_MARGIN,
                                                    None), s._memo) if why else g)


def touching_fallbacks(s: Setting) -> Iterator[Candidate]:
    """Last resort, when no touch-once candidate passed: the selected grasp, its
    fingertip-reachable version, the couples, the marginal moves and the other local
    circles whose contacts :func:`touch_once` had to move or drop, made
    fingertip-reachable only (as they were before the touch-once rule). A fingertip may then
    touch twice: the pipeline measures, ranks after and flags it
    (:class:`~graspopt.pipeline.stages.RankByForces`, ``PhysicsWarning``)."""
    note = f", {FALLBACK}"
    if _fault(s, s.selected):
        yield Candidate(s.selected, s.selected.info.get("construction", "selected") + note)
    for gen in (_reachable_contacts, _couples, _marginal_moves, _other_local_circles):
        for c in gen(s, _reach(s)):
            # touch_once would return the grasp itself exactly when no contact has a fault
            # (else it moves one or raises)
            if c.grasp is not None and _fault(s, c.grasp):
                yield dataclasses.replace(c, provenance=c.provenance + note)


def labellings(c: Candidate, which: tuple[str, ...] = ("cyclic", "all")) -> Iterator[Candidate]:
    """The candidate with each set of finger labellings the IK stage should try."""
    for lab in which:
        yield dataclasses.replace(c, labelings=lab, provenance=f"{c.provenance}, {lab} labellings")


#: The generators of Fig 4.1, in the order they are tried.
DEFAULT_GENERATORS: tuple[Callable[[Setting], Iterator[Candidate]], ...] = (
    mic_grasp, reachable_contacts, couples, marginal_moves, other_local_circles, slide_ends,
    touching_fallbacks)
