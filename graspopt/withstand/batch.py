""":func:`graspopt.max_wrench_scale` of many grasps in one call (the same answers).

:func:`scales_of` builds each grasp's force model as the one-at-a-time call
does (:func:`graspopt.forces.force_model`, the moment rows over its length
and about its centre, as :func:`~graspopt.withstand.queries.build_scale_problem`
writes them), solves every grasp's LPs along every direction with the
compiled, certified simplex of :mod:`.scale_kernel`, and hands each LP that
simplex does not certify to :func:`graspopt.max_wrench_scale` itself. The MDH's
three-contact models of a batch are built on stacked arrays in one pass
(:func:`mdh_inputs`, the formulas of :func:`~graspopt.forces.force_model`: one model
is built to check the limits, the configurations are checked against their grasps
as :func:`~graspopt.forces.check_ik_matches` does), not one ``ForceModel`` each.
"""

from __future__ import annotations

import numpy as np

from .._validate import as_per_contact
from ..contacts import Grasp
from ..errors import InvalidInputError
from ..forces import force_model
from ..forces.model import IK_MATCH_TOL, MU_CAP
from ..hand import MDH, IKSolution
from .queries import _directions, _warn_unbounded, max_wrench_scale
from .scale_kernel import OK, UNBOUNDED, scale_lps

__all__ = ["scales_of", "mdh_inputs"]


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


def _rotations(iks: list[IKSolution]) -> np.ndarray:
    """``ik.rotation`` of every configuration, shape (B, 2, 2): ``R(phi)``, times
    ``diag(1, -1)`` where mirrored."""
    phi = np.array([ik.palm_pose[2] for ik in iks])
    c, s = np.cos(phi), np.sin(phi)
    m = np.where([ik.mirrored for ik in iks], -1.0, 1.0)
    return np.stack([np.stack([c, -s * m], -1), np.stack([s, c * m], -1)], -2)


# size: force_model's formulas for a batch in order (friction, limits, maps, torques, check)
def mdh_inputs(grasps: list[Grasp], iks: list[IKSolution], hand: MDH, D: np.ndarray,
               limits: dict) -> tuple | None:
    """The scale kernel's arrays of MDH configurations of three-contact grasps, built
    on stacked arrays: ``force_model(g, hand, ik, **limits)``'s ``G_local`` and ``T``,
    the moment row and the directions (about the contacts' centroid) over its
    ``length``, its friction and limits; None where the forces are unbounded
    (``f_max=inf``: the per-model route warns as the one-at-a-time call does).

    Parameters
    ----------
    grasps : list of Grasp
        ``B`` three-contact grasps (m).
    iks : list of IKSolution
        A configuration of each (``solve_ik(hand, g)``'s), checked against its grasp
        (InvalidInputError as :func:`~graspopt.forces.check_ik_matches`).
    hand : MDH
    D : ndarray, shape (m, 3)
        Wrench directions (N, N, N m), about the object origin.
    limits : dict
        ``mu``, ``f_min`` (N), ``f_max`` (N), ``tau_max`` (N m), checked by one
        :func:`~graspopt.forces.force_model`.
    """
    m0 = force_model(grasps[0], hand, iks[0], **limits)  # the limits, checked once
    lim = m0.limits
    if not np.isfinite(lim.f_max):
        return None
    B = len(grasps)
    P = np.stack([g.points for g in grasps])  # (B, 3, 2)
    n = np.stack([g.normals for g in grasps])
    t = np.stack([-n[..., 1], n[..., 0]], axis=-1)  # Grasp.tangents: rot90(n)
    if limits.get("mu") is None:
        mu = np.stack([g.mu for g in grasps])
    else:
        mu = np.tile(as_per_contact("mu (friction coefficient)", limits["mu"], 3, 0.0), (B, 1))
    mu = np.where([[g.model == "frictionless"] for g in grasps], 0.0, np.minimum(mu, MU_CAP))
    center = P.mean(axis=1)
    p = P - center[:, None]
    r = np.mean(np.linalg.norm(p, axis=2), axis=1)
    length = np.where(r > 0, 2.0 ** np.round(np.log2(np.where(r > 0, r, 1.0))), 1.0)
    G = np.zeros((B, 3, 6))
    G[:, 0, 0::2], G[:, 1, 0::2] = n[..., 0], n[..., 1]
    G[:, 0, 1::2], G[:, 1, 1::2] = t[..., 0], t[..., 1]
    G[:, 2, 0::2] = p[..., 0] * n[..., 1] - p[..., 1] * n[..., 0]
    G[:, 2, 1::2] = p[..., 0] * t[..., 1] - p[..., 1] * t[..., 0]
    G[:, 2] /= length[:, None]
    Dl = np.repeat(np.array(D, dtype=float)[None], B, axis=0)
    Dl[..., 2] -= center[:, None, 0] * Dl[..., 1] - center[:, None, 1] * Dl[..., 0]
    Dl[..., 2] /= length[:, None]
    lab = np.array([ik.labeling for ik in iks], dtype=np.intp)  # (B, 3)
    th = np.stack([ik.theta for ik in iks])
    al = np.stack([ik.alpha for ik in iks])
    R = _rotations(iks)
    placed = np.einsum("bki,bji->bkj", hand.contact_points(th, al), R) + np.stack(
        [ik.palm_pose[:2] for ik in iks])[:, None]
    err = np.max(np.linalg.norm(placed - np.take_along_axis(P, lab[..., None], 1), axis=2),
                 axis=1)
    if not np.all(err <= IK_MATCH_TOL):
        b = int(np.flatnonzero(~(err <= IK_MATCH_TOL))[0])
        raise InvalidInputError(
            f"ik is not a solution of this grasp: its fingertips touch {err[b] * 1e3:.3g} mm "
            f"away from the grasp's contacts (grasp {b}); pass an IKSolution that "
            "solve_ik(hand, grasp) returned")
    J = hand.jacobians(th, al)  # (B, 3, 2) palm frame
    rows = np.arange(B)[:, None]
    Tm = np.zeros((B, 3, 6))
    for c, v in enumerate((n, t)):
        f_palm = np.einsum("bai,bja->bji", R, v[rows, lab])  # R^T f of finger j's contact
        Tm[rows, np.arange(3)[None], 2 * lab + c] = np.einsum("bja,bja->bj", J, f_palm)
    full = np.full(B, 1.0)
    return G, Dl, mu, full * lim.f_min, full * lim.f_max, Tm, full * lim.tau_max


def _mdh_rows(grasps: list[Grasp], kws: list[dict]) -> list[int]:
    """The grasps configured by one MDH with its IK solutions on three contacts (the
    stacked models' rows); none when several hands are given."""
    rows = [i for i, (g, kw) in enumerate(zip(grasps, kws, strict=True))
            if isinstance(kw.get("hand"), MDH) and isinstance(kw.get("ik"), IKSolution)
            and g.k == 3 and len(kw["ik"].labeling) == 3]
    return rows if len({id(kws[i]["hand"]) for i in rows}) == 1 else []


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
    mdh = _mdh_rows(grasps, kws)
    got = mdh_inputs([grasps[i] for i in mdh], [kws[i]["ik"] for i in mdh],
                     kws[mdh[0]]["hand"], D, limits) if mdh else None
    if got is not None:  # bounded forces: the MDH's stacked models, the rest as below
        _solve(got, mdh, grasps, D, kws, limits, out)
        rest = sorted(set(range(len(grasps))) - set(mdh))
        if rest:
            out[rest] = scales_of([grasps[i] for i in rest], D, [kws[i] for i in rest],
                                  limits)
        return out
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
        _solve(_inputs([models[i] for i in idx], D), idx, grasps, D, kws, limits, out)
    return out


def _solve(inputs: tuple, idx: list[int], grasps: list[Grasp], D: np.ndarray, kws: list[dict],
           limits: dict, out: np.ndarray) -> None:
    """The kernel on one group's arrays into ``out`` rows ``idx``; what it does not
    certify decided by :func:`graspopt.max_wrench_scale`."""
    s, st = scale_lps(*inputs)
    out[np.asarray(idx)] = np.where(st == UNBOUNDED, np.inf, s)
    for j, d in zip(*np.nonzero((st != OK) & (st != UNBOUNDED)), strict=True):
        i = idx[j]  # not certified: the LP decides
        out[i, d] = max_wrench_scale(grasps[i], D[d], **kws[i], **limits)[0]
