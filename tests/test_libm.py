"""graspopt._libm: the kernels' atan2 and acos are the C library's (Python's math
module) to the bit and float64, compiled here and in a process that runs them uncompiled,
where numpy's own versions (np.arctan2 on a CPU with AVX-512) may differ in the last bit."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np

from graspopt import _libm

CODE = """
import json, sys
import numpy as np
from graspopt import _jit, _libm
x, y = (np.array(v) for v in json.loads(sys.argv[1]))
out = [[float(_libm.atan2(a, b)), float(_libm.acos(a / 10)),
        type(_libm.atan2(a, b)).__name__] for a, b in zip(x, y)]
print(json.dumps({"mode": _jit.jit_mode(), "out": out}))
"""


def _args(n: int = 400) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(7)
    x = np.r_[rng.uniform(-10, 10, n), 0.0, -0.0, 1e-300, 10.0, -10.0]
    y = np.r_[rng.uniform(-10, 10, n), -0.0, 0.0, -1e-300, 0.0, 0.0]
    return x, y


def _want(x: np.ndarray, y: np.ndarray) -> list:
    return [[math.atan2(a, b), math.acos(a / 10), "float64"]
            for a, b in zip(x.tolist(), y.tolist(), strict=True)]


def test_the_functions_are_libms_in_this_process():
    x, y = _args()
    got = [[float(_libm.atan2(a, b)), float(_libm.acos(a / 10))]
           for a, b in zip(x, y, strict=True)]
    assert got == [w[:2] for w in _want(x, y)]  # compiled, numba returns Python floats
    assert math.isnan(_libm.acos(np.float64(np.nan)))


def test_the_functions_are_libms_uncompiled():
    x, y = _args()
    env = {**os.environ, "GRASPOPT_JIT": "interpret"}
    r = subprocess.run([sys.executable, "-c", CODE, json.dumps([x.tolist(), y.tolist()])],
                       capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    got = json.loads(r.stdout.splitlines()[-1])
    assert got["mode"] == "interpret"
    assert got["out"] == _want(x, y)


FAMILY = """
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[2])
from graspopt import _jit
import graspopt as go
from tests.families import moved_objects
out = []
for seed in json.loads(sys.argv[1]):
    for obj in moved_objects(seed):
        g = go.select_grasp(obj)
        out.append([[s.theta.tolist(), s.alpha.tolist()] for s in go.solve_ik(go.MDH.thesis(), g)])
print(json.dumps({"mode": _jit.jit_mode(), "out": out}))
"""


def test_the_ik_of_moved_objects_is_the_same_uncompiled_and_compiled():
    """The family, not one command: the bundled objects with several IK configurations,
    turned, moved and scaled at random; every configuration's angles (which go through
    atan2 and acos in the kernels) to the bit in both modes, each in its own process."""
    from pathlib import Path

    root = str(Path(__file__).resolve().parents[1])
    seeds = json.dumps([11, 12, 13])
    got = {}
    for mode in ("compile", "interpret"):
        r = subprocess.run([sys.executable, "-c", FAMILY, seeds, root], capture_output=True,
                           text=True, env={**os.environ, "GRASPOPT_JIT": mode}, timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
        got[mode] = json.loads(r.stdout.splitlines()[-1])
        assert got[mode]["mode"] == mode
    assert sum(len(x) for x in got["compile"]["out"]) >= 12  # configurations compared
    assert got["compile"]["out"] == got["interpret"]["out"]
