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

The touch-once rule and the fingertip-reachable move live in
:mod:`graspopt.pipeline.placement` (re-exported here); within one run (one
:class:`Setting`) every contact's check, reachable point and slide is done once and
remembered.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

from ..closure import select_grasp
from ..closure.select import couple_contacts
from ..contacts import Grasp
from ..errors import GraspOptError
from ..geometry import Object2D
from ..geometry.canonical2d import PlaneMotion
from ..hand import MDH
from ..mic import InscribedCircle, contacts_at
from ..mic.local import local_circles
from .placement import (
    CLEARANCE,
    END_MARGIN,
    SMOOTH_TURN,
    PlacementMemo,
    contact_fault,
    memo_fault,
    reachable,
    reachable_memo,
    touch_lengths,
    touch_once,
    touch_once_memo,
)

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
#: A local circle whose centre is within this (relative to the object size) is the MIC.
SAME_CIRCLE_TOL = 1e-6
#: How :func:`touching_fallbacks` marks its candidates' provenance.
FALLBACK = "reachable only (last resort: a fingertip may touch twice)"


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
    #: The motion from ``obj``'s frame to the caller's (a canonical copy's
    #: :class:`~graspopt.geometry.canonical2d.PlaneMotion`), for the coordinates the
    #: candidates' descriptions quote; None: ``obj`` is the caller's.
    motion: PlaneMotion | None = None
    #: The run's memo of contact checks and slides (:class:`PlacementMemo`): every generator
    #: shares it, and it lives and dies with this Setting (so with its object).
    _memo: PlacementMemo = field(init=False, repr=False, default_factory=lambda: PlacementMemo())


def _built(desc: str, build: Callable[[], Grasp]) -> Candidate:
    """A candidate from ``build()``, or the reason it could not be built."""
    try:
        return Candidate(build(), desc)
    except GraspOptError as e:
        return Candidate(None, desc, error=str(e))


def _fault(s: Setting, g: Grasp) -> str:
    """The first contact of ``g`` whose fingertip would not touch once, and why ("")."""
    for k in range(g.k):
        why = memo_fault(s.obj, g.points[k], g.normals[k], s.hand.tip_radius, CLEARANCE,
                        END_MARGIN, s._memo)
        if why:
            return f"contact {k}: {why}"
    return ""


def _once(s: Setting) -> Callable[[Grasp], Grasp]:
    """Made fingertip-reachable, then touch-once (the default placement of a move)."""
    args = touch_lengths(s.hand.tip_radius, CLEARANCE, END_MARGIN, None)
    return lambda g: touch_once_memo(s.obj, reachable_memo(s.obj, g, args[0], s._memo), *args,
                                     s._memo)


def _reach(s: Setting) -> Callable[[Grasp], Grasp]:
    """Made fingertip-reachable only (:func:`touching_fallbacks`)."""
    return lambda g: reachable_memo(s.obj, g, s.hand.tip_radius, s._memo)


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
        x, y = c.center if s.motion is None else s.motion.points(c.center)
        desc = f"inscribed circle of radius {c.radius * 1e3:.1f} mm at ({x:.4f}, {y:.4f})"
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
                         lambda g=g, why=why: touch_once_memo(
                             s.obj, g, *touch_lengths(s.hand.tip_radius, CLEARANCE, END_MARGIN,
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
