"""Behaviour cloning of the actor on the prior buffer (genrob.rl.demo_clone) and its place in the trainer."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import torch
from torch import nn

from genrob.nn import adapters
from genrob.rl.buffer import ReplayBuffer
from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
from genrob.rl.demo_clone import clone_actor, clone_loss
from genrob.rl.finetune import FinetuneConfig, finetune
from genrob.rl.policy import load_policy
from genrob.rl.pretrain import pretrain
from genrob.rl.prior import PriorPlan
from genrob.rl.recipe import RecipeConfig, prior_plan
from genrob.rl.sac import SACConfig

from .helpers import tiny_config
from .tiny_env import TINY_ID, TinyEnv


class _FixedMean(nn.Module):
    """An actor whose mean is one trainable vector (whatever the observation), with a frozen twin."""

    def __init__(self, mean, scale, bias):
        super().__init__()
        self.mean = nn.Parameter(torch.tensor(mean, dtype=torch.float32))
        self.frozen = nn.Parameter(torch.tensor(3.0), requires_grad=False)
        self.register_buffer("action_scale", torch.tensor(scale, dtype=torch.float32))
        self.register_buffer("action_bias", torch.tensor(bias, dtype=torch.float32))

    def forward(self, obs):
        mean = self.mean.expand(obs.shape[0], -1)
        return mean, torch.zeros_like(mean)


def _buffer(actions, obs_dim=3, seed=0) -> ReplayBuffer:
    actions = np.asarray(actions, dtype=np.float32)
    n = len(actions)
    buf = ReplayBuffer(n, obs_dim, actions.shape[1], seed=seed)
    buf.add(np.zeros((n, obs_dim), np.float32), actions, np.zeros(n, np.float32),
            np.zeros((n, obs_dim), np.float32), np.zeros(n, np.float32))
    return buf


def test_the_clone_loss_is_the_squared_distance_in_the_squashed_range():
    # tanh(atanh(0.5)) = 0.5 in both dimensions; scale (2, 1), bias (0, 1)
    actor = _FixedMean([math.atanh(0.5), math.atanh(0.5)], [2.0, 1.0], [0.0, 1.0])
    obs = torch.zeros(2, 3)
    # row 1: (1, 1.5) maps to (0.5, 0.5): no error; row 2: (-2, 1) maps to (-1, 0): 1.5^2 + 0.5^2 = 2.5
    act = torch.tensor([[1.0, 1.5], [-2.0, 1.0]])
    assert clone_loss(actor, obs, act).item() == pytest.approx((0.0 + 2.5) / 2, abs=1e-6)
    # an action outside the range is clamped to its edge: (8, 1) maps to (1, 0): 0.5^2 + 0.5^2
    assert clone_loss(actor, obs[:1], torch.tensor([[8.0, 1.0]])).item() == pytest.approx(0.5, abs=1e-6)
    # and below it to the other edge: (-8, -5) maps to (-1, -1): 1.5^2 + 1.5^2
    assert clone_loss(actor, obs[:1], torch.tensor([[-8.0, -5.0]])).item() == pytest.approx(4.5, abs=1e-6)


def test_cloning_moves_the_trainable_weights_to_the_demonstrated_action_and_no_others():
    actor = _FixedMean([0.0, 0.0], [2.0, 1.0], [0.0, 1.0])
    buf = _buffer([[1.0, 1.5]] * 16)  # (0.5, 0.5) in the squashed range
    result = clone_actor(actor, buf, updates=600, lr=0.05, batch_size=8)
    assert result.updates == 600
    assert result.first_loss == pytest.approx(0.5, abs=1e-6)  # tanh(0) = 0 against 0.5 twice
    assert result.last_loss < 1e-4
    assert torch.allclose(torch.tanh(actor.mean), torch.tensor([0.5, 0.5]), atol=1e-2)
    assert actor.frozen.item() == 3.0


def test_cloning_draws_its_batches_from_the_buffers_own_seeded_sampler():
    a = _FixedMean([0.0, 0.0], [1.0, 1.0], [0.0, 0.0])
    b = _FixedMean([0.0, 0.0], [1.0, 1.0], [0.0, 0.0])
    rows = np.random.default_rng(0).uniform(-1, 1, size=(50, 2))
    clone_actor(a, _buffer(rows, seed=4), updates=5, lr=0.1, batch_size=4)
    clone_actor(b, _buffer(rows, seed=4), updates=5, lr=0.1, batch_size=4)
    assert torch.equal(a.mean, b.mean)


@pytest.mark.parametrize("kwargs, match", [
    ({"updates": 0}, "updates must be >= 1"), ({"lr": 0.0}, "learning rate must be > 0"),
])
def test_cloning_refuses_a_plan_outside_its_range(kwargs, match):
    actor = _FixedMean([0.0], [1.0], [0.0])
    args = {"updates": 1, "lr": 1e-3, "batch_size": 2, **kwargs}
    with pytest.raises(ValueError, match=match):
        clone_actor(actor, _buffer([[0.5]]), **args)


def test_cloning_refuses_an_empty_buffer_and_an_actor_with_nothing_to_train():
    actor = _FixedMean([0.0], [1.0], [0.0])
    with pytest.raises(ValueError, match="empty prior buffer"):
        clone_actor(actor, ReplayBuffer(4, 3, 1), 1, 1e-3, 2)
    actor.mean.requires_grad_(False)
    with pytest.raises(ValueError, match="no trainable weights"):
        clone_actor(actor, _buffer([[0.5]]), 1, 1e-3, 2)


def test_the_recipe_hands_its_clone_settings_to_the_plan_and_needs_a_prior_buffer():
    plan = prior_plan(RecipeConfig(prior_steps=10, prior_source="expert", clone_updates=7, clone_lr=0.01))
    assert plan == PriorPlan(10, 0.5, "expert", 7, 0.01)
    assert prior_plan(RecipeConfig(prior_steps=10)).clone_updates == 0
    with pytest.raises(ValueError, match="needs recipe.prior_steps > 0"):
        RecipeConfig(clone_updates=1)
    with pytest.raises(ValueError, match="clone_updates must be >= 0"):
        RecipeConfig(prior_steps=10, clone_updates=-1)
    with pytest.raises(ValueError, match="clone_lr > 0"):
        RecipeConfig(prior_steps=10, clone_updates=1, clone_lr=0.0)
    with pytest.raises(ValueError, match="clone_updates must be >= 0"):
        PriorPlan(10, 0.5, "base", -1)
    with pytest.raises(ValueError, match="clone_lr must be > 0"):
        PriorPlan(10, 0.5, "base", 1, 0.0)


# ---- in the trainer ---------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def base(tmp_path_factory):
    run_dir, _ = pretrain(tiny_config(tmp_path_factory.mktemp("pre"), total_steps=200))
    return run_dir / "policy"


def _ft(base, runs_dir, recipe, total=64, sac=None):
    run = RunConfig(runs_dir=str(runs_dir), log_every=100, eval_every=0, checkpoint_every=0, final_eval_episodes=2,
                    progress=False, tensorboard=False)
    return FinetuneConfig(robot="hand", method="lora", base=str(base),
                          adapter=adapters.AdapterConfig(rank=2, alpha=2),
                          env=EnvConfig(task=TINY_ID, num_envs=2, eval_num_envs=2),
                          sac=SACConfig(batch_size=16, gamma=0.5, **(sac or {})),
                          train=TrainConfig(total_steps=total, learning_starts=64, utd=1.0, buffer_size=500,
                                            random_warmup=False),
                          recipe=recipe, run=run)


def test_the_trainer_clones_after_collecting_and_the_anchor_then_holds_the_clone(base, tmp_path, monkeypatch):
    from genrob.rl import trainer as trainer_module

    seen = {}
    original = trainer_module.Trainer._clone

    def watch(self, logger):
        seen["prior_rows"] = len(self.prior_buffer)
        seen["validated_first"] = [h["step"] for h in self.selection.history] if self.selection else None
        original(self, logger)
        seen["anchor_equals_actor"] = all(torch.equal(a, b) for a, b in zip(
            self.agent.anchor_actor.state_dict().values(), self.agent.actor.state_dict().values(), strict=True))
        seen["actor"] = {k: v.clone() for k, v in self.agent.actor.state_dict().items()}

    monkeypatch.setattr(trainer_module.Trainer, "_clone", watch)
    recipe = RecipeConfig(prior_steps=40, clone_updates=25, early_stopping=True, validation_cabinets=2,
                          validation_episodes=2, validation_every=1000)
    from genrob.rl import cabinet_sets

    monkeypatch.setattr(cabinet_sets, "DRAWER_TASK", TINY_ID)

    def factory(**kwargs):
        kwargs.pop("cabinet_seeds", None)
        return TinyEnv(**kwargs)

    # total = learning_starts: no online update, so the run's last policy is the clone itself
    run_dir, _ = finetune(_ft(base, tmp_path, recipe, sac={"anchor_weight": 1.0}), factory=factory)
    assert seen["prior_rows"] == 40 and seen["validated_first"] == [0]  # the base was validated before it
    assert seen["anchor_equals_actor"]
    rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    clone = [r for r in rows if "clone/updates" in r]
    assert len(clone) == 1 and clone[0]["step"] == 0 and clone[0]["clone/updates"] == 25.0
    assert clone[0]["clone/last_loss"] < clone[0]["clone/first_loss"]
    obs = torch.randn(32, 2)
    plain = load_policy(base).actor.act(obs, deterministic=True)
    last = load_policy(base, adapter=run_dir / "policy_last").actor.act(obs, deterministic=True)
    assert not torch.allclose(last, plain)  # the clone changed the actor


def test_without_clone_updates_the_trainer_does_not_clone(base, tmp_path, monkeypatch):
    from genrob.rl import trainer as trainer_module

    def boom(self, logger):
        raise AssertionError("cloned without clone_updates")

    monkeypatch.setattr(trainer_module.Trainer, "_clone", boom)
    finetune(_ft(base, tmp_path, RecipeConfig(prior_steps=40)), factory=lambda **kw: TinyEnv(**kw))


def test_a_killed_run_with_cloning_resumes_to_the_same_result_without_cloning_again(base, tmp_path, monkeypatch):
    import dataclasses

    from genrob.rl import trainer as trainer_module

    calls = []
    original = trainer_module.Trainer._clone

    def count(self, logger):
        calls.append(self.step)
        original(self, logger)

    monkeypatch.setattr(trainer_module.Trainer, "_clone", count)
    recipe = RecipeConfig(prior_steps=40, clone_updates=10)

    def cfg(name):
        c = _ft(base, tmp_path / name, recipe, total=200, sac={"anchor_weight": 1.0})
        return dataclasses.replace(c, train=dataclasses.replace(c.train, learning_starts=32),
                                   run=dataclasses.replace(c.run, checkpoint_every=100))

    factory = lambda **kw: TinyEnv(**kw)  # noqa: E731
    _, full = finetune(cfg("full"), factory=factory)
    killed = cfg("cut")
    assert finetune(dataclasses.replace(killed, run=dataclasses.replace(killed.run, stop_after=150)),
                    factory=factory)[1] is None
    _, resumed = finetune(cfg("cut"), factory=factory)
    assert resumed == full
    assert calls == [0, 0]  # once per run folder: the resume does not clone again
