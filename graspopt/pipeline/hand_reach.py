"""Contacts a hand can reach: the placement stage that slides the targets along the boundary.

The 2-D route hands a hand the candidate's contacts (the MIC selector's three, or their
modifications); a hand whose fingertips cannot sit at arbitrary contacts (a Robotiq-3F-like
gripper: its fingers B and C close in two parallel planes 73 mm apart, finger A in the
plane between them, so the three fingertip centres must project onto the palm's x axis at
exactly those offsets; an Allegro-like hand's four chains) misses them by a millimetre or
more, and the candidate fails for a geometry the grasp did not need. The MIC's contacts
certify closure for themselves; contacts near them close as well as long as the closure
test says so.

:class:`ReachPlaceHand` is :class:`~graspopt.pipeline.hand_stages.PlaceHand`, and where
none of its placements is usable, each of its best :data:`REACH_STARTS` end states (least
residual first) is moved by :func:`~graspopt.hand.place.place_sliding`: the joints, the
palm pose and each contact's offset along the section's boundary (an arc length of at
most :data:`REACH_SLIDE`, :func:`boundary_slide`) solved together (an end state farther
than twice the slide plus a fingertip radius from its targets is not slid: a slide moves
each target by about its length, a little more where the boundary turns, so no slide
brings it within reach). A slid placement is
used only when it is reachable (the fingertips within
:data:`~graspopt.hand.place.PLACE_TOL` of the slid targets, no self-collision), every slid
contact is one its fingertip touches once
(:func:`~graspopt.pipeline.placement.contact_fault`), the slid grasp is force-closed
(:func:`~graspopt.closure.force_closure`) and the unused fingertips clear the section
(:func:`~graspopt.pipeline.hand_stages.object_clearance`); the torque stage then checks
the task on the slid contacts, as on any candidate. The slid grasp replaces the
candidate's (its ``info["construction"]`` says which contact moved and how far), with
every placement of the hand on it (:func:`~graspopt.hand.place_contacts`, the slid one
first), so the mesh route has the same alternatives as for a candidate reached at once.
When no slid placement is usable, the stage's reason is the placement's, with what the
slides reached.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_count, as_scalar
from ..closure import force_closure
from ..contacts import Grasp
from ..forces.torques import DEFAULT_SAFETY
from ..geometry import Object2D
from ..hand import place_contacts
from ..hand.place import place_sliding
from ._slide import walk_many
from .hand_stages import (
    MAX_ASSIGNMENTS,
    PLACE_SEEDS,
    HandState,
    HandTorques,
    PlaceHand,
    SkipPath,
    object_clearance,
)
from .placement import CLEARANCE, END_MARGIN, contact_fault
from .stages import CheckClosure, Context, Stages, State

__all__ = ["ReachPlaceHand", "boundary_slide", "reach_stages", "tip_spans", "span_fault",
           "REACH_SLIDE", "REACH_STARTS", "SPAN_SAMPLES", "SPAN_TOL"]

#: The farthest (m, arc length along the section's boundary) a contact slides towards the
#: hand's reach: 40 mm. The Robotiq-like gripper missed the gelatin box's MIC contacts by
#: 20.4 mm (``benchmarks/results/hands_ycb.md``): its fingers B and C close in planes
#: 73 mm apart, and on the box's 72 x 29.5 mm sections every pair of the MIC contacts'
#: fingertip centres is 34 to 49 mm apart; slides of 25 mm came within 1.64 mm on the
#: second plane, slides of 40 mm reach it.
REACH_SLIDE = 4e-2
#: How many of the placement stage's end states (least residual first) are slid.
REACH_STARTS = 4
#: Joint samples (uniform in the ranges) of :func:`tip_spans`.
SPAN_SAMPLES = 512
#: How far (m) a pair of targets must lie outside the sampled span of its fingers' centres
#: for :func:`span_fault` to name it (the samples' span is inside the true one).
SPAN_TOL = 2e-3


def tip_spans(hand, samples: int = SPAN_SAMPLES, seed: int = 0) -> np.ndarray:
    """The least and largest distance (m) between each pair of fingertip centres over
    ``samples`` joint configurations drawn uniformly in the ranges (unlimited joints in
    ``[-pi, pi]``): ``(n_fingers, n_fingers, 2)``, an inner bound of each pair's span (a
    Robotiq-like gripper's fingers B and C: never under 73 mm, their closing planes')."""
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    lo, hi = np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)
    Q = np.random.default_rng(seed).uniform(lo, hi, (as_count("samples", samples, 1), len(lo)))
    C = np.array([hand.fingertips(q) for q in Q])  # (s, f, 3)
    D = np.linalg.norm(C[:, :, None] - C[:, None], axis=-1)
    return np.stack([D.min(axis=0), D.max(axis=0)], axis=-1)


def span_fault(hand, grasp: Grasp, fingers: tuple, spans: np.ndarray | None = None) -> str:
    """Why no placement can put fingers ``fingers`` on ``grasp``'s contacts whatever the
    palm: a pair of fingertip-centre targets (each contact less its finger's radius along
    the inward normal) farther than :data:`SPAN_TOL` outside that pair's sampled span
    (:func:`tip_spans`, or ``spans``); ``""`` when every pair is within."""
    sp = tip_spans(hand) if spans is None else spans
    r = np.asarray(hand.tip_radii, dtype=float)[list(fingers)][:, None]
    c = np.asarray(grasp.points, dtype=float) - r * np.asarray(grasp.normals, dtype=float)
    for j in range(len(fingers)):
        for k in range(j + 1, len(fingers)):
            d = float(np.linalg.norm(c[j] - c[k]))
            lo, hi = sp[fingers[j], fingers[k]]
            if d < lo - SPAN_TOL or d > hi + SPAN_TOL:
                return (f"fingers {fingers[j]} and {fingers[k]}'s fingertip centres are "
                        f"{lo * 1e3:.3g} to {hi * 1e3:.3g} mm apart, those of contacts {j} "
                        f"and {k} {d * 1e3:.3g} mm")
    return ""


def boundary_slide(obj: Object2D, grasp: Grasp):
    """``slide(s)`` for :func:`~graspopt.hand.place.place_sliding`: contact ``j`` moved an
    arc length ``s_j`` (m; positive along the boundary's direction) along the boundary of
    ``obj`` from ``grasp``'s contact ``j``, with the boundary's inward normal there; both
    ``(k, 3)`` in the plane ``z = 0``."""
    starts = [obj.locate(p) for p in np.asarray(grasp.points, dtype=float)]

    def slide(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        P, N = np.zeros((len(starts), 3)), np.zeros((len(starts), 3))
        for j, (seg, t) in enumerate(starts):
            w, n = walk_many(obj, seg, t, np.array([float(s[j])]))
            P[j, :2], N[j, :2] = w[0], n[0]
        return P, N

    return slide


def _slid_grasp(g: Grasp, P: np.ndarray, N: np.ndarray, s: np.ndarray) -> Grasp:
    moved = ", ".join(f"contact {j} slid {x * 1e3:+.1f} mm" for j, x in enumerate(s)
                      if abs(x) > 1e-7)
    return Grasp(P[:, :2], N[:, :2], mu=g.mu, model=g.model, origin=g.origin,
                 torque_scale=g.torque_scale,
                 info={**g.info, "construction": g.info.get("construction", "") +
                       f" + slid to the hand's reach ({moved or 'no contact moved'})"})


@dataclass(frozen=True)
class ReachPlaceHand:
    """:class:`~graspopt.pipeline.hand_stages.PlaceHand`, then the contacts slid towards
    the hand's reach where no placement is usable (module docstring). ``slide``: the
    farthest slide (m); ``starts``: end states slid (0: none, PlaceHand alone)."""

    seeds: int = PLACE_SEEDS
    assignments: int = MAX_ASSIGNMENTS
    slide: float = REACH_SLIDE
    starts: int = REACH_STARTS

    def __post_init__(self) -> None:
        object.__setattr__(self, "slide", as_scalar("slide (m)", self.slide, low=0.0))
        object.__setattr__(self, "starts", as_count("starts", self.starts, 0))

    def _usable(self, ctx: Context, state: State, p, s, P, N) -> tuple[State | None, str]:
        """The state on the slid grasp when slid placement ``p`` is usable, else why not."""
        hand, g = ctx.hand, state.grasp
        if not p.reachable:
            return None, p.reason
        r = np.asarray(hand.tip_radii, dtype=float)
        g2 = _slid_grasp(g, P, N, s)
        for j, f in enumerate(p.fingers):
            why = contact_fault(ctx.obj, g2.points[j], g2.normals[j], float(r[f]),
                                CLEARANCE, END_MARGIN)
            if why:
                return None, f"slid contact {j}: {why}"
        cl = force_closure(g2, solver=ctx.solver)
        if not cl.closed:
            return None, "the slid contacts are not force-closed"
        clear = object_clearance(hand, ctx.obj, p)
        if not clear > 0:
            return None, f"an unused finger meets the object ({clear * 1e3:.3g} mm)"
        more = place_contacts(hand, g2, fingers=p.fingers, seeds=self.seeds)
        cs = [object_clearance(hand, ctx.obj, x) for x in more]
        ok = [x.reachable and c > 0 for x, c in zip(more, cs, strict=True)]
        hs = HandState((p, *more), (clear, *cs), (True, *ok), (tuple(p.fingers),))
        return state.with_(grasp=g2, closure=cl, hand=hs), ""

    def __call__(self, ctx: Context, state: State) -> tuple[State, str]:
        st, why = PlaceHand(self.seeds, self.assignments)(ctx, state)
        if not why or st.hand is None or not st.hand.placements or self.starts == 0:
            return st, why
        reach = 2 * self.slide + float(np.max(ctx.hand.tip_radii))
        starts = [p for p in sorted(st.hand.placements, key=lambda p: p.residual)
                  if p.residual <= reach][:self.starts]
        if not starts:  # no slide within the bound brings the fingertips near
            return st, why + self._spans(ctx, state, st)
        slide = boundary_slide(ctx.obj, state.grasp)
        fails = []
        for p in starts:
            p2, s, P, N = place_sliding(ctx.hand, slide, p, self.slide)
            out, no = self._usable(ctx, state, p2, s, P, N)
            if out is not None:
                return out, ""
            fails.append((p2.residual, no))
        res, no = min(fails, key=lambda x: x[0])
        return st, (f"{why}; with the contacts slid up to {self.slide * 1e3:.3g} mm along "
                    f"the boundary ({len(starts)} starts) the fingertips come within "
                    f"{res * 1e3:.3g} mm: {no}" + self._spans(ctx, state, st))

    @staticmethod
    def _spans(ctx: Context, state: State, st: State) -> str:
        """Each finger assignment tried that no palm can fit (:func:`span_fault`), when
        every one of them is such."""
        tried = sorted({tuple(p.fingers) for p in st.hand.placements})
        if not tried:
            return ""
        spans = tip_spans(ctx.hand)
        faults = [(f, span_fault(ctx.hand, state.grasp, f, spans)) for f in tried]
        if not all(x for _, x in faults):
            return ""
        return "; on the given contacts no palm fits: " + "; ".join(
            f"fingers {list(f)}: {x}" for f, x in faults[:2]) + (
            f" (and {len(faults) - 2} other assignments)" if len(faults) > 2 else "")


def reach_stages(safety: float | None = DEFAULT_SAFETY, seeds: int = PLACE_SEEDS,
                 assignments: int = MAX_ASSIGNMENTS, slide: float = REACH_SLIDE,
                 starts: int = REACH_STARTS) -> Stages:
    """The default stages of a run with any hand: closure, :class:`ReachPlaceHand`,
    :class:`~graspopt.pipeline.hand_stages.HandTorques` (``safety``, unitless >= 1 or
    None), :class:`~graspopt.pipeline.hand_stages.SkipPath`."""
    return Stages(closure=CheckClosure(), analysis=(
        ReachPlaceHand(seeds, assignments, slide, starts), HandTorques(safety)),
        plan=SkipPath())
