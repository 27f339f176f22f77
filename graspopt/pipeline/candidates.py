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
from ..hand import MDH
from ..mic import InscribedCircle, contacts_at
from ..mic.exact import local_circles

__all__ = ["Candidate", "Setting", "reachable", "mic_grasp", "reachable_contacts", "couples",
           "marginal_moves", "other_local_circles", "slide_ends", "labellings",
           "DEFAULT_GENERATORS"]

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


def reachable(obj: Object2D, g: Grasp, tip_radius: float) -> Grasp:
    """Move each contact to where a fingertip sphere of ``tip_radius`` (m) can touch.

    A fingertip's centre must stay ``tip_radius`` away from the whole object.
    Starting from the ideal centre ``p - r_t n``, the centre is moved to the
    tip radius from its nearest boundary point until that point stops
    changing: a contact at a reflex vertex (or in a notch narrower than the
    tip) becomes the contact of the nearest admissible centre.
    """
    P, N = g.points.copy(), g.normals.copy()
    seg = obj.segments
    for k in range(g.k):
        c = g.points[k] - tip_radius * g.normals[k]
        for _ in range(REACH_ITERATIONS):
            d, pts, _ = seg.closest(c)
            j = int(np.argmin(d))
            p = pts[j]
            v = c - p
            dist = float(np.hypot(*v))
            inside = bool(obj.contains(c))
            if dist < REACH_TOL:
                v, dist = -seg.normal[j], 1.0
            out = -v / dist if inside else v / dist
            c_new = p + tip_radius * out
            if np.hypot(*(c_new - c)) < REACH_TOL * obj.size:
                break
            c = c_new
        P[k], N[k] = p, -out
    return Grasp(P, N, mu=g.mu, model=g.model, origin=g.origin, torque_scale=g.torque_scale,
                 info={**g.info, "construction": g.info.get("construction", "") +
                       " + fingertip-reachable contacts"})


def _built(desc: str, build: Callable[[], Grasp]) -> Candidate:
    """A candidate from ``build()``, or the reason it could not be built."""
    try:
        return Candidate(build(), desc)
    except GraspOptError as e:
        return Candidate(None, desc, error=str(e))


def mic_grasp(s: Setting) -> Iterator[Candidate]:
    """The selected grasp itself."""
    yield Candidate(s.selected, s.selected.info.get("construction", "selected"))


def reachable_contacts(s: Setting) -> Iterator[Candidate]:
    """The selected grasp with every contact moved to where a fingertip can touch."""
    g = reachable(s.obj, s.selected, s.hand.tip_radius)
    yield Candidate(g, g.info.get("construction", "reachable"))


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


def couples(s: Setting) -> Iterator[Candidate]:
    """Closure by couples with fingertips apart: one contact of the most nearly antipodal
    MIC pair, and two either side of its partner, at least a fingertip diameter apart."""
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
            return reachable(s.obj, g, s.hand.tip_radius)

        yield _built(f"closure by couples, contacts {ds * 1e3:.1f} mm either side", build)


def _moved(obj: Object2D, g: Grasp, k: int, ds: float) -> Grasp:
    j, t = obj.locate(g.points[k])
    p, n = obj.walk(j, t, ds)
    P, N = g.points.copy(), g.normals.copy()
    P[k], N[k] = p, n
    return Grasp(P, N, mu=g.mu, model=g.model, origin=g.origin, torque_scale=g.torque_scale,
                 info={**g.info, "construction": g.info.get("construction", "") +
                       f" + contact {k} moved {ds * 1e3:+.1f} mm"})


def marginal_moves(s: Setting) -> Iterator[Candidate]:
    """Each contact of the selected grasp moved along the boundary, both ways, by growing
    fractions of the MIC radius, then made fingertip-reachable."""
    g0 = s.selected
    for frac in MOVE_FRACTIONS:
        for k in range(g0.k):
            for sgn in (1, -1):
                ds = sgn * frac * s.mic.radius
                yield _built(f"move contact {k} by {ds * 1e3:+.1f} mm, fingertip-reachable",
                             lambda k=k, ds=ds: reachable(s.obj, _moved(s.obj, g0, k, ds),
                                                          s.hand.tip_radius))


def other_local_circles(s: Setting) -> Iterator[Candidate]:
    """The other local maxima of the clearance (one growth per piece of a triangulation,
    the thesis's section 3.3.1), each selected as a grasp of its own."""
    m, o = s.mic, s.obj
    for c in local_circles(o):
        if np.hypot(*(c.center - m.center)) <= SAME_CIRCLE_TOL * o.size or len(c.contacts) < 2:
            continue
        desc = (f"inscribed circle of radius {c.radius * 1e3:.1f} mm at "
                f"({c.center[0]:.4f}, {c.center[1]:.4f})")
        yield _built(desc, lambda c=c: reachable(
            o, select_grasp(o, mu=s.mu, mic=c, solver=s.solver), s.hand.tip_radius))


def slide_ends(s: Setting) -> Iterator[Candidate]:
    """The MIC's contacts at the other end(s) of its slide (tied centres)."""
    m = s.mic
    for tie in m.ties:
        cs = contacts_at(s.obj, tie, m.radius)
        if len(cs) >= 3:
            g = Grasp(np.array([c.point for c in cs[:3]]), np.array([c.normal for c in cs[:3]]),
                      mu=s.mu, origin=tie, torque_scale=m.radius,
                      info={"construction": "MIC slide end"})
            yield Candidate(g, "MIC slide end")


def labellings(c: Candidate, which: tuple[str, ...] = ("cyclic", "all")) -> Iterator[Candidate]:
    """The candidate with each set of finger labellings the IK stage should try."""
    for lab in which:
        yield dataclasses.replace(c, labelings=lab, provenance=f"{c.provenance}, {lab} labellings")


#: The generators of Fig 4.1, in the order they are tried.
DEFAULT_GENERATORS: tuple[Callable[[Setting], Iterator[Candidate]], ...] = (
    mic_grasp, reachable_contacts, couples, marginal_moves, other_local_circles, slide_ends)
