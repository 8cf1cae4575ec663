"""A new task needs no edit outside its own module: this test module alone defines a toy task (reach the drawer's
handle: the drawer task's scene and observation, success once the hand is within 5 cm of the handle), registers it
with ``register_task``, then makes, steps, pre-trains (a few SAC steps) and evaluates it through the normal entry
points (``gym.make``, ``resolve_task``, ``pretrain``, ``genrob evaluate``)."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

from genrob.tasks import registry
from genrob.tasks.drawer import OpenDrawerEnv

TASK = "toylab/ReachHandle-v0"
REACH = 0.05  # m: the toy's success radius around the handle


class ReachHandleEnv(OpenDrawerEnv):
    """The drawer task whose success is reaching the handle (``handle_distance`` <= 5 cm)."""

    def evaluate(self):
        info = super().evaluate()
        info["success"] = bool(info["handle_distance"] <= REACH)
        return info


@pytest.fixture
def toy():
    yield registry.register_task(TASK, ReachHandleEnv)
    registry.unregister_task(TASK)


def test_the_toy_task_is_made_resolved_and_stepped(toy):
    assert registry.resolve_task("ReachHandle-v0") == registry.resolve_task("reachhandle") == TASK
    assert TASK in registry.task_ids() and TASK not in registry.TASKS
    env = gym.make(TASK, split="test")
    assert isinstance(env.unwrapped, ReachHandleEnv)
    obs, info = env.reset(seed=0)
    assert info["handle_distance"] > REACH and not info["success"]
    obs, reward, _, _, info = env.step(np.zeros(8, np.float32))
    assert np.isfinite(obs).all() and np.isfinite(reward) and info["object_id"].startswith("cab-")
    env.close()


def test_the_toy_task_pretrains_and_evaluates_through_the_entry_points(toy, tmp_path):
    from genrob.cli import main as cli
    from genrob.rl.pretrain import pretrain
    from rl.helpers import forty_step_pretrain

    base_dir, result = pretrain(forty_step_pretrain(tmp_path, "reachhandle"))
    assert base_dir.name.startswith("ReachHandle-v0__hand__sac")
    assert json.loads((base_dir / "policy" / "config.json").read_text())["task"] == TASK

    out = tmp_path / "eval.json"
    assert cli(["evaluate", "--base", str(base_dir / "policy"), "--episodes", "2", "--num-envs", "1",
                "--env-kwargs", '{"split": "test", "max_episode_steps": 10}', "--out", str(out)]) == 0
    evaluated = json.loads(out.read_text())["base"]
    assert evaluated["per_episode"] == result["per_episode"]  # the toy task, as the run's own final evaluation


def test_a_taken_id_and_a_malformed_id_are_clear_errors(toy):
    with pytest.raises(ValueError, match="registered already"):
        registry.register_task(TASK, OpenDrawerEnv)
    with pytest.raises(ValueError, match="registered already"):
        registry.register_task("genrob/OpenDrawer-v0", ReachHandleEnv)
    assert registry.register_task(TASK, ReachHandleEnv) == TASK  # the same pair again: a no-op
    with pytest.raises(ValueError, match="must look like 'namespace/Name-vN'"):
        registry.register_task("ReachHandle", ReachHandleEnv)


def test_unregistering_removes_it_from_gymnasium_and_the_resolver():
    registry.register_task(TASK, ReachHandleEnv)
    registry.unregister_task(TASK)
    assert TASK not in gym.registry
    with pytest.raises(ValueError, match="unknown task 'reachhandle'"):
        registry.resolve_task("reachhandle")
    registry.unregister_task("genrob/OpenDrawer-v0")  # a built-in task stays
    assert "genrob/OpenDrawer-v0" in gym.registry
