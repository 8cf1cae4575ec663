"""A robot given by name or by a small spec file: what ``--robot`` accepts everywhere.

A spec file is JSON naming a URDF (relative paths are relative to the spec file) and the arguments of
``Robot.from_urdf``::

    {"urdf": "ur5.urdf", "base": "xy_yaw", "ee_link": "tool0", "tcp_xyz": [0, 0, 0.1], "tcp_rpy": [0, 0, 0],
     "name": "ur5_mobile", "base_limits": {"z": [0, 0.5]}, "base_velocity": {"x": 0.5}, "base_effort": {"x": 400},
     "home": {"shoulder": -1}}

Only ``urdf`` is required (``base`` defaults to ``xy_yaw``: a mobile base, which the tasks need). The same robot
then runs kinematically (the follower) and physically (``--embodiment physical``).

``ee_link`` is the link genrob's hand is mounted on (a flange, a tool frame), its z the approach direction. The
TCP then defaults to the hand's own, :data:`HAND_TCP_OFFSET` along that z (``tcp_xyz`` = ``[0, 0, 0.1034]``), so
the hand's base sits on the link (with the TCP on the link itself the hand would sit inside the arm: docs/robots.md
"The hand mounted inside the arm"). Give ``"tcp_xyz": [0, 0, 0]`` to put
the TCP on the link.
"""

from __future__ import annotations

import json
from pathlib import Path

from genrob.robots.registry import ROBOTS, UnknownRobotError, make_robot
from genrob.robots.robot import Robot

#: The hand's TCP along its base z (m): the Franka hand's TCP, 0.1034 m from the flange (docs/robots.md
#: "All three end in the same hand"); the same number as :data:`genrob.hand_model.TCP_OFFSET` (a test pins it).
HAND_TCP_OFFSET = 0.1034
SPEC_KEYS = {"urdf", "base", "ee_link", "tcp_xyz", "tcp_rpy", "name", "base_limits", "base_velocity", "base_effort",
             "home"}


def load_robot(robot: str | Path | Robot) -> Robot:
    """A ``Robot`` from a registered name, a spec file (``.json``) or a ``Robot`` (returned as is)."""
    if isinstance(robot, Robot):
        return robot
    text = str(robot)
    if text in ROBOTS:
        return make_robot(text)
    path = Path(text)
    if path.suffix.lower() != ".json":
        raise UnknownRobotError(f"unknown robot {text!r}; registered robots: {', '.join(ROBOTS)} (or give a robot "
                                "spec file, *.json: see genrob.robots.spec)")
    return robot_from_spec(read_spec(path))


def read_spec(path: str | Path) -> dict:
    """A spec file's checked contents, its ``urdf`` made absolute and its ``name`` filled in (the file's stem):
    what an export records so the runtime can rebuild the robot without the spec file."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"robot spec file not found: {path}")
    try:
        spec = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise ValueError(f"{path}: not valid JSON ({err})") from None
    if not isinstance(spec, dict) or "urdf" not in spec:
        raise ValueError(f"{path}: a robot spec is a JSON object with at least \"urdf\"")
    unknown = set(spec) - SPEC_KEYS
    if unknown:
        raise ValueError(f"{path}: unknown keys {sorted(unknown)}; allowed: {sorted(SPEC_KEYS)}")
    urdf = Path(spec["urdf"])
    if not urdf.is_absolute():
        urdf = path.parent / urdf
    return {**spec, "urdf": str(urdf.absolute()), "name": spec.get("name", path.stem)}


def robot_from_spec(spec: dict) -> Robot:
    """The ``Robot`` a checked spec (``read_spec``) describes."""
    urdf = Path(spec["urdf"])
    tcp = (tuple(spec.get("tcp_xyz", (0, 0, HAND_TCP_OFFSET))), tuple(spec.get("tcp_rpy", (0, 0, 0))))
    limits = {k: tuple(v) for k, v in (spec.get("base_limits") or {}).items()} or None
    return Robot.from_urdf(urdf, base=spec.get("base", "xy_yaw"), ee_link=spec.get("ee_link"), tcp=tcp,
                           name=spec["name"], base_limits=limits,
                           base_velocity=spec.get("base_velocity") or None,
                           base_effort=spec.get("base_effort") or None, home=spec.get("home") or None)
