"""Policies by name for rendering and evaluation: ``scripted``, ``random``, or a checkpoint path.

A policy here is ``policy(env, obs) -> action``; it may keep per-episode state and exposes ``reset()``.
Checkpoint loading is delegated to :func:`genrob.rl.policy.resolve_policy` (imported lazily: it needs torch).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Protocol

import numpy as np


class Policy(Protocol):
    def reset(self) -> None: ...

    def __call__(self, env, obs: np.ndarray) -> np.ndarray: ...


#: Scripted expert per task env class: class name -> (module, expert class). Looked up along the env's MRO, so a
#: subclass of a task gets its parent's expert; imported lazily (the experts import their tasks).
EXPERTS: dict[str, tuple[str, str]] = {
    "OpenDrawerEnv": ("genrob.tasks.expert", "DrawerExpert"),
    "OpenDoorEnv": ("genrob.tasks.door_expert", "DoorExpert"),
    "PushChairEnv": ("genrob.tasks.chair_expert", "ChairExpert"),
}


def expert_for(env, **kwargs):
    """A fresh scripted expert for ``env``'s task (wrappers are looked through); a clear error if none exists.

    ``kwargs`` go to the expert, e.g. ``gain`` (the fraction of the remaining joint error servoed per step: lower
    is slower)."""
    import importlib

    base = getattr(env, "unwrapped", env)
    for cls in type(base).__mro__:
        if cls.__name__ in EXPERTS:
            module, name = EXPERTS[cls.__name__]
            return getattr(importlib.import_module(module), name)(**kwargs)
    raise ValueError(f"no scripted expert for {type(base).__name__}; experts exist for {sorted(EXPERTS)}")


class ScriptedPolicy:
    """The task's scripted expert, chosen on the first call from the env it is given (drawer, door or chair).

    The expert is re-chosen when the policy is used on a different task's env.
    """

    def __init__(self, **expert_kwargs) -> None:
        """``expert_kwargs`` go to the expert (e.g. ``gain``)."""
        self.expert = None
        self._for: type | None = None
        self.expert_kwargs = expert_kwargs

    def reset(self) -> None:
        if self.expert is not None:
            self.expert.reset()

    def __call__(self, env, obs):
        kind = type(getattr(env, "unwrapped", env))
        if self.expert is None or kind is not self._for:
            self.expert, self._for = expert_for(env, **self.expert_kwargs), kind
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
    if not path.exists() and not name.startswith("shipped"):
        raise ValueError(f"unknown policy {name!r}: expected 'scripted', 'random', 'shipped' or a checkpoint path")
    try:
        from genrob.rl.policy import as_action_fn, policy_obs_dim, resolve_policy
    except ImportError as err:
        raise ValueError(f"cannot load checkpoint {name!r}: the learning module is unavailable ({err})") from err
    loaded = resolve_policy(name)
    return CallablePolicy(as_action_fn(loaded, policy_obs_dim(loaded)))
