"""The fast recipe's first minutes move training success off zero (slow: 50k env steps, ~5 min on 2 cores).

The recipe is docs/results.md §1's fast one, the shipped base's plus batch 512 (its timing runs add two learner
threads, which change only the floating-point sums, so this test keeps one and stays safe on a busy machine):
``genrob pretrain --sac.gamma 0.95 --env.num-envs 8 --net.critic-layer-norm --sac.batch-size 512
--run.checkpoint-every 25000 --train.seed 0``. Evaluations do not touch the training RNG streams, sync and async
envs step alike, and the checkpoint at 25k re-seeds the envs here as it did there, so these 50k steps are the
first 50k of that timing run (`docs/results/base-recipe/layernorm_b512__s0__idle_timing_hand/`): 0 % of training
episodes up to 25k, 24 % in the 25k-30k window, 21-48 % after. Batch 256 (the shipped base's recipe) is not the
recipe here because on the current machines its seed 0 opens no drawer before ~110k steps. Not a timing test: it
counts environment steps, not seconds.
"""

from __future__ import annotations

import json

import pytest

from genrob.nn.networks import NetConfig
from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
from genrob.rl.pretrain import PretrainConfig, pretrain
from genrob.rl.sac import SACConfig


@pytest.mark.slow
def test_fast_recipe_moves_success_off_zero_within_50k_steps(tmp_path):
    cfg = PretrainConfig(
        env=EnvConfig(num_envs=8),
        net=NetConfig(critic_layer_norm=True),
        sac=SACConfig(gamma=0.95, batch_size=512),
        train=TrainConfig(total_steps=50_000, seed=0, buffer_size=100_000),
        run=RunConfig(runs_dir=str(tmp_path), log_every=5_000, eval_every=0, checkpoint_every=25_000,
                      final_eval_episodes=5, progress=False, tensorboard=False),
    )
    run_dir, _ = pretrain(cfg)
    rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    success = [r["charts/success_rate"] for r in rows if "charts/success_rate" in r]
    assert success and success[0] == 0.0  # random warm-up opens nothing
    assert max(success) > 0.0, success
