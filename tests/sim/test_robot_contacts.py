"""`robot_contact_bodies`: the robot's self contacts and what its links touch, by body name (robots check
--physical reads them every step)."""

from __future__ import annotations

import mujoco
import numpy as np

from genrob.sim.robot_servos import robot_contact_bodies

XML = """<mujoco><worldbody>
  <geom name="cabinet" type="box" size="0.1 0.1 0.1" pos="0.5 0 0.5"/>
  <body name="robot_a" pos="0 0 0.5"><freejoint/><geom name="a" type="sphere" size="0.1"/></body>
  <body name="robot_b" pos="0.15 0 0.5"><freejoint/><geom name="b" type="sphere" size="0.1"/>
    <geom name="b_tip" type="sphere" size="0.1" pos="0.3 0 0"/></body>
  <body name="hand" pos="-0.15 0 0.5"><freejoint/><geom name="palm" type="sphere" size="0.1"/></body>
  <body name="robot_far" pos="0 0 2"><freejoint/><geom name="far" type="sphere" size="0.05"/></body>
</worldbody></mujoco>"""


def test_self_pairs_and_touched_links_by_body_name():
    model = mujoco.MjModel.from_xml_string(XML)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    names = [model.geom(g).name for g in range(model.ngeom)]
    link = np.array([n in ("a", "b", "b_tip", "far") for n in names])
    robot = np.flatnonzero(link | (np.array(names) == "palm"))
    pairs, touching = robot_contact_bodies(model, data, link, robot)
    # a-b (two links) and hand-a (the hand against a link) are self contacts; b's tip touches the cabinet
    assert pairs == {("robot_a", "robot_b"), ("hand", "robot_a")}
    assert touching == {"robot_b"}
