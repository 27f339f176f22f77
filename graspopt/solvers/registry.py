"""The table of backends, with capabilities as data, and solver lookup by name.

Nothing here imports a solver: installation is checked with
:func:`importlib.util.find_spec`, and a backend module is imported the first
time it is used.
"""

from __future__ import annotations

import importlib
import importlib.util
from dataclasses import dataclass
from functools import cache
from typing import Any

from ..errors import SolverNotFoundError
from .problem import ConicProblem
from .result import DEFAULT_TOL

__all__ = [
    "BackendInfo",
    "BACKENDS",
    "DEFAULT_SOLVERS",
    "available_solvers",
    "backend_info",
    "default_solver",
    "prepare",
    "solve",
]

KINDS = ("lp", "qp", "socp")


@dataclass(frozen=True)
class BackendInfo:
    """What a backend can do, as data.

    Attributes
    ----------
    name : str
        The name given to ``solver=``.
    kinds : frozenset of str
        Problem kinds it solves (``"lp"``, ``"qp"``, ``"socp"``).
    requires : tuple of str
        Python modules that must be importable.
    module : str
        graspopt's adapter module, relative to :mod:`graspopt.solvers.backends`.
    matrices : str
        ``"sparse"`` or ``"dense"``: what the backend works on.
    warm : bool
        Whether re-solves reuse a factorisation or basis.
    install : str
        What to install to get it.
    certifies : bool
        Whether the backend itself tells infeasible from unbounded (qpsolvers'
        backends only say "not found", QOCO has no detection). For the others
        graspopt computes and checks certificates on the same backend
        (docs/solvers.md), and reports ``Status.NOT_SOLVED`` when it cannot.
    fresh_resolve : bool
        Whether a re-solve of a prepared problem with a new right-hand side computes
        exactly what a fresh prepare-and-solve of that problem computes (no warm start,
        no state carried between solves). The phase-1 problem of graspopt's
        certificates (:mod:`graspopt.solvers.fallback`) is then prepared once per
        prepared problem and re-solved with each new ``b`` instead of rebuilt;
        ``tests/test_fallback_reuse.py`` checks the claim backend by backend.
    """

    name: str
    kinds: frozenset[str]
    requires: tuple[str, ...]
    module: str
    matrices: str
    warm: bool
    install: str
    certifies: bool = True
    fresh_resolve: bool = False

    @property
    def installed(self) -> bool:
        """Whether every required module can be found (without importing it)."""
        return all(_found(m) for m in self.requires)


@cache
def _found(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def _b(name, kinds, requires, module, matrices, warm, install, certifies=True,
       fresh=False) -> BackendInfo:
    return BackendInfo(name, frozenset(kinds.split()), tuple(requires.split()), module,
                       matrices, warm, install, certifies, fresh)


_LPQP = "lp qp"
_ALL = "lp qp socp"

# name, kinds, modules, adapter, matrices, warm re-solve, install hint; fresh: a re-solve
# is a fresh solve (daqp keeps no state, qpsolvers rebuilds the backend's problem);
# clarabel, osqp, HiGHS and QOCO carry state (equilibration, warm starts, bases), so their
# re-solves differ from fresh ones (in the last bits, or in QOCO's status on infeasible rows)
_TABLE = [
    _b("clarabel", _ALL, "clarabel", "clarabel_", "sparse", True, "pip install clarabel"),
    _b("osqp", _LPQP, "osqp", "osqp_", "sparse", True, "pip install osqp"),
    _b("highs", "lp", "highspy", "highs_", "sparse", True, "pip install highspy"),
    _b("daqp", _LPQP, "daqp", "daqp_", "dense", False, "pip install daqp", fresh=True),
    _b("qoco", _ALL, "qoco", "qoco_", "sparse", True, "pip install qoco", certifies=False),
    _b("cvxpy", _ALL, "cvxpy clarabel", "cvxpy_", "sparse", True, "pip install cvxpy"),
    _b("cvxpy:CLARABEL", _ALL, "cvxpy clarabel", "cvxpy_", "sparse", True, "pip install cvxpy"),
    _b("cvxpy:SCS", _ALL, "cvxpy scs", "cvxpy_", "sparse", True, "pip install cvxpy scs"),
    _b("cvxpy:ECOS", _ALL, "cvxpy ecos", "cvxpy_", "sparse", True, "pip install cvxpy ecos"),
    _b("cvxpy:OSQP", _LPQP, "cvxpy osqp", "cvxpy_", "sparse", True, "pip install cvxpy osqp"),
    _b("cvxpy:HIGHS", "lp", "cvxpy highspy", "cvxpy_", "sparse", True, "pip install cvxpy highspy"),
    _b("cvxpy:DAQP", _LPQP, "cvxpy daqp", "cvxpy_", "dense", True, "pip install cvxpy daqp"),
]

# qpsolvers' backends: (qpsolvers name, kinds, module it needs). LP means the
# backend accepts a zero P; quadprog and friends need a positive definite P.
_QPSOLVERS = [
    ("clarabel", _LPQP, "clarabel"),
    ("daqp", _LPQP, "daqp"),
    ("highs", _LPQP, "highspy"),
    ("osqp", _LPQP, "osqp"),
    ("scs", _LPQP, "scs"),
    ("ecos", "qp", "ecos"),  # qpsolvers turns the QP into an SOCP: P must be definite
    ("piqp", _LPQP, "piqp"),
    ("proxqp", "qp", "proxsuite"),  # ProxQP fails on LPs (P = 0) of graspopt's size
    ("quadprog", "qp", "quadprog"),
    ("cvxopt", _LPQP, "cvxopt"),
    ("qpalm", _LPQP, "qpalm"),
]
for _name, _kinds, _mod in _QPSOLVERS:
    _TABLE.append(_b(f"qpsolvers:{_name}", _kinds, f"qpsolvers {_mod}", "qpsolvers_",
                     "dense" if _name in ("daqp", "quadprog", "cvxopt") else "sparse", False,
                     f"pip install qpsolvers {_mod}", certifies=False, fresh=True))

#: Every backend graspopt knows, by name.
BACKENDS: dict[str, BackendInfo] = {b.name: b for b in _TABLE}

#: The default backend per problem kind (``solver=None``), chosen by
#: benchmarks/small_solvers.py on graspopt's own problems: daqp is the fastest
#: checked backend on QPs (about 0.4x clarabel's time cold, 0.66x warm) and passes the
#: known-answer battery; on LPs it is fastest too, but on degenerate LPs its active set
#: differs from an interior-point method's and changes reported answers (MIC contacts),
#: so LPs stay on clarabel, which also takes every SOCP.
DEFAULT_SOLVERS: dict[str, str] = {"lp": "clarabel", "qp": "daqp", "socp": "clarabel"}

#: A dense default backend (daqp) is used only for problems with at most this many
#: entries in ``A`` (rows times variables); larger ones go to :data:`LARGE_DEFAULT`.
DENSE_DEFAULT_LIMIT = 100_000

#: The default for problems too large for a dense default backend.
LARGE_DEFAULT = "clarabel"


def available_solvers(kind: str | None = None) -> list[str]:
    """Names of the backends installed here, optionally only those solving ``kind``.

    Parameters
    ----------
    kind : {"lp", "qp", "socp"}, optional
        Keep only backends that solve this problem kind.
    """
    if kind is not None and kind not in KINDS:
        raise SolverNotFoundError(f"unknown problem kind {kind!r}; choose one of {KINDS}")
    return [b.name for b in _TABLE if b.installed and (kind is None or kind in b.kinds)]


def backend_info(name: str) -> BackendInfo:
    """The :class:`BackendInfo` of ``name``; unknown names raise :class:`SolverNotFoundError`."""
    try:
        return BACKENDS[name]
    except KeyError:
        raise SolverNotFoundError(
            f"unknown solver {name!r}; known solvers: {', '.join(BACKENDS)}; "
            f"installed here: {', '.join(available_solvers())}"
        ) from None


def default_solver(kind: str) -> str:
    """The documented default backend for a problem kind.

    A dense default (daqp for QPs) applies to problems with at most
    :data:`DENSE_DEFAULT_LIMIT` entries in ``A``; larger ones use
    :data:`LARGE_DEFAULT`.
    """
    if kind not in DEFAULT_SOLVERS:
        raise SolverNotFoundError(f"unknown problem kind {kind!r}; choose one of {KINDS}")
    return DEFAULT_SOLVERS[kind]


def _resolve(problem: ConicProblem, solver: str | None) -> BackendInfo:
    if not isinstance(problem, ConicProblem):
        raise TypeError(f"expected a ConicProblem, got {type(problem).__name__}")
    kind = problem.kind
    name = default_solver(kind) if solver is None else solver
    if solver is None and BACKENDS[name].matrices == "dense" \
            and problem.m * problem.n > DENSE_DEFAULT_LIMIT:
        name = LARGE_DEFAULT  # a dense default is for small problems only
    if not isinstance(name, str):
        raise SolverNotFoundError(f"solver must be a name (str) or None, got {name!r}")
    info = backend_info(name)
    if kind not in info.kinds:
        can = available_solvers(kind)
        raise SolverNotFoundError(
            f"solver {name!r} cannot solve {kind.upper()} problems; installed solvers that can: "
            f"{', '.join(can) or 'none'}"
        )
    if not info.installed:
        missing = [m for m in info.requires if not _found(m)]
        raise SolverNotFoundError(
            f"solver {name!r} is not installed here (missing module(s): {', '.join(missing)}); "
            f"install it with `{info.install}`, or use one of: "
            f"{', '.join(available_solvers(kind)) or 'none'}"
        )
    return info


def prepare(problem: ConicProblem, solver: str | None = None, *, tol: float = DEFAULT_TOL,
            **settings: Any):
    """Hand ``problem`` to a backend, ready to be solved and re-solved.

    Parameters
    ----------
    problem : ConicProblem
        The problem.
    solver : str, optional
        A name from :func:`available_solvers`; ``None`` takes
        :data:`DEFAULT_SOLVERS` for the problem's kind.
    tol : float
        Relative residual tolerance of graspopt's own solution check, in
        (0, 1); anything else (0, negative, NaN, inf) raises
        :class:`~graspopt.errors.InvalidProblemError`.
    **settings
        Backend-native settings, overriding graspopt's high-accuracy defaults.

    Returns
    -------
    PreparedProblem
        Call ``.solve(q=None, b=None)`` on it.
    """
    from .backends.base import check_tol

    tol = check_tol(tol)
    info = _resolve(problem, solver)
    mod = importlib.import_module(f".backends.{info.module}", __package__)
    return mod.Prepared(problem, info.name, settings, tol, info=info)  # the record: its kinds


def solve(problem: ConicProblem, solver: str | None = None, *, tol: float = DEFAULT_TOL,
          **settings: Any):
    """Solve ``problem`` once; see :func:`prepare` for the parameters.

    Returns
    -------
    SolverResult
        Infeasible or unbounded problems give a result with that status, not
        an exception.
    """
    return prepare(problem, solver, tol=tol, **settings).solve()
