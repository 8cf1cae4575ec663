"""The hand's joints and velocities rebuilt from a TCP pose and twist, checked against the task's own hand."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import genrob  # noqa: F401  (registers the tasks)
from genrob.deploy.observation import (
    ObservationBuilder,
    hand_joints_from_tcp,
    hand_rates_from_twist,
    joint_velocity,
    tcp_from_hand_joints,
    twist_from_hand_rates,
)
from genrob.hand_model import HAND_MOUNT, TCP_OFFSET
from genrob.geometry import quat_to_matrix, rotation_log

HAND = {"tcp_offset": float(TCP_OFFSET), "mount": HAND_MOUNT.tolist()}  # policy.json's ``hand`` section


@pytest.mark.parametrize("seed", range(4))
def test_hand_joints_from_the_tasks_tcp_are_the_tasks_hand_joints(seed):
    env = gym.make("genrob/OpenDrawer-v0", split="test")
    obs, info = env.reset(seed=seed)
    np.testing.assert_allclose(hand_joints_from_tcp(info["tcp_pose"], HAND), obs[37:43], atol=1e-6)
    np.testing.assert_allclose(tcp_from_hand_joints(obs[37:43].astype(float), HAND), info["tcp_pose"], atol=1e-6)
    env.close()


def test_the_angle_triple_nearest_the_previous_one_is_chosen():
    joints = np.array([0.1, -0.2, 0.3, 0.4, 2.0, -0.5])  # hinge y beyond pi/2: not the principal triple
    tcp = tcp_from_hand_joints(joints, HAND)
    principal = hand_joints_from_tcp(tcp, HAND)
    assert abs(principal[4]) <= np.pi / 2 and not np.allclose(principal, joints)
    np.testing.assert_allclose(tcp_from_hand_joints(principal, HAND), tcp, atol=1e-12)  # the same pose
    np.testing.assert_allclose(hand_joints_from_tcp(tcp, HAND, near=joints + 0.05), joints, atol=1e-12)


def test_rates_from_twist_match_finite_differences_of_the_pose():
    rng = np.random.default_rng(0)
    for _ in range(5):
        joints = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-1.0, 1.0, 3)])
        rates = rng.uniform(-1, 1, 6)
        h = 1e-6
        p0, p1 = tcp_from_hand_joints(joints, HAND), tcp_from_hand_joints(joints + h * rates, HAND)
        v = (p1[:3] - p0[:3]) / h
        omega = rotation_log(quat_to_matrix(p1[3:]) @ quat_to_matrix(p0[3:]).T) / h
        twist = np.concatenate([v, omega])
        np.testing.assert_allclose(twist_from_hand_rates(joints, rates, HAND), twist, atol=1e-5)
        np.testing.assert_allclose(hand_rates_from_twist(joints, twist, HAND), rates, atol=1e-5)


def test_finite_difference_wraps_hinges():
    before = np.array([0, 0, 0, np.pi - 0.01, 0, 0, 0, 0.0])
    now = np.array([0.01, 0, 0, -np.pi + 0.01, 0, 0, 0.002, 0.0])
    np.testing.assert_allclose(joint_velocity(now, before, 0.05), [0.2, 0, 0, 0.4, 0, 0, 0.04, 0], atol=1e-9)


def test_builder_places_blocks_by_the_layout_and_names_what_is_missing():
    layout = {"dim": 6, "blocks": {"handle": [0, 2], "ee_qpos": [2, 4], "ee_qvel": [4, 6]},
              "object_blocks": ["handle"], "extra": []}
    b = ObservationBuilder(layout)
    np.testing.assert_array_equal(b.build({"handle": [1, 2]}, [3, 4], [5, 6]), [1, 2, 3, 4, 5, 6])
    with pytest.raises(ValueError, match=r"lacks the blocks \['handle'\]"):
        b.build({}, [3, 4], [5, 6])
    with pytest.raises(ValueError, match="block 'handle' has 3 values, the policy reads 2"):
        b.build({"handle": [1, 2, 3]}, [3, 4], [5, 6])
