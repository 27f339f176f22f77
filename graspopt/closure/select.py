"""Grasp synthesis from the maximal inscribed circle (thesis section 3.2).

- Inseparable MIC (contacts in no closed half-plane through the centre):
  three frictional contacts at its contact points (the three whose largest
  angular gap is smallest when there are more).
- Improperly separated MIC (antipodal contacts): with friction the two
  antipodal contacts already close (eq. 3.5); for three fingers, "closure by
  couples" (Figs 3.8, 3.9): keep one antipodal contact and place the other
  two on either side of its partner, so that their moments about the centre
  have opposite signs. When the MIC has a third contact (the exact method
  prefers such a circle, Fig 3.4) that contact is used instead.
- Frictionless, four fingers (Theorem 1): split one contact into two on
  either side along its edge, so that their moments about the centre are
  opposite; the contact split is the one with the longest free edge around
  it. Objects of the exception class of Fig 3.6 (parallel sides, arcs
  centred on the MIC centre) admit no such split: the grasp comes back with
  ``closed = False`` and the reason, never as a false closure.

Every grasp returned has been checked by :func:`force_closure`; the check
travels in ``grasp.info["closure"]``.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from .._validate import as_scalar
from ..contacts import Grasp
from ..errors import InvalidInputError
from ..geometry import Object2D, as_object
from ..mic import InscribedCircle, angular_gaps, maximal_inscribed_circle
from .closure import force_closure

__all__ = ["select_grasp", "couple_contacts"]


def _best_three(m: InscribedCircle) -> list[int]:
    if len(m.contacts) <= 3:
        return list(range(len(m.contacts)))
    best, best_gap = None, np.inf
    for tri in itertools.combinations(range(len(m.contacts)), 3):
        _, gaps = angular_gaps(m.center, m.points[list(tri)])
        if gaps.max() < best_gap - 1e-12:
            best, best_gap = list(tri), gaps.max()
    return best


def _finish(points, normals, mu, model, m, construction, solver, extra=None) -> Grasp:
    info: dict = {}
    g = Grasp(np.array(points), np.array(normals), mu=mu, model=model, origin=m.center,
              torque_scale=m.radius, info=info)
    # the grasp owns ``info``, filled here once its check is known
    info.update({"closure": force_closure(g, solver=solver), "mic": m,
                 "construction": construction})
    info.update(extra or {})
    return g


def couple_contacts(obj: Object2D, m: InscribedCircle, a: int, b: int, ds: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    """The contacts of closure by couples (Figs 3.8, 3.9): MIC contact ``a`` kept, two
    contacts ``ds`` (m) either side of MIC contact ``b`` along the boundary.

    Returns points (3, 2) (m) and inward normals (3, 2).
    """
    j, t = obj.locate(m.points[b])
    p1, n1 = obj.walk(j, t, ds)
    p2, n2 = obj.walk(j, t, -ds)
    return np.array([m.points[a], p1, p2]), np.array([m.normals[a], n1, n2])


def _couples(obj: Object2D, m: InscribedCircle, mu: float, solver) -> Grasp:
    """Two antipodal contacts: keep a, place two contacts around b with opposite moments."""
    pts, nrm = m.points, m.normals
    # the antipodal pair: largest angle between contact directions
    best = max(itertools.combinations(range(len(pts)), 2),
               key=lambda ij: -np.dot(nrm[ij[0]], nrm[ij[1]]))
    a, b = best
    if len(pts) >= 3:  # a third MIC contact (Fig 3.4): use it
        third = [k for k in range(len(pts)) if k not in best][0]
        g = _finish([pts[a], pts[b], pts[third]], [nrm[a], nrm[b], nrm[third]], mu,
                    "point_friction", m, "mic_three_contacts", solver)
        if g.info["closure"].closed:
            return g
    for frac in (0.25, 0.5, 0.75, 1.0, 0.125):
        ds = frac * m.radius
        P, N = couple_contacts(obj, m, a, b, ds)
        r1, r2 = P[1] - m.center, P[2] - m.center
        m1 = r1[0] * N[1, 1] - r1[1] * N[1, 0]
        m2 = r2[0] * N[2, 1] - r2[1] * N[2, 0]
        if m1 * m2 >= 0:
            continue
        g = _finish(P, N, mu, "point_friction", m, "closure_by_couples", solver,
                    {"offset": ds})
        if g.info["closure"].closed:
            return g
    return _finish(pts[:3] if len(pts) >= 3 else np.vstack([pts, pts[:1]]),
                   nrm[:3] if len(pts) >= 3 else np.vstack([nrm, nrm[:1]]), mu,
                   "point_friction", m, "closure_by_couples_failed", solver)


def _fig36(obj: Object2D, m: InscribedCircle) -> bool:
    """Every boundary normal passes through a centre of the MIC (anywhere along its
    slide) or is parallel to the antipodal contacts' normals: Fig 3.6's class."""
    seg = obj.segments
    pts, nrm = seg.a + 0.5 * seg.d, seg.normal  # an arc as chords: normals through its centre
    N = m.normals
    dots = N @ N.T
    i = int(np.unravel_index(np.argmin(dots), dots.shape)[0])
    if dots.min() > -1 + 1e-9:
        return False  # no antipodal pair
    ref = N[i]
    parallel = np.abs(np.abs(nrm @ ref) - 1) < 1e-9
    chord = np.sqrt(seg.length2)
    for c in [m.center] + [0.5 * (m.center + t) for t in m.ties]:
        r = pts - c
        mom = np.abs(r[:, 0] * nrm[:, 1] - r[:, 1] * nrm[:, 0]) / m.radius
        # a piece of an arc about c: its bisector passes through c, and it is short
        arc = (mom < 1e-6) & (chord < 0.2 * np.hypot(r[:, 0], r[:, 1]))
        if np.all(arc | parallel) and arc.any():
            return True
    return False


def _search_four(obj: Object2D, m: InscribedCircle, solver):
    """Best frictionless 4-subset of the MIC contacts (and of its slide's other end),
    each as it is or moved along the boundary, by the batched exact test."""
    from ..mic import contacts_at
    from .batch import closure_batch

    base = [(c.point, c.normal) for c in m.contacts]
    for t in m.ties:
        base += [(c.point, c.normal) for c in contacts_at(obj, t, m.radius)]
    cand = []
    for p, _ in base:
        j, t = obj.locate(p)
        for ds in (0.0, 0.3 * m.radius, -0.3 * m.radius, 0.6 * m.radius, -0.6 * m.radius):
            cand.append(obj.walk(j, t, ds) if ds else obj.boundary_point(j, t))
    P = np.array([c[0] for c in cand])
    N = np.array([c[1] for c in cand])
    subsets = np.array(list(itertools.combinations(range(len(cand)), 4)))
    if not len(subsets):
        return None
    r = P[subsets] - m.center  # (S, 4, 2)
    n = N[subsets]
    mom = (r[..., 0] * n[..., 1] - r[..., 1] * n[..., 0]) / m.radius
    W = np.concatenate([np.transpose(n, (0, 2, 1)), mom[:, None, :]], axis=1)  # (S, 3, 4)
    closed, eps = closure_batch(W)
    if not closed.any():
        return None
    k = int(np.argmax(eps))
    sel = subsets[k]
    return _finish(P[sel], N[sel], 0.0, "frictionless", m, "four_contact_search", solver,
                   {"epsilon_l1": float(eps[k])})


def _frictionless_four(obj: Object2D, m: InscribedCircle, solver) -> Grasp:
    idx = _best_three(m)
    pts, nrm = m.points[idx], m.normals[idx]
    if len(idx) == 2:  # improper: split both sides around one contact of the pair
        pts, nrm = np.vstack([pts, pts[1:]]), np.vstack([nrm, nrm[1:]])
    seg = obj.segments
    L = np.sqrt(seg.length2)
    # free edge around each contact: distance to its edge's nearer end
    cands = []
    for k in range(len(pts)):
        j, t = obj.locate(pts[k])
        room = min(t, 1 - t) * L[j]
        cands.append((room, k, j, t))
    cands.sort(reverse=True)
    for room, k, j, t in cands:
        for frac in (0.5, 0.25, 0.75, 0.1):
            ds = frac * min(room, m.radius) if room > 1e-9 * obj.size else frac * m.radius
            p1, n1 = obj.walk(j, t, ds)
            p2, n2 = obj.walk(j, t, -ds)
            others = [i for i in range(len(pts)) if i != k][:2]
            P = [pts[others[0]], pts[others[1]], p1, p2]
            N = [nrm[others[0]], nrm[others[1]], n1, n2]
            g = _finish(P, N, 0.0, "frictionless", m, "theorem1_split", solver,
                        {"split_contact": k, "offset": ds})
            if g.info["closure"].closed:
                return g
    exception = _fig36(obj, m)
    reason = ("exception class of Fig 3.6: parallel sides and arcs centred on the MIC centre; "
              "no frictionless closure by splitting a MIC contact") if exception else \
        "no split of a MIC contact gave frictionless closure"
    # closure elsewhere (Fig 3.7): search moved and slide-end contacts
    found = _search_four(obj, m, solver)
    if found is not None and found.info["closure"].closed:
        return found.with_(info={**found.info, "theorem1": reason,
                                 "exception": "fig3_6" if exception else None})
    return g.with_(info={**g.info, "construction": "theorem1_failed", "reason": reason,
                         "exception": "fig3_6" if exception else None})


#: Largest distance of a given MIC's contacts from the object's boundary, relative to its size.
MIC_ON_OBJECT_TOL = 1e-6


def _check_mic(obj: Object2D, mic: object) -> InscribedCircle:
    """Refuse a MIC that is not an InscribedCircle of ``obj`` (InvalidInputError)."""
    if not isinstance(mic, InscribedCircle):
        raise InvalidInputError(f"mic must be an InscribedCircle (maximal_inscribed_circle(obj))"
                                f", got {type(mic).__name__}")
    if len(mic.contacts) == 0:
        raise InvalidInputError("mic has no contacts; compute it with a method that extracts "
                                "them (maximal_inscribed_circle(obj))")
    off = float(np.max(obj.segments.distance(mic.points)))
    if not off <= MIC_ON_OBJECT_TOL * obj.size or not bool(obj.contains(mic.center)):
        raise InvalidInputError(f"mic is not a circle of this object: its contacts lie up to "
                                f"{off * 1e3:.3g} mm off the boundary; pass "
                                "maximal_inscribed_circle(obj) of the same object")
    return mic


def select_grasp(obj: Any, mu: float = 0.5, fingers: int = 3, solver: str | None = None,
                 mic: InscribedCircle | None = None) -> Grasp:
    """The thesis's MIC grasp for ``obj``.

    Parameters
    ----------
    obj : anything :func:`graspopt.as_object` takes
        The object (m).
    mu : float
        Friction coefficient of the contacts (3 fingers); ``fingers=4``
        requires ``mu=0`` (the frictionless construction of Theorem 1).
    fingers : {3, 4}
        Number of contacts.
    solver : str, optional
        LP backend for the closure check.
    mic : InscribedCircle, optional
        A precomputed MIC (default: the exact one).

    Returns
    -------
    Grasp
        With moments about the MIC centre (``origin``), torque scale the MIC
        radius, and ``info`` holding ``closure`` (the check), ``mic``,
        ``construction`` and, when closure failed, ``reason``.
    """
    o = as_object(obj)
    if fingers not in (3, 4):
        raise InvalidInputError(f"fingers must be 3 or 4, got {fingers}")
    mu = as_scalar("mu (the friction coefficient)", mu, low=0.0)
    if fingers == 4 and mu != 0:
        raise InvalidInputError("fingers=4 is the frictionless construction: pass mu=0")
    if fingers == 3 and not mu > 0:
        raise InvalidInputError("three contacts need friction (mu > 0) to close a planar "
                                "object; use fingers=4 with mu=0 for frictionless closure")
    m = maximal_inscribed_circle(o) if mic is None else _check_mic(o, mic)
    if fingers == 4:
        return _frictionless_four(o, m, solver)
    if m.separation == "inseparable":
        idx = _best_three(m)
        g = _finish(m.points[idx], m.normals[idx], mu, "point_friction", m, "mic_inseparable",
                    solver)
        if g.info["closure"].closed:
            return g
    return _couples(o, m, mu, solver)
