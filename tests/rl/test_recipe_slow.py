"""The base recipe's first minutes move training success off zero (slow: ~40k env steps, minutes on 2 cores).

The recipe is the background run of docs/results.md §1 (shipped recipe + per-episode geometry randomisation):
``genrob pretrain --sac.gamma 0.95 --env.num-envs 8 --env.env-kwargs '{"geometry_jitter": 1.0}' --train.seed 0``.
Evaluation and checkpoints do not touch the training RNG streams, so these 40k steps are that run's first 40k.
Not a timing test: it counts environment steps, not seconds.
"""

from __future__ import annotations

import json

import pytest

from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
from genrob.rl.pretrain import PretrainConfig, pretrain
from genrob.rl.sac import SACConfig


@pytest.mark.slow
def test_recipe_moves_success_off_zero_within_40k_steps(tmp_path):
    cfg = PretrainConfig(
        env=EnvConfig(num_envs=8, env_kwargs=json.dumps({"geometry_jitter": 1.0})),
        sac=SACConfig(gamma=0.95),
        train=TrainConfig(total_steps=40_000, seed=0, buffer_size=40_000),
        run=RunConfig(runs_dir=str(tmp_path), log_every=5_000, eval_every=0, checkpoint_every=0,
                      final_eval_episodes=5, progress=False, tensorboard=False),
    )
    run_dir, _ = pretrain(cfg)
    rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    success = [r["charts/success_rate"] for r in rows if "charts/success_rate" in r]
    assert success and success[0] == 0.0  # random warm-up opens nothing
    assert max(success) > 0.0, success
