"""A tiny task SAC must solve in a few hundred steps: match the action to the observation.

obs = s ~ U(-1, 1)^2 (fresh every step), reward = -mean((a - s)^2), 8 steps per episode, ``success`` when the
episode's mean reward beats -0.1. Random actions score about -0.67 per step; the optimum is 0.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

TINY_ID = "genrob-test/Tiny-v0"
EPISODE = 8


class TinyEnv(gym.Env):
    observation_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)

    def __init__(self, split: str = "train"):
        self.split = split

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._t, self._sum = 0, 0.0
        self._s = self.np_random.uniform(-1, 1, 2).astype(np.float32)
        return self._s.copy(), {"success": False}

    def step(self, action):
        reward = -float(np.mean((np.asarray(action) - self._s) ** 2))
        self._t += 1
        self._sum += reward
        self._s = self.np_random.uniform(-1, 1, 2).astype(np.float32)
        done = self._t >= EPISODE
        return self._s.copy(), reward, False, done, {"success": done and self._sum / self._t > -0.1}


def register() -> str:
    if TINY_ID not in gym.registry:
        gym.register(id=TINY_ID, entry_point=TinyEnv)
    return TINY_ID
