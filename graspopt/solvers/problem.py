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

The module imports nothing of graspopt but :mod:`graspopt.errors`, so other
planners can use :mod:`graspopt.solvers` alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..errors import InvalidProblemError

__all__ = ["Cones", "ConicProblem"]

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
        soc = tuple(int(k) for k in self.soc)
        object.__setattr__(self, "soc", soc)
        if int(self.zero) != self.zero or self.zero < 0:
            raise InvalidProblemError(
                f"Cones.zero must be a non-negative integer, got {self.zero!r}"
            )
        if int(self.nonneg) != self.nonneg or self.nonneg < 0:
            raise InvalidProblemError(
                f"Cones.nonneg must be a non-negative integer, got {self.nonneg!r}"
            )
        if any(k < 1 for k in soc):
            raise InvalidProblemError(f"every second-order cone needs dimension >= 1, got {soc}")
        object.__setattr__(self, "zero", int(self.zero))
        object.__setattr__(self, "nonneg", int(self.nonneg))

    @property
    def dim(self) -> int:
        """Total number of rows the cones cover."""
        return self.zero + self.nonneg + sum(self.soc)


def _as_matrix(name: str, M: object, shape: tuple[int, int] | None = None) -> sp.csc_matrix:
    if sp.issparse(M):
        out = sp.csc_matrix(M, dtype=float)
    else:
        arr = np.asarray(M, dtype=float)
        if arr.ndim == 1 and shape is not None and shape[0] == 1:
            arr = arr[None, :]
        if arr.ndim != 2:
            raise InvalidProblemError(f"{name} must be a 2-D matrix, got shape {arr.shape}")
        out = sp.csc_matrix(arr)
    if shape is not None and out.shape != shape:
        raise InvalidProblemError(f"{name} must have shape {shape}, got {out.shape}")
    if not np.all(np.isfinite(out.data)):
        raise InvalidProblemError(f"{name} contains NaN or inf")
    return out


def _as_vector(name: str, v: object, n: int | None = None) -> np.ndarray:
    arr = np.asarray(v, dtype=float)
    if arr.ndim == 0 and n is not None:
        arr = np.full(n, float(arr))
    if arr.ndim != 1:
        raise InvalidProblemError(f"{name} must be a vector, got shape {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise InvalidProblemError(f"{name} must have length {n}, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise InvalidProblemError(f"{name} contains NaN or inf")
    return arr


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

    def __post_init__(self) -> None:
        if not isinstance(self.cones, Cones):
            raise InvalidProblemError(f"cones must be a Cones instance, got {type(self.cones)}")
        q = _as_vector("q", self.q)
        n = q.shape[0]
        if n == 0:
            raise InvalidProblemError("the problem has no variables (q is empty)")
        b = _as_vector("b", self.b)
        m = b.shape[0]
        A = _as_matrix("A", np.zeros((0, n)) if m == 0 and self.A is None else self.A, (m, n))
        if self.cones.dim != m:
            raise InvalidProblemError(
                f"the cones cover {self.cones.dim} rows (zero={self.cones.zero}, "
                f"nonneg={self.cones.nonneg}, soc={self.cones.soc}) but A and b have {m}"
            )
        P = None
        if self.P is not None:
            P = _as_matrix("P", self.P, (n, n))
            asym = abs(P - P.T)
            if asym.nnz and asym.max() > 1e-9 * max(1.0, abs(P).max()):
                raise InvalidProblemError(
                    "P must be symmetric (pass the full matrix, not a triangle)"
                )
            if P.nnz == 0:
                P = None
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "P", P)
        if m * n <= DENSE_LIMIT:
            object.__setattr__(self, "A_dense", A.toarray())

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
        eq: tuple[object, object] | None = None,
        ineq: tuple[object, object] | None = None,
        soc: Sequence[tuple[object, object]] = (),
        name: str = "",
    ) -> ConicProblem:
        """Build a problem from named constraint blocks.

        Parameters
        ----------
        q : array_like, shape (n,)
            Linear cost.
        P : array_like, shape (n, n), optional
            Quadratic cost.
        eq : (A_eq, b_eq), optional
            ``A_eq x = b_eq``.
        ineq : (G, h), optional
            ``G x <= h``.
        soc : sequence of (A_k, b_k)
            ``b_k - A_k x`` in the second-order cone: ``||(b_k - A_k x)[1:]||
            <= (b_k - A_k x)[0]``.
        name : str
            Label.
        """
        qv = _as_vector("q", q)
        n = qv.shape[0]
        blocks: list[sp.csc_matrix] = []
        rhs: list[np.ndarray] = []
        sizes = {"zero": 0, "nonneg": 0}
        for key, blk in (("zero", eq), ("nonneg", ineq)):
            if blk is None:
                continue
            M, v = blk
            v = _as_vector(f"{key} right-hand side", v)
            M = _as_matrix(f"{key} matrix", M, (v.shape[0], n))
            blocks.append(M)
            rhs.append(v)
            sizes[key] = v.shape[0]
        soc_dims = []
        for k, (M, v) in enumerate(soc):
            v = _as_vector(f"soc[{k}] right-hand side", v)
            M = _as_matrix(f"soc[{k}] matrix", M, (v.shape[0], n))
            blocks.append(M)
            rhs.append(v)
            soc_dims.append(v.shape[0])
        A = sp.vstack(blocks, format="csc") if blocks else sp.csc_matrix((0, n))
        b = np.concatenate(rhs) if rhs else np.zeros(0)
        return cls(q=qv, A=A, b=b, cones=Cones(sizes["zero"], sizes["nonneg"], tuple(soc_dims)),
                   P=P, name=name)

    def with_data(self, q: object = None, b: object = None) -> ConicProblem:
        """A copy with a new cost ``q`` and/or right-hand side ``b`` (same structure)."""
        return ConicProblem(
            q=self.q if q is None else q,
            A=self.A,
            b=self.b if b is None else b,
            cones=self.cones,
            P=self.P,
            name=self.name,
        )

    def dense_A(self) -> np.ndarray:
        """``A`` as a dense array (cached for small problems)."""
        return self.A_dense if self.A_dense is not None else self.A.toarray()
