"""Interchangeable solvers for LP, QP and SOCP behind one problem form.

>>> from graspopt import solvers
>>> p = solvers.ConicProblem.from_blocks([1.0, 1.0], ineq=([[-1, 0], [0, -1]], [0, 0]))
>>> solvers.solve(p, solver="clarabel").status
<Status.OPTIMAL: 'optimal'>

Constraint blocks can be named and read back by name::

    p = solvers.ConicProblem.from_blocks(q, eq={"balance": (A, b)},
                                         ineq={"torque": (G, h)})
    r = solvers.solve(p)
    p.rows("torque"), r.dual("torque"), r.slack("torque")

See :mod:`graspopt.solvers.problem` for the form, :mod:`.registry` for the
backends and their capabilities.
"""

from .backends.base import PreparedProblem
from .problem import Block, Cones, ConicProblem
from .registry import (
    BACKENDS,
    DEFAULT_SOLVERS,
    BackendInfo,
    available_solvers,
    backend_info,
    default_solver,
    prepare,
    solve,
)
from .result import DEFAULT_TOL, BlockValues, Residuals, SolverResult, Status, residuals

__all__ = [
    "BACKENDS",
    "DEFAULT_SOLVERS",
    "DEFAULT_TOL",
    "BackendInfo",
    "Block",
    "BlockValues",
    "Cones",
    "ConicProblem",
    "PreparedProblem",
    "Residuals",
    "SolverResult",
    "Status",
    "available_solvers",
    "backend_info",
    "default_solver",
    "prepare",
    "residuals",
    "solve",
]
