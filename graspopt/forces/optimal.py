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

import threading
from collections import OrderedDict
from collections.abc import Callable

import numpy as np

from ..contacts import Grasp
from ..errors import InvalidInputError
from ..hand import MDH, Hand, IKSolution, Placement
from .model import ForceModel, force_model
from .problem import FORMULATIONS, ForceProblem, build
from .result import ForceDistribution

__all__ = ["ForceProblem", "build_force_problem", "distribute_forces", "METHODS",
           "force_problem_for", "cached_problem", "problem_key", "CACHE_SIZE"]

METHODS = ("qp", "lp", "socp", "margin", "thesis")


def build_force_problem(model: ForceModel, wrench: object, method: str = "qp") -> ForceProblem:
    """The planar conic problem of ``method`` for ``model`` and ``wrench`` (N, N, N m)."""
    if method not in FORMULATIONS:
        raise InvalidInputError(f"unknown force method {method!r}; choose one of {METHODS}")
    objective, cone = FORMULATIONS[method]
    return build(model, wrench, dim=3, objective=objective, cone=cone, method=method)


def distribute_forces(grasp: Grasp, wrench: object, hand: MDH | Hand | None = None,
                      ik: IKSolution | Placement | None = None, method: str = "qp",
                      solver: str | None = None, **limits) -> ForceDistribution:
    """Contact forces that balance ``wrench`` on the object.

    Parameters
    ----------
    grasp : Grasp
        Planar contacts (m) with friction.
    wrench : array_like, shape (3,)
        External wrench on the object ``(fx, fy, mz)`` (N, N, N m) about the
        object frame's origin; the contact forces balance it.
    hand, ik : MDH and IKSolution, or any Hand and a Placement, optional
        The configuration whose joint torques are computed and limited: the MDH's three
        joints, or any hand's (``go.load_hand(...)``, placed by
        :func:`~graspopt.hand.place_contacts`) with ``tau = J(q)^T f`` bounded per joint
        in the ``torque`` block (``tau_max`` default ``hand.torque_limits``; a number is
        every joint's limit, an array ``(n_joints,)`` one per joint). The result's
        ``torques`` are ``(n_joints,)``.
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

        if hand is not None and not isinstance(hand, MDH):
            raise InvalidInputError("method='thesis' is the MDH's 6x6 solve; with another "
                                    "hand choose one of 'qp', 'lp', 'socp', 'margin'")

        return thesis_forces(grasp, wrench, hand=hand, ik=ik, **limits)
    if method not in METHODS:
        raise InvalidInputError(f"unknown force method {method!r}; choose one of {METHODS}")
    fp = force_problem_for(grasp, wrench, hand, ik, method, limits)
    return fp.read(fp.prepare(solver).solve())


#: Built force problems kept (the most recently used ones), by grasp, hand,
#: configuration, limits and formulation.
CACHE_SIZE = 64
_BUILT: OrderedDict = OrderedDict()
_LOCK = threading.Lock()


def _value_key(v: object) -> tuple:
    """A hashable key of a limit's value and type (arrays by dtype, shape and bytes)."""
    if isinstance(v, np.ndarray):
        return ("ndarray", v.dtype.str, v.shape, v.tobytes())
    hash(v)  # TypeError: not cacheable
    return (type(v), v)


def problem_key(hand: MDH | Hand | None, ik: IKSolution | Placement | None, method: object,
                limits: dict) -> tuple | None:
    """What a grasp's force problem of ``method`` (any hashable label of the formulation)
    depends on besides the grasp (whose arrays are read-only) and the wrench; None when
    something cannot be keyed (then no cache)."""
    try:
        ik_key = None if ik is None else (
            type(ik), ik.theta.tobytes(), ik.alpha.tobytes(), tuple(ik.labeling),
            ik.palm_pose.tobytes()) if isinstance(ik, IKSolution) else _value_key(ik)
        return (method, hand if hand is None or type(hand) is MDH else _value_key(hand),
                ik_key, tuple(sorted((k, _value_key(v)) for k, v in limits.items())))
    except (TypeError, AttributeError):
        return None


def _with_b(fp: ForceProblem, b: np.ndarray) -> ForceProblem:
    """``fp`` with the right-hand side ``b``: the problem's data shared (none of it
    depends on the wrench but ``b``), no validation repeated."""
    prob = object.__new__(type(fp.problem))
    prob.__dict__.update(fp.problem.__dict__)
    object.__setattr__(prob, "b", b)
    out = object.__new__(ForceProblem)
    out.__dict__.update(fp.__dict__)
    object.__setattr__(out, "problem", prob)
    return out


def force_problem_for(grasp: Grasp, wrench: object, hand: MDH | Hand | None,
                      ik: IKSolution | Placement | None, method: str, limits: dict) -> ForceProblem:
    """``build_force_problem(force_model(grasp, hand, ik, **limits), wrench, method)``, the
    same problem, its wrench-independent part built once (:func:`cached_problem`)."""
    if method not in FORMULATIONS:
        return build_force_problem(force_model(grasp, hand, ik, **limits), wrench, method)
    return cached_problem(grasp, wrench, problem_key(hand, ik, method, limits), lambda: (
        build_force_problem(force_model(grasp, hand, ik, **limits), np.zeros(3), method)))


def cached_problem(grasp: Grasp, wrench: object, key: tuple | None,
                   make: Callable[[], ForceProblem]) -> ForceProblem:
    """The force problem ``make()`` builds for the zero wrench, with ``wrench``'s right-hand
    side: ``make`` is called once per grasp and ``key`` (what the problem depends on
    besides the grasp, whose arrays are read-only, and the wrench: hand, configuration,
    limits, formulation), the :data:`CACHE_SIZE` most recently used problems kept.
    ``key=None``: built afresh. The answers are those of a problem built for ``wrench``:
    only the equilibrium rows of ``b`` depend on it."""
    if key is None:
        fp = make()
        return _with_b(fp, fp.rhs(wrench))
    k = (id(grasp), key)  # the kept problem holds the grasp: its id is not reused
    with _LOCK:
        fp = _BUILT.get(k)
        if fp is not None:
            _BUILT.move_to_end(k)
    if fp is None or fp.model.grasp is not grasp:
        fp = make()
        fp.edge_rows  # noqa: B018 (the limiter's row map, a cached_property: computed once)
        with _LOCK:
            _BUILT[k] = fp
            while len(_BUILT) > CACHE_SIZE:
                _BUILT.popitem(last=False)
    return _with_b(fp, fp.rhs(wrench))
