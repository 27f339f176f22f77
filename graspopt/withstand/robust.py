"""Robust quality: a grasp's capacity under small perturbations of the model.

The capacity along a direction ``d`` is the largest load ``s d`` the grasp
withstands (:func:`graspopt.max_wrench_scale`). Here it is recomputed for
perturbed grasps:

- each contact moved ``shift`` (default 3 mm) either way along the boundary;
- the friction coefficient scaled by ``1 +- mu_rel`` (default 20 %);
- the palm pose off by ``pose_error = (dx, dy, dphi)`` (default 1 mm, 1 mm,
  0.01 rad) either way: the contacts move rigidly with the hand and land on
  the nearest boundary points;

with the hand's IK re-solved for each moved grasp (same labelling, the
solution nearest the nominal joints; none: capacity 0). The robust
capacity is the worst over the perturbations, per direction.

Each grasp's capacities along all directions come from one prepared
problem re-solved with a new right-hand side (the solver layer's warm
re-solves): the homogeneous form

.. math::

    \\min_{x, t} t \\quad \\text{s.t.} \\quad G x = -d, \\quad |f_t| \\le \\mu f_n,
    \\quad 0 \\le f_n \\le t f_{max}, \\quad |T x| \\le t \\tau_{max}

gives ``s = 1 / t`` (``inf`` at ``t = 0``, 0 when infeasible), the same
number as the scale LP with ``f_min = 0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array
from ..contacts import Grasp
from ..errors import InvalidInputError, SolverError
from ..forces import force_model
from ..geometry import Object2D
from ..hand import MDH, Hand, IKSolution, Placement, solve_ik
from ..solvers import ConicProblem, Status, prepare
from .conditioning import default_normal_force_limit

__all__ = ["RobustCapacity", "robust_capacity", "capacities", "model_capacities",
           "perturbed_grasps", "perturbed_capacities"]


@dataclass(frozen=True)
class RobustCapacity:
    """Capacities (N per unit direction) of the nominal and perturbed grasps.

    Attributes
    ----------
    nominal : ndarray (m,)
    perturbed : ndarray (P, m)
        One row per perturbation, labelled by ``labels``.
    labels : tuple of str
    worst : ndarray (m,)
        ``min(nominal, perturbed.min(0))``.
    """

    nominal: np.ndarray
    perturbed: np.ndarray
    labels: tuple
    worst: np.ndarray

    @property
    def quality(self) -> float:
        """The robust quality: the smallest worst-case capacity over the directions."""
        return float(np.min(self.worst))

    @property
    def retained(self) -> float:
        """Smallest ``worst / nominal`` over the directions with a finite nominal."""
        ok = np.isfinite(self.nominal) & (self.nominal > 0)
        return float(np.min(self.worst[ok] / self.nominal[ok])) if ok.any() else float("nan")


def _rows(model) -> tuple[np.ndarray, np.ndarray]:
    """The homogeneous capacity LP of one force model: ``(A_eq (3, n + 1), G (r, n + 1))``
    over ``(x, t)``, with ``A_eq (x, t) = -d`` and ``G (x, t) <= 0``."""
    lim = model.limits
    k, n = model.k, 2 * model.k
    rows = []
    for j in range(k):  # friction: -mu f_n +- f_t <= 0, and f_n >= f_min
        for sgn in (1.0, -1.0):
            r = np.zeros(n + 1)
            r[2 * j], r[2 * j + 1] = -lim.mu[j], sgn
            rows.append(r)
        r = np.zeros(n + 1)
        r[2 * j] = -1.0
        rows.append(r)
        if np.isfinite(lim.f_max):
            r = np.zeros(n + 1)
            r[2 * j], r[-1] = 1.0, -lim.f_max
            rows.append(r)
    if model.T is not None and np.ndim(lim.tau_max) == 0 and np.isfinite(lim.tau_max):
        for sgn in (1.0, -1.0):
            rows.extend(np.c_[sgn * model.T, -np.full(3, lim.tau_max)])
    elif model.T is not None and np.ndim(lim.tau_max) == 1:  # any hand: a limit per joint
        keep = np.isfinite(lim.tau_max)
        for sgn in (1.0, -1.0):
            rows.extend(np.c_[sgn * model.T[keep], -lim.tau_max[keep]])
    r = np.zeros(n + 1)
    r[-1] = -1.0
    rows.append(r)
    return np.c_[model.G_local, np.zeros(3)], np.array(rows)  # moments about model.center


def _batch(models: list) -> tuple[ConicProblem, list[slice]]:
    """One LP holding every model's homogeneous problem as a block of its own, the cost the
    sum of their ``t``: separable, so its optimum has every block at its own optimum."""
    parts = [_rows(m) for m in models]
    widths = [eq.shape[1] for eq, _ in parts]
    cols = np.cumsum([0, *widths])
    n = int(cols[-1])
    Aeq = np.zeros((3 * len(parts), n))
    G = np.zeros((sum(g.shape[0] for _, g in parts), n))
    q = np.zeros(n)
    r0 = 0
    for b, (eq, g) in enumerate(parts):
        c = slice(int(cols[b]), int(cols[b + 1]))
        Aeq[3 * b:3 * b + 3, c] = eq
        G[r0:r0 + g.shape[0], c] = g
        r0 += g.shape[0]
        q[c.stop - 1] = 1.0
    prob = ConicProblem.from_blocks(q, eq=(Aeq, np.zeros(len(Aeq))), ineq=(G, np.zeros(len(G))),
                                    name="capacity")
    return prob, [slice(int(cols[b]), int(cols[b + 1])) for b in range(len(parts))]


def model_capacities(models: list, directions: np.ndarray, solver: str | None = None
                     ) -> np.ndarray:
    """Capacity of each force model along each direction, shape (len(models), m).

    All models go into one LP (:func:`_batch`), prepared once and re-solved per
    direction with a new right-hand side; a direction some model cannot resist at all
    (the joint LP infeasible) is solved model by model, that model's capacity 0.
    """
    D = np.atleast_2d(np.asarray(directions, dtype=float))
    out = np.empty((len(models), len(D)))
    if not models:
        return out
    prob, cols = _batch(models)
    prep = prepare(prob, solver=solver)
    n_eq = 3 * len(models)
    for i, d in enumerate(D):
        b = prob.b.copy()  # each model's direction about its own centre (its G_local)
        b[:n_eq] = -np.concatenate([m.to_local(d) for m in models])
        r = prep.solve(b=b)
        if r.found:
            for k, c in enumerate(cols):
                x = r.x[c]
                t = float(x[-1])
                out[k, i] = np.inf if t <= 1e-9 * max(1.0, np.abs(x[:-1]).max()) else 1.0 / t
        elif r.status is Status.INFEASIBLE and len(models) > 1:
            out[:, i] = [model_capacities([m], d[None], solver)[0, 0] for m in models]
        elif r.status is Status.INFEASIBLE:
            out[0, i] = 0.0
        else:
            raise SolverError(f"{r.solver} returned {r.status.value} on direction {i}",
                              problem=prob, result=r)
    return out


def capacities(grasp: Grasp, directions: np.ndarray, hand: MDH, ik: IKSolution,
               solver: str | None = None, **limits) -> np.ndarray:
    """Capacity along each direction (m,), one prepared problem re-solved per direction."""
    return model_capacities([force_model(grasp, hand, ik, **limits)], directions, solver)[0]


def _moved(obj: Object2D, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    P, N = [], []
    for p in pts:
        j, t = obj.locate(p)
        q, n = obj.boundary_point(j, t)
        P.append(q)
        N.append(n)
    return np.array(P), np.array(N)


def perturbed_grasps(obj: Object2D, grasp: Grasp, shift: float = 3e-3,
                     mu_rel: float = 0.2, pose_error: object = (1e-3, 1e-3, 0.01)):
    """``(label, grasp)`` pairs of the perturbations (see the module docstring)."""
    if not (shift >= 0 and 0 <= mu_rel < 1):
        raise InvalidInputError("need shift >= 0 (m) and 0 <= mu_rel < 1")
    pe = np.asarray(pose_error, dtype=float)
    if pe.shape != (3,) or np.any(pe < 0):
        raise InvalidInputError("pose_error must be (dx, dy, dphi) >= 0 (m, m, rad)")
    kw = dict(model=grasp.model, origin=grasp.origin, torque_scale=grasp.torque_scale)
    out = []
    for k in range(grasp.k):
        for sgn in (1, -1):
            if shift == 0:
                continue
            j, t = obj.locate(grasp.points[k])
            p, n = obj.walk(j, t, sgn * shift)
            P, N = grasp.points.copy(), grasp.normals.copy()
            P[k], N[k] = p, n
            out.append((f"contact {k} {sgn * shift * 1e3:+.1f} mm", Grasp(P, N, mu=grasp.mu,
                                                                            **kw)))
    for f in (1 - mu_rel, 1 + mu_rel):
        if mu_rel:
            out.append((f"mu x{f:.2f}", Grasp(grasp.points, grasp.normals, mu=grasp.mu * f,
                                              **kw)))
    c = grasp.points.mean(0)
    for axis in range(3):
        for sgn in (1, -1):
            if pe[axis] == 0:
                continue
            dx = np.zeros(3)
            dx[axis] = sgn * pe[axis]
            R = np.array([[np.cos(dx[2]), -np.sin(dx[2])], [np.sin(dx[2]), np.cos(dx[2])]])
            moved = (grasp.points - c) @ R.T + c + dx[:2]
            P, N = _moved(obj, moved)
            out.append((f"palm {'xyz'[axis] if axis < 2 else 'phi'} {sgn:+d}",
                        Grasp(P, N, mu=grasp.mu, **kw)))
    return out


#: Seeds of the contact placement that re-places any hand on a perturbed grasp.
PLACE_SEEDS = 4


def _nearest_placement(hand, g, ik):
    """The reachable placement of ``hand`` on ``g`` (same fingers) nearest ``ik``'s joints
    and palm, or None."""
    from ..hand import place_contacts

    sols = [p for p in place_contacts(hand, g, fingers=ik.fingers, seeds=PLACE_SEEDS)
            if p.reachable]
    if not sols:
        return None
    d = [max(np.abs(p.q - ik.q).max(), np.abs(p.rotation - ik.rotation).max(),
             np.abs(p.translation - ik.translation).max()) for p in sols]
    return sols[int(np.argmin(d))]


def _nearest_ik(hand, g, ik):
    if not isinstance(hand, MDH):
        return _nearest_placement(hand, g, ik)
    sols = solve_ik(hand, g, labelings=[ik.labeling])
    if not sols:
        return None
    d = [np.abs(np.mod(s.theta - ik.theta + np.pi, 2 * np.pi) - np.pi).max() for s in sols]
    return sols[int(np.argmin(d))]


def robust_capacity(obj: Object2D, grasp: Grasp, hand: MDH | Hand,
                    ik: IKSolution | Placement,
                    directions: object, shift: float = 3e-3, mu_rel: float = 0.2,
                    pose_error: object = (1e-3, 1e-3, 0.01), f_max: float | None = None,
                    solver: str | None = None) -> RobustCapacity:
    """Worst capacity over the perturbations of :func:`perturbed_grasps`.

    ``f_max`` (N) defaults to the hand's normal-force limit
    (:func:`~graspopt.withstand.conditioning.default_normal_force_limit`); with any other
    :class:`~graspopt.hand.Hand` (``ik`` a :class:`~graspopt.hand.Placement`) to none (its
    joints' limits bound the forces), each perturbed grasp held at the reachable
    placement nearest ``ik`` (:func:`~graspopt.hand.place_contacts` with the same fingers,
    :data:`PLACE_SEEDS` seeds; capacity 0 where none is reachable).
    """
    D = as_array("directions (fx, fy, mz)", directions, (None, 3), allow_vector=True)
    fmax = (float(f_max) if f_max is not None else default_normal_force_limit(hand)
            if isinstance(hand, MDH) else np.inf)
    pairs = perturbed_grasps(obj, grasp, shift, mu_rel, pose_error)
    nominal, P = perturbed_capacities(grasp, pairs, D, hand, ik, solver, fmax)
    worst = np.minimum(nominal, P.min(0)) if len(P) else nominal.copy()
    return RobustCapacity(nominal, P, tuple(label for label, _ in pairs), worst)


def perturbed_capacities(grasp: Grasp, pairs: list, directions: np.ndarray, hand: MDH,
                         ik: IKSolution, solver: str | None, f_max: float
                         ) -> tuple[np.ndarray, np.ndarray]:
    """``(nominal (m,), perturbed (P, m))``: the capacities of ``grasp`` at ``ik`` and of
    :func:`perturbed_grasps`' ``(label, grasp)`` pairs, each held at the IK solution
    nearest ``ik`` (capacity 0 where none exists; a friction perturbation keeps ``ik``),
    all in one batch (:func:`model_capacities`)."""
    models, where = [force_model(grasp, hand, ik, f_max=f_max)], []
    for label, g in pairs:
        s = _nearest_ik(hand, g, ik) if not label.startswith("mu") else ik
        where.append(None if s is None else len(models))
        if s is not None:
            models.append(force_model(g, hand, s, f_max=f_max))
    C = model_capacities(models, directions, solver)
    P = np.array([np.zeros(len(C[0])) if w is None else C[w] for w in where]) if where \
        else np.zeros((0, len(C[0])))
    return C[0], P


def physics_rank(obj: Object2D, grasp: Grasp, hand: MDH, solutions: list,
                 directions: object, touch_tol: float = 1e-3,
                 solver: str | None = None) -> list[tuple[tuple, IKSolution, dict]]:
    """Hand configurations of one grasp ordered by what physics rewards.

    The key, smallest first: flagged (ill-conditioned, a finger through its axis or a
    fingertip within ``touch_tol`` (m) of a second feature: the pipeline's model flags),
    then the robust quality (largest first). Returns ``(key, ik, info)`` triples;
    ``info`` holds the :class:`~graspopt.withstand.conditioning.Conditioning`, the
    second touches and the :class:`RobustCapacity`.
    """
    from ..hand.touch import secondary_touches
    from .conditioning import conditioning

    out = []
    for s in solutions:
        c = conditioning(grasp, hand, s)
        t = secondary_touches(hand, obj, grasp, s, tol=touch_tol)
        rc = robust_capacity(obj, grasp, hand, s, directions, solver=solver)
        flagged = (not c.well_conditioned) or bool(t)
        out.append(((int(flagged), -rc.quality), s, {"conditioning": c, "touches": t,
                                                     "robust": rc}))
    out.sort(key=lambda r: r[0])
    return out
