"""`genrob robots check --physical` (issue 30, build item 3): the verdict on a robot made to fail on purpose (its end
link out of reach), on a real robot that opens drawers, and each cause of the verdict from figures given."""

from __future__ import annotations

from collections import Counter

import pytest

from genrob.cli import main
from genrob.cli.robots import PhysicalStats, physical_verdict
from genrob.robots.robot import Robot

#: A 0.2 m arm on a mobile base: its TCP cannot get near a drawer handle (the robot made to fail).
SHORT = """<robot name="short_arm">
  <link name="base_link"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="l1"><collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.03" length="0.1"/></geometry>
    </collision></link>
  <link name="l2"><collision><origin xyz="0.05 0 0"/><geometry><box size="0.1 0.04 0.04"/></geometry></collision>
    </link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="10" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="tool"/><origin xyz="0.1 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>"""


def _short(tmp_path):
    (tmp_path / "short.urdf").write_text(SHORT)
    spec = tmp_path / "short.json"
    spec.write_text('{"urdf": "short.urdf", "base": "xy_yaw", "ee_link": "tool", "tcp_xyz": [0, 0, 0], "tcp_rpy": [0, 1.5708, 0]}')
    return spec


def test_an_end_link_out_of_reach_fails_with_the_reason_and_a_picture(tmp_path, capsys):
    png = tmp_path / "start.png"
    assert main(["robots", "check", str(_short(tmp_path)), "--physical", "--episodes", "2",
                 "--physical-out", str(png)]) == 1
    out = capsys.readouterr().out
    assert "the scripted expert opened 0/2 drawers" in out
    assert "- end link 'tool' out of reach: in 2/2 episodes the TCP came no closer than" in out
    assert "Its TCP reaches heights 0.05 .. 0.25 m" in out and "handles were at" in out
    assert "(by reward stage: far " in out and "PHYSICAL FAIL" in out
    assert png.stat().st_size > 5000 or "(no picture: rendering does not work here" in out


def test_a_real_robot_that_opens_drawers_passes(tmp_path, capsys):
    from tests.robots.conftest import upstream_urdf

    pytest.importorskip("collada", reason="the UR3's COLLADA visuals need pycollada")
    path = upstream_urdf("ur_description/urdf/ur3_robot.urdf")
    assert main(["robots", "check", str(path), "--base", "xy_yaw", "--ee-link", "tool0", "--physical",
                 "--episodes", "1", "--physical-out", str(tmp_path / "ur3.png")]) == 0
    out = capsys.readouterr().out
    assert "opened 1/1 drawers" in out and "- servo tracking error: mean " in out and "PHYSICAL OK" in out


def _robot(tmp_path) -> Robot:
    (tmp_path / "short.urdf").write_text(SHORT)
    return Robot.from_urdf(tmp_path / "short.urdf", base="xy_yaw", ee_link="tool")


def test_each_cause_is_named_with_what_to_change(tmp_path):
    stats = PhysicalStats(episodes=4, successes=3, steps=100, tracking_mm=[12.0] * 100,
                          contact_steps=30, contact_force=80.0, contact_bodies=Counter({"robot_l2": 30}),
                          self_steps=5, self_pairs=Counter({("robot_l1", "robot_l2"): 5}),
                          at_limit=Counter({"j2": 40, "j1": 2}), at_force=Counter({"base_x": 60, "j1": 3}))
    usable, lines = physical_verdict(_robot(tmp_path), stats)
    text = "\n".join(lines)
    assert usable and lines[0].endswith("opened 3/4 drawers with the robot's own body")
    assert "touch the furniture or floor on 30% of steps (largest force 80 N; links: l2)" in text
    assert "self contacts on 5% of steps (l1-l2)" in text
    assert "mean 12.0 mm" in text and "the joints lag their targets" in text
    assert "joints at their limits: j2 (40% of steps)" in text and "j1" not in text.split("limits:")[1]
    assert "joints at their force limit: base_x (60% of steps)" in text and "<limit effort>" in text
    assert "j1" not in text.split("force limit:")[1]
    assert "out of reach" not in text and "IK misses" not in text
    calm = PhysicalStats(episodes=1, successes=0, steps=10, tracking_mm=[2.0] * 10, closest=[0.01])
    usable, lines = physical_verdict(_robot(tmp_path), calm)
    assert not usable and "lag" not in "\n".join(lines) and "out of reach" not in "\n".join(lines)
    assert "force limit" not in "\n".join(lines)
