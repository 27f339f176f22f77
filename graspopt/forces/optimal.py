"""Optimal force distribution: QP, LP, SOCP and maximum-margin formulations.

All share the constraints of :mod:`.model` (variables ``x`` = contact-frame
components, N):

.. math::

    G x = -w, \\quad |f_{t,k}| \\le \\mu_k f_{n,k}, \\quad
    f_{\\min} \\le f_{n,k} \\le f_{\\max}, \\quad |T x| \\le \\tau_{\\max}

and differ in the objective and the cone form:

- ``"qp"``: minimum norm, ``min sum |f_k|^2`` (friction as the two exact
  planar cone edges);
- ``"lp"``: minimum total squeeze, ``min sum f_n``;
- ``"socp"``: minimum squeeze with each friction cone as a second-order cone
  (the form that carries over to 3-D);
- ``"margin"``: maximum margin ``s`` (N) with ``|f_t| + s <= mu f_n`` and
  ``|tau| + s l_f <= tau_max``: forces as deep inside the cones and torque
  limits as possible; ``s* < 0`` measures how far the wrench is from being
  held, and the binding constraints name the limiting contact or joint.

Every formulation has a ``build_*`` that returns the problem (a
:class:`ForceProblem`, re-solvable with a new wrench) and is solved by any
backend that takes its kind (``solver=``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..contacts import Grasp
from ..errors import InvalidInputError, SolverError
from ..hand import MDH, IKSolution
from ..solvers import ConicProblem, PreparedProblem, SolverResult, Status, prepare
from .model import ForceModel, force_model
from .result import ForceDistribution, describe

__all__ = ["ForceProblem", "build_force_problem", "distribute_forces", "METHODS"]

METHODS = ("qp", "lp", "socp", "margin", "thesis")


@dataclass(frozen=True, eq=False)
class ForceProblem:
    """A built force formulation: the conic problem and how to read it.

    Attributes
    ----------
    problem : ConicProblem
        With ``b[:3] = -w`` for the wrench ``w`` it was built with.
    model : ForceModel
    method : str
    rows : dict
        Row ranges of the constraint groups (``"friction"``, ``"torque"``,
        ``"fmin"``, ``"fmax"``) in ``A``, for naming the limiting constraint.
    """

    problem: ConicProblem
    model: ForceModel
    method: str
    rows: dict

    def rhs(self, wrench: object) -> np.ndarray:
        """The right-hand side for another wrench (3,)."""
        b = self.problem.b.copy()
        b[:3] = -np.asarray(wrench, dtype=float)
        return b

    def prepare(self, solver: str | None = None, **settings) -> PreparedProblem:
        """Hand the problem to a backend for repeated solves (``.solve(b=self.rhs(w))``)."""
        return prepare(self.problem, solver=solver, **settings)

    def read(self, res: SolverResult, wrench: object) -> ForceDistribution:
        """Interpret a solver result as a :class:`ForceDistribution`."""
        return _read(self, res, np.asarray(wrench, dtype=float))


def _check_wrench(w: object) -> np.ndarray:
    w = np.asarray(w, dtype=float)
    if w.shape != (3,):
        raise InvalidInputError(f"a planar wrench is (fx, fy, mz): shape (3,), got {w.shape}")
    if not np.all(np.isfinite(w)):
        raise InvalidInputError("the wrench contains NaN or inf")
    return w


def build_force_problem(model: ForceModel, wrench: object, method: str = "qp") -> ForceProblem:
    """The conic problem of ``method`` for ``model`` and ``wrench`` (N, N, N m)."""
    if method not in ("qp", "lp", "socp", "margin"):
        raise InvalidInputError(f"unknown force method {method!r}; choose one of {METHODS}")
    w = _check_wrench(wrench)
    k, lim = model.k, model.limits
    nx = 2 * k + (1 if method == "margin" else 0)
    pad = (lambda M: np.c_[M, np.zeros((M.shape[0], 1))]) if method == "margin" else (lambda M: M)
    sc = np.zeros((0, nx))
    rows: dict[str, tuple[int, int]] = {}
    G_rows, h_rows = [], []

    def add(name, M, h):
        start = sum(len(x) for x in h_rows)
        G_rows.append(M)
        h_rows.append(np.asarray(h, dtype=float))
        rows[name] = (start, start + len(h))

    eye = np.eye(2 * k)
    fn_sel = eye[0::2]
    ft_sel = eye[1::2]
    if method != "socp":
        M = np.vstack([ft_sel - lim.mu[:, None] * fn_sel, -ft_sel - lim.mu[:, None] * fn_sel])
        M = pad(M)
        if method == "margin":
            M[:, -1] = 1.0
        add("friction", M, np.zeros(2 * k))
    add("fmin", pad(-fn_sel), np.full(k, -lim.f_min))
    if np.isfinite(lim.f_max):
        add("fmax", pad(fn_sel), np.full(k, lim.f_max))
    if model.T is not None:
        M = pad(np.vstack([model.T, -model.T]))
        if method == "margin":
            M[:, -1] = model.hand.crank_length
        add("torque", M, np.full(6, lim.tau_max))
    soc = []
    if method == "socp":
        for j in range(k):
            A = np.zeros((2, nx))
            A[0, 2 * j] = -lim.mu[j]
            A[1, 2 * j + 1] = -1.0
            soc.append((A, np.zeros(2)))
    q = np.zeros(nx)
    P = None
    if method == "qp":
        P = 2.0 * np.eye(nx)
    elif method in ("lp", "socp"):
        q[0 : 2 * k : 2] = 1.0
    else:
        q[-1] = -1.0
    Aeq = pad(model.G)
    G = np.vstack(G_rows) if G_rows else sc
    h = np.concatenate(h_rows) if h_rows else np.zeros(0)
    prob = ConicProblem.from_blocks(q, P=P, eq=(Aeq, -w), ineq=(G, h), soc=soc,
                                    name=f"forces_{method}")
    return ForceProblem(prob, model, method, rows)


def _limiter(fp: ForceProblem, res: SolverResult) -> str:
    """Name the binding constraint groups with the largest multipliers."""
    if res.z is None:
        return ""
    z = res.z[3:]
    names = []
    k = fp.model.k
    order = np.argsort(-z)
    for i in order[:3]:
        if z[i] <= 1e-9 * max(1.0, z.max()):
            break
        for name, (a, b) in fp.rows.items():
            if a <= i < b:
                j = i - a
                if name == "friction":
                    names.append(f"friction at contact {j % k}")
                elif name == "torque":
                    names.append(f"torque limit of joint {j % 3}")
                elif name == "fmax":
                    names.append(f"normal force limit at contact {j}")
                elif name == "fmin":
                    names.append(f"minimum normal force at contact {j}")
    seen = []
    for n in names:
        if n not in seen:
            seen.append(n)
    return ", ".join(seen)


def _read(fp: ForceProblem, res: SolverResult, w: np.ndarray) -> ForceDistribution:
    model, method = fp.model, fp.method
    if res.status is Status.INFEASIBLE or (res.status is Status.NOT_SOLVED and method != "margin"):
        return describe(model, None, False, "infeasible", float("nan"), method,
                        "no contact forces hold this wrench within the limits", res)
    if res.status is Status.UNBOUNDED:
        return describe(model, None, False, "unbounded", float("nan"), method,
                        "no limit bounds the margin: the squeeze can grow without loading any "
                        "joint (add f_max or a hand configuration)", res)
    if not res.found:
        raise SolverError(f"{res.solver} returned {res.status.value} ({res.native_status}) on "
                          f"the {method} force problem; try another solver", problem=fp.problem,
                          result=res)
    x = res.x[: 2 * model.k]
    if method == "margin":
        s = float(res.x[-1])
        feasible = s >= -1e-9
        msg = "" if feasible else f"short by {-s:.3g} N; limited by {_limiter(fp, res)}"
        if feasible:
            msg = f"limited by {_limiter(fp, res)}"
        return describe(model, x, feasible, "optimal" if res.optimal else res.status.value, s,
                        method, msg, res)
    return describe(model, x, True, "optimal" if res.optimal else res.status.value,
                    res.objective, method, "", res)


def distribute_forces(grasp: Grasp, wrench: object, hand: MDH | None = None,
                      ik: IKSolution | None = None, method: str = "qp",
                      solver: str | None = None, **limits) -> ForceDistribution:
    """Contact forces that balance ``wrench`` on the object.

    Parameters
    ----------
    grasp : Grasp
        Planar contacts (m) with friction.
    wrench : array_like, shape (3,)
        External wrench on the object ``(fx, fy, mz)`` (N, N, N m) about the
        object frame's origin; the contact forces balance it.
    hand, ik : MDH and IKSolution, optional
        The configuration whose joint torques are computed and limited.
    method : {"qp", "lp", "socp", "margin", "thesis"}
        See the module docstring; ``"thesis"`` is the 6x6 solve with its M
        iteration (:func:`graspopt.forces.thesis.thesis_forces`).
    solver : str, optional
        Backend name (see :func:`graspopt.solvers.available_solvers`).
    **limits
        ``mu``, ``f_min`` (N), ``f_max`` (N), ``tau_max`` (N m); see
        :func:`graspopt.forces.model.force_model`. ``"thesis"`` also takes
        ``M0`` and ``max_iter``.
    """
    if method == "thesis":
        from .thesis import thesis_forces

        return thesis_forces(grasp, wrench, hand=hand, ik=ik, **limits)
    if method not in METHODS:
        raise InvalidInputError(f"unknown force method {method!r}; choose one of {METHODS}")
    model = force_model(grasp, hand, ik, **limits)
    fp = build_force_problem(model, wrench, method)
    res = fp.prepare(solver).solve()
    return fp.read(res, wrench)
