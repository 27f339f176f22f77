"""What the campaigns share: an outcome, and a call judged by what it should do."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import graspopt as go


@dataclass(frozen=True)
class Outcome:
    """One case: its label, its kind (``ok``, ``silent wrong``, ``raw error``,
    ``accepted invalid``, ``refused valid``) and what happened."""

    case: str
    kind: str
    detail: str = ""


def attempt(fn: Callable[[], Any]) -> tuple[str, Any]:
    """``("value", v)``, ``("refused", e)`` (a GraspOptError) or ``("raw", e)``."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return "value", fn()
    except go.GraspOptError as e:
        return "refused", e
    except RecursionError as e:
        return "raw", e
    except Exception as e:  # noqa: BLE001 - what the campaign counts
        return "raw", e


def judge(case: str, fn: Callable[[], Any], valid: bool | None,
          check: Callable[[Any], str] | None = None) -> Outcome:
    """Run ``fn``: a valid input must give a value (that ``check`` finds right: it
    returns ``""`` or what is wrong), an invalid one a GraspOptError; ``valid=None``
    (either is right: an empty list of wrenches, a documented refusal of a degenerate
    case) counts only raw errors."""
    how, v = attempt(fn)
    if how == "raw":
        return Outcome(case, "raw error", f"{type(v).__name__}: {str(v)[:160]}")
    if valid is None:
        return Outcome(case, "ok")
    if how == "refused":
        if valid:
            return Outcome(case, "refused valid", f"{type(v).__name__}: {str(v)[:160]}")
        return Outcome(case, "ok")
    if not valid:
        return Outcome(case, "accepted invalid", f"returned {type(v).__name__}")
    wrong = check(v) if check is not None else ""
    return Outcome(case, "silent wrong", wrong) if wrong else Outcome(case, "ok")
