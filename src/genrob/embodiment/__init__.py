"""genrob.embodiment: what acts in a task's scene (:mod:`genrob.embodiment.base`): the free hand, a physically
simulated robot, and the kinematic follower (a robot shadowing the hand by IK, paper §III-C, eqs. 3-9).

The names ``embodiment=`` and ``--embodiment`` take live in :mod:`genrob.embodiment.registry` (``kinematic``, the
default, and ``physical``; ``registry.names()`` lists them). Importing this package imports nothing heavy: the
names below load their modules on first use.
"""

from __future__ import annotations

import importlib

#: public name -> the module that defines it
_EXPORTS = {
    "FollowerConfig": "genrob.embodiment.ik_config",
    "FollowerCore": "genrob.embodiment.follower",
    "RobotFollower": "genrob.embodiment.follower",
    "VecRobotFollower": "genrob.embodiment.follower",
    "make_follower_env": "genrob.embodiment.follower",
    "make_follower_vec_env": "genrob.embodiment.follower",
    "PlacementError": "genrob.embodiment.placement",
    "place_base": "genrob.embodiment.placement",
    "robot_label": "genrob.embodiment.registry",
    "make_env": "genrob.embodiment.registry",
}


def make_physical_env(task: str, robot, config=None, **env_kwargs):
    """``gym.make(task)`` (a Gymnasium id) with ``robot`` physically simulated in the scene
    (:mod:`genrob.embodiment.physical`)."""
    from genrob.embodiment.registry import make_env

    return make_env("physical", task, robot, config, **env_kwargs)


def __getattr__(name: str):
    if name == "EMBODIMENTS":  # the registered names, read when asked (a registered toy counts)
        from genrob.embodiment.registry import names

        return names()
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = sorted([*_EXPORTS, "EMBODIMENTS", "make_physical_env"])
