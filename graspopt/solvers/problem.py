"""One problem form for LP, QP and SOCP.

.. math::

    \\min_x \\; \\tfrac12 x^\\top P x + q^\\top x
    \\quad \\text{s.t.} \\quad A x + s = b, \\quad s \\in \\mathcal{K}

with :math:`\\mathcal{K} = \\{0\\}^{z} \\times \\mathbb{R}_+^{l} \\times
\\mathcal{Q}^{k_1} \\times \\dots`, the rows of ``A`` ordered as the cones:
first ``zero`` equality rows, then ``nonneg`` inequality rows
(:math:`a_i^\\top x \\le b_i`), then one block per second-order cone
:math:`\\mathcal{Q}^k = \\{(t, u) : \\|u\\|_2 \\le t\\}`. This is clarabel's
and SCS's form; the other backends translate from it.

Rows are also *named*: :meth:`ConicProblem.from_blocks` takes the constraint
blocks by name (``eq={"balance": (A, b)}``, ``ineq={"torque": (G, h)}``,
``soc={"cone_0": (A0, b0)}``; dicts keep their order) and keeps a row map,
:attr:`ConicProblem.blocks`. ``problem.rows("torque")`` is the slice of that
block's rows in ``A``, ``b``, the duals ``z`` and the slacks;
``result.dual("torque")`` / ``result.slack("torque")`` (or
``problem.dual(result, "torque")``) read a solution by name, and re-solves
(``prepare(p).solve(b=...)``, :meth:`ConicProblem.with_data`) keep the map.
Unnamed blocks (``eq=(A, b)``, ``soc=[(A0, b0), ...]``) are called ``"eq"``,
``"ineq"``, ``"soc_0"``, ``"soc_1"``, ...

Every array is copied on the way in: changing the caller's ``b`` afterwards
changes nothing here. ``P`` must be symmetric positive semidefinite (checked).

The module imports nothing of graspopt but :mod:`graspopt.errors` and the registry-free
input normaliser :mod:`graspopt._normalise` (which checks its data and cone sizes), so
other planners can use :mod:`graspopt.solvers` alone.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .._normalise import as_count, as_instance
from ..errors import InvalidProblemError
from .blocks import (
    Block,
    as_dense_or_sparse,
    as_matrix,
    as_vector,
    check_blocks,
    csc_of_dense,
    default_blocks,
    parse_blocks,
)

__all__ = ["Block", "Cones", "ConicProblem"]

#: Problems with at most this many entries in ``A`` also keep a dense copy,
#: which makes residual checks on small re-solved problems cheap.
DENSE_LIMIT = 4096


@dataclass(frozen=True)
class Cones:
    """Sizes of the cones, in the order of the rows of ``A``.

    Parameters
    ----------
    zero : int
        Number of equality rows (``s = 0``).
    nonneg : int
        Number of inequality rows (``s >= 0``).
    soc : tuple of int
        Dimension of each second-order cone (each at least 1; a cone of
        dimension 1 is ``t >= 0``).
    """

    zero: int = 0
    nonneg: int = 0
    soc: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        try:
            soc = tuple(self.soc)
        except TypeError:
            raise InvalidProblemError(f"Cones.soc must be a sequence of integers, got "
                                      f"{self.soc!r}") from None
        if not all(type(k) is int and k >= 1 for k in soc):  # else as they are: the same
            soc = tuple(as_count(f"Cones.soc[{i}] (a second-order cone's integer dimension)",
                                 k, low=1, error=InvalidProblemError) for i, k in enumerate(soc))
        object.__setattr__(self, "soc", soc)
        for key in ("zero", "nonneg"):
            object.__setattr__(self, key, as_count(
                f"Cones.{key} (a non-negative integer)", getattr(self, key),
                error=InvalidProblemError))

    @property
    def dim(self) -> int:
        """Total number of rows the cones cover."""
        return self.zero + self.nonneg + sum(self.soc)


def csc_with_data(A: sp.csc_matrix, data: np.ndarray) -> sp.csc_matrix:
    """``A``'s pattern (its index arrays copied) holding ``data`` (float, ``A.nnz``): the
    matrix ``A.copy()`` with ``A.data`` replaced gives, without scipy's constructor (its
    format checks cost tens of microseconds; the pattern is ``A``'s, already checked)."""
    if data.shape != A.data.shape or data.dtype != A.data.dtype:
        raise InvalidProblemError(f"csc_with_data: data must have shape {A.data.shape} and "
                                  f"dtype {A.data.dtype}, got {data.shape} {data.dtype}")
    out = object.__new__(type(A))
    out.__dict__.update(A.__dict__)  # shape and the pattern's flags (sorted, canonical)
    out.indices, out.indptr, out.data = A.indices.copy(), A.indptr.copy(), data
    return out


#: Up to this many variables ``P`` is checked on its dense copy (the same tests and
#: decisions as on the sparse matrix, without its sparse temporaries: the force problems'
#: few hundred variables at most).
DENSE_P_CHECK = 300


def _checked_P(P: sp.csc_matrix) -> sp.csc_matrix | None:
    """``P`` refused unless symmetric and positive semidefinite (beyond rounding), None
    when it is all zeros."""
    if P.shape[0] <= DENSE_P_CHECK:
        Pd = P.toarray()
        scale = max(1.0, float(np.abs(Pd).max(initial=0.0)))
        if np.abs(Pd - Pd.T).max(initial=0.0) > 1e-9 * scale:
            raise InvalidProblemError("P must be symmetric (pass the full matrix, not a triangle)")
        if not np.any(Pd):
            return None
        _check_psd(P, Pd, scale)
        return P
    asym = abs(P - P.T)
    if asym.nnz and asym.max() > 1e-9 * max(1.0, abs(P).max()):
        raise InvalidProblemError("P must be symmetric (pass the full matrix, not a triangle)")
    if P.nnz == 0 or not np.any(P.data):
        return None
    _check_psd(P)
    return P


def _check_psd(P: sp.csc_matrix, Pd: np.ndarray | None = None, scale: float | None = None
               ) -> None:
    """Refuse a ``P`` that is not positive semidefinite (beyond rounding); ``Pd`` its dense
    copy and ``scale`` ``max(1, max |P|)`` when the caller has them."""
    d = P.diagonal() if Pd is None else np.diag(Pd).copy()
    scale = max(1.0, float(abs(P).max())) if scale is None else scale
    if (d < -1e-9 * scale).any():
        i = int(np.argmin(d))
        raise InvalidProblemError(f"P must be positive semidefinite (a convex cost); P[{i},{i}]"
                                  f" = {d[i]:.3g} < 0")
    n = P.shape[0]
    if Pd is not None:
        if not np.any(Pd - np.diag(d)):  # diagonal: its entries checked above
            return
    else:
        off = P - sp.diags(d)
        if off.nnz == 0 or not np.any(off.data):
            return
    if n <= 3000:
        Pd = P.toarray() if Pd is None else Pd
        try:
            np.linalg.cholesky(Pd + 1e-10 * scale * np.eye(n))
            return
        except np.linalg.LinAlgError:
            lam = float(np.linalg.eigvalsh(Pd)[0])
    else:
        from scipy.sparse.linalg import eigsh

        lam = float(eigsh(P, k=1, which="SA", return_eigenvectors=False)[0])
    if lam < -1e-9 * scale:
        raise InvalidProblemError(f"P must be positive semidefinite (a convex cost); its "
                                  f"smallest eigenvalue is {lam:.3g}")


@dataclass(frozen=True, eq=False)
class ConicProblem:
    """A convex problem in the standard conic form of this module.

    Parameters
    ----------
    q : array_like, shape (n,)
        Linear cost.
    A : array_like or sparse, shape (m, n)
        Constraint matrix, rows ordered as ``cones``.
    b : array_like, shape (m,)
        Right-hand side.
    cones : Cones
        Cone sizes; ``cones.dim`` must equal ``m``.
    P : array_like or sparse, shape (n, n), optional
        Symmetric positive semidefinite quadratic cost; ``None`` for an LP or
        SOCP with linear cost. Only its upper triangle need be meaningful:
        a non-symmetric ``P`` is rejected.
    name : str
        Label used in messages and benchmark tables.
    blocks : tuple of Block, optional
        Row map (named blocks tiling the rows in order); by default one block
        per cone kind, ``"eq"``, ``"ineq"``, ``"soc_0"``, ...

    Notes
    -----
    Inputs are validated on construction (shapes, NaN/inf, cone sizes).
    ``kind`` is ``"lp"``, ``"qp"`` or ``"socp"`` (a problem with a second-
    order cone is an SOCP whatever its cost).
    """

    q: np.ndarray
    A: sp.csc_matrix
    b: np.ndarray
    cones: Cones
    P: sp.csc_matrix | None = None
    name: str = ""
    A_dense: np.ndarray | None = field(default=None, repr=False)
    blocks: tuple[Block, ...] = field(default=(), repr=False)

    def __post_init__(self) -> None:
        as_instance("cones", self.cones, Cones, allow_none=False, what="a Cones instance",
                    error=InvalidProblemError)
        q = as_vector("q", self.q)
        n = q.shape[0]
        if n == 0:
            raise InvalidProblemError("the problem has no variables (q is empty)")
        b = as_vector("b", self.b)
        m = b.shape[0]
        A = as_dense_or_sparse("A", np.zeros((0, n)) if m == 0 and self.A is None else self.A,
                               (m, n))
        dense = None
        if not sp.issparse(A):
            dense, A = A, csc_of_dense(A)
        if self.cones.dim != m:
            raise InvalidProblemError(
                f"the cones cover {self.cones.dim} rows (zero={self.cones.zero}, "
                f"nonneg={self.cones.nonneg}, soc={self.cones.soc}) but A and b have {m}"
            )
        P = None
        if self.P is not None:
            P = _checked_P(as_matrix("P", self.P, (n, n)))
        c = self.cones
        if self.blocks:
            check_blocks(tuple(self.blocks), c.zero, c.nonneg, c.soc)
            object.__setattr__(self, "blocks", tuple(self.blocks))
        else:
            object.__setattr__(self, "blocks", default_blocks(c.zero, c.nonneg, c.soc))
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "P", P)
        if m * n <= DENSE_LIMIT:
            object.__setattr__(self, "A_dense", dense if dense is not None else A.toarray())
        else:
            object.__setattr__(self, "A_dense", None)

    # ------------------------------------------------------------------ sizes
    @property
    def n(self) -> int:
        """Number of variables."""
        return self.q.shape[0]

    @property
    def m(self) -> int:
        """Number of constraint rows."""
        return self.b.shape[0]

    @property
    def kind(self) -> str:
        """``"lp"``, ``"qp"`` or ``"socp"``."""
        if self.cones.soc:
            return "socp"
        return "lp" if self.P is None else "qp"

    # --------------------------------------------------------------- builders
    @classmethod
    def from_blocks(
        cls,
        q: object,
        *,
        P: object = None,
        eq: object = None,
        ineq: object = None,
        soc: object = (),
        name: str = "",
    ) -> ConicProblem:
        """Build a problem from (named) constraint blocks, keeping the row map.

        Parameters
        ----------
        q : array_like, shape (n,)
            Linear cost.
        P : array_like, shape (n, n), optional
            Quadratic cost (symmetric positive semidefinite).
        eq : (A_eq, b_eq) or dict of name -> (A_eq, b_eq), optional
            ``A_eq x = b_eq``. A bare pair is the block ``"eq"``.
        ineq : (G, h) or dict of name -> (G, h), optional
            ``G x <= h``. A bare pair is the block ``"ineq"``.
        soc : sequence of (A_k, b_k), or dict of name -> (A_k, b_k) or name -> list of pairs
            ``b_k - A_k x`` in the second-order cone: ``||(b_k - A_k x)[1:]||
            <= (b_k - A_k x)[0]``. A sequence gives blocks ``"soc_0"``,
            ``"soc_1"``, ...; a dict value that is a list of pairs is one block
            of several cones.
        name : str
            Label.

        Returns
        -------
        ConicProblem
            With :attr:`blocks` in the order given (dicts keep their order);
            block names are unique across ``eq``, ``ineq`` and ``soc``.

        Examples
        --------
        >>> p = ConicProblem.from_blocks([1.0, 1.0], ineq={"lower": (-np.eye(2), [0, 0])})
        >>> p.rows("lower"), p.block_names
        (slice(0, 2, None), ('lower',))
        """
        qv = as_vector("q", q)
        A, b, zero, nonneg, dims, blocks = parse_blocks(qv.shape[0], eq, ineq, soc)
        return cls(q=qv, A=A, b=b, cones=Cones(zero, nonneg, dims), P=P, name=name,
                   blocks=blocks)

    # -------------------------------------------------------------- row map
    @property
    def block_names(self) -> tuple[str, ...]:
        """Names of the constraint blocks, in row order."""
        return tuple(b.name for b in self.blocks)

    def block(self, name: str) -> Block:
        """The :class:`Block` called ``name`` (kind, rows, cone sizes)."""
        for b in self.blocks:
            if b.name == name:
                return b
        raise InvalidProblemError(f"no constraint block named {name!r}; this problem's blocks "
                                  f"are {', '.join(map(repr, self.block_names)) or 'none'}")

    def rows(self, name: str) -> slice:
        """The rows of block ``name`` in ``A``, ``b``, the duals ``z`` and the slacks."""
        return self.block(name).rows

    def dual(self, result: object, name: str) -> np.ndarray | None:
        """The duals of block ``name`` in ``result`` (``None`` without duals)."""
        rows = self.rows(name)
        z = getattr(result, "z", None)
        return None if z is None else z[rows]

    def slack(self, result: object, name: str, b: object = None) -> np.ndarray | None:
        """The slacks ``b - A x`` of block ``name`` at ``result.x`` (``None`` without ``x``).

        ``b`` defaults to the right-hand side the result was solved with.
        """
        rows = self.rows(name)
        x = getattr(result, "x", None)
        if x is None:
            return None
        if b is None:
            b = getattr(result, "b", None)
        bb = self.b if b is None else np.asarray(b, dtype=float)
        return bb[rows] - self.A[rows] @ x

    def with_data(self, q: object = None, b: object = None) -> ConicProblem:
        """A copy with a new cost ``q`` and/or right-hand side ``b`` (same structure and blocks).

        Only the new vectors are validated; ``A``, ``P`` and the row map are shared.
        """
        new = object.__new__(ConicProblem)
        new.__dict__.update({k: v for k, v in self.__dict__.items() if not k.startswith("_")})
        if q is not None:
            object.__setattr__(new, "q", as_vector("q", q, self.n))
        if b is not None:
            object.__setattr__(new, "b", as_vector("b", b, self.m))
        return new

    def with_A(self, A: sp.csc_matrix, A_dense: np.ndarray | None = None) -> ConicProblem:
        """A copy with a new constraint matrix ``A`` (sparse, shape ``(m, n)``, the same
        row map and cones; its dense copy ``A_dense`` kept when given). The caller
        vouches for the structure (``forces.problem.refill``: the same rows re-filled)."""
        if A.shape != self.A.shape:
            raise InvalidProblemError(f"with_A: A must have shape {self.A.shape}, got {A.shape}")
        new = object.__new__(ConicProblem)
        new.__dict__.update({k: v for k, v in self.__dict__.items() if not k.startswith("_")})
        object.__setattr__(new, "A", A)
        object.__setattr__(new, "A_dense", A_dense)
        return new

    def dense_A(self) -> np.ndarray:
        """``A`` as a dense array (cached for small problems)."""
        return self.A_dense if self.A_dense is not None else self.A.toarray()
