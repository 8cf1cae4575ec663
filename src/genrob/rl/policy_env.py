"""The one builder of the env a policy runs in: the task, through a robot's follower or as the plain hand task,
its observations aligned to the drawer's layout when the policy reads another task (cross-task), and the info
keys its adapter reads appended as extra columns.

Fine-tuning (training and evaluation envs), ``genrob evaluate``, ``genrob render``, the report's media and the
cross-robot evaluation all build through here, so a policy meets the same observations everywhere.
"""

from __future__ import annotations

import functools

import gymnasium as gym

from genrob.rl.envs import EnvFactory, InfoToObservation, make_vector_env


def default_factory(task: str, robot: str, follower_kwargs: str = "{}", alignment: str = "none",
                    embodiment: str = "kinematic") -> EnvFactory | None:
    """The env of ``embodiment`` (a name in ``genrob.embodiment.registry``; ``kinematic``: the follower for a robot,
    ``physical``: the robot simulated) for ``robot`` (``hand``: none; None, the plain hand task, for the default
    embodiment); observations aligned to the drawer's layout when ``alignment`` is 'obs' or 'obs+extra'
    (cross-task, ``genrob.tasks.alignment``)."""
    from genrob.embodiment.registry import DEFAULT, kind, make_env
    from genrob.io import json_object
    from genrob.tasks.alignment import ALIGNMENT_MODES
    from genrob.tasks.registry import resolve_task

    kwargs = json_object(follower_kwargs, "follower_kwargs")
    if alignment not in ALIGNMENT_MODES:
        raise ValueError(f"alignment must be one of {', '.join(ALIGNMENT_MODES)}, got {alignment!r}")
    embodiment = kind(embodiment).name
    if robot == "hand" and kind(embodiment).needs_robot:
        raise ValueError(f"embodiment {embodiment!r} needs a robot (--robot NAME or a spec file), not 'hand'")
    factory = None
    if robot != "hand" or embodiment != DEFAULT:
        from genrob.embodiment import FollowerConfig

        factory = functools.partial(make_env, embodiment, resolve_task(task), None if robot == "hand" else robot,
                                    FollowerConfig(**kwargs))
    if alignment == "none":
        return factory
    return functools.partial(_aligned_env, resolve_task(task), factory, alignment)


def _aligned_env(task: str, factory: EnvFactory | None, alignment: str, **env_kwargs):
    import genrob  # noqa: F401  (registers the tasks)
    from genrob.tasks.alignment import AlignedObservation

    env = factory(**env_kwargs) if factory is not None else gym.make(task, **env_kwargs)
    return AlignedObservation(env, task, alignment)


def make_policy_envs(task: str, robot: str, num_envs: int, kwargs: dict, alignment: str = "none",
                     extra_obs: tuple[str, ...] = (), follower_kwargs: str = "{}", vectorization: str = "sync",
                     embodiment: str = "kinematic"):
    """``num_envs`` copies (a vector env) of the env a policy with these settings runs in."""
    factory = default_factory(task, robot, follower_kwargs, alignment, embodiment)
    return make_vector_env(task, num_envs, kwargs, vectorization, factory, tuple(extra_obs))


def make_policy_env(task: str, robot: str, kwargs: dict, alignment: str = "none", extra_obs: tuple[str, ...] = (),
                    follower_kwargs: str = "{}", embodiment: str = "kinematic") -> gym.Env:
    """One such env (rendering: pass ``render_mode`` etc. in ``kwargs``; a robot's follower takes ``visualize``)."""
    import genrob  # noqa: F401  (registers the tasks)
    from genrob.tasks.registry import resolve_task

    factory = default_factory(task, robot, follower_kwargs, alignment, embodiment)
    env = (factory or functools.partial(gym.make, resolve_task(task)))(**kwargs)
    return InfoToObservation(env, tuple(extra_obs)) if extra_obs else env
