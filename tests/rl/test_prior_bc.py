"""The behaviour-cloning term on the prior rows (``sac.prior_bc_weight``): its exact value on a hand-built batch,
the prior mask a mixed batch carries, the trainer asking for it only when the term is on, and the backend it runs on."""

from __future__ import annotations

import types

import pytest
import torch

from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl.buffer import ReplayBuffer
from genrob.rl.prior import PriorBuffer, PriorPlan, mixed_batch
from genrob.rl.sac import PriorClone, SACAgent, SACConfig, actor_loss
from genrob.rl.trainer import Trainer

OBS, ACT = 5, 3


def _agent(**cfg) -> SACAgent:
    torch.manual_seed(0)
    net = NetConfig(hidden=(16, 16), dtype="fp32")
    low, high = torch.tensor([-1.0, -2.0, 0.0]), torch.tensor([1.0, 0.5, 3.0])
    return SACAgent(Actor(OBS, ACT, net, low, high).double(), TwinCritic(OBS, ACT, net).double(),
                    SACConfig(batch_size=4, **cfg))


def test_the_term_is_its_weight_times_mean_abs_q_times_the_prior_rows_squared_error():
    agent = _agent(prior_bc_weight=0.7)
    g = torch.Generator().manual_seed(1)
    obs = torch.randn(4, OBS, generator=g, dtype=torch.float64)
    act = torch.tensor([[0.5, -2.0, 3.0], [0.0, 0.0, 1.5], [-1.0, 0.5, 0.0], [9.0, 9.0, 9.0]], dtype=torch.float64)
    mask = torch.tensor([1.0, 1.0, 1.0, 0.0], dtype=torch.float64)  # the last row is online: its action is ignored
    torch.manual_seed(5)
    plain, _ = actor_loss(agent.state, obs, None)
    torch.manual_seed(5)
    with_bc, _ = actor_loss(agent.state, obs, None, PriorClone(0.7, mask, act))
    torch.manual_seed(5)
    sampled, _, _ = agent.actor.sample_with_mean(obs)
    scale = agent.critic(obs, sampled).min(0).values.abs().mean()
    mean = agent.actor(obs)[0]
    # the actions mapped into [-1, 1]: (a - bias) / scale with bias (0, -0.75, 1.5), scale (1, 1.25, 1.5)
    target = torch.tensor([[0.5, -1.0, 1.0], [0.0, 0.6, 0.0], [-1.0, 1.0, -1.0]], dtype=torch.float64)
    err = (torch.tanh(mean[:3]) - target).pow(2).sum(-1).mean()
    assert with_bc.item() - plain.item() == pytest.approx(0.7 * scale.item() * err.item(), rel=1e-12)


def test_no_prior_rows_no_term_and_no_mask_no_term():
    agent = _agent(prior_bc_weight=0.7)
    obs = torch.randn(4, OBS, dtype=torch.float64)
    act = torch.zeros(4, ACT, dtype=torch.float64)
    torch.manual_seed(2)
    plain, _ = actor_loss(agent.state, obs, None)
    torch.manual_seed(2)
    none, _ = actor_loss(agent.state, obs, None, PriorClone(0.7, torch.zeros(4, dtype=torch.float64), act))
    assert none.item() == plain.item()
    assert PriorClone.of(agent.state, {"obs": obs, "act": act}) is None
    assert PriorClone.of(_agent().state, {"obs": obs, "act": act, "prior": torch.ones(4)}) is None  # weight 0


def _buffers():
    online, prior = ReplayBuffer(20, 2, 1, seed=0), PriorBuffer(10, 2, 1, seed=1)
    for buf, sign in ((online, -1.0), (prior, 1.0)):
        n = buf.capacity
        v = torch.arange(1, n + 1, dtype=torch.float32).numpy() * sign
        buf.add(torch.stack([torch.tensor(v)] * 2, 1).numpy(), v[:, None] * 0, v, v[:, None].repeat(2, 1), v * 0)
    return online, prior


@pytest.mark.parametrize("share, k", [(0.5, 4), (0.25, 2), (0.0, 0), (1.0, 8)])
def test_a_marked_mixed_batch_flags_exactly_its_prior_rows(share, k):
    online, prior = _buffers()
    batch = mixed_batch(online, prior, 8, share, mark=True)
    assert batch["prior"].tolist() == [1.0] * k + [0.0] * (8 - k)
    assert ((batch["obs"][:, 0] > 0) == batch["prior"].bool()).all()  # prior rows are the positive ones
    assert "prior" not in mixed_batch(online, prior, 8, share)


@pytest.mark.parametrize("weight, marked", [(0.0, False), (0.3, True)])
def test_the_trainer_marks_prior_rows_only_when_the_term_is_on(weight, marked):
    online, prior = _buffers()
    fake = types.SimpleNamespace(buffer=online, prior_buffer=prior, prior_plan=PriorPlan(10, 0.5),
                                 agent=types.SimpleNamespace(cfg=SACConfig(prior_bc_weight=weight)))
    assert ("prior" in Trainer._batch(fake, 8)) is marked


def test_the_term_runs_on_the_hand_written_backend_and_a_negative_weight_is_refused():
    """The hand-written update writes the term's gradient out (its float64 parity with autograd:
    tests/rl/test_sac_by_hand.py and test_sac_compiled.py)."""
    assert _agent(prior_bc_weight=0.5).backend_name == "hand-written"
    assert _agent(prior_bc_weight=0.5, hand_gradients=False).backend_name == "autograd"
    with pytest.raises(ValueError, match="prior_bc_weight must be >= 0"):
        _agent(prior_bc_weight=-0.1)


def test_an_update_with_the_term_moves_the_actor_towards_the_prior_actions():
    """Sixty updates on one batch whose prior rows all ask for the action 0.9 (in [-1, 1]) on the first joint: with
    the term, the actor's squashed mean there ends closer to 0.9 than without (reward -5 at a termination: |Q| ~ 5,
the term's scale)."""
    gaps = []
    for weight in (0.0, 5.0):
        agent = _agent(prior_bc_weight=weight, actor_lr=1e-2)
        g = torch.Generator().manual_seed(3)
        obs = torch.randn(4, OBS, generator=g, dtype=torch.float64)
        batch = {"obs": obs, "act": torch.tensor([[0.9, -0.75, 1.5]] * 4, dtype=torch.float64),
                 "rew": torch.full((4,), -5.0, dtype=torch.float64), "next_obs": obs, "term": torch.ones(4, dtype=torch.float64),
                 "prior": torch.ones(4, dtype=torch.float64)}
        for _ in range(60):
            agent.update(batch)
        gaps.append((torch.tanh(agent.actor(obs)[0][:, 0]) - 0.9).abs().mean().item())
    assert gaps[1] < 0.5 * gaps[0]
