"""The URDF's own gripper, hanging off the chain after its last joint, is replaced by genrob's hand (issue 30 item 2:
example-robot-data's Panda hand and fingers past ``panda_link8``, welded rigid, rammed the drawer: 0/10 physically
opened; without them 7/10, docs/robots.md); links off the chain before the last joint stay welded and simulated."""

from __future__ import annotations

import mujoco

from genrob.embodiment.robot_mjcf import off_chain_links, replaced_by_hand, robot_mjcf
from genrob.embodiment.visual import drawn_links
from genrob.robots.robot import Robot
from genrob.scenes.mjcf import scene_xml

ARM = """<robot name="gripper_arm">
  <link name="base_link"><collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision></link>
  <link name="l1"><collision><geometry><box size="0.1 0.1 0.4"/></geometry></collision></link>
  <link name="camera"><collision><geometry><box size="0.05 0.05 0.05"/></geometry></collision></link>
  <link name="l2"><collision><geometry><box size="0.1 0.1 0.3"/></geometry></collision></link>
  <link name="flange"/>
  <link name="gripper"><collision><geometry><box size="0.1 0.2 0.05"/></geometry></collision></link>
  <link name="finger"><collision><geometry><box size="0.02 0.02 0.06"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="cam_mount" type="fixed"><parent link="l1"/><child link="camera"/><origin xyz="0.1 0 0.2"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="to_flange" type="fixed"><parent link="l2"/><child link="flange"/><origin xyz="0 0 0.3"/></joint>
  <joint name="to_gripper" type="fixed"><parent link="flange"/><child link="gripper"/><origin xyz="0 0 0.03"/></joint>
  <joint name="finger_joint" type="prismatic"><parent link="gripper"/><child link="finger"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="10" velocity="0.1"/></joint>
</robot>"""


def test_the_urdfs_gripper_is_replaced_by_genrobs_hand_and_said_once(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(ARM)
    robot = Robot.from_urdf(path, base="xy_yaw", ee_link="flange", name="gripper_arm")
    assert replaced_by_hand(robot) == ["gripper", "finger"]
    assert [lk.name for lk in off_chain_links(robot)] == ["camera"]  # off the chain before the last joint: kept
    built = robot_mjcf(robot)
    (line,) = [w for w in built.warnings if "replaced by genrob's hand" in w]
    assert "(gripper, finger)" in line and "'flange'" in line
    m = mujoco.MjModel.from_xml_string(scene_xml(built.worldbody, built.actuators, 0.002, top_xml=built.assets))
    names = {m.geom(g).name for g in range(m.ngeom)}
    assert "robot_camera_0" in names and not any(n.startswith(("robot_gripper", "robot_finger")) for n in names)
    assert "gripper" not in drawn_links(robot) and "camera" in drawn_links(robot)


def test_a_robot_without_a_gripper_loses_nothing(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(ARM)
    robot = Robot.from_urdf(path, base="xy_yaw", ee_link="finger", name="to_the_finger")
    assert replaced_by_hand(robot) == [] and not any("replaced" in w for w in robot_mjcf(robot).warnings)
