"""Offscreen pictures of a simulated grasp, where an OpenGL backend exists.

MuJoCo renders offscreen through EGL or OSMesa (``MUJOCO_GL=egl`` or
``osmesa``, chosen before MuJoCo is first imported). :func:`gl_available`
says whether one works here; :func:`render` returns an RGB image or raises
:class:`~graspopt.errors.MethodError` with what to install.
"""

from __future__ import annotations

import os

import numpy as np

from ..errors import MethodError

__all__ = ["gl_available", "render"]


def _renderer(model, height: int, width: int):
    import mujoco

    return mujoco.Renderer(model, height=height, width=width)


def gl_available() -> bool:
    """Whether an offscreen OpenGL context can be made (tries the current ``MUJOCO_GL``)."""
    import warnings

    try:
        import mujoco

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='.1'/>"
                                               "</worldbody></mujoco>")
            r = _renderer(m, 16, 16)
            r.close()
        return True
    except Exception:  # noqa: BLE001 - any GL failure means no backend
        return False


def render(sm, d, width: int = 640, height: int = 480, distance: float | None = None,
           elevation: float = -30.0, azimuth: float = 120.0) -> np.ndarray:
    """An RGB image ``(height, width, 3)`` of the model's state ``d``."""
    import mujoco

    try:
        r = _renderer(sm.model, height, width)
    except Exception as e:  # noqa: BLE001
        raise MethodError(f"no offscreen OpenGL backend ({e}); install EGL or OSMesa "
                          "(e.g. apt-get install libosmesa6) and set MUJOCO_GL=egl or "
                          f"osmesa (now {os.environ.get('MUJOCO_GL', 'unset')})") from e
    cam = mujoco.MjvCamera()
    cam.lookat[:] = np.r_[sm.obj.centroid, 0.3 * sm.hand.tube_height]
    cam.distance = distance or 3.0 * max(sm.obj.size, 2 * sm.hand.axis_radius)
    cam.elevation, cam.azimuth = elevation, azimuth
    r.update_scene(d, camera=cam)
    img = r.render().copy()
    r.close()
    return img
