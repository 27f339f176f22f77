"""Named constraint blocks and the row map of a :class:`~.problem.ConicProblem`.

A problem's rows are laid out as its cones (equalities, then inequalities,
then second-order cones); a *block* is a named, contiguous run of rows of one
kind. :meth:`ConicProblem.from_blocks` takes blocks by name and keeps the map,
so code above the solver layer reads "the rows of the torque limits" by name
instead of by a hard-coded offset::

    p = ConicProblem.from_blocks(q, eq={"balance": (A, b)},
                                 ineq={"cone_normal": (G1, h1), "torque": (G2, h2)},
                                 soc={"cone_0": (A0, b0), "cone_1": (A1, b1)})
    p.rows("torque")               # slice of the torque rows in A, b and z
    r = solve(p)
    r.dual("torque"), r.slack("torque")

Validation of the block data (shapes, NaN, strings) is in :func:`as_matrix`
and :func:`as_vector`, shared with :mod:`.problem`.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .._normalise import as_array
from ..errors import InvalidProblemError

__all__ = ["Block", "as_dense_or_sparse", "as_matrix", "as_vector", "default_blocks",
           "parse_blocks"]

#: The three block kinds, in the order their rows appear in ``A``.
KINDS = ("eq", "ineq", "soc")


@dataclass(frozen=True)
class Block:
    """One named run of rows.

    Attributes
    ----------
    name : str
        The block's name (unique within its problem).
    kind : {"eq", "ineq", "soc"}
        Equalities (zero cone), inequalities (non-negative orthant) or
        second-order cones.
    start, stop : int
        The rows ``start:stop`` of ``A``, ``b``, the duals ``z`` and slacks.
    soc : tuple of int
        Dimensions of the cones of a ``"soc"`` block (a block may group
        several cones), ``()`` otherwise.
    """

    name: str
    kind: str
    start: int
    stop: int
    soc: tuple[int, ...] = ()

    @property
    def rows(self) -> slice:
        """The block's rows as a slice."""
        return slice(self.start, self.stop)

    @property
    def size(self) -> int:
        """Number of rows."""
        return self.stop - self.start


def as_dense_or_sparse(name: str, M: object, shape: tuple[int, int] | None = None):
    """``M`` validated and copied: a float ndarray for dense input, a CSC matrix for sparse.

    Bad data (shape, NaN/inf, strings, complex, ragged) raise :class:`InvalidProblemError`
    (the normaliser's checks, :func:`graspopt._normalise.as_array`).
    """
    if sp.issparse(M):
        as_array(name, M.data, finite=False, error=InvalidProblemError)  # real numbers
        out = sp.csc_matrix(M, dtype=float, copy=True)
        as_array(name, out.data, error=InvalidProblemError)  # finite once summed
    else:
        out = as_array(name, M, error=InvalidProblemError)
        if out.ndim == 1 and shape is not None and shape[0] == 1:
            out = out[None, :]
        if out.ndim == 2 and out.size == 0 and shape is not None and shape[0] * shape[1] == 0:
            out = out.reshape(shape)
        if out.ndim != 2:
            raise InvalidProblemError(f"{name} must be a 2-D matrix, got shape {out.shape}")
    if shape is not None and out.shape != shape:
        raise InvalidProblemError(f"{name} must have shape {shape}, got {out.shape}")
    return out


def csc_of_dense(M: np.ndarray) -> sp.csc_matrix:
    """``scipy.sparse.csc_matrix(M)`` of a finite 2-D float array: the same arrays (the
    non-zeros column by column, rows ascending, ``-0.0`` dropped as a zero; scipy picks
    the index type from the contents, as it does for ``M``), found with one ``nonzero`` of
    the transpose instead of scipy's detour through a coordinate matrix."""
    m, n = M.shape
    cols, rows = np.nonzero(M.T)
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(cols, minlength=n), out=indptr[1:])
    if max(m, n, len(rows)) >= _INT32_MAX:  # large index arrays: scipy picks their type
        return sp.csc_matrix((M.T[cols, rows], rows, indptr), shape=(m, n))
    # scipy's constructor checks and converts; these arrays are canonical already, and
    # their index type is the one it picks for contents below 2^31 (an empty matrix's)
    t = _empty_csc(m, n)
    out = object.__new__(type(t))
    out.__dict__.update(t.__dict__)
    out.data = M.T[cols, rows]
    out.indices, out.indptr = rows.astype(t.indices.dtype), indptr.astype(t.indptr.dtype)
    return out


_INT32_MAX = 2**31 - 1


@functools.lru_cache(maxsize=256)
def _empty_csc(m: int, n: int) -> sp.csc_matrix:
    """The empty ``(m, n)`` CSC matrix (a template: its attributes and index type)."""
    return sp.csc_matrix((m, n))


def as_matrix(name: str, M: object, shape: tuple[int, int] | None = None) -> sp.csc_matrix:
    """``M`` as a new CSC float matrix of ``shape``; bad data raise :class:`InvalidProblemError`."""
    out = as_dense_or_sparse(name, M, shape)
    return out if sp.issparse(out) else csc_of_dense(out)  # scipy's csc_matrix(out)


def as_vector(name: str, v: object, n: int | None = None) -> np.ndarray:
    """``v`` as a new 1-D float array (of length ``n``; a scalar is ``n`` copies of it), or
    :class:`InvalidProblemError` (the normaliser's checks, then the length)."""
    arr = as_array(name, v, error=InvalidProblemError)
    if arr.ndim == 0 and n is not None:
        arr = np.full(n, float(arr))
    if arr.ndim != 1:
        raise InvalidProblemError(f"{name} must be a vector, got shape {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise InvalidProblemError(f"{name} must have length {n}, got {arr.shape[0]}")
    return arr


def _is_pair(v: object) -> bool:
    """Whether ``v`` is one ``(A, b)`` pair (not a list of pairs)."""
    if not isinstance(v, (tuple, list)) or len(v) != 2:
        return False
    rhs = v[1]
    if sp.issparse(rhs) or isinstance(rhs, np.ndarray):
        return rhs.ndim <= 1
    try:
        return all(np.ndim(e) == 0 and not isinstance(e, (tuple, list)) for e in rhs)
    except TypeError:
        return np.ndim(rhs) == 0


# size: every accepted form of a block argument, a message each
def _named(arg: str, blocks: object, default: str, many: bool) -> list[tuple[str, list]]:
    """``[(name, [(A, b), ...]), ...]`` from a block argument of :meth:`from_blocks`.

    ``eq``/``ineq`` take one pair (named ``default``) or a mapping name -> pair;
    ``soc`` a sequence of pairs (named ``soc_0``, ``soc_1``, ...) or a mapping
    name -> pair or name -> list of pairs (one block of several cones).
    """
    if blocks is None:
        return []
    if isinstance(blocks, Mapping):
        out = []
        for name, v in blocks.items():
            if not isinstance(name, str) or not name:
                raise InvalidProblemError(f"{arg} block names must be non-empty strings, "
                                          f"got {name!r}")
            if _is_pair(v):
                out.append((name, [v]))
            elif many and isinstance(v, (list, tuple)) and all(_is_pair(p) for p in v) and v:
                out.append((name, list(v)))
            else:
                what = "an (A, b) pair or a list of them" if many else "an (A, b) pair"
                raise InvalidProblemError(f"{arg}[{name!r}] must be {what}")
        return out
    if not many:
        if not _is_pair(blocks):
            raise InvalidProblemError(f"{arg} must be an (A, b) pair or a dict of named pairs")
        return [(default, [blocks])]
    if not isinstance(blocks, Sequence) or isinstance(blocks, str):
        raise InvalidProblemError(f"{arg} must be a list of (A, b) pairs or a dict of named pairs")
    for k, v in enumerate(blocks):
        if not _is_pair(v):
            raise InvalidProblemError(f"{arg}[{k}] must be an (A, b) pair")
    return [(f"{default}_{k}", [v]) for k, v in enumerate(blocks)]


def parse_blocks(n: int, eq: object, ineq: object, soc: object):
    """Stack named blocks into ``(A, b, zero, nonneg, soc_dims, blocks)``.

    Parameters
    ----------
    n : int
        Number of variables.
    eq, ineq, soc
        As :meth:`ConicProblem.from_blocks` takes them.

    Returns
    -------
    A : ndarray or csc_matrix, shape (m, n)
        Dense when every block was dense.
    b : ndarray, shape (m,)
    zero, nonneg : int
    soc_dims : tuple of int
    blocks : tuple of Block
    """
    mats: list[sp.csc_matrix] = []
    rhs: list[np.ndarray] = []
    blocks: list[Block] = []
    sizes = {"eq": 0, "ineq": 0}
    soc_dims: list[int] = []
    row = 0
    for kind, arg, default in (("eq", eq, "eq"), ("ineq", ineq, "ineq"), ("soc", soc, "soc")):
        for name, pairs in _named(kind, arg, default, many=kind == "soc"):
            if any(b.name == name for b in blocks):
                raise InvalidProblemError(f"block name {name!r} is used twice; names must be "
                                          "unique across eq, ineq and soc")
            dims = []
            for j, (M, v) in enumerate(pairs):
                label = f"{kind}[{name!r}]" + (f"[{j}]" if len(pairs) > 1 else "")
                v = as_vector(f"{label} right-hand side", v)
                if kind == "soc" and v.shape[0] == 0:
                    raise InvalidProblemError(f"{label} is an empty cone; give it >= 1 row")
                mats.append(as_dense_or_sparse(f"{label} matrix", M, (v.shape[0], n)))
                rhs.append(v)
                dims.append(v.shape[0])
            size = sum(dims)
            blocks.append(Block(name, kind, row, row + size,
                                tuple(dims) if kind == "soc" else ()))
            row += size
            if kind == "soc":
                soc_dims.extend(dims)
            else:
                sizes[kind] += size
    if not mats:
        A = np.zeros((0, n))
    elif any(sp.issparse(M) for M in mats):
        A = sp.vstack(mats, format="csc")
    else:  # dense blocks stay dense: one sparse conversion later, in ConicProblem
        A = np.vstack(mats)
    b = np.concatenate(rhs) if rhs else np.zeros(0)
    return A, b, sizes["eq"], sizes["ineq"], tuple(soc_dims), tuple(blocks)


def default_blocks(zero: int, nonneg: int, soc: tuple[int, ...]) -> tuple[Block, ...]:
    """The row map of a problem built without names: ``"eq"``, ``"ineq"``, ``"soc_k"``."""
    out = []
    if zero:
        out.append(Block("eq", "eq", 0, zero))
    if nonneg:
        out.append(Block("ineq", "ineq", zero, zero + nonneg))
    a = zero + nonneg
    for k, d in enumerate(soc):
        out.append(Block(f"soc_{k}", "soc", a, a + d, (d,)))
        a += d
    return tuple(out)


def check_blocks(blocks: tuple[Block, ...], zero: int, nonneg: int,
                 soc: tuple[int, ...]) -> None:
    """Refuse a row map that does not tile the rows in cone order."""
    row = 0
    cones = list(soc)
    for b in blocks:
        if not isinstance(b, Block) or b.kind not in KINDS or b.start != row or b.stop < row:
            raise InvalidProblemError("blocks must be Block objects tiling the rows in order "
                                      f"(at row {row}, got {b!r})")
        lo, hi = {"eq": (0, zero), "ineq": (zero, zero + nonneg)}.get(
            b.kind, (zero + nonneg, zero + nonneg + sum(soc)))
        if b.start < lo or b.stop > hi:
            raise InvalidProblemError(f"block {b.name!r} ({b.kind}) spans rows {b.start}:{b.stop}"
                                      f" outside the {b.kind} rows {lo}:{hi}")
        if b.kind == "soc":
            k = len(b.soc)
            if tuple(cones[:k]) != b.soc or sum(b.soc) != b.size:
                raise InvalidProblemError(f"block {b.name!r} does not match the cones {soc}")
            cones = cones[k:]
        row = b.stop
    if row != zero + nonneg + sum(soc):
        raise InvalidProblemError(f"blocks cover {row} rows but the cones cover "
                                  f"{zero + nonneg + sum(soc)}")
    names = [b.name for b in blocks]
    if len(set(names)) != len(names):
        raise InvalidProblemError(f"block names must be unique, got {names}")
