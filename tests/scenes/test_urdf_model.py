"""The furniture reader is a layer on the robot reader: one tree, one ``Joint``, the furniture rules on top."""

from __future__ import annotations

import math

import pytest

from genrob.robots.urdf import Joint
from genrob.scenes.imported.urdf_model import FurnitureImportError, read_urdf


def _urdf(tmp_path, joint: str, top: str = "robot"):
    path = tmp_path / "obj.urdf"
    path.write_text(f"""<?xml version="1.0"?>
<{top} name="t">
  <link name="base"/><link name="door"/>
  {joint}
</{top}>
""")
    return path


def test_joints_are_the_robot_readers_with_a_continuous_joint_opening_over_a_full_turn(tmp_path):
    model = read_urdf(_urdf(tmp_path, '<joint name="j" type="continuous"><parent link="base"/><child link="door"/>'
                                      '<axis xyz="0 0 2"/></joint>'))
    (j,) = model.joints
    assert type(j) is Joint and model.root == "base" and model.parent_joint("door") is j
    assert (j.lower, j.upper) == (0.0, 2 * math.pi) and j.axis.tolist() == [0.0, 0.0, 1.0]


def test_a_fixed_joint_has_an_empty_range_and_a_unit_axis(tmp_path):
    (j,) = read_urdf(_urdf(tmp_path, '<joint name="j" type="fixed"><parent link="base"/><child link="door"/>'
                                     '<axis xyz="0 3 0"/></joint>')).joints
    assert (j.lower, j.upper) == (0.0, 0.0) and j.axis.tolist() == [0.0, 1.0, 0.0]


def test_an_empty_range_is_an_error_naming_file_and_joint(tmp_path):
    with pytest.raises(FurnitureImportError, match=r"obj.urdf: joint 'j': joint range \[0.2, 0.2\] is empty"):
        read_urdf(_urdf(tmp_path, '<joint name="j" type="prismatic"><parent link="base"/><child link="door"/>'
                                  '<limit lower="0.2" upper="0.2"/></joint>'))


def test_the_robot_readers_errors_arrive_as_furniture_import_errors(tmp_path):
    with pytest.raises(FurnitureImportError, match=r"obj.urdf: top element is <thing>"):
        read_urdf(_urdf(tmp_path, "", top="thing"))
    with pytest.raises(FurnitureImportError, match=r"obj.urdf: joint 'j' refers to unknown link 'shelf'"):
        read_urdf(_urdf(tmp_path, '<joint name="j" type="fixed"><parent link="base"/><child link="shelf"/></joint>'))
