"""genrob: teach a manipulation skill once on a disembodied hand, carry it to whole-body robots with adapters.

Importing the package registers its Gymnasium tasks (``genrob/OpenDrawer-v0`` ...). Heavy dependencies
(torch, peft, mujoco rendering) are imported only by the modules that need them.
"""

__version__ = "0.1.0"

import os as _os

# Headless rendering needs its OpenGL backend chosen before mujoco is first imported (EGL by default).
_os.environ.setdefault("MUJOCO_GL", "egl")

from genrob.tasks.registry import register_all as _register_all

_register_all()
