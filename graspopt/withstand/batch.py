""":func:`graspopt.max_wrench_scale` of many grasps in one call (the same answers).

:func:`scales_of` builds each grasp's force model as the one-at-a-time call
does (:func:`graspopt.forces.force_model`, the moment rows over its length
and about its centre, as :func:`~graspopt.withstand.queries.build_scale_problem`
writes them), solves every grasp's LPs along every direction with the
compiled, certified simplex of :mod:`.scale_kernel`, and hands each LP that
simplex does not certify to :func:`graspopt.max_wrench_scale` itself.
"""

from __future__ import annotations

import numpy as np

from ..contacts import Grasp
from ..forces import force_model
from .queries import _directions, _warn_unbounded, max_wrench_scale
from .scale_kernel import OK, UNBOUNDED, scale_lps

__all__ = ["scales_of"]


def _inputs(models: list, D: np.ndarray) -> tuple:
    """The kernel's arrays of models of one contact count."""
    G = np.stack([m.G_local for m in models])
    L = np.array([m.length for m in models])
    G[:, 2] /= L[:, None]
    Dl = np.stack([m.to_local(D) for m in models])
    Dl[:, :, 2] /= L[:, None]
    with_t = models[0].T is not None
    T = np.stack([m.T for m in models]) if with_t else None
    lim = [m.limits for m in models]
    return (G, Dl, np.stack([lm.mu for lm in lim]), np.array([lm.f_min for lm in lim]),
            np.array([lm.f_max for lm in lim]), T, np.array([lm.tau_max for lm in lim]))


def scales_of(grasps: list[Grasp], directions: object, kws: list[dict],
              limits: dict) -> np.ndarray:
    """``max_wrench_scale(grasps[i], directions, **kws[i], **limits)`` for every ``i``,
    shape (len(grasps), m): the LPs by one certified compiled simplex, the ones it does
    not certify by :func:`graspopt.max_wrench_scale`.

    Parameters
    ----------
    grasps : list of Grasp
    directions : array_like, shape (m, 3)
        Wrench directions (fx, fy, mz; N, N, N m), nonzero.
    kws : list of dict
        Per grasp ``{"hand": MDH, "ik": IKSolution}``, ``{"hand": Hand, "ik": Placement}``
        (any other hand: its LPs by :func:`graspopt.max_wrench_scale`) or ``{}``.
    limits : dict
        ``mu``, ``f_min``, ``f_max``, ``tau_max`` as in :func:`graspopt.max_wrench_scale`.
    """
    D = _directions(directions)
    out = np.full((len(grasps), len(D)), np.nan)
    models = []
    for g, kw in zip(grasps, kws, strict=True):
        m = force_model(g, kw.get("hand"), kw.get("ik"), **limits)
        if not np.isfinite(m.limits.f_max):  # f_max bounds every contact's polygon
            _warn_unbounded(m, "max_wrench_scale")
        models.append(m)
    groups: dict[tuple, list[int]] = {}
    for i, m in enumerate(models):
        if m.any_hand:  # limits per joint, not the kernel's one: the LPs themselves
            out[i] = max_wrench_scale(grasps[i], D, **kws[i], **limits)
            continue
        groups.setdefault((m.k, m.T is not None), []).append(i)
    for idx in groups.values():
        s, st = scale_lps(*_inputs([models[i] for i in idx], D))
        rows = np.asarray(idx)
        out[rows] = np.where(st == UNBOUNDED, np.inf, s)
        for j, d in zip(*np.nonzero((st != OK) & (st != UNBOUNDED)), strict=True):
            i = idx[j]  # not certified: the LP decides
            out[i, d] = max_wrench_scale(grasps[i], D[d], **kws[i], **limits)[0]
    return out
