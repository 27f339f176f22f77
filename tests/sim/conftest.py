import pytest

import graspopt.sim  # noqa: F401  (chooses an offscreen GL backend before MuJoCo loads)

pytest.importorskip("mujoco")
