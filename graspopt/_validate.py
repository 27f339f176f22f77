"""One input normaliser for array-likes and scalars: shape, dtype, finiteness, range.

Every error is an :class:`~graspopt.errors.InvalidInputError` whose message
names the argument and says what was expected, so no numpy broadcast error,
``TypeError`` or silent truncation reaches the caller (complex values, strings,
ragged lists and booleans-as-numbers are refused, not coerced).

>>> as_array("wrench", [0, 1, 2], shape=(3,))
array([0., 1., 2.])
>>> as_array("wrenches", [[0, 1, 2]], shape=(None, 3))
array([[0., 1., 2.]])
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np

from .errors import InvalidInputError

__all__ = ["as_array", "as_scalar", "as_per_contact"]


def _numeric(name: str, x: object) -> np.ndarray:
    if isinstance(x, (str, bytes)):
        raise InvalidInputError(f"{name} must be numbers, got the string {x!r}")
    try:
        a = np.asarray(x)
    except (ValueError, TypeError) as e:  # ragged nesting
        raise InvalidInputError(f"{name} must be a rectangular array of numbers ({e})") from e
    if a.dtype == object:
        raise InvalidInputError(f"{name} must be a rectangular array of numbers, got {x!r}"[:200])
    if a.dtype.kind == "c":
        raise InvalidInputError(f"{name} must be real numbers, got complex values")
    if a.dtype.kind not in "biuf":
        raise InvalidInputError(f"{name} must be numbers, got dtype {a.dtype} ({x!r})"[:200])
    return a.astype(float, copy=True)


def as_array(name: str, x: object, shape: Sequence[int | None] | None = None,
             finite: bool = True, allow_vector: bool = False) -> np.ndarray:
    """``x`` as a float array (a copy) of ``shape`` (``None`` entries are free).

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    x : array_like
    shape : sequence of int or None, optional
        Required shape; ``None`` for any length along that axis.
    finite : bool
        Refuse NaN and inf.
    allow_vector : bool
        With a 2-D ``shape``, accept one row (shape ``shape[1:]``) as a batch of one.
    """
    a = _numeric(name, x)
    if shape is not None:
        shape = tuple(shape)
        if allow_vector and len(shape) == 2 and a.ndim == 1:
            a = a[None]
        ok = a.ndim == len(shape) and all(
            s is None or s == n for s, n in zip(shape, a.shape, strict=False))
        if not ok:
            want = "(" + ", ".join("m" if s is None else str(s) for s in shape) + (
                ",)" if len(shape) == 1 else ")")
            raise InvalidInputError(f"{name} must have shape {want}, got {a.shape}")
    if finite and not np.all(np.isfinite(a)):
        raise InvalidInputError(f"{name} must be finite (no NaN or inf)")
    return a


def as_scalar(name: str, x: object, low: float | None = None, high: float | None = None,
              strict_low: bool = False, allow_inf: bool = False, unit: str = "") -> float:
    """``x`` as a float within ``[low, high]`` (``(low, high]`` when ``strict_low``)."""
    if isinstance(x, bool) or not isinstance(x, (numbers.Real, np.floating, np.integer)):
        if isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iuf":
            x = float(x)
        else:
            raise InvalidInputError(f"{name} must be a number{' (' + unit + ')' if unit else ''}, "
                                    f"got {x!r}"[:200])
    v = float(x)
    u = f" {unit}" if unit else ""
    if np.isnan(v) or (np.isinf(v) and not allow_inf):
        raise InvalidInputError(f"{name} must be a finite number{u}, got {v}")
    if low is not None and (v < low or (strict_low and v == low)):
        rel = ">" if strict_low else ">="
        raise InvalidInputError(f"{name} must be {rel} {low:g}{u}, got {v:g}")
    if high is not None and v > high:
        raise InvalidInputError(f"{name} must be <= {high:g}{u}, got {v:g}")
    return v


def as_per_contact(name: str, x: object, k: int, low: float | None = None) -> np.ndarray:
    """A scalar or one value per contact, as a (k,) float array, finite and >= ``low``."""
    a = _numeric(name, x)
    if a.ndim == 0:
        a = np.full(k, float(a))
    elif a.shape != (k,):
        raise InvalidInputError(f"{name} must be one number or one per contact ({k}), got "
                                f"shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InvalidInputError(f"{name} must be finite (no NaN or inf), got {a}")
    if low is not None and np.any(a < low):
        raise InvalidInputError(f"{name} must be >= {low:g}, got {a}")
    return a
