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


class InfoToObservation(gym.Wrapper):
    """Append scalar ``info`` entries to the observation: ``[obs, info[k] for k in keys]``.

    This is how a task supplies the gated adapter's extra inputs, e.g. ``handle_distance`` (the hand-to-part
    distance d of paper §III-E): the policy input becomes ``[base_obs, extra_obs]``.
    """

    def __init__(self, env: gym.Env, keys: tuple[str, ...]):
        super().__init__(env)
        import numpy as np

        self.keys = tuple(keys)
        low = np.concatenate([env.observation_space.low, np.full(len(keys), -np.inf)]).astype(np.float32)
        high = np.concatenate([env.observation_space.high, np.full(len(keys), np.inf)]).astype(np.float32)
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)

    def _extend(self, obs, info):
        import numpy as np

        missing = [k for k in self.keys if k not in info]
        if missing:
            raise KeyError(f"env info lacks {missing} (needed as extra observation columns)")
        return np.concatenate([obs, np.asarray([float(info[k]) for k in self.keys], dtype=np.float32)])

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return self._extend(obs, info), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._extend(obs, info), reward, terminated, truncated, info


def make_vector_env(task: str, num_envs: int, kwargs: dict, vectorization: str = "sync",
                    factory: EnvFactory | None = None, extra_obs: tuple[str, ...] = ()) -> gym.vector.VectorEnv:
    """``num_envs`` copies of ``task`` (via ``gymnasium.make_vec``) or of ``factory(**kwargs)``.

    ``extra_obs``: info keys appended to each observation (see :class:`InfoToObservation`).
    """
    wrappers = [functools.partial(InfoToObservation, keys=tuple(extra_obs))] if extra_obs else None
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
                            vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP}, wrappers=wrappers, **kwargs)
    fns = [functools.partial(_build, factory, kwargs, tuple(extra_obs)) for _ in range(num_envs)]
    cls = gym.vector.AsyncVectorEnv if vectorization == "async" else gym.vector.SyncVectorEnv
    return cls(fns, autoreset_mode=AutoresetMode.SAME_STEP)


def _build(factory: EnvFactory, kwargs: dict, extra_obs: tuple[str, ...]) -> gym.Env:
    env = factory(**kwargs)
    return InfoToObservation(env, extra_obs) if extra_obs else env


def canonical_task(task: str) -> str:
    """A genrob task's full id for any of its names (``drawer`` -> ``genrob/OpenDrawer-v0``); any other Gymnasium id
    (e.g. ``Pendulum-v1``) as given. What a base records as its task."""
    from genrob.tasks.registry import resolve_task

    try:
        return resolve_task(task)
    except ValueError:
        return task  # any other Gymnasium id


def task_short_name(task: str) -> str:
    """``genrob/OpenDrawer-v0`` (or its alias ``drawer``) -> ``OpenDrawer-v0`` (the run-folder prefix)."""
    from genrob.tasks.registry import resolve_task

    try:
        task = resolve_task(task)
    except ValueError:
        pass  # any other Gymnasium id, e.g. Pendulum-v1
    return task.split("/")[-1]
