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
