"""Small configurations shared by the rl tests (tiny networks, tiny budgets)."""

from __future__ import annotations

from genrob.nn.networks import NetConfig
from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
from genrob.rl.pretrain import PretrainConfig
from genrob.rl.sac import SACConfig

from .tiny_env import register


def tiny_config(runs_dir, total_steps: int = 400, **run_overrides) -> PretrainConfig:
    task = register()
    run = dict(runs_dir=str(runs_dir), log_every=100, eval_every=0, checkpoint_every=0, final_eval_episodes=8,
               progress=False, tensorboard=False)
    run.update(run_overrides)
    return PretrainConfig(
        env=EnvConfig(task=task, num_envs=2, eval_num_envs=2),
        net=NetConfig(hidden=(32, 32)),
        sac=SACConfig(gamma=0.5, batch_size=64, actor_lr=1e-3, critic_lr=1e-3, alpha_lr=1e-3),
        train=TrainConfig(total_steps=total_steps, learning_starts=64, utd=1.0, buffer_size=10_000, seed=0),
        run=RunConfig(**run),
    )


def forty_step_pretrain(runs_dir, task: str, env_kwargs: str = '{"max_episode_steps": 10}',
                        eval_env_kwargs: str = '{"split": "test", "max_episode_steps": 10}') -> PretrainConfig:
    """A 40-step pre-training of ``task`` (one env, 16x16 networks, 2 final evaluation episodes): what the tests
    of a newly registered task or embodiment run through the real entry points."""
    env = EnvConfig(task=task, num_envs=1, eval_num_envs=1, env_kwargs=env_kwargs, eval_env_kwargs=eval_env_kwargs)
    run = RunConfig(runs_dir=str(runs_dir), log_every=100, eval_every=0, checkpoint_every=0, final_eval_episodes=2,
                    progress=False, tensorboard=False)
    train = TrainConfig(total_steps=40, learning_starts=20, utd=1.0, buffer_size=1000, seed=0)
    return PretrainConfig(env=env, net=NetConfig(hidden=(16, 16)), train=train, sac=SACConfig(batch_size=16), run=run)
