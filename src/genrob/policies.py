"""Policies by name for rendering and evaluation: ``scripted``, ``random``, or a checkpoint path.

A policy here is ``policy(env, obs) -> action``; it may keep per-episode state and exposes ``reset()``.
Checkpoint loading is delegated to :func:`genrob.rl.checkpoint.load_policy` (imported lazily: it needs torch).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Protocol

import numpy as np


class Policy(Protocol):
    def reset(self) -> None: ...

    def __call__(self, env, obs: np.ndarray) -> np.ndarray: ...


class ScriptedPolicy:
    def __init__(self) -> None:
        from genrob.tasks.expert import DrawerExpert

        self.expert = DrawerExpert()

    def reset(self) -> None:
        self.expert.reset()

    def __call__(self, env, obs):
        return self.expert.act(env)


class RandomPolicy:
    def __init__(self, seed: int = 0) -> None:
        self.rng = np.random.default_rng(seed)

    def reset(self) -> None:
        pass

    def __call__(self, env, obs):
        return self.rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32)


class CallablePolicy:
    """Wraps a stateless ``obs -> action`` function (e.g. a trained actor's deterministic action)."""

    def __init__(self, fn: Callable[[np.ndarray], np.ndarray]) -> None:
        self.fn = fn

    def reset(self) -> None:
        pass

    def __call__(self, env, obs):
        return np.asarray(self.fn(obs), dtype=np.float32)


def make_policy(name: str, seed: int = 0) -> Policy:
    if name == "scripted":
        return ScriptedPolicy()
    if name == "random":
        return RandomPolicy(seed)
    path = Path(name)
    if not path.exists():
        raise ValueError(f"unknown policy {name!r}: expected 'scripted', 'random' or a checkpoint path")
    try:
        from genrob.rl.checkpoint import load_policy
    except ImportError as err:
        raise ValueError(f"cannot load checkpoint {name!r}: the learning module is unavailable ({err})") from err
    return CallablePolicy(load_policy(path))
