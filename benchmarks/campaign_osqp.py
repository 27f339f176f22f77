"""Campaign 4: an inaccurate backend (OSQP) never says yes where the answer is no.

For grasps of the bundled objects and random wrench directions, the largest scale the
default (exact) route finds is ``s``; ``withstands`` and ``distribute_forces`` with
``solver="osqp"`` are asked at ``0.5 s`` (must be yes), ``(1 - 1e-3) s`` (either: OSQP
may not certify so close) and ``(1 + 1e-3) s`` (must be no: a yes there is a
``silent wrong``). ``maximal_inscribed_circle(method="lp", solver="osqp")`` on convex
polygons must give the exact method's radius within 1e-6 of its size (or a refusal).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from campaign_common import Outcome, attempt

import graspopt as go

OBJECTS = ("triangle_345", "L_shape", "noisy_star_10", "rectangle_2x1", "regular_5gon")
CONVEX = ("triangle_345", "rectangle_2x1", "regular_5gon", "regular_8gon", "square",
          "ellipse_64")


def _answer(case: str, got: object, want: bool | None) -> Outcome:
    how, v = got
    if how == "raw":
        return Outcome(case, "raw error", f"{type(v).__name__}: {str(v)[:160]}")
    if how == "refused" or want is None:
        return Outcome(case, "ok")
    yes = bool(np.asarray(v).ravel()[0]) if not hasattr(v, "feasible") else bool(v.feasible)
    return Outcome(case, "ok") if yes == want else Outcome(
        case, "silent wrong", f"answered {'yes' if yes else 'no'}, the exact answer "
        f"{'yes' if want else 'no'}")


def osqp_cases(mode: str) -> Iterator[Outcome]:
    """withstands, distribute_forces and the LP MIC on OSQP against the exact answers."""
    rng = np.random.default_rng(7)
    n = 4 if mode == "quick" else 24
    lim = {"f_max": 10.0}
    for name in OBJECTS:
        obj = go.as_object(f"problems/objects/{name}.json")
        g = go.select_grasp(obj, mu=0.5)
        L = float(np.ptp(obj.exterior, axis=0).max())
        dirs = rng.normal(size=(n, 3)) * [1, 1, L]
        s = go.max_wrench_scale(g, dirs, **lim)
        for k in np.flatnonzero(np.isfinite(s) & (s > 0)):
            for f, want in ((0.5, True), (1 - 1e-3, None), (1 + 1e-3, False)):
                w = f * s[k] * dirs[k]
                yield _answer(f"withstands osqp {name} {f:g} s",
                              attempt(lambda w=w, g=g: go.withstands(g, w[None], solver="osqp",
                                                                **lim)), want)
                yield _answer(f"distribute_forces osqp {name} {f:g} s",
                              attempt(lambda w=w, g=g: go.distribute_forces(g, w, solver="osqp",
                                                                       **lim)), want)
    for name in CONVEX:
        obj = go.as_object(f"problems/objects/{name}.json")
        r0 = go.maximal_inscribed_circle(obj).radius
        L = float(np.ptp(obj.exterior, axis=0).max())
        how, r = attempt(lambda obj=obj: go.maximal_inscribed_circle(obj, method="lp",
                                                                     solver="osqp"))
        case = f"maximal_inscribed_circle lp osqp {name}"
        if how == "raw":
            yield Outcome(case, "raw error", f"{type(r).__name__}: {str(r)[:160]}")
        elif how == "value" and abs(r.radius - r0) > 1e-6 * L:
            yield Outcome(case, "silent wrong", f"radius {r.radius:.9g}, exact {r0:.9g}")
        else:
            yield Outcome(case, "ok")
