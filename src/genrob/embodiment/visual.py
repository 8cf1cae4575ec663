"""Draw the robot in the hand's scene: one visual-only mocap body per link, moved to its FK pose before render.

The hand env accepts extra world-body MJCF (``extra_worldbody_xml``, with ``extra_asset_xml`` for mesh assets) and
moves mocap bodies with ``set_mocap_pose`` (docs/architecture.md); the robot is drawn with its URDF's visual meshes
where it has them (as the physical robot is), else with its primitive collision shapes. Geoms neither collide nor
have mass, so the hand's physics is unchanged by the drawing.
"""

from __future__ import annotations

import numpy as np

from genrob.embodiment.robot_mjcf import off_chain_links, visual_mesh_xml
from genrob.robots.kinematics import LinkFrame
from genrob.robots.meshes import usable_meshes
from genrob.robots.robot import Robot
from genrob.geometry import matrix_to_quat
from genrob.scenes.imported.decompose import default_cache_dir

PREFIX = "genrob_robot_"
COLOUR = "0.55 0.6 0.68 1"


def body_name(link: str) -> str:
    return PREFIX + link


def _mesh_name(link: str, k: int) -> str:
    return f"{body_name(link)}_mesh{k}"


def robot_drawing(robot: Robot) -> tuple[str, str]:
    """(world-body MJCF, top-level ``<asset>`` MJCF) that draw the robot: one mocap body per drawn link
    (:func:`drawn_links`), with its visual meshes where it has them (the same mesh geoms as the physical robot's,
    :func:`genrob.embodiment.robot_mjcf.visual_mesh_xml`) or else its primitive shapes. The assets are "" for a
    robot without visual meshes."""
    parts, assets = [], []
    visuals, shapes = _visuals(robot), robot.urdf_model.links
    for lk in _drawn(robot):
        link, geoms = lk.name, []
        for k, mesh in enumerate(visuals.get(link, [])):
            asset, geom = visual_mesh_xml(_mesh_name(link, k), mesh, mesh.origin, group=1, rgba=COLOUR)
            assets.append(asset)
            geoms.append(geom)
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
    return "\n".join(parts), (f"<asset>{''.join(assets)}</asset>" if assets else "")


def _drawn(robot: Robot) -> list[LinkFrame]:
    """Links with something to draw (visual meshes or primitive shapes): the chain's and those off it (a torso, a
    head, legs: welded to their nearest chain link at their zero pose, as the physical robot has them)."""
    visuals, shapes = _visuals(robot), robot.urdf_model.links
    return [lk for lk in (*robot.kin.links, *off_chain_links(robot)) if visuals.get(lk.name) or shapes.get(lk.name)]


def _visuals(robot: Robot) -> dict:
    """The visual meshes MuJoCo can draw (COLLADA converted into the cache, :mod:`genrob.robots.meshes`), looked up
    once per robot: :func:`update_mocap` asks for them every rendered frame."""
    if "_drawable_meshes" not in robot.__dict__:
        robot.__dict__["_drawable_meshes"] = usable_meshes(robot.urdf_model, default_cache_dir())[0]
    return robot.__dict__["_drawable_meshes"]


def drawn_links(robot: Robot) -> list[str]:
    return [lk.name for lk in _drawn(robot)]


def link_poses(robot: Robot, q: np.ndarray) -> dict[str, np.ndarray]:
    """World (4, 4) pose of every drawn link at configuration ``q``: a link sits at its offset after the moved
    frame of joint ``after``, which any chain link after the same joint gives back."""
    chain = robot.kin.link_frames(np.asarray(q, dtype=float)[None])
    moved = {}
    for lk in robot.kin.links:
        moved.setdefault(lk.after, chain[lk.name][0] @ np.linalg.inv(lk.offset))
    return {lk.name: chain[lk.name][0] if lk.name in chain else moved[lk.after] @ lk.offset for lk in _drawn(robot)}


def update_mocap(env, robot: Robot, q: np.ndarray) -> None:
    """Move the robot's mocap bodies in ``env`` (a hand env with ``set_mocap_pose``) to configuration ``q``."""
    for link, t in link_poses(robot, q).items():
        env.set_mocap_pose(body_name(link), t[:3, 3], matrix_to_quat(t[:3, :3]))
