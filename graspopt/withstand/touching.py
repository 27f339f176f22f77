"""Capacity with every place a fingertip touches the object modelled as a contact.

graspopt's force model has one contact per fingertip. Where a fingertip
also touches a second feature (:func:`graspopt.hand.touch.fingertip_touches`),
that touch carries force too: here each touch is a point contact with
friction, the finger's joint torque is the sum of the moments of all its
contact forces about its joint axis,

.. math::

    \\tau_i = \\sum_{c \\in i} (r_c - b_i) \\times f_c,

and the largest load along a direction is the LP of
:func:`graspopt.max_wrench_scale` over these contacts (the same limits:
friction, normal forces in ``[0, f_max]``, ``|tau| <= tau_max``). With more
contacts than equations the forces are indeterminate, so this is the most
any distribution can hold: an upper bound on the physics; with no second
touch it equals :func:`graspopt.max_wrench_scale`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array
from ..contacts import Grasp
from ..errors import InvalidInputError, SolverError
from ..forces.model import about
from ..geometry import Object2D
from ..hand import MDH, IKSolution
from ..hand.touch import fingertip_touches
from ..solvers import ConicProblem, Status, prepare
from .conditioning import default_normal_force_limit

__all__ = ["TouchModel", "touch_model", "max_wrench_scale_touching"]


@dataclass(frozen=True, eq=False)
class TouchModel:
    """Linear maps of every touch: ``G (3, 2c)`` to the object wrench about the origin,
    ``T (3, 2c)`` to joint torques; ``finger (c,)``, ``points``/``normals (c, 2)``, ``mu (c,)``;
    ``G_local`` the wrench about ``center`` (m, the grasp's contact centroid), what the
    capacity LP uses (the same LP wherever the object is)."""

    G: np.ndarray
    T: np.ndarray
    finger: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    mu: np.ndarray
    G_local: np.ndarray | None = None
    center: np.ndarray | None = None

    @property
    def n_contacts(self) -> int:
        return len(self.finger)


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def touch_model(obj: Object2D, grasp: Grasp, hand: MDH, ik: IKSolution,
                tol: float = 2e-4, separation: float = 1e-3) -> TouchModel:
    """The :class:`TouchModel` of every touch within ``tol`` (m) at ``ik``: the intended
    contacts as the grasp has them, the second touches from the geometry."""
    if grasp.k != 3:
        raise InvalidInputError(f"a hand configuration needs a three-contact grasp, got "
                                f"{grasp.k}")
    fingers, P, N, mu = [], [], [], []
    for i in range(3):
        j = ik.labeling[i]
        fingers.append(i)
        P.append(grasp.points[j])
        N.append(grasp.normals[j])
        mu.append(grasp.mu[j])
    for t in fingertip_touches(hand, obj, grasp, ik, tol, separation):
        if not t.intended:
            fingers.append(t.finger)
            P.append(t.point)
            N.append(t.normal)
            mu.append(grasp.mu[ik.labeling[t.finger]])
    P, N = np.array(P), np.array(N)
    c = len(P)
    G, T = np.zeros((3, 2 * c)), np.zeros((3, 2 * c))
    ctr = grasp.points.mean(axis=0)
    Gl = np.zeros((3, 2 * c))
    R = ik.rotation
    for k in range(c):
        tang = np.array([-N[k, 1], N[k, 0]])
        r_palm = ik.object_to_palm(P[k])
        for col, f in enumerate((N[k], tang)):
            G[:2, 2 * k + col] = Gl[:2, 2 * k + col] = f
            G[2, 2 * k + col] = _cross(P[k], f)
            Gl[2, 2 * k + col] = _cross(P[k] - ctr, f)
            T[fingers[k], 2 * k + col] = _cross(r_palm - hand.axes[fingers[k]], R.T @ f)
    return TouchModel(G, T, np.array(fingers), P, N, np.array(mu, dtype=float), Gl, ctr)


# size: the touches' cases and statuses in one place
def max_wrench_scale_touching(obj: Object2D, grasp: Grasp, hand: MDH, ik: IKSolution,
                              directions: object, f_max: float | None = None,
                              tol: float = 2e-4, solver: str | None = None,
                              return_forces: bool = False):
    """Largest ``s`` with ``s d`` withstood by all the touches, per direction (m,).

    ``f_max`` (N) defaults to the hand's normal-force limit. With ``return_forces``
    also the optimal components (m, 2c) (nan rows where unbounded or infeasible) and
    the :class:`TouchModel`.
    """
    D = as_array("directions (fx, fy, mz)", directions, (None, 3), allow_vector=True)
    fmax = default_normal_force_limit(hand) if f_max is None else float(f_max)
    tm = touch_model(obj, grasp, hand, ik, tol)
    n = 2 * tm.n_contacts
    rows = []
    for k in range(tm.n_contacts):
        for sgn in (1.0, -1.0):
            r = np.zeros(n + 1)
            r[2 * k], r[2 * k + 1] = -tm.mu[k], sgn
            rows.append(r)
        for sgn, bound in ((-1.0, 0.0), (1.0, fmax)):
            r = np.zeros(n + 1)
            r[2 * k] = sgn
            rows.append((r, bound))
    lin = [(r, 0.0) if not isinstance(r, tuple) else r for r in rows]
    for sgn in (1.0, -1.0):
        for i in range(3):
            lin.append((np.r_[sgn * tm.T[i], 0.0], hand.torque_limit))
    lin.append((np.r_[np.zeros(n), -1.0], 0.0))
    Gi = np.array([r for r, _ in lin])
    h = np.array([b for _, b in lin])
    q = np.zeros(n + 1)
    q[-1] = -1.0
    out, X = np.empty(len(D)), np.full((len(D), n), np.nan)
    for m, d in enumerate(about(D, tm.center)):  # about the grasp's centre, as G_local
        prob = ConicProblem.from_blocks(q, eq=(np.c_[tm.G_local, d], np.zeros(3)), ineq=(Gi, h),
                                        name="max_scale_touching")
        res = prepare(prob, solver=solver).solve()
        if res.status is Status.UNBOUNDED:
            out[m] = np.inf
        elif res.found:
            out[m], X[m] = max(0.0, float(res.x[-1])), res.x[:n]
        elif res.status is Status.INFEASIBLE:
            out[m] = 0.0
        else:
            raise SolverError(f"{res.solver} returned {res.status.value} on direction {m}",
                              problem=prob, result=res)
    return (out, X, tm) if return_forces else out
