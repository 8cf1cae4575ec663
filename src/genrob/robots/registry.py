"""The built-in robots: one line each, built through the same ``Robot.from_urdf`` a user calls for their own.

Tests parametrise over ``ROBOTS``, so a robot added here is checked for FK/IK and for stepping the tasks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

from genrob.robots.robot import Robot


@dataclass(frozen=True)
class RobotSpec:
    urdf: str  # file name in genrob/robots/urdf
    base: str
    ee_link: str = "tcp"
    base_limits: dict = field(default_factory=dict)
    base_velocity: dict = field(default_factory=dict)
    base_effort: dict = field(default_factory=dict)  # force (N) / torque (N m) limit per virtual base joint, used
    # by the physics (the base actuators' forcerange); joints not named get genrob's default
    home: dict = field(default_factory=dict)
    summary: str = ""


# Home poses: a comfortable "ready" posture with the TCP in front of the robot, the seed of base placement.
_PANDA_READY = {"panda_joint1": 0.0, "panda_joint2": -math.pi / 4, "panda_joint3": 0.0,
                "panda_joint4": -3 * math.pi / 4, "panda_joint5": 0.0, "panda_joint6": math.pi / 2,
                "panda_joint7": math.pi / 4}

ROBOTS: dict[str, RobotSpec] = {
    "a2single": RobotSpec(
        "a2single.urdf", "xyz_yaw",
        # haosulab/ManiSkill mobile_panda_single_arm.urdf: linear_actuator_height 0 .. 1.6 m; ManiSkill2
        # mani_skill2/agents/configs/mobile_panda/defaults.py base_pd_joint_vel: x, y 0.5 m/s, yaw 3.14 rad/s,
        # lift 0.5 m/s (= the URDF's velocity="0.50"), force_limit 500 on every base joint.
        base_limits={"z": (0.0, 1.6)}, base_velocity={"x": 0.5, "y": 0.5, "z": 0.5, "yaw": 3.14},
        base_effort={"x": 500.0, "y": 500.0, "z": 500.0, "yaw": 500.0},
        home={"base_z": 0.3, **_PANDA_READY},
        summary="4-DoF base (x, y, lift, yaw) + Franka Panda (11 DoF)",
    ),
    "hsr": RobotSpec(
        "hsr.urdf", "xy_yaw",
        # hsr-project/hsrb_moveit_config config/joint_limits.yaml: odom_x, odom_y 0.2 m/s, odom_t 1.0 rad/s.
        # Base force: no figure upstream for the planar base; hsrb_description hsrb4s.urdf gives the drive wheels
        # 11.067 N m each at radius 0.04 m (2 x 11.067 / 0.04 = 553.35 N along x and y, rule: both wheels'
        # torque at the rim) and base_roll_joint 34.46 N m (used for yaw).
        base_velocity={"x": 0.2, "y": 0.2, "yaw": 1.0},
        base_effort={"x": 553.35, "y": 553.35, "yaw": 34.46},
        home={"arm_lift_joint": 0.2, "arm_flex_joint": -1.2, "wrist_flex_joint": -0.4},
        summary="Toyota HSR-B: 3-DoF base (x, y, yaw) + 5-DoF arm (8 DoF)",
    ),
    "aliengo_z1": RobotSpec(
        "aliengo_z1.urdf", "xy_yaw",
        # No base speed or force in unitreerobotics/unitree_ros (a legged base has no planar joints): 0.5 m/s and
        # 1 rad/s are genrob's choice (the paper's 3-DoF base model); base_effort is left to the physics builder.
        base_velocity={"x": 0.5, "y": 0.5, "yaw": 1.0},
        home={"joint2": 1.2, "joint3": -1.0, "joint4": -0.2},
        summary="Unitree Aliengo (legs rigid at the stand pose, 3-DoF base x, y, yaw) + Unitree Z1 (9 DoF)",
    ),
}


def urdf_path(filename: str) -> Path:
    return Path(str(resources.files("genrob.robots").joinpath("urdf", filename)))


class UnknownRobotError(KeyError):
    """A robot name that is not in ``ROBOTS`` (a KeyError whose message prints without quotes)."""

    def __str__(self) -> str:
        return str(self.args[0])


@lru_cache(maxsize=None)
def make_robot(name: str) -> Robot:
    """A built-in robot by name (cached: robots are immutable once built). Unknown names raise ``KeyError``."""
    if name not in ROBOTS:
        raise UnknownRobotError(f"unknown robot {name!r}; registered robots: {', '.join(ROBOTS)}")
    spec = ROBOTS[name]
    return Robot.from_urdf(
        urdf_path(spec.urdf), base=spec.base, ee_link=spec.ee_link, name=name,
        base_limits=spec.base_limits or None, base_velocity=spec.base_velocity or None,
        base_effort=spec.base_effort or None, home=spec.home or None,
    )
