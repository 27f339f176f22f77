"""The registry-free input normaliser: array-likes and scalars (shape, dtype, finiteness,
range), whole numbers, choices, flags, instances and callables.

Every error is an :class:`~graspopt.errors.InvalidInputError` (or the subclass a caller
names with ``error=``, e.g. the solver layer's
:class:`~graspopt.errors.InvalidProblemError`) whose message names the argument and says
what was expected, so no numpy broadcast error, ``TypeError`` or silent truncation
reaches the caller (complex values, strings, ragged lists and booleans-as-numbers are
refused, not coerced).

This module imports nothing of graspopt but :mod:`graspopt.errors`, so it sits below the
solver layer, which checks its own options and data through it. The rest of the package
imports these names from :mod:`graspopt._validate`, which adds ``as_solver`` (a check
against the solver registry, hence above the solver layer).

>>> as_array("wrench", [0, 1, 2], shape=(3,))
array([0., 1., 2.])
>>> as_array("wrenches", [[0, 1, 2]], shape=(None, 3))
array([[0., 1., 2.]])
"""

from __future__ import annotations

import numbers
import reprlib
from collections.abc import Sequence

import numpy as np

from .errors import InvalidInputError

__all__ = ["as_array", "as_scalar", "as_per_contact", "as_count", "as_choice", "as_flag",
           "as_instance", "as_callable", "as_callables"]

#: The exception the checks raise unless a caller names a subclass (``error=``).
Error = type[InvalidInputError]

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxstring, _REPR.maxother = 3, 6, 6, 60, 60


def _short(x: object) -> str:
    """A bounded repr of ``x`` for a message: depth- and length-limited (a list nested 1e5 deep
    neither recurses nor floods the message), at most 200 characters."""
    try:
        return _REPR.repr(x)[:200]
    except Exception:  # a broken __repr__ must not replace the message  # noqa: BLE001
        return f"<{type(x).__name__}>"


def _numeric(name: str, x: object, error: Error = InvalidInputError) -> np.ndarray:
    if isinstance(x, (str, bytes)):
        raise error(f"{name} must be numbers, got the string {_short(x)}")
    try:
        a = np.asarray(x)
    except (ValueError, TypeError) as e:  # ragged nesting
        raise error(f"{name} must be a rectangular array of numbers ({e})") from e
    except RecursionError:
        raise error(f"{name} is nested too deeply to be an array of numbers") from None
    if a.dtype == object:
        raise error(f"{name} must be a rectangular array of numbers, got {_short(x)}"[:200])
    if a.dtype.kind == "c":
        raise error(f"{name} must be real numbers, got complex values")
    if a.dtype.kind not in "biuf":
        raise error(f"{name} must be numbers, got dtype {a.dtype} ({_short(x)})"[:200])
    return a.astype(float, copy=True)


def as_array(name: str, x: object, shape: Sequence[int | None] | None = None,
             finite: bool = True, allow_vector: bool = False, *,
             error: Error = InvalidInputError) -> np.ndarray:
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
    error : type, optional
        The exception raised (a subclass of :class:`~graspopt.errors.InvalidInputError`).
    """
    a = _numeric(name, x, error)
    if shape is not None:
        shape = tuple(shape)
        if allow_vector and len(shape) == 2 and a.ndim == 1:
            a = a[None]
        ok = a.ndim == len(shape) and all(
            s is None or s == n for s, n in zip(shape, a.shape, strict=False))
        if not ok:
            want = "(" + ", ".join("m" if s is None else str(s) for s in shape) + (
                ",)" if len(shape) == 1 else ")")
            raise error(f"{name} must have shape {want}, got {a.shape}")
    if finite and not np.all(np.isfinite(a)):
        raise error(f"{name} must be finite (no NaN or inf)")
    return a


# size: every kind of number refused or taken in one place (bool, str, 0-d array: its branches)
def as_scalar(name: str, x: object, low: float | None = None, high: float | None = None,
              strict_low: bool = False, allow_inf: bool = False, unit: str = "", *,
              strict_high: bool = False, error: Error = InvalidInputError) -> float:
    """``x`` as a float within ``[low, high]`` (``(low, ...`` when ``strict_low``, ``..., high)``
    when ``strict_high``); ``error`` is the exception raised (``InvalidInputError``'s)."""
    if isinstance(x, bool) or not isinstance(x, (numbers.Real, np.floating, np.integer)):
        if isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iuf":
            x = float(x)
        else:
            raise error(f"{name} must be a number{' (' + unit + ')' if unit else ''}, "
                        f"got {_short(x)}"[:200])
    v = float(x)
    u = f" {unit}" if unit else ""
    if np.isnan(v) or (np.isinf(v) and not allow_inf):
        raise error(f"{name} must be a finite number{u}, got {v}")
    if low is not None and (v < low or (strict_low and v == low)):
        rel = ">" if strict_low else ">="
        raise error(f"{name} must be {rel} {low:g}{u}, got {v:g}")
    if high is not None and (v > high or (strict_high and v == high)):
        rel = "<" if strict_high else "<="
        raise error(f"{name} must be {rel} {high:g}{u}, got {v:g}")
    return v


def as_per_contact(name: str, x: object, k: int, low: float | None = None) -> np.ndarray:
    """A scalar or one value per contact, as a (k,) float array, finite and >= ``low``."""
    a = _numeric(name, x)
    if isinstance(x, (bool, np.bool_)) or np.asarray(x).dtype.kind == "b":
        raise InvalidInputError(f"{name} must be numbers, not booleans, got {_short(x)}")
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


def as_count(name: str, x: object, low: int = 0, high: int | None = None, *,
             error: Error = InvalidInputError) -> int:
    """``x`` as a whole number within ``[low, high]`` (a bool or 2.5 is refused); ``error`` is
    the exception raised (``InvalidInputError``'s)."""
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, np.integer)):
        if isinstance(x, (float, np.floating)) and np.isfinite(x) and float(x).is_integer():
            x = int(x)
        else:
            raise error(f"{name} must be a whole number, got {_short(x)}"[:200])
    v = int(x)
    if v < low or (high is not None and v > high):
        rng = f">= {low}" if high is None else f"in {low}..{high}"
        raise error(f"{name} must be a whole number {rng}, got {v}")
    return v


def as_choice(name: str, x: object, choices: Sequence[str]) -> str:
    """``x`` as one of the strings ``choices``."""
    if not isinstance(x, str) or x not in choices:
        raise InvalidInputError(f"{name} must be one of {', '.join(map(repr, choices))}, "
                                f"got {_short(x)}"[:200])
    return x


def as_flag(name: str, x: object) -> bool:
    """``x`` as a bool (True/False, numpy's too; not 0, 1 or a string)."""
    if not isinstance(x, (bool, np.bool_)):
        raise InvalidInputError(f"{name} must be True or False, got {_short(x)}"[:200])
    return bool(x)


def as_instance(name: str, x: object, cls: type | tuple, allow_none: bool = True,
                what: str = "", *, error: Error = InvalidInputError) -> object:
    """``x`` itself when it is an instance of ``cls`` (or ``None`` when allowed); ``error`` is
    the exception raised (``InvalidInputError``'s)."""
    if (x is None and allow_none) or isinstance(x, cls):
        return x
    want = what or (cls.__name__ if isinstance(cls, type) else " or ".join(
        c.__name__ for c in cls))
    raise error(f"{name} must be {want}{' or None' if allow_none else ''}, got "
                            f"{type(x).__name__} {_short(x)}"[:200])


def as_callable(name: str, x: object, allow_none: bool = True, what: str = "") -> object:
    """``x`` itself when it is callable (or ``None`` when allowed)."""
    if (x is None and allow_none) or callable(x):
        return x
    raise InvalidInputError(f"{name} must be {what or 'a callable'}"
                            f"{' or None' if allow_none else ''}, got {type(x).__name__} "
                            f"{_short(x)}"[:200])


def as_callables(name: str, x: object, allow_none: bool = True, what: str = "") -> object:
    """``x`` as a tuple of callables (a string or a lone callable refused), or ``None``
    when allowed."""
    if x is None and allow_none:
        return None
    want = what or "a sequence of callables"
    if isinstance(x, (str, bytes)) or callable(x):
        raise InvalidInputError(f"{name} must be {want}, got {type(x).__name__} {_short(x)}"[:200])
    try:
        items = tuple(x)  # type: ignore[arg-type]
    except TypeError:
        raise InvalidInputError(f"{name} must be {want}, got {type(x).__name__} "
                                f"{_short(x)}"[:200]) from None
    for i, f in enumerate(items):
        as_callable(f"{name}[{i}]", f, allow_none=False)
    return items
