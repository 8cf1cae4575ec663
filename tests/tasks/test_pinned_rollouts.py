"""Pinned fixed-seed rollouts of every hand task: the task-hook refactor (issue 16 item 2) and the embodiment seam
(issue 12 §2) must leave the hand's episodes bit-for-bit unchanged.

Each case resets with a fixed seed, runs a fixed action sequence (half random actions from a seeded generator, half
the scripted expert, so contacts and grasps are exercised) and hashes every observation's bytes and every reward's
and success flag's repr. The hashes were recorded on the code before the refactor (commit 3764e6e).
"""

from __future__ import annotations

import hashlib

import gymnasium as gym
import numpy as np
import pytest

from genrob.policies import ScriptedPolicy
from genrob.tasks.registry import register_all

register_all()

PINNED = {
    ("genrob/OpenDrawer-v0", True): "14a4dc12baf55795d706e05516210fb17632356db2fef25e51c85f50aa6bf29b",
    ("genrob/OpenDrawer-v0", False): "369a46d65ba947d7c80e2a3c16f67756580424659a06c8eaa810026c072023e1",
    ("genrob/OpenDoor-v0", True): "ea1a0afe8004eda381ba474b57e194f1c252ba9547bdea2854646cf3d23625a3",
    ("genrob/PushChair-v0", True): "a80a1f31e8151e960f00096dfc345542056613d5f60253dd1070b675ca8ba91e",
}


def rollout_digest(task: str, randomize: bool, seed: int = 7, steps: int = 60) -> str:
    env = gym.make(task, randomize=randomize, terminate_on_success=False)
    expert = ScriptedPolicy()
    rng = np.random.default_rng(123)
    h = hashlib.sha256()
    obs, info = env.reset(seed=seed)
    expert.reset()
    h.update(np.asarray(obs, np.float32).tobytes())
    h.update(repr(info["handle_distance"]).encode())
    for t in range(steps):
        a = rng.uniform(-1, 1, 8).astype(np.float32) if t < 15 else expert(env, obs)
        obs, reward, terminated, truncated, info = env.step(a)
        h.update(np.asarray(obs, np.float32).tobytes())
        h.update(repr((float(reward), bool(info["success"]), int(info["stage"]))).encode())
    env.close()
    return h.hexdigest()


@pytest.mark.parametrize("task,randomize", list(PINNED))
def test_rollout_matches_the_pinned_digest(task, randomize):
    assert rollout_digest(task, randomize) == PINNED[(task, randomize)]
