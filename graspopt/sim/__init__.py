"""Physics in the loop: graspopt's grasps executed in MuJoCo (optional extra ``sim``).

``graspopt`` itself never imports MuJoCo (``graspopt.simulate`` is loaded on
first use), and neither does importing this package: the modules import it
inside their functions. Offscreen pictures need an OpenGL backend chosen
before MuJoCo is first imported: without a display and without
``MUJOCO_GL`` set, this package chooses EGL where its library is present.
"""

import ctypes.util
import os

if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY") \
        and ctypes.util.find_library("EGL"):
    os.environ["MUJOCO_GL"] = "egl"
