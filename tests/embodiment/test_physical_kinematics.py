"""The physically simulated robot's MuJoCo chain is genrob's robot model (``Robot.fk``): at any configuration, and
after stepping, where the measured TCP is what a real robot's runtime computes from its joint encoders."""

from __future__ import annotations

import numpy as np
import pytest

from genrob.embodiment.joint_control import robot_joint_positions
from genrob.robots.registry import ROBOTS
from genrob.geometry import quat_to_matrix, rotation_log
from genrob.hand_model import TCP_OFFSET
from genrob.tasks.drawer import OpenDrawerEnv

#: Both are double-precision chains of the same transforms: observed <= 6e-16 m (three robots, 8 configurations).
TOL = 1e-9


def _env(robot: str) -> OpenDrawerEnv:
    cab = "cab-19" if robot == "aliengo_z1" else "cab-00"  # a drawer each robot reaches (test_physical.REACHABLE)
    env = OpenDrawerEnv(embodiment="physical", robot=robot, split="all", cabinets=[cab], randomize=False)
    env.reset(seed=0)
    return env


def _pose_error(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """(m, rad) between two (x, y, z, qw, qx, qy, qz) poses."""
    rot = quat_to_matrix(a[3:]) @ quat_to_matrix(b[3:]).T
    return float(np.linalg.norm(a[:3] - b[:3])), float(np.linalg.norm(rotation_log(rot)))


def _configurations(robot, n: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -2.0)
    hi = np.where(np.isfinite(robot.upper), robot.upper, 2.0)
    return [robot.home.copy()] + [rng.uniform(lo, hi) for _ in range(n)]


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_mujoco_tcp_site_is_robot_fk_at_home_and_random_configurations(robot):
    env = _env(robot)
    scene, r = env.scene, env.embodiment.robot
    for q in _configurations(r, 7, seed=1):
        site = scene.site_pose_at(scene.agent.tcp_site, scene.agent.qpos, q)
        pos_err, rot_err = _pose_error(site, r.fk(q[None])[0])
        assert pos_err <= TOL and rot_err <= TOL, (q.tolist(), pos_err, rot_err)
    env.close()


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_measured_tcp_after_a_step_is_fk_of_the_measured_joints(robot):
    """After a control step the env's TCP (what its observation's hand coordinates are measured from) and the hand
    body's velocity belong to the joints' current position and velocity, not to the last physics substep's (mj_step
    leaves the kinematics one substep behind: ~1 mm at the TCP while the robot moves)."""
    env = _env(robot)
    scene, r = env.scene, env.embodiment.robot
    action = np.array([0.6, -0.5, 0.5, 0.4, -0.4, 0.5, 1.0, 1.0], np.float32)
    for _ in range(6):
        env.step(action)
        q, dq = robot_joint_positions(env), scene.qvel[scene.agent.qvel].copy()
        pos_err, rot_err = _pose_error(env.tcp_pose(), r.fk(q[None])[0])
        assert pos_err <= TOL and rot_err <= TOL, (pos_err, rot_err)
        _, tcp, jac = (x[0] for x in r.kin.fk_jacobian(q[None]))
        twist = jac @ dq  # TCP (v, omega), world frame
        body = scene.agent.hand_body
        w_v = scene.body_velocity(body)  # (omega, v) at the hand body's origin
        v_tcp = w_v[3:] + np.cross(w_v[:3], tcp - scene.data.xipos[body])
        np.testing.assert_allclose(np.concatenate([v_tcp, w_v[:3]]), twist, atol=1e-9)
        # the observation's slide rates: the hand base's (TCP_OFFSET behind the TCP) velocity, as the free hand's
        _, ee_qvel = env.embodiment.ee_state(scene)
        base = tcp - quat_to_matrix(env.tcp_pose()[3:])[:, 2] * TCP_OFFSET
        np.testing.assert_allclose(ee_qvel[:3], twist[:3] + np.cross(twist[3:], base - tcp), atol=1e-9)
    assert np.linalg.norm(dq) > 0.05  # the robot was moving: a stale measurement would show
    env.close()
