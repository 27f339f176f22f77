"""The force models of the most recently used grasps and configurations, kept.

One run of the pipeline asks for the same configuration's :class:`ForceModel` several
times: the rank stage (its force problem), the conditioning of every configuration it
measures and the task check of the chosen one. :func:`cached_model` is
:func:`~graspopt.forces.force_model` with its answer kept (the :data:`CACHE_SIZE` most
recently used), keyed as the force problems of :mod:`.optimal` are: by the grasp (whose
arrays are read-only; the kept model holds it, so its id is not reused), the hand, the
configuration (its angles, palm pose and labelling by value) and the limits.
"""

from __future__ import annotations

import threading
from collections import OrderedDict

from ..contacts import Grasp
from ..hand import MDH, Hand, IKSolution, Placement
from .model import ForceModel, force_model
from .optimal import problem_key

__all__ = ["cached_model", "CACHE_SIZE"]

#: Force models kept (the most recently used ones).
CACHE_SIZE = 64
_KEPT: OrderedDict = OrderedDict()
_LOCK = threading.Lock()


def cached_model(grasp: Grasp, hand: MDH | Hand | None = None,
                 ik: IKSolution | Placement | None = None, **limits) -> ForceModel:
    """``force_model(grasp, hand, ik, **limits)``, the very object an earlier call with the
    same grasp, hand, configuration and limits returned when it is still kept (a frozen
    model: its maps and limits are the same numbers). A call that cannot be keyed (an
    unhashable limit) builds afresh; bad input raises as :func:`force_model` does."""
    key = problem_key(hand, ik, "force model", limits)
    if key is None:
        return force_model(grasp, hand, ik, **limits)
    k = (id(grasp), key)
    with _LOCK:
        m = _KEPT.get(k)
        if m is not None:
            _KEPT.move_to_end(k)
    if m is None or m.grasp is not grasp:
        m = force_model(grasp, hand, ik, **limits)
        with _LOCK:
            _KEPT[k] = m
            while len(_KEPT) > CACHE_SIZE:
                _KEPT.popitem(last=False)
    return m
