"""The base recipe's first minutes move training success off zero (slow: 100k env steps, ~15 min on 2 cores).

The recipe is the shipped base's (docs/results.md §1: the previous recipe plus critic LayerNorm):
``genrob pretrain --sac.gamma 0.95 --env.num-envs 8 --net.critic-layer-norm --run.checkpoint-every 50000
--train.seed 0``. Evaluations do not touch the training RNG streams, and the checkpoint at 50k re-seeds the envs
here as it did there, so these 100k steps are that run's first 100k: 0 % of training episodes up to 95k, 44 % in
the 95k–100k window. Not a timing test: it counts environment steps, not seconds.
"""

from __future__ import annotations

import json

import pytest

from genrob.nn.networks import NetConfig
from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
from genrob.rl.pretrain import PretrainConfig, pretrain
from genrob.rl.sac import SACConfig


@pytest.mark.slow
def test_recipe_moves_success_off_zero_within_100k_steps(tmp_path):
    cfg = PretrainConfig(
        env=EnvConfig(num_envs=8),
        net=NetConfig(critic_layer_norm=True),
        sac=SACConfig(gamma=0.95),
        train=TrainConfig(total_steps=100_000, seed=0, buffer_size=100_000),
        run=RunConfig(runs_dir=str(tmp_path), log_every=5_000, eval_every=0, checkpoint_every=50_000,
                      final_eval_episodes=5, progress=False, tensorboard=False),
    )
    run_dir, _ = pretrain(cfg)
    rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    success = [r["charts/success_rate"] for r in rows if "charts/success_rate" in r]
    assert success and success[0] == 0.0  # random warm-up opens nothing
    assert max(success) > 0.0, success
