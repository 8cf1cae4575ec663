"""Servo gains are tuned at each episode's start configuration, not only at the home posture (issue 30 item 2).

A user robot's default home (zeros clipped into the limits) is an arm pointing up: tuned there, the joints about
vertical axes got a fraction of the stiffness they need stretched towards a drawer (example-robot-data's Panda:
servo lag 17.8 mm mean, 17/20 drawers opened physically; tuned at the start pose 2.9 mm and 20/20, docs/robots.md).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from genrob.robots.robot import Robot
from genrob.tasks.drawer import OpenDrawerEnv

#: A column, a vertical-axis shoulder and two pitch links with real masses: upright at home (q = 0).
ARM = """<robot name="upright_arm">
  <link name="base_link"><inertial><mass value="5"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.25"/><geometry><box size="0.2 0.2 0.5"/></geometry></collision></link>
  <link name="shoulder"><inertial><mass value="2"/><inertia ixx="0.005" iyy="0.005" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="upper"><inertial><origin xyz="0 0 0.2"/><mass value="3"/><inertia ixx="0.04" iyy="0.04" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.04" length="0.4"/></geometry></collision></link>
  <link name="fore"><inertial><origin xyz="0 0 0.2"/><mass value="2"/><inertia ixx="0.03" iyy="0.03" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.035" length="0.4"/></geometry></collision></link>
  <link name="wrist"><inertial><mass value="0.5"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="flange"><inertial><mass value="0.3"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="pan" type="revolute"><parent link="base_link"/><child link="shoulder"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/><limit lower="-2.8" upper="2.8" effort="80" velocity="2"/></joint>
  <joint name="lift" type="revolute"><parent link="shoulder"/><child link="upper"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="80" velocity="2"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="40" velocity="2"/></joint>
  <joint name="wpitch" type="revolute"><parent link="fore"/><child link="wrist"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="10" velocity="2"/></joint>
  <joint name="wroll" type="revolute"><parent link="wrist"/><child link="flange"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
</robot>"""


def joint_inertia(model, data, joints) -> np.ndarray:
    """Diagonal of the joint-space inertia at ``data``'s configuration, computed here independently."""
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    return np.array([full[model.jnt_dofadr[model.joint(j).id], model.jnt_dofadr[model.joint(j).id]] for j in joints])


def test_gains_follow_the_start_configuration_not_the_upright_home(tmp_path):
    (tmp_path / "arm.urdf").write_text(ARM)
    robot = Robot.from_urdf(tmp_path / "arm.urdf", base="xy_yaw", ee_link="flange", name="upright_arm",
                            tcp=((0, 0, 0.1034), (0, 0, 0)))
    assert np.all(robot.home[robot.n_base:] == 0.0)  # upright
    env = OpenDrawerEnv(embodiment="physical", robot=robot, split="all", cabinets=["cab-00"], randomize=False)
    emb = env.embodiment
    omega = emb.servo.omega
    env.reset(seed=0)
    scene = env.scene
    ids, joints = scene.agent, emb._built.joint_names
    q_start = scene.data.qpos[ids.qpos].copy()
    assert np.abs(q_start[robot.n_base:] - robot.home[robot.n_base:]).max() > 0.3  # the arm is not at home
    start = mujoco.MjData(scene.model)
    start.qpos[ids.qpos] = q_start
    mujoco.mj_forward(scene.model, start)
    np.testing.assert_allclose(ids.kp, omega**2 * joint_inertia(scene.model, start, joints), rtol=1e-9)
    np.testing.assert_allclose(ids.kv, 2 * emb.servo.zeta * omega * joint_inertia(scene.model, start, joints),
                               rtol=1e-9)
    home = mujoco.MjData(scene.model)
    home.qpos[ids.qpos] = robot.home
    mujoco.mj_forward(scene.model, home)
    pan = joints.index("robot_pan")
    assert joint_inertia(scene.model, start, joints)[pan] > 3 * joint_inertia(scene.model, home, joints)[pan]
    # and the actuators compiled into the model carry those gains
    a = scene.model.actuator(emb._built.actuator_names[pan]).id
    assert scene.model.actuator_gainprm[a, 0] == ids.kp[pan] == -scene.model.actuator_biasprm[a, 1]
    env.close()


def test_base_slides_push_with_the_robots_weight_where_that_exceeds_the_default(tmp_path):
    """TIAGo dual (100 kg) had its base slides at the fixed 300 N on most steps (14/20 drawers opened physically,
    18/20 with the weight rule); a light robot keeps 300 N."""
    from genrob.embodiment.robot_mjcf import DEFAULT_EFFORT

    for base_mass, heavy in ((5.0, False), (80.0, True)):
        (tmp_path / "arm.urdf").write_text(ARM.replace('<mass value="5"/>', f'<mass value="{base_mass}"/>'))
        robot = Robot.from_urdf(tmp_path / "arm.urdf", base="xy_yaw", ee_link="flange", name="arm")
        env = OpenDrawerEnv(embodiment="physical", robot=robot, split="all", cabinets=["cab-00"], randomize=False)
        env.reset(seed=0)
        m, built = env.scene.model, env.embodiment._built
        weight = m.body_subtreemass[m.body(built.body_names[0]).id] * 9.81
        assert (weight > DEFAULT_EFFORT["base"]) == heavy
        limits = [m.actuator_forcerange[m.actuator(a).id, 1] for a in built.actuator_names[: robot.n_base]]
        expected_slide = weight if heavy else DEFAULT_EFFORT["base"]
        np.testing.assert_allclose(limits[:2], expected_slide, rtol=1e-6)  # x, y
        assert limits[2] == DEFAULT_EFFORT["base"]  # the yaw hinge keeps its torque limit
        env.close()


def test_a_described_base_effort_reaches_the_physics_and_the_weight_rule_leaves_it(tmp_path):
    """A spec's / the registry's ``base_effort`` is the base actuators' forcerange as given, the weight rule raising
    only the slides it does not name; the built-ins carry their cited figures (robots/registry.py)."""
    from genrob.embodiment.robot_mjcf import DEFAULT_EFFORT

    (tmp_path / "arm.urdf").write_text(ARM.replace('<mass value="5"/>', '<mass value="80.0"/>'))
    robot = Robot.from_urdf(tmp_path / "arm.urdf", base="xy_yaw", ee_link="flange", name="arm",
                            base_effort={"x": 123.0, "yaw": 45.0})
    env = OpenDrawerEnv(embodiment="physical", robot=robot, split="all", cabinets=["cab-00"], randomize=False)
    env.reset(seed=0)
    m, built = env.scene.model, env.embodiment._built
    weight = m.body_subtreemass[m.body(built.body_names[0]).id] * 9.81
    limits = [m.actuator_forcerange[m.actuator(a).id].tolist() for a in built.actuator_names[: robot.n_base]]
    assert limits[0] == [-123.0, 123.0] and limits[2] == [-45.0, 45.0]  # x and yaw as described
    assert limits[1][1] == pytest.approx(weight, rel=1e-6) and weight > DEFAULT_EFFORT["base"]  # y: the weight rule
    env.close()
    expected = {"a2single": [500.0, 500.0, 500.0, 500.0], "hsr": [553.35, 553.35, 34.46],
                "aliengo_z1": [DEFAULT_EFFORT["base"]] * 3}
    for name, want in expected.items():
        env = OpenDrawerEnv(embodiment="physical", robot=name, split="all", cabinets=["cab-00"], randomize=False)
        env.reset(seed=0)
        m, built = env.scene.model, env.embodiment._built
        n = env.embodiment.robot.n_base
        assert [m.actuator_forcerange[m.actuator(a).id, 1] for a in built.actuator_names[:n]] == want, name
        env.close()


@pytest.mark.parametrize("effort, message", [({"x": 0.0}, "must be a finite force or torque > 0"),
                                              ({"x": float("nan")}, "must be a finite force or torque > 0"),
                                              ({"z": 100.0}, "which base 'xy_yaw' does not have")])
def test_a_bad_base_effort_is_a_clear_error(tmp_path, effort, message):
    (tmp_path / "arm.urdf").write_text(ARM)
    with pytest.raises(ValueError, match=message):
        Robot.from_urdf(tmp_path / "arm.urdf", base="xy_yaw", ee_link="flange", base_effort=effort)
