"""Draw the robot in the hand's scene: one visual-only mocap body per link, moved to its FK pose before render.

The hand env accepts extra world-body MJCF (``extra_worldbody_xml``) and moves mocap bodies with
``set_mocap_pose`` (docs/architecture.md); the robot is built from the primitive collision shapes of its URDF.
Geoms neither collide nor have mass, so the hand's physics is unchanged by the drawing.
"""

from __future__ import annotations

import numpy as np

from genrob.robots.robot import Robot
from genrob.robots.transforms import matrix_to_quat

PREFIX = "genrob_robot_"
COLOUR = "0.55 0.6 0.68 1"


def body_name(link: str) -> str:
    return PREFIX + link


def robot_mjcf(robot: Robot) -> str:
    """MJCF fragment: mocap bodies for every chain link that has primitive shapes."""
    parts = []
    for link, shapes in robot.shapes.items():
        if not shapes:
            continue
        geoms = []
        for k, shape in enumerate(shapes):
            pos = " ".join(f"{v:.6g}" for v in shape.origin[:3, 3])
            quat = " ".join(f"{v:.8g}" for v in matrix_to_quat(shape.origin[:3, :3]))
            if shape.kind == "box":
                kind, size = "box", " ".join(f"{0.5 * v:.6g}" for v in shape.size)
            elif shape.kind == "cylinder":
                kind, size = "cylinder", f"{shape.size[0]:.6g} {0.5 * shape.size[1]:.6g}"
            else:
                kind, size = "sphere", f"{shape.size[0]:.6g}"
            geoms.append(f'<geom name="{body_name(link)}_{k}" type="{kind}" size="{size}" pos="{pos}" quat="{quat}" '
                         f'rgba="{COLOUR}" contype="0" conaffinity="0" group="1"/>')
        parts.append(f'<body name="{body_name(link)}" mocap="true">{"".join(geoms)}</body>')
    return "\n".join(parts)


def drawn_links(robot: Robot) -> list[str]:
    return [link for link, shapes in robot.shapes.items() if shapes]


def update_mocap(env, robot: Robot, q: np.ndarray) -> None:
    """Move the robot's mocap bodies in ``env`` (a hand env with ``set_mocap_pose``) to configuration ``q``."""
    frames = robot.kin.link_frames(np.asarray(q, dtype=float)[None])
    for link in drawn_links(robot):
        t = frames[link][0]
        env.set_mocap_pose(body_name(link), t[:3, 3], matrix_to_quat(t[:3, :3]))
