"""Parity with standard SAC on Gymnasium's Pendulum-v1: mean return >= -250 within 20k steps (minutes: slow)."""

from __future__ import annotations

import pytest

from genrob.nn.networks import NetConfig
from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
from genrob.rl.pretrain import PretrainConfig, pretrain
from genrob.rl.sac import SACConfig


@pytest.mark.slow
@pytest.mark.parametrize("actor_update_interval", [1, 2])
def test_pendulum_parity(tmp_path, actor_update_interval):
    cfg = PretrainConfig(
        env=EnvConfig(task="Pendulum-v1", num_envs=4, eval_num_envs=5),
        net=NetConfig(hidden=(256, 256)),  # bf16 body + fp32 heads: the levers must not change learning
        sac=SACConfig(actor_update_interval=actor_update_interval),
        train=TrainConfig(total_steps=20_000, learning_starts=2_000, utd=1.0, seed=1),
        run=RunConfig(runs_dir=str(tmp_path), eval_every=0, checkpoint_every=10_000, final_eval_episodes=20,
                      progress=False, tensorboard=False),
    )
    _, result = pretrain(cfg)
    assert result["episode_reward"] >= -250, result
