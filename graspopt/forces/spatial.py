"""Locally prismatic 3-D force analysis (thesis section 4.2).

The object is locally prismatic at the contacts: contact points lie in the
grasp plane ``z = 0`` and their normals in it. Each contact force has three
components ``(f_n, f_t, f_z)`` (inward normal, in-plane tangent
``rot90(n)``, out of plane) and, for a soft finger, a torsional moment
``m_n`` about the normal. Wrenches are 6-D ``(f, m)`` about the object
origin. Friction is the exact Coulomb cone ``|(f_t, f_z)| <= mu f_n``, with
the soft finger's ``|(f_t, f_z, m_n / rho)| <= mu f_n`` (``rho`` a torsion
length, m): second-order cones. Joint torques come from the in-plane
components only (the vertical ``f_z`` runs along the tube, parallel to the
joint axis), so the lifting case (weight along the tubes) is carried by
friction alone.
"""

from __future__ import annotations

import numpy as np

from ..contacts import Grasp
from ..errors import InvalidInputError
from ..hand import MDH, IKSolution
from ..solvers import ConicProblem, Status, solve
from .model import force_model

__all__ = ["build_spatial_problem", "distribute_forces_3d", "SpatialDistribution"]

from dataclasses import dataclass, field


@dataclass(frozen=True, eq=False)
class SpatialDistribution:
    """3-D contact forces of a locally prismatic grasp.

    Attributes
    ----------
    feasible : bool
    status : str
    forces : ndarray, shape (k, 3) or None
        Force each finger applies (N, object frame).
    torsion : ndarray, shape (k,) or None
        Torsional moments about the normals (N m), soft fingers.
    torques : ndarray, shape (3,) or None
        Joint torques (N m).
    cone_margin : ndarray, shape (k,) or None
        ``mu f_n - |(f_t, f_z[, m_n / rho])|`` (N).
    objective : float
        Total normal force (N).
    message : str
    solver_result : object
    """

    feasible: bool
    status: str
    forces: np.ndarray | None
    torsion: np.ndarray | None
    torques: np.ndarray | None
    cone_margin: np.ndarray | None
    objective: float
    message: str = ""
    solver_result: object = None
    info: dict = field(default_factory=dict)


def build_spatial_problem(grasp: Grasp, wrench: object, hand: MDH | None = None,
                          ik: IKSolution | None = None, soft_finger: bool = False,
                          torsion_radius: float = 0.005, mu: object = None,
                          f_min: float = 0.0, f_max: float | None = None,
                          tau_max: float | None = None, objective: str = "squeeze"):
    """The SOCP: min total normal force (``objective="squeeze"``) or max margin ``s``
    (N; ``"margin"``: ``|(f_t, f_z)| + s <= mu f_n``, ``|tau| + s l_f <= tau_max``)
    subject to 6-D equilibrium and the limits. Returns ``(problem, model, d, rows)``."""
    if objective not in ("squeeze", "margin"):
        raise InvalidInputError(f"objective must be 'squeeze' or 'margin', got {objective!r}")
    w = np.asarray(wrench, dtype=float)
    if w.shape != (6,) or not np.all(np.isfinite(w)):
        raise InvalidInputError(f"a spatial wrench is (fx, fy, fz, mx, my, mz): got {wrench!r}")
    if not torsion_radius > 0:
        raise InvalidInputError("torsion_radius must be positive (m)")
    model = force_model(grasp, hand, ik, mu=mu, f_min=f_min, f_max=f_max, tau_max=tau_max)
    lim = model.limits
    k = grasp.k
    d = 4 if soft_finger else 3
    extra = 1 if objective == "margin" else 0
    nx = d * k + extra
    p, n, t = grasp.points, grasp.normals, grasp.tangents
    G = np.zeros((6, nx))
    for j in range(k):
        P3 = np.r_[p[j], 0.0]
        axes = [np.r_[n[j], 0.0], np.r_[t[j], 0.0], np.array([0.0, 0.0, 1.0])]
        for c, ax in enumerate(axes):
            G[:3, d * j + c] = ax
            G[3:, d * j + c] = np.cross(P3, ax)
        if soft_finger:
            G[3:, d * j + 3] = np.r_[n[j], 0.0]
    ineq_rows, h = [], []
    for j in range(k):
        r = np.zeros(nx)
        r[d * j] = -1.0
        ineq_rows.append(r)
        h.append(-lim.f_min)
        if np.isfinite(lim.f_max):
            r = np.zeros(nx)
            r[d * j] = 1.0
            ineq_rows.append(r)
            h.append(lim.f_max)
    rows = {"fbounds": (0, len(h))}
    if model.T is not None:
        T3 = np.zeros((3, nx))
        for j in range(k):
            T3[:, d * j] = model.T[:, 2 * j]
            T3[:, d * j + 1] = model.T[:, 2 * j + 1]
        Tm = np.vstack([T3, -T3])
        if extra:
            Tm[:, -1] = hand.crank_length
        rows["torque"] = (len(h), len(h) + 6)
        ineq_rows += list(Tm)
        h += [lim.tau_max] * 6
    soc = []
    for j in range(k):
        A = np.zeros((d, nx))
        A[0, d * j] = -lim.mu[j]
        A[1, d * j + 1] = -1.0
        A[2, d * j + 2] = -1.0
        if soft_finger:
            A[3, d * j + 3] = -1.0 / torsion_radius
        if extra:
            A[0, -1] = 1.0  # mu f_n - s
        soc.append((A, np.zeros(d)))
    q = np.zeros(nx)
    if extra:
        q[-1] = -1.0
        # keep the margin LP bounded: s at most the largest normal force bound or 1e3 N
        r = np.zeros(nx)
        r[-1] = 1.0
        ineq_rows.append(r)
        h.append(1e3 if not np.isfinite(lim.f_max) else lim.f_max)
    else:
        q[0 : d * k : d] = 1.0
    Gq = G
    prob = ConicProblem.from_blocks(q, eq=(Gq, -w), ineq=(np.array(ineq_rows), np.array(h)),
                                    soc=soc, name=f"forces_3d_{objective}")
    return prob, model, d, rows


def distribute_forces_3d(grasp: Grasp, wrench: object, hand: MDH | None = None,
                         ik: IKSolution | None = None, soft_finger: bool = False,
                         torsion_radius: float = 0.005, solver: str | None = None,
                         **limits) -> SpatialDistribution:
    """Minimum-squeeze 3-D contact forces balancing a 6-D ``wrench`` (N, N m); see the
    module docstring. ``solver`` must take SOCPs."""
    prob, model, d, _ = build_spatial_problem(grasp, wrench, hand, ik, soft_finger,
                                              torsion_radius, **limits)
    res = solve(prob, solver=solver)
    if res.status is Status.INFEASIBLE:
        return SpatialDistribution(False, "infeasible", None, None, None, None, float("nan"),
                                   "no 3-D contact forces hold this wrench within the limits",
                                   res)
    if not res.found:
        from ..errors import SolverError

        raise SolverError(f"{res.solver} returned {res.status.value} on the 3-D force SOCP; "
                          "try another solver", problem=prob, result=res)
    x = res.x.reshape(grasp.k, d)
    n3 = np.c_[grasp.normals, np.zeros(grasp.k)]
    t3 = np.c_[grasp.tangents, np.zeros(grasp.k)]
    forces = x[:, :1] * n3 + x[:, 1:2] * t3 + x[:, 2:3] * np.array([0.0, 0.0, 1.0])
    tors = x[:, 3] if d == 4 else None
    tang = np.linalg.norm(x[:, 1:], axis=1) if d == 3 else np.linalg.norm(
        np.c_[x[:, 1:3], x[:, 3] / torsion_radius], axis=1)
    tau = None if model.T is None else model.T @ x[:, :2].reshape(-1)
    return SpatialDistribution(True, "optimal" if res.optimal else res.status.value, forces,
                               tors, tau, model.limits.mu * x[:, 0] - tang, res.objective, "",
                               res)
