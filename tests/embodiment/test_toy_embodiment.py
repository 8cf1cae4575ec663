"""A new embodiment needs no edit outside its own module: this test module alone defines a toy agent, registers
it, then builds a task with it, steps it, fine-tunes a policy on it (a few SAC steps) and evaluates the result
through the normal entry points (``gym.make``, ``finetune``, ``genrob evaluate``)."""

from __future__ import annotations

import dataclasses
import json

import gymnasium as gym
import numpy as np
import pytest

from genrob.embodiment import registry
from genrob.hand_model import finger_targets
from genrob.embodiment.hand import hand_ids
from genrob.embodiment.hand_mjcf import hand_mjcf

TASK = "genrob/OpenDrawer-v0"
#: What the toy adds to every info: how many control periods it has acted this episode.
KEY = "toy_steps"


class JumpyHand:
    """A toy agent: the free hand's body, whose servo targets are put straight at ``joints + action * STEP``
    (no band, no accumulated target) and which reports its own step count."""

    name = "toy"
    STEP = np.array([0.02, 0.02, 0.02, 0.06, 0.06, 0.06])

    def __init__(self, robot=None, config=None):
        self.n_substeps, self.steps = 25, 0

    def mjcf(self):
        return hand_mjcf()

    def bind(self, model):
        return hand_ids(model)

    def configure(self, dt, n_substeps):
        self.n_substeps = int(n_substeps)

    def seed(self, seed):
        pass

    def place(self, scene, tcp, angles, fingers):
        from genrob.hand_model import hand_base, hand_rotation

        h = scene.agent
        scene.data.qpos[h.qpos] = np.concatenate([hand_base(tcp, hand_rotation(angles)), angles, fingers])
        scene.data.ctrl[h.ctrl] = scene.data.qpos[h.qpos]
        self.steps = 0

    def act(self, scene, action):
        h = scene.agent
        ctrl = scene.ctrl[h.ctrl_s]
        ctrl[:6] = scene.qpos[h.qpos_s][:6] + action[:6] * self.STEP
        ctrl[6:] = finger_targets(action)
        scene.step(self.n_substeps)
        self.steps += 1
        return {KEY: self.steps}

    def ee_state(self, scene):
        h = scene.agent
        return scene.qpos[h.qpos_s], scene.qvel[h.qvel_s]

    def shape_reward(self, reward, info):
        return reward

    def start_info(self):
        return {KEY: 0}


@pytest.fixture
def toy():
    kind = registry.register(registry.EmbodimentKind("toy", "a jumpy free hand (test only)", JumpyHand))
    yield kind
    registry.unregister(kind.name)


def test_the_toy_builds_steps_and_is_the_registrys(toy):
    from genrob.embodiment import EMBODIMENTS
    from genrob.embodiment.base import Embodiment

    assert "toy" in registry.names() and "toy" in EMBODIMENTS and registry.run_suffix("toy") == "-toy"
    env = gym.make(TASK, embodiment="toy", split="test")
    other = gym.make(TASK, embodiment="toy", split="test")
    agent = env.unwrapped.embodiment
    assert isinstance(agent, JumpyHand) and isinstance(agent, Embodiment)
    assert other.unwrapped.embodiment is not agent  # one agent per env
    obs, info = env.reset(seed=0)
    assert info[KEY] == 0 and obs.shape == env.observation_space.shape
    for t in range(3):
        obs, reward, _, _, info = env.step(np.full(8, 0.5, np.float32))
    assert info[KEY] == 3 and np.isfinite(obs).all() and np.isfinite(reward)
    env.close()
    other.close()


def test_a_toy_embodiment_fine_tunes_and_evaluates_through_the_entry_points(toy, tmp_path):
    from genrob.cli import main as cli
    from genrob.rl.config import RunConfig, TrainConfig
    from genrob.rl.finetune import FinetuneConfig, finetune
    from genrob.rl.policy_env import make_policy_env
    from genrob.rl.pretrain import pretrain
    from genrob.rl.sac import SACConfig
    from rl.helpers import forty_step_pretrain

    built = make_policy_env(TASK, "hand", {"split": "test"}, embodiment="toy")  # what finetune and evaluate build
    assert isinstance(built.unwrapped.embodiment, JumpyHand)
    built.close()

    pre = forty_step_pretrain(tmp_path, TASK)
    env_cfg, run = pre.env, dataclasses.asdict(pre.run)
    base_dir, _ = pretrain(pre)
    cfg = FinetuneConfig(robot="hand", method="full", base=str(base_dir / "policy"), embodiment="toy", env=env_cfg,
                         sac=SACConfig(batch_size=16),
                         train=TrainConfig(total_steps=40, learning_starts=20, utd=1.0, buffer_size=1000,
                                           random_warmup=False),
                         run=RunConfig(**run))
    run_dir, result = finetune(cfg)
    assert run_dir.name.split("__")[1] == "hand-toy"  # its own rows in tables: the run label's suffix
    info = json.loads((run_dir / "policy" / "genrob_adapter.json").read_text())
    assert info["embodiment"] == "toy"

    out = tmp_path / "eval.json"
    assert cli(["evaluate", "--base", str(base_dir / "policy"), "--adapter", str(run_dir / "policy"),
                "--episodes", "2", "--num-envs", "1", "--env-kwargs", '{"split": "test", "max_episode_steps": 10}',
                "--out", str(out)]) == 0
    evaluated = json.loads(out.read_text())[str(run_dir / "policy")]
    assert evaluated["per_episode"] == result["per_episode"]  # evaluated on the toy, as it was trained


def test_the_old_spelling_hand_still_builds_the_free_hand_and_warns():
    with pytest.warns(DeprecationWarning, match="'hand' is deprecated; use 'kinematic'"):
        env = gym.make(TASK, embodiment="hand", split="test")
    assert env.unwrapped.embodiment.name == "kinematic"
    env.close()
