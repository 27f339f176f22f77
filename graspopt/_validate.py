"""The one input normaliser, as the package imports it: every check of
:mod:`graspopt._normalise` (array-likes and scalars: shape, dtype, finiteness, range;
whole numbers, choices, flags, instances, callables) and :func:`as_solver`, which checks a
solver's name against the solver registry.

The registry-free checks live in :mod:`graspopt._normalise`, below the solver layer, so
the solver layer checks its own options and data with them; this module asks the
registry, so it sits above the solver layer. Every error is an
:class:`~graspopt.errors.InvalidInputError` (a
:class:`~graspopt.errors.SolverNotFoundError` for a solver) whose message names the
argument.

>>> as_array("wrench", [0, 1, 2], shape=(3,))
array([0., 1., 2.])
>>> as_scalar("mu", 0.5, low=0.0)
0.5
"""

from __future__ import annotations

from ._normalise import (
    as_array,
    as_callable,
    as_callables,
    as_choice,
    as_count,
    as_flag,
    as_instance,
    as_per_contact,
    as_scalar,
)

__all__ = ["as_array", "as_scalar", "as_per_contact", "as_count", "as_choice", "as_flag",
           "as_solver", "as_instance", "as_callable", "as_callables"]


def as_solver(name: str, x: object, kind: str | None = None) -> str | None:
    """``None`` (the documented default) or the name of a known, installed backend
    (:class:`~graspopt.errors.SolverNotFoundError` otherwise, naming the argument)."""
    if x is None:
        return None
    from .errors import SolverNotFoundError
    from .solvers.registry import BACKENDS, available_solvers

    if not isinstance(x, str) or x not in BACKENDS:
        raise SolverNotFoundError(f"{name}: unknown solver {x!r}; installed here: "
                                  f"{', '.join(available_solvers(kind))}"[:300])
    info = BACKENDS[x]
    if not info.installed:
        raise SolverNotFoundError(f"{name}: solver {x!r} is not installed here; install it "
                                  f"with `{info.install}`")
    if kind is not None and kind not in info.kinds:
        raise SolverNotFoundError(f"{name}: solver {x!r} cannot solve {kind.upper()} "
                                  f"problems; use one of {', '.join(available_solvers(kind))}")
    return x
