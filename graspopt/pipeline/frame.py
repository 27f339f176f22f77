"""The frame a pipeline selects its grasp in: the object's canonical frame, so that the
grasp moves with the object.

The selection (the MIC, :func:`~graspopt.select_grasp` and the candidate generators) makes
discrete choices: which three of four contacts of a circle that touches four, which of
two local circles of equal radius, whether a circle's contacts are inseparable to within
a tolerance. Made on the object as given, rounding decides them, and rounding changes
when the object is turned or moved: a cross turned 37 degrees or moved 10 km got
another grasp. :func:`selection_frame` gives the object in its canonical frame
(:func:`~graspopt.geometry.canonical2d.canonical_object`: the same coordinates, bit for bit,
for every rigid motion of it), the selection runs there, and
:meth:`SelectionFrame.grasp`, :meth:`~SelectionFrame.circle` and
:meth:`~SelectionFrame.candidates` turn what it chose back into the object's frame, where
every later stage (closure, IK or placement, forces, torques, path) works on the object
as given.

The canonical copy's coordinates are rounded to 1 nm (finer for objects under 1 cm), so
the circle handed back lies within about a nanometre of the given object's (the report's
``mic`` is the canonical circle turned back); the contacts are put back on the given
object's boundary (the closest point), where every later stage checks them. A caller's own
``selector`` or ``generators`` are given the object as it is (they may rely on its
coordinates): then the selection is not frame-free.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from ..contacts import Grasp
from ..geometry import Object2D
from ..geometry.canonical2d import PlaneMotion, canonical_object
from ..mic import InscribedCircle
from .candidates import Candidate

__all__ = ["SelectionFrame", "selection_frame", "FRAMES"]

#: Where a pipeline selects: the canonical frame, or the object's coordinates as given.
FRAMES = ("canonical", "given")
#: A contact turned back within this (relative to the object's size) of the given object's
#: boundary is put on it (the canonical grid's rounding is 1e-9 m, 1e-7 of the size at
#: most; a contact farther off, which no generator makes, is kept as it is).
ON_BOUNDARY = 1e-6


def _frozen(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.setflags(write=False)


@dataclass(frozen=True)
class SelectionFrame:
    """The object the selection reads and the motion from its frame to the caller's.

    Attributes
    ----------
    obj : Object2D
        The canonical copy, or the caller's object when ``motion`` is None.
    motion : PlaneMotion or None
        Canonical frame -> the object's frame; None: the selection is in the object's own
        frame (every map below is the identity).
    given : Object2D or None
        The caller's object (with ``motion``): the contacts turned back are put on its
        boundary.
    """

    obj: Object2D
    motion: PlaneMotion | None = None
    given: Object2D | None = None

    def point_in(self, p: object) -> np.ndarray:
        """A point ``(2,)`` (m) of the object's frame in the selection's."""
        p = np.asarray(p, dtype=float)
        return p if self.motion is None else self.motion.points_back(p)

    def vector_in(self, v: object) -> np.ndarray:
        """A direction ``(2,)`` of the object's frame in the selection's."""
        v = np.asarray(v, dtype=float)
        return v if self.motion is None else self.motion.vectors_back(v)

    def circle(self, m: InscribedCircle) -> InscribedCircle:
        """The selection's circle in the object's frame, its contacts sorted by angle about
        its centre there (as every MIC method sorts them)."""
        if self.motion is None:
            return m
        M = self.motion
        c = M.points(m.center)
        P, N = M.points(m.contact_points), M.vectors(m.contact_normals)
        v = P - c
        order = np.argsort(np.arctan2(v[:, 1], v[:, 0]), kind="stable")
        P, N, V = P[order], N[order], np.asarray(m.contact_is_vertex)[order]
        ties = tuple(M.points(t) for t in m.ties)
        _frozen(c, P, N, V, *ties)
        return InscribedCircle.from_arrays(c, m.radius, P, N, V, m.separation, m.max_gap,
                                           m.method, ties, m.solver_result, dict(m.info))

    def grasp(self, g: Grasp) -> Grasp:
        """A grasp of the selection's frame in the object's (contacts, normals and moment
        origin moved; the circle in its ``info["mic"]`` too; its ``info["closure"]``
        dropped, a certificate in the selection's frame)."""
        if self.motion is None:
            return g
        M = self.motion
        # the closure check's certificate (a Farkas ray, duals) is a wrench of the
        # selection's frame: left out, so the turned grasp's closure is checked again
        info = {k: v for k, v in g.info.items() if k != "closure"}
        if isinstance(info.get("mic"), InscribedCircle):
            info["mic"] = self.circle(info["mic"])
        return Grasp(self._on_boundary(M.points(g.points)), M.vectors(g.normals), mu=g.mu,
                     model=g.model, torque_scale=g.torque_scale, origin=M.points(g.origin),
                     info=info)

    def _on_boundary(self, P: np.ndarray) -> np.ndarray:
        """Points ``(k, 2)`` (m) within the grid's rounding of the given object's boundary
        moved onto it (the closest point of the nearest segment: ``Object2D.locate``)."""
        o = self.given
        out = np.empty_like(P)
        for i, p in enumerate(P):
            q, _ = o.boundary_point(*o.locate(p))
            out[i] = q if float(np.hypot(*(q - p))) <= ON_BOUNDARY * o.size else p
        return out

    def candidates(self, cands: Iterable[Candidate]) -> Iterator[Candidate]:
        """The generators' candidates, their grasps in the object's frame (lazily)."""
        for c in cands:
            yield c if self.motion is None or c.grasp is None else \
                dataclasses.replace(c, grasp=self.grasp(c.grasp))


def selection_frame(obj: Object2D, canonical: bool = True) -> SelectionFrame:
    """The frame to select a grasp of ``obj`` in: its canonical frame when ``canonical``
    (and the object has a canonical copy), else its own (module docstring)."""
    found = canonical_object(obj) if canonical else None
    return SelectionFrame(obj) if found is None else SelectionFrame(*found, given=obj)
