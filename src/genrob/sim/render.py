"""Offscreen rendering of a task's current MuJoCo state.

Renderers are cached per compiled scene on the env (a renderer is bound to one model). Shadows and MSAA are
disabled in the scene MJCF, which keeps headless rendering at hundreds of frames per second.
"""

from __future__ import annotations

import mujoco
import numpy as np


def render_frame(env, camera: str = "front") -> np.ndarray:
    """An RGB frame (H, W, 3) uint8 of ``env``'s current scene from a named camera."""
    sc = env.scene
    key = env.object_id
    r = env._renderers.get(key)
    if r is None:
        try:
            r = mujoco.Renderer(sc.model, height=env.height, width=env.width)
        except Exception as err:  # no GL backend: say how to get one
            raise RuntimeError(
                f"cannot create an offscreen renderer ({err}); set MUJOCO_GL=egl or MUJOCO_GL=osmesa "
                "(apt-get install libosmesa6) before importing genrob"
            ) from err
        env._renderers[key] = r
    try:
        cam = sc.model.camera(camera).id
    except KeyError as err:
        names = [sc.model.camera(i).name for i in range(sc.model.ncam)]
        raise ValueError(f"unknown camera {camera!r}; cameras: {names}") from err
    r.update_scene(sc.data, camera=cam)
    return r.render().copy()
