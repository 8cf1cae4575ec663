"""Vector environments for training and evaluation.

Both use Gymnasium's SAME_STEP autoreset: a step that ends an episode returns the *next* episode's first
observation and puts the true last observation and info under ``info["final_obs"]`` / ``info["final_info"]``.
That keeps one transition per env per step, which is what a replay buffer wants (NEXT_STEP mode inserts a dummy
reset step).
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import gymnasium as gym
from gymnasium.vector import AutoresetMode

#: Builds one env from keyword arguments; the follower (genrob.embodiment) plugs in here for fine-tuning.
EnvFactory = Callable[..., gym.Env]


def make_vector_env(task: str, num_envs: int, kwargs: dict, vectorization: str = "sync",
                    factory: EnvFactory | None = None) -> gym.vector.VectorEnv:
    """``num_envs`` copies of ``task`` (via ``gymnasium.make_vec``) or of ``factory(**kwargs)``."""
    import genrob  # noqa: F401  (registers genrob tasks)

    if factory is None:
        from genrob.tasks.registry import resolve_task

        try:
            task_id = resolve_task(task)
        except ValueError:
            task_id = task  # any registered Gymnasium id, e.g. Pendulum-v1
        if task_id not in gym.registry:
            raise ValueError(f"unknown task {task!r}: not a registered Gymnasium environment")
        return gym.make_vec(task_id, num_envs=num_envs, vectorization_mode=vectorization,
                            vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP}, **kwargs)
    fns = [functools.partial(factory, **kwargs) for _ in range(num_envs)]
    cls = gym.vector.AsyncVectorEnv if vectorization == "async" else gym.vector.SyncVectorEnv
    return cls(fns, autoreset_mode=AutoresetMode.SAME_STEP)


def task_short_name(task: str) -> str:
    """``genrob/OpenDrawer-v0`` -> ``OpenDrawer-v0`` (the run-folder prefix)."""
    return task.split("/")[-1]
