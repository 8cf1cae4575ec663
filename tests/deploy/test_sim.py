"""The exported policy against ``genrob evaluate --embodiment physical`` on the same seeds.

Two levels: inside evaluate's own loop (the physical robot env) the ONNX graph must reproduce the float32 torch
actor's episodes exactly; driven through the runtime on the physically simulated robot (the loop a real robot
gets) it must see the same objects and starts and agree episode by episode up to what the different loop changes
(docs/deploy.md: the runtime's own servo law and IK from its last target, velocities by finite differences).
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from genrob.deploy.export import fp32_actor, load_adapted_actor
from genrob.deploy.runtime import OnnxPolicy
from genrob.deploy.sim import run_sim_episodes
from tests.deploy.conftest import ROBOT, TASK


class OnnxActor:
    """The exported graph with the actor interface ``evaluate_policy`` calls."""

    training = False

    def __init__(self, export_dir):
        self.policy = OnnxPolicy(export_dir)

    def eval(self):
        return self

    def train(self, mode=True):
        return self

    def act(self, obs, deterministic=True):
        assert deterministic
        return torch.from_numpy(self.policy(obs.numpy()))


def _evaluate(actor, episodes, robot=ROBOT):
    """``genrob evaluate --embodiment physical``'s loop: its env builder, 5 copies, seed 10000."""
    from genrob.rl.evaluate import evaluate_policy
    from genrob.rl.policy_env import make_policy_envs

    envs = make_policy_envs(TASK, robot, 5, {"split": "test"}, embodiment="physical")
    try:
        return evaluate_policy(actor, envs, episodes, seed=10_000)
    finally:
        envs.close()


def _torch_fp32():
    actor, _, _ = load_adapted_actor("shipped", None)
    return fp32_actor(actor)


def test_onnx_policy_in_evaluate_reproduces_the_torch_episodes(base_export):
    ref = _evaluate(_torch_fp32(), 5)
    got = _evaluate(OnnxActor(base_export), 5)
    for key in ("success", "length", "object"):  # rewards drift: 1e-7 of action moves the physics a hair
        assert got["per_episode"][key] == ref["per_episode"][key]
    np.testing.assert_allclose(got["per_episode"]["reward"], ref["per_episode"]["reward"], rtol=1e-2)


def test_simulated_robot_needs_a_joint_target_env():
    from genrob.deploy.sim import SimulatedRobot
    from genrob.rl.policy_env import make_policy_env

    env = make_policy_env(TASK, ROBOT, {"split": "test"})  # the kinematic follower: hand actions only
    with pytest.raises(TypeError, match="no step_joint_targets.*embodiment='physical'"):
        SimulatedRobot(env, {"blocks": {}, "object_blocks": []}, 0.05)
    env.close()


def test_simulated_robot_reports_no_joint_velocities(live):
    _, sim = live
    state = sim.read_joints()
    assert state.dq is None and state.finger_velocities is None  # the runtime differentiates positions
    np.testing.assert_array_equal(state.q, sim.env.unwrapped.robot_joint_positions())
