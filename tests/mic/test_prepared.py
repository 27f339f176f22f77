"""The general route keeps its search inputs and grid index per object
(``search._Prepared``): a prebuilt object's second call, and a call on an object
built again from the same rings, give the first call's circle bit for bit, over
holed and star-shaped polygons under random rigid motions and scales; and the cache
does not keep an object alive.
"""

from __future__ import annotations

import gc
import weakref

import numpy as np

import graspopt as go
from graspopt.mic import search


def _motion(rng, V):
    th = rng.uniform(0, 2 * np.pi)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    return np.asarray(V, float) @ R.T * 10 ** rng.uniform(-2, 2) + rng.uniform(-1e3, 1e3, 2)


def _polygons(rng):
    out = []
    for n in (12, 40):  # stars
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
        r = rng.uniform(0.4, 1, n)
        out.append(_motion(rng, np.c_[r * np.cos(a), r * np.sin(a)]))
    for k in (4, 9):  # a square with a small polygonal hole
        a = np.linspace(0, 2 * np.pi, k, endpoint=False)
        hole = np.c_[0.3 + 0.1 * np.cos(a), 0.6 + 0.1 * np.sin(a)]
        sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
        both = _motion(rng, np.vstack([sq, hole]))
        out.append({"exterior": both[:4].tolist(), "holes": [both[4:].tolist()]})
    return out


def _same(a, b):
    assert np.array_equal(a.center, b.center) and a.radius == b.radius
    assert np.array_equal(a.contact_points, b.contact_points)
    assert np.array_equal(a.contact_normals, b.contact_normals)
    assert a.separation == b.separation and a.info["global"] == b.info["global"]


def test_prebuilt_and_rebuilt_objects_agree():
    rng = np.random.default_rng(2)
    for p in _polygons(rng):
        obj = go.as_object(p)
        first = go.maximal_inscribed_circle(obj)
        assert first.info["global"] in ("branch-and-bound", "enumeration")
        _same(first, go.maximal_inscribed_circle(obj))  # the kept inputs
        _same(first, go.maximal_inscribed_circle(go.as_object(p)))  # built again


def test_the_cache_keeps_no_object_alive():
    obj = go.as_object(_polygons(np.random.default_rng(4))[2])
    go.maximal_inscribed_circle(obj)
    ref = weakref.ref(obj)
    assert obj in search._PREPARED
    del obj
    gc.collect()
    assert ref() is None
