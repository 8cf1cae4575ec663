"""genrob.embodiment: what acts in a task's scene (:mod:`genrob.embodiment.base`): the free hand, a physically
simulated robot, and the kinematic follower (a robot shadowing the hand by IK, paper §III-C, eqs. 3-9).

``EMBODIMENTS`` are the names the command line takes (``--embodiment``): ``kinematic`` (default, the follower) and
``physical``.
"""

from pathlib import Path

from genrob.embodiment.follower import (
    FollowerConfig,
    FollowerCore,
    RobotFollower,
    VecRobotFollower,
    make_follower_env,
    make_follower_vec_env,
)
from genrob.embodiment.placement import PlacementError, place_base

EMBODIMENTS = ("kinematic", "physical")


def make_physical_env(task: str, robot, config: FollowerConfig | None = None, **env_kwargs):
    """``gym.make(task)`` with ``robot`` physically simulated in the scene (:mod:`genrob.embodiment.physical`)."""
    import gymnasium as gym

    from genrob.tasks.registry import register_all, resolve_task

    register_all()
    env_kwargs.pop("visualize", None)  # the robot is in the scene: nothing extra to draw
    return gym.make(resolve_task(task), embodiment="physical", robot=robot, robot_config=config, **env_kwargs)


def robot_label(robot, embodiment: str = "kinematic") -> str:
    """The robot's name in run folders: a spec file's robot by its name, ``-physical`` appended in that mode."""
    name = str(robot)
    if name.lower().endswith(".json"):
        from genrob.robots.spec import load_robot

        name = load_robot(Path(name)).name
    return name + ("-physical" if embodiment == "physical" else "")

__all__ = [
    "FollowerConfig",
    "FollowerCore",
    "PlacementError",
    "RobotFollower",
    "VecRobotFollower",
    "make_follower_env",
    "make_follower_vec_env",
    "make_physical_env",
    "robot_label",
    "EMBODIMENTS",
    "place_base",
]
