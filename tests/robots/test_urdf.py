"""Bring your own robot: Robot.from_urdf on user files, and a clear error for every kind of bad input."""

from __future__ import annotations

import numpy as np
import pytest

from genrob.robots.registry import ROBOTS, make_robot, urdf_path
from genrob.robots.robot import Robot
from genrob.robots.urdf import URDFError

ARM = """<robot name="toy">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2" rpy="0 0.3 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="tool"/><origin xyz="0.25 0 0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.2" velocity="0.1"/></joint>
  {extra}
</robot>"""


def test_user_urdf_with_every_base_type(tmp_path):
    path = tmp_path / "toy.urdf"
    path.write_text(ARM.format(extra=""))
    for base, n_base in (("fixed", 0), ("xy_yaw", 3), ("xyz_yaw", 4)):
        robot = Robot.from_urdf(path, base=base, tcp=((0, 0, 0.05), (0, 0, 0)))
        assert robot.dof == 3 + n_base and robot.ee_link == "tool"
        assert robot.joint_names[n_base:] == ["j1", "j2", "j3"]
    fixed = Robot.from_urdf(path)
    at_zero = fixed.fk(np.zeros(3))[0]
    # j2 tilts by 0.3 about y at zero: the tool sits at (0.25 cos 0.3, 0, 0.5 - 0.25 sin 0.3) + 0.05 along its z.
    expected = np.array([0.25 * np.cos(0.3) + 0.05 * np.sin(0.3), 0, 0.5 - 0.25 * np.sin(0.3) + 0.05 * np.cos(0.3)])
    np.testing.assert_allclose(Robot.from_urdf(path, tcp=((0, 0, 0.05), (0, 0, 0))).fk(np.zeros(3))[0, :3],
                               expected, atol=1e-12)
    assert at_zero.shape == (7,)


def test_base_joints_move_the_whole_robot():
    robot = make_robot("hsr")
    q = robot.home.copy()
    moved = q.copy()
    moved[:3] = [1.0, -2.0, np.pi / 2]
    p0, p1 = robot.fk(q)[0, :3], robot.fk(moved)[0, :3]
    np.testing.assert_allclose(p1, [1.0 - p0[1], -2.0 + p0[0], p0[2]], atol=1e-12)


def test_builtins_ship_as_package_data_with_a_source_header():
    for spec in ROBOTS.values():
        text = urdf_path(spec.urdf).read_text()
        assert "Upstream sources" in text and "/work/" not in text


def test_to_urdf_round_trips():
    robot = make_robot("a2single")
    again = Robot.from_urdf(robot.to_urdf(), ee_link="genrob_tcp")
    q = robot.sample_q(np.random.default_rng(0), 10)
    np.testing.assert_allclose(again.fk(q), robot.fk(q), atol=1e-12)


@pytest.mark.parametrize(
    "text, message",
    [
        ("<robot name='x'><link name='a'/>", "malformed XML"),
        ("<model/>", "expected <robot>"),
        ("<robot name='x'/>", "no <link>"),
        (ARM.format(extra="<link name='l1'/>"), "defined twice"),
        (ARM.format(extra="<joint name='jx' type='fixed'><parent link='base'/><child link='l2'/></joint>"),
         "not a tree"),
        (ARM.format(extra="<link name='orphan'/>"), "exactly one root"),
        (ARM.format(extra="<link name='f'/><joint name='jf' type='floating'><parent link='l1'/>"
                          "<child link='f'/></joint>"), "not supported"),
        (ARM.format(extra="<link name='f'/><joint name='jf' type='revolute'><parent link='l1'/>"
                          "<child link='f'/><axis xyz='0 0 1'/></joint>"), "needs <limit"),
        (ARM.format(extra="<link name='f'/><joint name='jf' type='revolute'><parent link='l1'/><child link='f'/>"
                          "<axis xyz='0 0 1'/><limit lower='1' upper='-1'/></joint>"), "lower limit"),
        (ARM.format(extra="<link name='f'/><joint name='jf' type='revolute'><parent link='l1'/><child link='f'/>"
                          "<axis xyz='0 0 0'/><limit lower='-1' upper='1'/></joint>"), "zero-length axis"),
        (ARM.format(extra="<joint name='jf' type='fixed'><parent link='l1'/><child link='nowhere'/></joint>"),
         "unknown link"),
        (ARM.replace('xyz="0 0 0.3"', 'xyz="0 0 abc"').format(extra=""), "expected 3 numbers"),
    ],
)
def test_malformed_urdf_raises_a_clear_error(text, message):
    with pytest.raises(URDFError, match=message):
        Robot.from_urdf(text)


def test_branching_tree_needs_an_ee_link():
    branched = ARM.format(extra="<link name='side'/><joint name='js' type='revolute'><parent link='l1'/>"
                                "<child link='side'/><axis xyz='1 0 0'/><limit lower='-1' upper='1'/></joint>")
    with pytest.raises(URDFError, match="not a serial chain"):
        Robot.from_urdf(branched)
    robot = Robot.from_urdf(branched, ee_link="tool")
    assert robot.ignored_joints == ["js"]


def test_missing_ee_link_names_the_links():
    with pytest.raises(URDFError, match="'hand_tcp' not found.*base, l1"):
        Robot.from_urdf(ARM.format(extra=""), ee_link="hand_tcp")


def test_mimic_joint_on_the_chain_is_rejected():
    text = ARM.format(extra="").replace('<axis xyz="1 0 0"/>', '<axis xyz="1 0 0"/><mimic joint="j1"/>')
    with pytest.raises(URDFError, match="mimic"):
        Robot.from_urdf(text)


def test_other_bad_arguments(tmp_path):
    with pytest.raises(FileNotFoundError):
        Robot.from_urdf(tmp_path / "missing.urdf")
    with pytest.raises(ValueError, match="unknown base type"):
        Robot.from_urdf(ARM.format(extra=""), base="omni")
    with pytest.raises(ValueError, match="does not have"):
        Robot.from_urdf(ARM.format(extra=""), base="xy_yaw", base_limits={"z": (0, 1)})
    with pytest.raises(ValueError, match="home: unknown joint"):
        Robot.from_urdf(ARM.format(extra=""), home={"j9": 0.0})
    with pytest.raises(ValueError, match="tcp must be"):
        Robot.from_urdf(ARM.format(extra=""), tcp=np.eye(3))


def test_unknown_robot_name():
    with pytest.raises(KeyError, match="unknown robot 'spot'.*a2single"):
        make_robot("spot")
    try:
        make_robot("spot")
    except KeyError as err:
        assert str(err).startswith("unknown robot")  # no KeyError quoting in the CLI's one-line message
