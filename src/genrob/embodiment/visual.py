"""Draw the robot in the hand's scene: one visual-only mocap body per link, moved to its FK pose before render.

The hand env accepts extra world-body MJCF (``extra_worldbody_xml``, with ``extra_asset_xml`` for mesh assets) and
moves mocap bodies with ``set_mocap_pose`` (docs/architecture.md); the robot is drawn with its URDF's visual meshes
where it has them (as the physical robot is), else with its primitive collision shapes. Geoms neither collide nor
have mass, so the hand's physics is unchanged by the drawing.
"""

from __future__ import annotations

import numpy as np

from genrob.embodiment.robot_mjcf import off_chain_links
from genrob.robots.kinematics import LinkFrame
from genrob.robots.robot import Robot
from genrob.robots.transforms import matrix_to_quat

PREFIX = "genrob_robot_"
COLOUR = "0.55 0.6 0.68 1"


def body_name(link: str) -> str:
    return PREFIX + link


def _mesh_name(link: str, k: int) -> str:
    return f"{body_name(link)}_mesh{k}"


def robot_mjcf(robot: Robot) -> str:
    """MJCF fragment: one mocap body per drawn link (:func:`drawn_links`), with its visual meshes where it has them
    (as the physical robot is drawn) or else its primitive shapes. Mesh geoms need :func:`robot_assets` in the
    scene's top level."""
    parts = []
    visuals, shapes = robot.urdf_model.visuals, robot.urdf_model.links
    for link in drawn_links(robot):
        geoms = []
        for k, mesh in enumerate(visuals.get(link, [])):
            pos = " ".join(f"{v:.6g}" for v in mesh.origin[:3, 3])
            quat = " ".join(f"{v:.8g}" for v in matrix_to_quat(mesh.origin[:3, :3]))
            rgba = " ".join(f"{v:.6g}" for v in mesh.rgba) if mesh.rgba is not None else COLOUR
            geoms.append(f'<geom name="{_mesh_name(link, k)}" type="mesh" mesh="{_mesh_name(link, k)}" pos="{pos}" '
                         f'quat="{quat}" rgba="{rgba}" contype="0" conaffinity="0" density="0" group="1"/>')
        for k, shape in enumerate(shapes.get(link, []) if not geoms else []):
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


def robot_assets(robot: Robot) -> str:
    """The ``<asset>`` section of :func:`robot_mjcf`'s mesh geoms ("" for a robot without visual meshes)."""
    meshes = []
    for link in drawn_links(robot):
        for k, m in enumerate(robot.urdf_model.visuals.get(link, [])):
            scale = " ".join(f"{v:.6g}" for v in m.scale)
            meshes.append(f'<mesh name="{_mesh_name(link, k)}" file="{m.path.resolve()}" scale="{scale}"/>')
    return f"<asset>{''.join(meshes)}</asset>" if meshes else ""


def _all_links(robot: Robot) -> list[LinkFrame]:
    """The chain's links and the links off it (a torso, a head, legs: welded to their nearest chain link at their
    zero pose, as the physical robot has them)."""
    return [*robot.kin.links, *off_chain_links(robot)]


def drawn_links(robot: Robot) -> list[str]:
    """Links with something to draw (visual meshes or primitive shapes), on the chain or off it."""
    visuals, shapes = robot.urdf_model.visuals, robot.urdf_model.links
    return [lk.name for lk in _all_links(robot) if visuals.get(lk.name) or shapes.get(lk.name)]


def link_poses(robot: Robot, q: np.ndarray) -> dict[str, np.ndarray]:
    """World (4, 4) pose of every link of :func:`_all_links` at configuration ``q``: a link sits at its offset
    after the moved frame of joint ``after``, which any chain link after the same joint gives back."""
    chain = robot.kin.link_frames(np.asarray(q, dtype=float)[None])
    moved = {}
    for lk in robot.kin.links:
        moved.setdefault(lk.after, chain[lk.name][0] @ np.linalg.inv(lk.offset))
    return {lk.name: chain[lk.name][0] if lk.name in chain else moved[lk.after] @ lk.offset
            for lk in _all_links(robot)}


def update_mocap(env, robot: Robot, q: np.ndarray) -> None:
    """Move the robot's mocap bodies in ``env`` (a hand env with ``set_mocap_pose``) to configuration ``q``."""
    poses = link_poses(robot, q)
    for link in drawn_links(robot):
        t = poses[link]
        env.set_mocap_pose(body_name(link), t[:3, 3], matrix_to_quat(t[:3, :3]))
