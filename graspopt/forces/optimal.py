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
:class:`~graspopt.forces.problem.ForceProblem` with named constraint blocks,
re-solvable with a new wrench) and is solved by any backend that takes its
kind (``solver=``).
"""

from __future__ import annotations

from ..contacts import Grasp
from ..errors import InvalidInputError
from ..hand import MDH, IKSolution
from .model import ForceModel, force_model
from .problem import FORMULATIONS, ForceProblem, build
from .result import ForceDistribution

__all__ = ["ForceProblem", "build_force_problem", "distribute_forces", "METHODS"]

METHODS = ("qp", "lp", "socp", "margin", "thesis")


def build_force_problem(model: ForceModel, wrench: object, method: str = "qp") -> ForceProblem:
    """The planar conic problem of ``method`` for ``model`` and ``wrench`` (N, N, N m)."""
    if method not in FORMULATIONS:
        raise InvalidInputError(f"unknown force method {method!r}; choose one of {METHODS}")
    objective, cone = FORMULATIONS[method]
    return build(model, wrench, dim=3, objective=objective, cone=cone, method=method)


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
    return fp.read(fp.prepare(solver).solve())
