"""Joint angles as the hand's modules take them: :func:`as_angles`.

The one normaliser of a ``(..., 3)`` array of joint angles (one per finger, rad),
shared by the hand model (:mod:`.mdh`) and the clearance formula
(:mod:`.clearance`), so neither imports the other for it.
"""

from __future__ import annotations

import numpy as np

from .._validate import as_array
from ..errors import InvalidInputError

__all__ = ["as_angles"]


def as_angles(theta: object, name: str = "theta") -> np.ndarray:
    """``theta`` as a float array of shape ``(..., 3)`` (rad), finite.

    The common case (a finite float64 ndarray of the right shape) costs one finiteness
    test; anything else (NaN and inf too) goes through :func:`graspopt._validate.as_array`.
    :class:`~graspopt.errors.InvalidInputError` names ``name`` otherwise.
    """
    if type(theta) is np.ndarray and theta.dtype == np.float64 and np.isfinite(theta).all():
        t = theta
    else:  # the normaliser's checks (and message) for all else, NaN and inf included
        t = as_array(f"{name} (rad)", theta)
    if t.ndim == 0 or t.shape[-1] != 3:
        raise InvalidInputError(f"{name} must have shape (..., 3) (one angle per finger, rad), "
                                f"got {t.shape}")
    return t
