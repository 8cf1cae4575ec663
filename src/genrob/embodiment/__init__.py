"""genrob.embodiment: a whole-body robot follows the disembodied hand (paper §III-C, eqs. 3-9)."""

from genrob.embodiment.follower import (
    FollowerConfig,
    FollowerCore,
    RobotFollower,
    VecRobotFollower,
    make_follower_env,
    make_follower_vec_env,
)
from genrob.embodiment.placement import PlacementError, place_base

__all__ = [
    "FollowerConfig",
    "FollowerCore",
    "PlacementError",
    "RobotFollower",
    "VecRobotFollower",
    "make_follower_env",
    "make_follower_vec_env",
    "place_base",
]
