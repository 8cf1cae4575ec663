"""URDF ``<visual>`` meshes: how file names resolve, what is skipped and said, and that a user robot's meshes weigh
nothing even where its URDF has no ``<inertial>`` (MuJoCo would otherwise give a mesh geom mass)."""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest

from genrob.embodiment.robot_mjcf import robot_mjcf
from genrob.robots.robot import Robot
from genrob.robots.urdf import parse_urdf, resolve_mesh_path
from genrob.scenes.mjcf import scene_xml

STL = Path(__file__).resolve().parents[2] / "src/genrob/robots/urdf/meshes/panda/link1.stl"

ARM = """<robot name="two_link">
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="base_link">
    <collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision>
    <visual><origin xyz="0 0 0.1"/><geometry><mesh filename="{mesh}" scale="2 2 2"/></geometry>
      <material name="blue"/></visual>
  </link>
  <link name="link1">
    <collision><geometry><box size="0.1 0.1 0.4"/></geometry></collision>
    <visual><geometry><mesh filename="{mesh}"/></geometry><material name="red"><color rgba="1 0 0 1"/></material></visual>
    <visual><geometry><box size="0.1 0.1 0.4"/></geometry></visual>
  </link>
  <link name="tcp"/>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="link1"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="tip" type="fixed"><parent link="link1"/><child link="tcp"/><origin xyz="0 0 0.4"/></joint>
</robot>"""


def _write(tmp_path: Path, mesh: str) -> Path:
    (tmp_path / "meshes").mkdir(exist_ok=True)
    shutil.copyfile(STL, tmp_path / "meshes" / "part.stl")
    path = tmp_path / "arm.urdf"
    path.write_text(ARM.format(mesh=mesh))
    return path


def test_relative_mesh_paths_resolve_from_the_urdf_folder_with_scale_origin_and_colours(tmp_path):
    model = parse_urdf(_write(tmp_path, "meshes/part.stl"))
    (base,), (link1,) = model.visuals["base_link"], model.visuals["link1"]  # the primitive <visual> is not a mesh
    assert base.path == tmp_path / "meshes" / "part.stl" and base.scale == (2.0, 2.0, 2.0)
    np.testing.assert_array_equal(base.origin[:3, 3], [0.0, 0.0, 0.1])
    assert base.rgba == (0.0, 0.0, 1.0, 1.0)  # the named top-level material
    assert link1.rgba == (1.0, 0.0, 0.0, 1.0) and link1.scale == (1.0, 1.0, 1.0)  # an inline colour
    assert model.visual_notes == []


def test_package_uris_resolve_to_a_folder_of_that_name_at_or_above_the_urdf(tmp_path):
    pkg = tmp_path / "my_robot_description"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    shutil.copyfile(STL, pkg / "meshes" / "part.stl")
    uri = "package://my_robot_description/meshes/part.stl"
    assert resolve_mesh_path(uri, pkg / "urdf") == pkg / "meshes" / "part.stl"
    assert resolve_mesh_path(uri, tmp_path) == pkg / "meshes" / "part.stl"
    assert resolve_mesh_path("package://other_pkg/meshes/part.stl", pkg / "urdf") is None
    assert resolve_mesh_path(f"file://{pkg / 'meshes' / 'part.stl'}", tmp_path) == pkg / "meshes" / "part.stl"


@pytest.mark.parametrize("mesh, why", [("meshes/missing.stl", "not found"), ("meshes/part.fbx", "is .fbx")])
def test_unusable_meshes_are_skipped_and_said(tmp_path, mesh, why):
    path = _write(tmp_path, mesh)
    (tmp_path / "meshes" / "part.fbx").write_text("not a mesh genrob reads")
    model = parse_urdf(path)
    assert model.visuals == {}
    assert len(model.visual_notes) == 2 and all(why in n and "collision primitives" in n for n in model.visual_notes)


def _compile(robot: Robot) -> mujoco.MjModel:
    built = robot_mjcf(robot)
    return mujoco.MjModel.from_xml_string(scene_xml(built.worldbody, built.actuators, 0.002, top_xml=built.assets))


def test_a_user_robots_meshes_weigh_nothing_even_without_inertials(tmp_path, caplog):
    robot = Robot.from_urdf(_write(tmp_path, "meshes/part.stl"), base="xy_yaw", ee_link="tcp", name="two_link")
    (tmp_path / "bare").mkdir()
    bare = Robot.from_urdf(_write(tmp_path / "bare", "meshes/missing.stl"), base="xy_yaw", ee_link="tcp",
                           name="two_link")
    with caplog.at_level(logging.WARNING):
        m, b = _compile(robot), _compile(bare)
    assert m.nmesh == 2 and b.nmesh == 0
    np.testing.assert_array_equal(m.body_mass, b.body_mass)  # masses from the collision boxes only
    assert "2 visual mesh(es) skipped" in " ".join(robot_mjcf(bare).warnings)
