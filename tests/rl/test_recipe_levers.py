"""The recipe's levers through ``finetune`` on the tiny task: the prior buffer and "do no harm" early stopping
resume exactly, selection can pick the base, the critic warm-up holds the actor still while the prior data is
mixed in.

The tiny task takes no cabinets, so these tests let it stand in for the drawer task (``cabinet_sets.DRAWER_TASK``)
and build the validation env from its ``cabinet_seeds`` kwarg through a factory; the drawer's own cabinets are
checked in tests/rl/test_cabinet_sets.py and tests/rl/test_recipe_drawer.py.
"""

from __future__ import annotations

import dataclasses
import json

import pytest
import torch
from safetensors.torch import load_file

from genrob.nn import adapters
from genrob.rl import cabinet_sets
from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
from genrob.rl.finetune import FinetuneConfig, finetune
from genrob.rl.policy import load_policy
from genrob.rl.pretrain import pretrain
from genrob.rl.recipe import RecipeConfig
from genrob.rl.sac import SACConfig

from .helpers import tiny_config
from .tiny_env import TINY_ID, TinyEnv


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    run_dir, _ = pretrain(tiny_config(tmp_path_factory.mktemp("pre"), total_steps=200))
    return run_dir / "policy"


@pytest.fixture(autouse=True)
def tiny_takes_cabinets(monkeypatch):
    monkeypatch.setattr(cabinet_sets, "DRAWER_TASK", TINY_ID)


class _NeverSucceeds(TinyEnv):
    def step(self, action):
        obs, r, term, trunc, info = super().step(action)
        return obs, r, term, trunc, {**info, "success": False}


def _factory(calls: list, validation_env=TinyEnv):
    def factory(**kwargs):
        calls.append(dict(kwargs))
        seeds = kwargs.pop("cabinet_seeds", None)
        return (validation_env if seeds is not None else TinyEnv)(**kwargs)

    return factory


def _ft(base, runs_dir, method="lora", total=300, recipe=None, sac=None, **run):
    run_cfg = dict(runs_dir=str(runs_dir), log_every=100, eval_every=0, checkpoint_every=0, final_eval_episodes=4,
                   progress=False, tensorboard=False)
    run_cfg.update(run)
    return FinetuneConfig(robot="hand", method=method, base=str(base),
                          adapter=adapters.AdapterConfig(rank=2, alpha=2, bottleneck=4),
                          env=EnvConfig(task=TINY_ID, num_envs=2, eval_num_envs=2, eval_env_kwargs='{"split": "test"}'),
                          sac=SACConfig(batch_size=32, gamma=0.5, **(sac or {})),
                          train=TrainConfig(total_steps=total, learning_starts=32, utd=1.0, buffer_size=5000,
                                            random_warmup=False),
                          recipe=recipe or RecipeConfig(), run=RunConfig(**run_cfg))


LEVERS = RecipeConfig(prior_steps=51, prior_share=0.5, early_stopping=True, validation_cabinets=3,
                      validation_every=100, validation_episodes=4)


def _eval(run_dir) -> dict:
    out = json.loads((run_dir / "eval.json").read_text())
    out.pop("wall_clock_s")
    return out


def test_prior_buffer_and_early_stopping_resume_exactly(base, tmp_path):
    sac = {"anchor_weight": 1.0, "anchor_decay": 50, "anchor_floor": 0.25, "actor_delay": 20}
    full_dir, full = finetune(_ft(base, tmp_path / "full", recipe=LEVERS, sac=sac, checkpoint_every=100),
                              factory=_factory([]))
    cfg = _ft(base, tmp_path / "cut", recipe=LEVERS, sac=sac, checkpoint_every=100)
    killed = dataclasses.replace(cfg, run=dataclasses.replace(cfg.run, stop_after=250))
    assert finetune(killed, factory=_factory([]))[1] is None
    cut_dir, resumed = finetune(cfg, factory=_factory([]))
    assert resumed == full
    for name in ("policy", "policy_last"):
        assert (full_dir / name / "adapter_model.safetensors").read_bytes() == \
            (cut_dir / name / "adapter_model.safetensors").read_bytes()
    assert _eval(full_dir) == _eval(cut_dir)
    selection = _eval(full_dir)["selection"]
    assert [h["step"] for h in selection["history"]] == [0, 100, 200, 300]
    assert selection["validation_cabinet_seeds"] == [20000, 20001, 20002]
    assert _eval(full_dir)["prior"] == {"transitions": 51, "share": 0.5, "source": "base"}
    # the prior buffer is in every checkpoint, the same rows in both runs, and never grew past its 51
    ckpts = sorted((full_dir / "checkpoints").glob("step_*"))
    prior = [load_file(c / "prior.safetensors") for c in ckpts]
    assert all(p["obs"].shape[0] == 51 for p in prior)
    assert torch.equal(prior[0]["obs"], prior[-1]["obs"])
    assert torch.equal(load_file(cut_dir / "checkpoints" / ckpts[-1].name / "prior.safetensors")["obs"],
                       prior[-1]["obs"])


def test_validation_envs_never_get_the_test_cabinets(base, tmp_path):
    calls = []
    finetune(_ft(base, tmp_path, total=100, recipe=LEVERS), factory=_factory(calls))
    validation = [c for c in calls if "cabinet_seeds" in c]
    assert validation and all(c == {"cabinet_seeds": [20000, 20001, 20002]} for c in validation)
    assert [c for c in calls if c.get("split") == "test"]  # the final evaluation still runs on the test split


def test_selection_can_pick_the_base_and_then_the_runs_policy_is_the_base(base, tmp_path):
    run_dir, _ = finetune(_ft(base, tmp_path, recipe=LEVERS), factory=_factory([], _NeverSucceeds))
    selection = _eval(run_dir)["selection"]
    assert selection["selected_step"] == 0 and selection["selected_base"]
    assert [h["success_rate"] for h in selection["history"]] == [0.0] * 4  # ties all along: the base keeps them
    obs = torch.randn(64, 2)
    plain = load_policy(base).actor.act(obs, deterministic=True)
    chosen = load_policy(base, adapter=run_dir / "policy").actor.act(obs, deterministic=True)
    last = load_policy(base, adapter=run_dir / "policy_last").actor.act(obs, deterministic=True)
    assert torch.equal(chosen, plain)
    assert not torch.allclose(last, plain)  # it did train; early stopping threw that away
    rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    assert rows[0]["step"] == 0 and rows[0]["val/success_rate"] == 0.0


def test_critic_warm_up_with_the_prior_buffer_trains_the_critic_and_leaves_the_actor(base, tmp_path, monkeypatch):
    from genrob.rl import trainer as trainer_module

    batches = []

    def mixed(online, prior, batch_size, share, mark=False):
        batches.append((len(prior), batch_size, share))
        assert not mark  # no BC term, no prior mask
        return original(online, prior, batch_size, share, mark)

    original = trainer_module.mixed_batch
    monkeypatch.setattr(trainer_module, "mixed_batch", mixed)
    recipe = RecipeConfig(prior_steps=40, prior_share=0.5)
    run_dir, _ = finetune(_ft(base, tmp_path, method="full", total=200, recipe=recipe,
                              sac={"actor_delay": 10_000}), factory=_factory([]))
    tuned = load_file(run_dir / "policy" / "adapter_model.safetensors")
    start = load_file(base / "model.safetensors")
    actor = [k for k in start if k.startswith("actor.")]
    critic = [k for k in start if k.startswith("critic.")]
    assert actor and critic and set(actor + critic) <= set(tuned)
    assert all(torch.equal(tuned[k], start[k]) for k in actor)
    assert not all(torch.equal(tuned[k], start[k]) for k in critic)
    # every update's batch was mixed with the full prior buffer: (200 - 32) steps x UTD 1 = 168 updates
    assert batches == [(40, 32, 0.5)] * 168
