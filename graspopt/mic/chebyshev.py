"""The Chebyshev-centre LP: the MIC of a convex polygon through the solver layer.

.. math::

    \\max_{c, r} \\; r \\quad \\text{s.t.} \\quad n_j^\\top (c - a_j) \\ge r
    \\quad \\text{for every edge } j

with ``n_j`` the inward unit normal and ``a_j`` a point of edge ``j``. Only
for convex polygons: for a non-convex one the edge lines cut through the
object and the LP answers a different question, so it is refused.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import AccuracyWarning, MethodError, SolverError
from ..geometry import Object2D
from ..solvers import ConicProblem, Status, default_solver, solve
from .result import InscribedCircle, contact_arrays, gap_tolerance, make_circle

__all__ = ["build_chebyshev_lp", "chebyshev_mic"]


def local_origin(obj: Object2D) -> np.ndarray:
    """The point (m) the LP's centre is measured from: the centre of the bounding box, so
    the LP of an object far from its frame's origin is that of the object at the origin."""
    x0, y0, x1, y1 = obj.bounds
    return np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])


def build_chebyshev_lp(obj: Object2D) -> ConicProblem:
    """The LP in variables ``(cx, cy, r)`` (m, the centre from :func:`local_origin`):
    minimise ``-r`` subject to ``-n_j . c + r <= -n_j . (a_j - o)``."""
    if not obj.is_convex:
        why = "it has holes" if obj.holes else f"it has {len(obj.reflex_vertices)} reflex vertices"
        raise MethodError(
            f"the Chebyshev-centre LP needs a convex polygon, and this object is not ({why}); "
            "use method='exact'"
        )
    seg = obj.segments
    n = seg.normal
    G = np.c_[-n, np.ones(len(n))]
    h = -(n * (seg.a - local_origin(obj))).sum(axis=1)
    return ConicProblem.from_blocks([0.0, 0.0, -1.0], ineq=(G, h), name="chebyshev_mic")


def chebyshev_mic(obj: Object2D, solver: str | None = None, **settings) -> InscribedCircle:
    """Solve the Chebyshev LP with ``solver``; the contacts are read from the geometry
    at its centre (:func:`.result.contact_arrays`, as for every method), within the
    solver's accuracy (``1e-7`` of the size, or ten times the gap between the LP's
    radius and the centre's true clearance).

    An answer is right only when its contacts hold the circle in place (not
    ``"separable"``: the KKT condition of the LP, read off the geometry) and the backend
    calls it optimal; otherwise the LP is solved again with the default backend, with an
    :class:`~graspopt.errors.AccuracyWarning` (or, from the default backend, the warning
    alone: the radius may be below the largest)."""
    prob = build_chebyshev_lp(obj)
    circle = _circle(obj, prob, solve(prob, solver=solver, **settings))
    why = _doubt(circle)
    name = default_solver("lp")
    if why and solver not in (None, name):  # say so, and solve it right
        warnings.warn(f"Chebyshev LP: {circle.solver_result.solver} {why}; solved again "
                      f"with {name}", AccuracyWarning, stacklevel=3)
        circle = _circle(obj, prob, solve(prob, solver=name))
        why = _doubt(circle)
    if why:
        warnings.warn(f"Chebyshev LP: {circle.solver_result.solver} {why}: the radius may be "
                      "below the largest", AccuracyWarning, stacklevel=3)
    return circle


def _doubt(circle: InscribedCircle) -> str:
    """Why an LP circle may not be the largest (empty: no reason)."""
    res = circle.solver_result
    if res.status is not Status.OPTIMAL:
        return f"returned {res.status.value} ({res.native_status})"
    if circle.separation == "separable":  # the contacts let the circle move and grow
        return "returned a centre whose contacts do not hold the circle (separable)"
    return ""


def _circle(obj: Object2D, prob: ConicProblem, res) -> InscribedCircle:
    """The circle at the LP's centre: its radius the centre's true clearance, its contacts
    read from the geometry there by the same routine as every method (to the solver's
    accuracy), not from the duals (degenerate at a square's centre)."""
    if res.status not in (Status.OPTIMAL, Status.OPTIMAL_INACCURATE):
        raise SolverError(
            f"the Chebyshev LP of a valid convex polygon must be solvable, but {res.solver} "
            f"returned {res.status.value} ({res.native_status}); try another solver",
            problem=prob, result=res,
        )
    c = np.array(res.x[:2], dtype=float) + local_origin(obj)
    r = float(obj.segments.closest(c)[0].min())
    gap = abs(float(res.x[2]) - r)
    contacts = contact_arrays(obj, c, r, rel_tol=max(1e-7, 10.0 * gap / obj.size))
    return make_circle(c, r, contacts, "lp", solver_result=res,
                       info={"solver": res.solver, "status": res.status.value},
                       gap_tol=gap_tolerance(obj, r))
