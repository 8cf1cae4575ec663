"""genrob.sim: MuJoCo scene assembly, stepping and rendering (the only package that imports mujoco).

Headless rendering needs an OpenGL backend chosen before mujoco is imported: default to EGL (works with the
stock Debian/Ubuntu GL packages); set ``MUJOCO_GL=osmesa`` for pure software rendering.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
