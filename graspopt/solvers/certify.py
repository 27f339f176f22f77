"""Certificates of infeasibility and unboundedness, checked by graspopt.

A backend's "infeasible" or "unbounded" is a claim, checked here as
``OPTIMAL`` is checked by the residuals of :mod:`.result`:

- ``INFEASIBLE`` carries a Farkas ray ``y`` (m,): ``A'y = 0``, ``y in K*``,
  ``b'y < 0``. For any ``x``, ``y'(b - Ax) = b'y < 0`` while ``y's >= 0`` for
  every ``s in K``: no ``x`` is feasible.
- ``UNBOUNDED`` carries a feasible point ``x0`` (primal residual within
  tolerance) and an improving ray ``d`` (n,): ``P d = 0``, ``-A d in K``,
  ``q'd < 0``: ``x0 + t d`` stays feasible and its cost falls without bound.

The tests are relative and invariant to scaling a row (or a cone) by a
positive factor: ``|A'y|_inf <= tol max_j (|A|'|y|)_j`` (so a product that
is small only because the rows are small is not mistaken for zero),
``b'y <= -tol |b|'|y|``; for the ray ``(A d)_i`` against ``(|A| |d|)_i``
row by row, ``q'd <= -tol |q|'|d|``. A claim that fails its
check is reported ``NOT_SOLVED`` by the caller.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from .problem import ConicProblem

__all__ = ["CERT_TOL", "FEAS_TOL", "farkas_ok", "ray_ok", "row_scale", "scale_rows",
           "primal_violation", "decides_feasible"]

#: Relative tolerance of the certificate checks (first-order backends such as
#: OSQP stop their infeasibility detection at about 1e-6 relative).
CERT_TOL = 1e-5

#: Rows whose largest entry is below this fraction of the largest row's are
#: numerically zero for :func:`row_scale` and are not scaled.
ZERO_ROW = 1e-10


def _soc_excess(v: np.ndarray, problem: ConicProblem) -> np.ndarray:
    """Per cone, ``|tail| - head`` of ``v`` (positive outside the cone)."""
    c = problem.cones
    out = []
    a = c.zero + c.nonneg
    for k in c.soc:
        out.append(float(np.linalg.norm(v[a + 1 : a + k])) - float(v[a]))
        a += k
    return np.array(out)


def _soc_scale(w: np.ndarray, problem: ConicProblem) -> np.ndarray:
    c = problem.cones
    out = []
    a = c.zero + c.nonneg
    for k in c.soc:
        out.append(float(w[a : a + k].max()))
        a += k
    return np.array(out)


def _absA(problem: ConicProblem):
    return np.abs(problem.A_dense) if problem.A_dense is not None else abs(problem.A)


#: Each problem's ``A'`` and ``|A|'`` as :func:`farkas_ok` multiplies them, made once per
#: problem (the same objects ``problem.A.T`` and ``_absA(problem).T`` would be on every
#: call: the same products, bit for bit); an entry goes with its problem. A batch of
#: wrenches checks one problem's certificates hundreds of times.
_TRANSPOSES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _transposes(problem: ConicProblem):
    """``(y -> A'y, |A|')`` of ``problem``, kept in :data:`_TRANSPOSES`."""
    try:
        return _TRANSPOSES[problem]
    except KeyError:
        t = _TRANSPOSES[problem] = (_matvec(problem.A.T), _absA(problem).T)
        return t


def _matvec(M):
    """``v -> M @ v`` for a CSR or CSC matrix ``M`` of floats: the kernel scipy's product
    calls (``csr_matvec``/``csc_matvec`` into a zeroed result, the same sums in the same
    order, bit for bit), without its dispatch, which costs ten times the product on the
    rows of a grasp; scipy's product itself where that kernel is not there."""
    try:
        from scipy.sparse import _sparsetools
        fn = getattr(_sparsetools, f"{M.format}_matvec")
    except (ImportError, AttributeError):
        return M.__matmul__
    if M.dtype != np.float64:
        return M.__matmul__
    rows, cols = M.shape
    indptr, indices, data = M.indptr, M.indices, M.data

    def product(v: np.ndarray) -> np.ndarray:
        if v.dtype != np.float64 or v.shape != (cols,) or not v.flags.c_contiguous:
            return M @ v
        out = np.zeros(rows)
        fn(rows, cols, indptr, indices, data, v, out)
        return out

    return product


def farkas_ok(problem: ConicProblem, y: object, b: np.ndarray | None = None,
              tol: float = CERT_TOL) -> bool:
    """Whether ``y`` proves ``Ax + s = b, s in K`` infeasible.

    Parameters
    ----------
    problem : ConicProblem
        The problem (its ``A`` and cones).
    y : array_like, shape (m,)
        Candidate ray, in the dual convention of :class:`~.result.SolverResult`.
    b : ndarray, optional
        The right-hand side (default ``problem.b``).
    tol : float
        Relative tolerance.
    """
    if y is None or problem.m == 0:
        return False
    y = np.asarray(y, dtype=float)
    if y.shape != (problem.m,):
        return False
    # |y| once: its maximum is NaN or inf exactly when an entry is (np.max propagates NaN),
    # and |y / ymax| is |y| / ymax bit for bit (a division by a positive number)
    ay = np.abs(y)
    ymax = float(ay.max())
    if not math.isfinite(ymax) or ymax == 0.0:
        return False
    y = y / ymax
    ay /= ymax
    b = problem.b if b is None else b
    c = problem.cones
    by = float(b @ y)
    if not by < -tol * float(np.abs(b) @ ay) or by >= 0.0:
        return False
    At_times, absAt = _transposes(problem)
    r = np.abs(At_times(y))
    # relative to the largest column of |A|'|y|: invariant to scaling rows (y scales
    # inversely), and a product small only because the rows are small is not zero
    scale = float((absAt @ ay).max())
    if not float(r.max()) <= tol * scale:
        return False
    lo = c.zero
    if c.nonneg and float(y[lo : lo + c.nonneg].min()) < -tol:
        return False
    return not (c.soc and (_soc_excess(y, problem) > tol).any())


def ray_ok(problem: ConicProblem, d: object, q: np.ndarray | None = None,
           tol: float = CERT_TOL) -> bool:
    """Whether ``d`` is an improving ray: ``P d = 0``, ``-A d in K``, ``q'd < 0``.

    Parameters
    ----------
    problem : ConicProblem
        The problem.
    d : array_like, shape (n,)
        Candidate direction.
    q : ndarray, optional
        The cost (default ``problem.q``).
    tol : float
        Relative tolerance.
    """
    if d is None:
        return False
    d = np.asarray(d, dtype=float)
    if d.shape != (problem.n,) or not np.isfinite(d).all():
        return False
    dmax = float(np.abs(d).max())
    if dmax == 0.0:
        return False
    d = d / dmax
    q = problem.q if q is None else q
    qd = float(q @ d)
    if not qd < -tol * float(np.abs(q) @ np.abs(d)) or qd >= 0.0:
        return False
    if problem.P is not None:
        Pd = np.abs(problem.P @ d)
        if not float(Pd.max()) <= tol * float((abs(problem.P) @ np.abs(d)).max()):
            return False
    if problem.m == 0:
        return True
    c = problem.cones
    u = problem.A @ d
    w = _absA(problem) @ np.abs(d)  # per-row scale of u (invariant to scaling a row)
    w = np.maximum(w, ZERO_ROW * float(w.max(initial=0.0)))  # numerically zero rows
    z, ln = c.zero, c.nonneg
    if z and (np.abs(u[:z]) > tol * w[:z] + 1e-300).any():
        return False
    if ln and (u[z : z + ln] > tol * w[z : z + ln] + 1e-300).any():
        return False
    # -u in the cone: |u_tail| <= -u_head
    return not (c.soc and (_soc_excess(-u, problem) > tol * _soc_scale(w, problem)
                           + 1e-300).any())


#: A point certifies feasibility when no row (over its own largest entry) is violated by
#: more than this times ``1 + |x|_inf``: a yes needs a point that satisfies the problem
#: itself, whatever the backend said about its accuracy.
FEAS_TOL = 1e-6


def primal_violation(problem: ConicProblem, x: object, b: np.ndarray | None = None) -> float:
    """The largest violation of ``Ax + s = b, s in K`` by ``x``, each row (each cone) over
    its own largest ``|A_ij|``, relative to ``1 + |x|_inf``: the same number for a
    constraint written in any unit (``inf`` for a point that is not finite).

    Parameters
    ----------
    problem : ConicProblem
    x : array_like, shape (n,)
    b : ndarray, optional
        The right-hand side (default ``problem.b``).
    """
    x = np.asarray(x, dtype=float)
    if x.shape != (problem.n,) or not np.isfinite(x).all():
        return float("inf")
    if problem.m == 0:
        return 0.0
    b = problem.b if b is None else b
    A = problem.A_dense if problem.A_dense is not None else problem.A
    s = b - A @ x
    norms = _absA(problem).max(axis=1)
    norms = np.asarray(norms.toarray() if hasattr(norms, "toarray") else norms,
                       dtype=float).ravel()
    c = problem.cones
    a = c.zero + c.nonneg
    for k in c.soc:
        norms[a : a + k] = norms[a : a + k].max()
        a += k
    v = s / np.where(norms > 0, norms, 1.0)
    out = float(np.abs(v[: c.zero]).max(initial=0.0))
    if c.nonneg:
        out = max(out, -float(v[c.zero : c.zero + c.nonneg].min()))
    if c.soc:
        out = max(out, float(_soc_excess(v, problem).max()))
    return out / (1.0 + float(np.abs(x).max()))


def decides_feasible(result) -> bool | None:
    """What a solve says about feasibility, certified: ``True`` for ``OPTIMAL`` (its
    residuals checked) and for an ``OPTIMAL_INACCURATE`` point that satisfies the problem
    itself (:func:`primal_violation` within :data:`FEAS_TOL`; one that fails does not),
    ``False`` for ``INFEASIBLE`` (whose Farkas ray the backend layer checked), ``None``
    when the solve decides nothing (an inaccurate point that violates the problem, an
    iteration limit, an unverified claim)."""
    st = result.status.value
    if st == "infeasible":
        return False
    if st == "optimal":  # its residuals were checked by graspopt (result.finish)
        return True
    if result.x is None or result.problem is None or st != "optimal_inaccurate":
        return None
    v = primal_violation(result.problem, result.x, result.b)
    return True if v <= FEAS_TOL else None


#: The default band's row scaling of each problem, computed once (a problem is frozen and
#: compared by identity; an entry goes with its problem). The solver layer's values derived
#: from a problem it does not own are kept this way, never written onto the problem.
_ROW_SCALES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def row_scale(problem: ConicProblem, band: float = 100.0) -> np.ndarray | None:
    """Power-of-two row scaling that brings every row's largest entry near 1.

    Rows (and second-order cones, scaled as one) whose largest ``|A_ij|`` lies
    outside ``[1/band, band]`` get the power of two nearest its inverse; the
    rest keep 1, and so do rows below ``ZERO_ROW`` times the largest row
    (numerically zero rows, which scaling would turn into constraints).
    Powers of two scale exactly: the scaled problem has the same solutions,
    and its duals are the original ones divided by the factors.

    The wide default band leaves grasp problems (moment arms of centimetres,
    unit normals) as they are; it catches rows scaled by orders of magnitude
    (a constraint written in micrometres, a row multiplied by 1e-9), which is
    where first-order and active-set backends give false certificates.

    Returns
    -------
    ndarray, shape (m,), or None
        The factors, or ``None`` when every row is left alone. Computed once per
        problem for the default band (kept in :data:`_ROW_SCALES`).
    """
    if band != 100.0:
        return _row_scale(problem, band)
    try:
        return _ROW_SCALES[problem]
    except KeyError:
        D = _ROW_SCALES[problem] = _row_scale(problem, band)
        return D


def _row_scale(problem: ConicProblem, band: float) -> np.ndarray | None:
    m = problem.m
    if m == 0:
        return None
    if problem.A_dense is not None:
        norms = np.abs(problem.A_dense).max(axis=1)
    else:
        A = problem.A
        norms = np.zeros(m)
        np.maximum.at(norms, A.indices, np.abs(A.data))
    c = problem.cones
    a = c.zero + c.nonneg
    norms = norms.copy()
    for k in c.soc:
        norms[a : a + k] = norms[a : a + k].max()
        a += k
    # rows that are numerically zero next to the others (a moment row of normals through
    # the origin: entries ~1e-17) stay as they are: scaling them up would turn noise into
    # a constraint
    live = norms > ZERO_ROW * float(norms.max())
    out = live & ((norms > band) | (norms < 1.0 / band))
    if not out.any():
        return None
    D = np.ones(m)
    D[out] = np.exp2(-np.round(np.log2(norms[out])))
    return D


def scale_rows(A, D: np.ndarray):
    """``diag(D) @ A`` for a CSC matrix ``A``, as a new CSC matrix (same pattern)."""
    import scipy.sparse as sp

    return sp.csc_matrix((A.data * D[A.indices], A.indices, A.indptr), shape=A.shape)
