"""The exported policy against ``genrob evaluate`` on the same seeds.

Two levels: inside evaluate's own loop (the follower env) the ONNX graph must reproduce the torch actor's episodes
exactly; driven through the runtime on the kinematic simulated robot (the loop a real robot gets) it must see the
same objects and starts and agree episode by episode up to what the different loop changes (measured on 50
episodes, docs/deploy.md: a2single 45 of 50 episodes agree, hsr 48 of 50).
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
    from genrob.rl.envs import make_vector_env
    from genrob.rl.evaluate import evaluate_policy
    from genrob.rl.finetune import default_factory

    envs = make_vector_env(TASK, 5, {"split": "test"}, "sync", default_factory(TASK, robot), ())
    try:
        return evaluate_policy(actor, envs, episodes, seed=10_000)
    finally:
        envs.close()


def _torchfp32_actor():
    actor, _, _ = load_adapted_actor("shipped", None)
    return fp32_actor(actor)


def test_onnx_policy_in_evaluate_reproduces_the_torch_episodes(base_export):
    ref = _evaluate(_torchfp32_actor(), 5)
    got = _evaluate(OnnxActor(base_export), 5)
    for key in ("success", "length", "object"):  # rewards drift by ~1e-3: 1e-7 of action moves the physics a hair
        assert got["per_episode"][key] == ref["per_episode"][key]
    np.testing.assert_allclose(got["per_episode"]["reward"], ref["per_episode"]["reward"], rtol=1e-3)


def test_runtime_on_the_kinematic_robot_matches_evaluate(base_export):
    ref = _evaluate(_torchfp32_actor(), 10)["per_episode"]
    got = run_sim_episodes(base_export, 10, num_envs=5, seed=10_000)["per_episode"]
    assert got["object"] == ref["object"]  # same seeds: the same cabinets in the same order
    agree = sum(a == b for a, b in zip(got["success"], ref["success"]))
    assert agree >= 7, (got["success"], ref["success"])
    assert 0.3 <= np.mean(got["success"])
    assert max(got["refused_steps"]) <= 2 and not any(got["stopped"])


@pytest.mark.slow
@pytest.mark.parametrize("robot, min_agree", [("a2single", 44), ("hsr", 45)])
def test_runtime_matches_evaluate_on_50_episodes(tmp_path, robot, min_agree):
    from genrob.deploy.export import export_policy

    export_policy("shipped", None, robot, tmp_path / "out", verify_episodes=1)
    ref = _evaluate(load_adapted_actor("shipped", None)[0], 50, robot)["per_episode"]  # bf16, as genrob evaluate
    got = run_sim_episodes(tmp_path / "out", 50, num_envs=5, seed=10_000)["per_episode"]
    assert got["object"] == ref["object"]
    assert sum(a == b for a, b in zip(got["success"], ref["success"])) >= min_agree
    assert abs(np.mean(got["success"]) - np.mean(ref["success"])) <= 0.1


class PhysicalContractEnv:
    """Exactly the contract the physically simulated robots expose (on ``env.unwrapped``): joint positions and
    ``step_joint_targets``, no joint velocities. Backed by the kinematic robot so the test runs today."""

    def __init__(self, inner):
        self._inner = inner
        self.unwrapped = self

    def reset(self, seed=None):
        return self._inner.reset(seed=seed)

    def robot_joint_positions(self):
        return self._inner.robot_joint_positions()

    def step_joint_targets(self, q_target, finger_target):
        return self._inner.step_joint_targets(q_target, finger_target)

    def close(self):
        self._inner.close()


def test_simulated_robot_speaks_the_physical_robots_contract(base_export):
    from genrob.deploy.runtime import PolicyRuntime, run_episode
    from genrob.deploy.sim import SimulatedRobot, make_kinematic_env

    rt = PolicyRuntime(base_export)
    env = PhysicalContractEnv(make_kinematic_env(TASK, rt.robot, {}, split="test"))
    sim = SimulatedRobot(env, rt.spec["observation"], rt.period)
    sim.reset(seed=10_000)
    assert sim.read_joints().dq is None  # no velocities in the contract: the runtime differentiates positions
    results = run_episode(rt, sim, 200, done=lambda: sim.done)
    assert sim.done and all(r.sent for r in results[:20])
    env.close()
