"""Typed solver results: one status enum, the native status kept, self-checks.

The residual checker is laid out once per problem structure and holds no
state that a check changes: one checker may serve many threads and
re-solves (the right-hand side and cost are arguments, never cached).
Residuals are measured on the row-equilibrated problem of
:func:`.certify.row_scale`, so they do not depend on how a row is scaled.
"""

from __future__ import annotations

import enum
import math
import weakref
from dataclasses import dataclass, field

import numpy as np

from .certify import row_scale, scale_rows
from .problem import DENSE_LIMIT, ConicProblem

__all__ = ["BlockValues", "DEFAULT_TOL", "Residuals", "SolverResult", "Status", "residuals"]

#: Relative tolerance on residuals for a solution to count as optimal.
DEFAULT_TOL = 1e-6


class Status(str, enum.Enum):  # noqa: UP042 (str() and f-strings stay "Status.X")
    """Outcome of a solve, the same for every backend.

    ``OPTIMAL`` is only reported for a solution whose primal (and, where the
    backend gives duals, dual) residuals were checked by graspopt.

    A ``str`` enum: a member equals its value (``Status.OPTIMAL == "optimal"``),
    so code written against the string statuses of earlier versions keeps working.
    """

    OPTIMAL = "optimal"
    #: The backend claims success but a residual check failed, or the backend
    #: itself reported reduced accuracy.
    OPTIMAL_INACCURATE = "optimal_inaccurate"
    INFEASIBLE = "infeasible"
    UNBOUNDED = "unbounded"
    #: Iteration or time limit reached.
    LIMIT_REACHED = "limit_reached"
    NUMERICAL_ERROR = "numerical_error"
    #: The backend returned no solution and no certificate saying why (some
    #: qpsolvers backends only report "not found").
    NOT_SOLVED = "not_solved"

    @property
    def has_solution(self) -> bool:
        """Whether ``x`` holds a (possibly inaccurate) solution."""
        return self in (Status.OPTIMAL, Status.OPTIMAL_INACCURATE)


@dataclass(frozen=True)
class Residuals:
    """Scaled residuals of a candidate primal-dual pair.

    Attributes
    ----------
    primal : float
        Largest violation of ``Ax + s = b, s in K``, relative to
        ``1 + |A| |x|`` (infinity norms).
    dual : float
        ``|Px + q + A'z|_inf`` relative to ``1 + |q|_inf``, plus the
        violation of ``z in K*``; ``nan`` when no duals are known.
    gap : float
        Complementarity ``|s'z|`` (the duality gap of a feasible pair)
        relative to ``1 + |q'x| + |b'z|``; ``nan`` when no duals are known.
    """

    primal: float
    dual: float
    gap: float = float("nan")

    def ok(self, tol: float = DEFAULT_TOL) -> bool:
        """All residuals within ``tol`` (missing duals count as passing)."""
        return self.primal <= tol and not (self.dual > tol) and not (self.gap > tol)


class _Checker:
    """Residual check of one problem's structure, laid out once.

    For small problems (those keeping a dense ``A``) the primal slack, the
    stationarity residual and the duals come out of one product with the
    stacked matrix ``[[-A, 0], [P, A'], [0, I]]`` and the linear parts of every
    violation from one gather: re-solves of grasp-sized problems pay a few
    microseconds for the check, not tens.
    """

    def __init__(self, problem: ConicProblem) -> None:
        c = problem.cones
        n, m = problem.n, problem.m
        self.D = D = row_scale(problem)
        A_dense, A = problem.A_dense, problem.A
        if D is not None:  # check the equilibrated problem: rows scaled by D (exact)
            if A_dense is None:
                A = scale_rows(A, D)
            else:
                A_dense = D[:, None] * A_dense
        self.Dinv = None if D is None else 1.0 / D
        self.m, self.n = m, n
        self.z, self.l = c.zero, c.nonneg
        heads, tails, ids = [], [], []
        a = c.zero + c.nonneg
        for j, k in enumerate(c.soc):
            heads.append(a)
            tails.extend(range(a + 1, a + k))
            ids.extend([j] * (k - 1))
            a += k
        self.heads = np.array(heads, dtype=np.intp)
        self.tails = np.array(tails, dtype=np.intp)
        self.ids = np.array(ids, dtype=np.intp)
        self.k = len(heads)
        self.A = A_dense if A_dense is not None else A
        self.AT = self.A.T
        if A_dense is not None:
            self.Anorm = float(np.abs(A_dense).max()) if A_dense.size else 0.0
        else:
            self.Anorm = float(abs(A).max()) if A.nnz else 0.0
        self.P = problem.P
        # a dense copy of P for small problems: scipy's sparse product costs microseconds
        self.Pd = (problem.P.toarray() if problem.P is not None and n * n <= DENSE_LIMIT
                   else problem.P)
        # the stacked matrix is O(m^2): only worth it for small problems
        self.fused = A_dense is not None and 0 < m and (2 * m + n) * (n + m) <= 16384
        # laid out at the second check (a re-solve): a one-off solve pays only the plain
        # check; the layout is one tuple, assigned at once (threads see all or nothing)
        self._src = (A_dense, problem.P) if self.fused else None
        self._layout = None
        self._checks = 0

    def _lay_out_fused(self) -> None:
        """The stacked matrix ``M`` and the gathers ``L``, ``C`` of the fused check."""
        A_dense, P_sparse = self._src
        n, m = self.n, self.m
        A = A_dense
        P = P_sparse.toarray() if P_sparse is not None else np.zeros((n, n))
        # r = M @ (x, z) + (b, q, 0) = (s, g, z); M is never written after this
        M = np.zeros((2 * m + n, n + m))
        M[:m, :n] = -A
        M[m : m + n, :n] = P
        M[m : m + n, n : n + m] = A.T
        M[m + n :, n : n + m] = np.eye(m)
        # Violations u = L r + sqrt(C (r*r)), rows ordered
        # [primal: +s_0, -s_0, -s_+, cones | dual: +g, -g, -z_+, cones*]:
        # L picks and signs entries of r, C sums the squared cone tails. A cone of
        # dimension 2 (|u| <= t: planar friction) is linear, two rows u - t, -u - t.
        z, l = self.z, self.l
        dims = [int((self.ids == c_).sum()) + 1 for c_ in range(self.k)]
        ncone = sum(2 if d == 2 else 1 for d in dims)
        npri = 2 * z + l + ncone
        rows = npri + 2 * n + l + ncone
        L = np.zeros((rows, 2 * m + n))
        C = np.zeros((rows, 2 * m + n))
        i = 0
        jz, jl, jn = np.arange(z), np.arange(l), np.arange(n)
        L[jz, jz] = 1.0
        L[z + jz, jz] = -1.0
        i += 2 * z
        L[i + jl, z + jl] = -1.0
        i += l
        for base in (0, m + n):  # s lives in r[:m], the duals z in r[m+n:]
            if base:
                L[i + jn, m + jn] = 1.0
                L[i + n + jn, m + jn] = -1.0
                i += 2 * n
                L[i + jl, base + z + jl] = -1.0
                i += l
            for c_, h in enumerate(self.heads):
                tail = self.tails[self.ids == c_]
                if dims[c_] == 2:
                    for sign in (1.0, -1.0):
                        L[i, base + h] = -1.0
                        L[i, base + tail[0]] = sign
                        i += 1
                else:
                    L[i, base + h] = -1.0
                    C[i, base + tail] = 1.0
                    i += 1
        self._layout = (M, L, C if any(d > 2 for d in dims) else None,
                        np.array([0, npri], dtype=np.intp), np.array([0, n], dtype=np.intp))

    def _soc(self, v: np.ndarray) -> float:
        t = v[self.tails]
        norms = np.sqrt(np.bincount(self.ids, t * t, minlength=self.k))
        return float((norms - v[self.heads]).max())

    def _fused(self, x, z, b, q) -> tuple[float, float, float]:
        m, n = self.m, self.n
        M, L, C, cut, xzcut = self._layout
        xz = np.concatenate((x, z))
        r = M @ xz
        r[:m] += b
        r[m : m + n] += q
        u = L @ r
        if C is not None:
            u += np.sqrt(C @ (r * r))
        pv, dv = np.maximum.reduceat(u, cut)
        ax, az = np.maximum.reduceat(np.abs(xz), xzcut)
        if not math.isfinite(ax):
            return float("nan"), float("nan"), float("nan")
        if not math.isfinite(az):  # NaN duals poison the product: check the primal alone
            return self._plain(x, None, b, q)
        # primal scale from |A| |x| (|b| ~ |A x| at any near-feasible point), dual scale
        # from |q| and |A| |z|, as in the unfused check
        zz = xz[n:]
        return (max(float(pv), 0.0) / (1.0 + self.Anorm * ax),
                max(float(dv), 0.0) / (1.0 + max(float(np.abs(q).max()), self.Anorm * az)),
                _gap(r[:m], zz, x, q, b))

    def check(self, x, z, b, q) -> tuple[float, float, float]:
        """Scaled (primal, dual, gap) residuals; dual and gap are ``nan`` when ``z`` is None.

        ``z`` and ``b`` are in the caller's (unscaled) rows; the check scales them.
        """
        if self.D is not None:
            b = self.D * b
            if z is not None:
                z = z * self.Dinv
        if self.fused and z is not None:
            if self._layout is not None:
                return self._fused(x, z, b, q)
            self._checks += 1
            if self._checks > 1:
                self._lay_out_fused()
                return self._fused(x, z, b, q)
        return self._plain(x, z, b, q)

    def _plain(self, x, z, b, q) -> tuple[float, float, float]:
        nan = float("nan")
        if self.m == 0:
            if not math.isfinite(float(np.abs(x).max())):
                return nan, nan, nan
            if z is None:
                return 0.0, nan, nan
            g = q + self.P @ x if self.P is not None else q
            return 0.0, float(np.abs(g).max()) / (1.0 + float(np.abs(q).max())), 0.0
        ax = float(np.abs(x).max())
        if not math.isfinite(ax):
            return nan, nan, nan
        xs = 1.0 + self.Anorm * ax
        s = b - self.A @ x
        pv = float(np.abs(s[: self.z]).max(initial=0.0))
        if self.l:
            pv = max(pv, -float(s[self.z : self.z + self.l].min()))
        if self.k:
            pv = max(pv, self._soc(s))
        if z is None or not math.isfinite(float(np.abs(z).max())):
            return pv / xs, nan, nan
        g = q + self.AT @ z
        if self.P is not None:
            g = g + self.P @ x
        dv = float(np.abs(g).max())
        if self.l:
            dv = max(dv, -float(z[self.z : self.z + self.l].min()))
        if self.k:
            dv = max(dv, self._soc(z))
        zs = 1.0 + max(float(np.abs(q).max()), self.Anorm * float(np.abs(z).max()))
        return pv / xs, dv / zs, _gap(s, z, x, q, b)


def _gap(s: np.ndarray, z: np.ndarray, x: np.ndarray, q: np.ndarray, b: np.ndarray) -> float:
    """Complementarity ``|s'z|`` relative to ``1 + |q'x| + |b'z|``.

    With primal and dual feasibility, ``s'z`` is the duality gap: a feasible
    ``x`` with feasible duals is optimal exactly when it vanishes.
    """
    return abs(float(s @ z)) / (1.0 + abs(float(q @ x)) + abs(float(b @ z)))


#: The residual checker of each problem, laid out once (kept beside the problem, as
#: :data:`~graspopt.solvers.certify._ROW_SCALES` keeps its row scaling).
_CHECKERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _checker(problem: ConicProblem) -> _Checker:
    try:
        return _CHECKERS[problem]
    except KeyError:
        ch = _CHECKERS[problem] = _Checker(problem)
        return ch


def residuals(problem: ConicProblem, x: np.ndarray, z: np.ndarray | None = None,
              b: np.ndarray | None = None, q: np.ndarray | None = None) -> Residuals:
    """Residuals of ``x`` (and duals ``z``) for ``problem``.

    The primal residual is the largest violation of ``Ax + s = b, s in K``
    relative to ``1 + |A| |x|`` (``|b|`` is ``|A x|`` up to the violation at
    any near-feasible point); the dual one that of ``Px + q + A'z = 0,
    z in K*`` relative to ``1 + max(|q|, |A| |z|)`` (infinity norms); the gap
    ``|s'z|`` relative to ``1 + |q'x| + |b'z|``. All three are measured on the
    problem with its rows equilibrated (:func:`.certify.row_scale`), so
    scaling a row by a constant does not change them.

    Parameters
    ----------
    problem : ConicProblem
        The problem (its structure; ``b`` and ``q`` may be overridden).
    x : ndarray, shape (n,)
        Primal candidate.
    z : ndarray, shape (m,), optional
        Dual candidate in the convention ``Px + q + A'z = 0``, ``z in K*``.
    b, q : ndarray, optional
        Current right-hand side and cost when they differ from the problem's
        (re-solves).
    """
    b = problem.b if b is None else b
    q = problem.q if q is None else q
    return Residuals(*_checker(problem).check(x, z, b, q))


@dataclass(frozen=True, eq=False)
class SolverResult:
    """What a backend returned, normalised.

    Attributes
    ----------
    status : Status
        One status for every backend.
    x : ndarray, shape (n,) or None
        Primal solution (``None`` unless ``status.has_solution``).
    z : ndarray, shape (m,) or None
        Duals in the convention ``Px + q + A'z = 0``, ``z in K*``, where the
        backend gives them.
    objective : float
        ``1/2 x'Px + q'x`` at ``x`` (``nan`` without a solution).
    solver : str
        Backend name as given to ``solver=``.
    native_status : str
        The backend's own status, verbatim.
    iterations : int
        Iterations reported by the backend (-1 if unknown).
    build_time : float
        Seconds spent building the backend's problem (0 on re-solves).
    solve_time : float
        Seconds spent in the backend's solve call, as timed by graspopt.
    residuals : Residuals or None
        Residuals checked by graspopt (``None`` without a solution).
    problem : ConicProblem or None
        The problem solved (its row map names the blocks of ``z``).
    b, q : ndarray or None
        The right-hand side and cost this solve used (they differ from
        ``problem.b``/``problem.q`` after a re-solve with new data).
    certificate : ndarray or None
        What proves an ``INFEASIBLE`` or ``UNBOUNDED`` status, checked by
        :mod:`.certify`: the Farkas ray ``y`` (m,) of infeasibility, or the
        improving ray ``d`` (n,) of unboundedness.
    feasible_point : ndarray or None
        For ``UNBOUNDED``: a checked feasible ``x0`` (n,); ``x0 + t d`` is
        feasible for every ``t >= 0`` and its cost is unbounded below.
    """

    status: Status
    x: np.ndarray | None
    z: np.ndarray | None
    objective: float
    solver: str
    native_status: str
    iterations: int = -1
    build_time: float = 0.0
    solve_time: float = 0.0
    residuals: Residuals | None = None
    problem: ConicProblem | None = field(default=None, repr=False)
    b: np.ndarray | None = field(default=None, repr=False)
    q: np.ndarray | None = field(default=None, repr=False)
    certificate: np.ndarray | None = field(default=None, repr=False)
    feasible_point: np.ndarray | None = field(default=None, repr=False)

    @property
    def found(self) -> bool:
        """Whether a solution (optimal or inaccurate) is available."""
        return self.status.has_solution

    @property
    def optimal(self) -> bool:
        """Whether the status is ``OPTIMAL`` (residuals checked)."""
        return self.status is Status.OPTIMAL

    def is_optimal(self, eps: float = DEFAULT_TOL) -> bool:
        """Optimal with residuals at most ``eps``."""
        return self.found and self.residuals is not None and self.residuals.ok(eps)

    def primal_residual(self) -> float:
        """Scaled primal residual (``inf`` without a solution)."""
        return self.residuals.primal if self.residuals is not None else float("inf")

    def dual_residual(self) -> float:
        """Scaled dual residual (``nan`` without duals, ``inf`` without a solution)."""
        return self.residuals.dual if self.residuals is not None else float("inf")

    # ------------------------------------------------------------ named blocks
    def _problem(self) -> ConicProblem:
        if self.problem is None:
            from ..errors import InvalidProblemError

            raise InvalidProblemError("this result carries no problem; read it with "
                                      "problem.dual(result, name) instead")
        return self.problem

    def dual(self, name: str) -> np.ndarray | None:
        """Duals ``z`` of the constraint block ``name`` (``None`` without duals)."""
        return self._problem().dual(self, name)

    def slack(self, name: str) -> np.ndarray | None:
        """Slacks ``b - A x`` of the block ``name`` (``None`` without a solution)."""
        return self._problem().slack(self, name, self.b)

    def block(self, name: str) -> BlockValues:
        """The block ``name`` with its rows, duals and slacks in this result."""
        p = self._problem()
        blk = p.block(name)
        return BlockValues(blk.name, blk.kind, blk.rows, p.dual(self, name),
                           p.slack(self, name, self.b))


@dataclass(frozen=True)
class BlockValues:
    """A named constraint block read off a :class:`SolverResult`.

    Attributes
    ----------
    name, kind : str
        Block name and kind (``"eq"``, ``"ineq"``, ``"soc"``).
    rows : slice
        Its rows in ``A``, ``b`` and ``z``.
    dual : ndarray or None
        Its duals (``None`` when the backend gave none or there is no solution).
    slack : ndarray or None
        ``b - A x`` on its rows (``None`` without a solution).
    """

    name: str
    kind: str
    rows: slice
    dual: np.ndarray | None
    slack: np.ndarray | None


def finish(problem: ConicProblem, solver: str, status: Status, native: str, x, z=None,
           iterations: int = -1, build_time: float = 0.0, solve_time: float = 0.0,
           b: np.ndarray | None = None, q: np.ndarray | None = None,
           tol: float = DEFAULT_TOL, certificate: np.ndarray | None = None,
           feasible_point: np.ndarray | None = None) -> SolverResult:
    """Assemble a :class:`SolverResult`, checking residuals of claimed solutions.

    A backend's "solved" is downgraded to ``OPTIMAL_INACCURATE`` when the
    residuals exceed ``tol``, and to ``NUMERICAL_ERROR`` when the solution
    contains NaN. Certificates of ``INFEASIBLE``/``UNBOUNDED`` are checked by
    the caller (:class:`~.backends.base.PreparedProblem`) and stored as given.
    """
    b = problem.b if b is None else b
    q = problem.q if q is None else q
    res = None
    objective = float("nan")
    if status.has_solution:
        x = np.asarray(x, dtype=float) if x is not None else None
        if x is None or x.shape != (problem.n,):
            return _broken(problem, solver, native, "solution missing", iterations, build_time,
                           solve_time, b, q)
        if problem.m == 0:  # no rows: the duals are known (empty), stationarity is checked
            z = np.zeros(0)
        elif z is not None:
            z = np.asarray(z, dtype=float)
            if z.shape != (problem.m,):
                z = None
        res = residuals(problem, x, z, b=b, q=q)
        if res.primal != res.primal:  # NaN or inf in x
            return _broken(problem, solver, native, "solution not finite", iterations,
                           build_time, solve_time, b, q)
        if res.dual != res.dual and z is not None:  # NaN in the duals: drop them
            z = None
            res = Residuals(res.primal, float("nan"), float("nan"))
        objective = float(q @ x)
        if problem.P is not None:
            objective += 0.5 * float(x @ (_checker(problem).Pd @ x))
        if status is Status.OPTIMAL and not res.ok(tol):
            status = Status.OPTIMAL_INACCURATE
        certificate = feasible_point = None
    else:
        x = None
        z = None
    return SolverResult(status, x, z, objective, solver, native, iterations, build_time,
                        solve_time, res, problem, b, q, certificate, feasible_point)


def _broken(problem, solver, native, why, iterations, build_time, solve_time, b, q):
    return SolverResult(Status.NUMERICAL_ERROR, None, None, float("nan"), solver,
                        f"{native} ({why})", iterations, build_time, solve_time, None,
                        problem, b, q)
