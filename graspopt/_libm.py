"""The C library's ``atan2`` and ``acos`` for graspopt's kernels, in both modes of
:mod:`graspopt._jit`.

A compiled kernel's ``np.arctan2`` on two floats is the C library's ``atan2`` (numba
lowers it to the libm call); the same kernel run uncompiled (``GRASPOPT_JIT=interpret``)
called numpy's ufunc, which on a CPU with AVX-512 dispatches to its own vectorised
implementations (SVML): they differ from libm in the last bit on a few percent of
arguments, so the uncompiled command printed other last digits than the compiled one
(``tests/test_coldstart.py``). These kernels call :mod:`math`'s functions (libm in both
modes) and return numpy's float64, so that what follows (a division by zero giving inf,
not ``ZeroDivisionError``) is the same uncompiled as compiled. Compiled, they are
inlined: the same machine code as ``np.arctan2`` on scalars, the same numbers.
``sin``, ``cos``, ``sqrt`` and ``hypot`` need no such care: numpy's float64 versions
are libm's (or correctly rounded) in both modes, and ``np.hypot`` stays in the kernels
(Python's own ``math.hypot`` is not libm's and differs from it in the last bit).
Array arguments are not accepted.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit

__all__ = ["atan2", "acos"]


@njit(inline="always", nogil=True)
def atan2(y: float, x: float) -> float:
    """libm's ``atan2(y, x)`` (rad), a float64."""
    return np.float64(math.atan2(y, x))


@njit(inline="always", nogil=True)
def acos(x: float) -> float:
    """libm's ``acos(x)`` (rad) for ``-1 <= x <= 1`` (or nan), a float64."""
    return np.float64(math.acos(x))

