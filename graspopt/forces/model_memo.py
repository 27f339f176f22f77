"""The force models of the most recently used grasps and configurations, kept.

One run of the pipeline asks for the same configuration's :class:`ForceModel` several
times: the rank stage (its force problem), the conditioning of every configuration it
measures and the task check of the chosen one. :func:`cached_model` is
:func:`~graspopt.forces.force_model` with its answer kept (the :data:`CACHE_SIZE` most
recently used), keyed as the force problems of :mod:`.optimal` are: by the grasp (whose
arrays are read-only; the kept model holds it, so its id is not reused), the hand, the
configuration (its angles, palm pose and labelling by value) and the limits.

Another MDH configuration of a grasp whose model is kept (the same hand and limits) is
derived from it: only the torque map ``T`` and the configuration differ (the grasp maps,
the centre, the moment length and the limits depend on the grasp and the limits alone),
the configuration checked against the grasp as :func:`force_model` checks it
(:func:`~graspopt.forces.model.check_ik_matches`) and ``T`` by the function
:func:`force_model` uses (:func:`~graspopt.forces.model.mdh_torque_map`), so the model
is the one it builds, number for number.
"""

from __future__ import annotations

import dataclasses
import threading
from collections import OrderedDict

from ..contacts import Grasp
from ..hand import MDH, Hand, IKSolution, Placement
from .model import ForceModel, check_ik_matches, force_model, mdh_torque_map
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
    model: its maps and limits are the same numbers), or derived from a kept model of
    another MDH configuration of the grasp (see the module docstring). A call that cannot
    be keyed (an unhashable limit) builds afresh; bad input raises as :func:`force_model`
    does."""
    key = problem_key(hand, ik, "force model", limits)
    if key is None:
        return force_model(grasp, hand, ik, **limits)
    k = (id(grasp), key)
    sib = (id(grasp), key[0], key[1], key[3])  # the same grasp, hand and limits
    with _LOCK:
        m = _KEPT.get(k)
        if m is not None:
            _KEPT.move_to_end(k)
        other = _KEPT.get(_SIBLING.get(sib)) if m is None else None
    if m is None or m.grasp is not grasp:
        m = (_other_configuration(other, ik) if other is not None and other.grasp is grasp
             else None) or force_model(grasp, hand, ik, **limits)
        with _LOCK:
            _KEPT[k] = m
            _SIBLING[sib] = k
            while len(_KEPT) > CACHE_SIZE:
                _KEPT.popitem(last=False)
            if len(_SIBLING) > 2 * CACHE_SIZE:  # forget the grasps no longer kept
                for s in [s for s, kk in _SIBLING.items() if kk not in _KEPT]:
                    del _SIBLING[s]
    return m


#: The key of the latest model kept per grasp, hand and limits (any configuration).
_SIBLING: dict = {}


def _other_configuration(m: ForceModel, ik: object) -> ForceModel | None:
    """``m`` (an MDH model of a three-contact grasp) at the configuration ``ik``: the
    model :func:`force_model` builds for it, or None where that is not sure to hold (any
    other hand, or ``ik`` not an MDH IK solution: built afresh)."""
    hand, grasp = m.hand, m.grasp
    if type(hand) is not MDH or type(ik) is not IKSolution or type(m.ik) is not IKSolution \
            or m.T is None or len(ik.labeling) != 3:
        return None
    check_ik_matches(hand, grasp, ik)  # as force_model refuses another grasp's solution
    return dataclasses.replace(m, T=mdh_torque_map(hand, ik, m.F), ik=ik)
