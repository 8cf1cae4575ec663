"""genrob: teach a manipulation skill once on a disembodied hand, carry it to whole-body robots with adapters.

Importing the package registers its Gymnasium tasks (``genrob/OpenDrawer-v0`` ...) and wires the embodiment
registry into them (tasks and embodiments never import each other; this root knows both). Heavy dependencies
(torch, peft, mujoco rendering) are imported only by the modules that need them.
"""

__version__ = "0.1.0"

import os as _os

# Headless rendering needs its OpenGL backend chosen before mujoco is first imported (EGL by default).
_os.environ.setdefault("MUJOCO_GL", "egl")

from genrob.tasks.hand_task import install_agent_factory as _install_agent_factory
from genrob.tasks.registry import register_all as _register_all


def _build_agent(name, robot, config):
    """The tasks' agent factory: ``embodiment=NAME`` through the embodiment registry (imported on first use)."""
    from genrob.embodiment.registry import build_agent

    return build_agent(name, robot, config)


_install_agent_factory(_build_agent)
_register_all()
