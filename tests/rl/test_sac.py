"""SAC update mechanics on synthetic batches; the replay buffer."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl.buffer import ReplayBuffer
from genrob.rl.sac import SACAgent, SACConfig

OBS, ACT, B = 7, 3, 32


def _agent(**kw) -> SACAgent:
    torch.manual_seed(0)
    net = NetConfig(hidden=(32, 32))
    return SACAgent(Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net), SACConfig(batch_size=B, **kw))


def _batch(seed=0):
    g = torch.Generator().manual_seed(seed)
    return {"obs": torch.randn(B, OBS, generator=g), "act": torch.rand(B, ACT, generator=g) * 2 - 1,
            "rew": torch.randn(B, generator=g), "next_obs": torch.randn(B, OBS, generator=g),
            "term": (torch.rand(B, generator=g) < 0.2).float()}


def test_shapes_and_ranges():
    agent = _agent()
    obs = torch.randn(B, OBS)
    act, logp = agent.actor.sample(obs)
    assert act.shape == (B, ACT) and logp.shape == (B,)
    assert act.abs().max() <= 1.0
    assert agent.critic(obs, act).shape == (2, B)
    assert agent.actor.act(obs, deterministic=True).shape == (B, ACT)


@pytest.mark.parametrize("interval", [1, 2])
def test_update_finite_and_moves_the_right_things(interval):
    agent = _agent(actor_update_interval=interval)
    critic0 = [p.clone() for p in agent.critic.parameters()]
    target0 = [p.clone() for p in agent.critic_target.parameters()]
    actor0 = [p.clone() for p in agent.actor.parameters()]
    alpha0 = agent.alpha.item()
    for i in range(4):
        metrics = agent.update(_batch(i))
        assert all(torch.isfinite(v).all() for v in metrics.values()), metrics
    assert {"losses/qf_loss", "losses/alpha"} <= set(metrics)
    assert all(m.ndim == 0 for m in metrics.values())
    assert any(not torch.equal(a, b) for a, b in zip(critic0, agent.critic.parameters()))
    assert any(not torch.equal(a, b) for a, b in zip(actor0, agent.actor.parameters()))
    assert agent.alpha.item() != alpha0
    # Polyak: the target moved, but only a little.
    moved = [(p - p0).abs().max().item() for p, p0 in zip(agent.critic_target.parameters(), target0)]
    assert 0 < max(moved) < 0.05


def test_log_prob_matches_torch_distributions():
    """Our stable tanh-squash log-density equals torch.distributions' transformed Normal."""
    from torch.distributions import AffineTransform, Normal, TanhTransform, TransformedDistribution

    torch.manual_seed(0)
    actor = Actor(3, 2, NetConfig(hidden=(8,), dtype="fp32"), action_low=[-2.0, 0.0], action_high=[2.0, 1.0])
    obs = torch.randn(500, 3)
    with torch.no_grad():
        act, logp = actor.sample(obs)
        mean, log_std = actor(obs)
    dist = TransformedDistribution(Normal(mean.double(), log_std.exp().double()),
                                   [TanhTransform(), AffineTransform(actor.action_bias.double(), actor.action_scale.double())])
    inside = ((act - actor.action_bias).abs() / actor.action_scale < 0.999).all(-1)  # atanh is ill-conditioned at the edge
    ref = dist.log_prob(act.double()).sum(-1)
    assert torch.allclose(logp.double()[inside], ref[inside], atol=2e-3)
    assert (act[:, 0].abs() <= 2).all() and (act[:, 1] >= 0).all() and (act[:, 1] <= 1).all()


def test_fused_mlp_matches_modules_and_gradcheck():
    from genrob.nn.networks import MLP, FusedMLP

    torch.manual_seed(0)
    mlp = MLP(5, (8, 8), 3).double()
    x = torch.randn(6, 5, dtype=torch.float64, requires_grad=True)
    params = [t for m in mlp.body if isinstance(m, torch.nn.Linear) for t in (m.weight, m.bias)]
    params += [mlp.head.weight, mlp.head.bias]
    assert torch.autograd.gradcheck(lambda x, *p: FusedMLP.apply(False, x, *p), (x, *params))
    fused = mlp(x)
    mlp._plain = lambda: False
    assert torch.allclose(fused, mlp(x))


def test_fused_mlp_with_a_frozen_layer_gives_the_modules_gradients():
    """Frozen weights (a residual adapter's base) get no gradient; the rest equal autograd through the modules."""
    from genrob.nn.networks import MLP

    torch.manual_seed(0)
    mlp = MLP(5, (8, 8), 3).double()
    for p in mlp.body[0].parameters():
        p.requires_grad_(False)
    x = torch.randn(6, 5, dtype=torch.float64)
    mlp(x).pow(2).sum().backward()
    fused = [None if p.grad is None else p.grad.clone() for p in mlp.parameters()]
    mlp.zero_grad()
    mlp._plain = lambda: False
    mlp(x).pow(2).sum().backward()
    assert [g is None for g in fused] == [True, True, False, False, False, False]
    for g, p in zip(fused, mlp.parameters()):
        if g is not None:
            assert torch.allclose(g, p.grad, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("bf16", [False, True])
def test_fused_mlp_without_grad_is_the_same_arithmetic(bf16):
    from genrob.nn.networks import MLP

    torch.manual_seed(0)
    mlp = MLP(61, (256, 256), 1, bf16=bf16)
    x = torch.randn(32, 61)
    with_graph = mlp(x)
    assert with_graph.grad_fn is not None
    with torch.no_grad():
        without = mlp(x)
    assert without.grad_fn is None and torch.equal(without, with_graph.detach())


def test_replay_buffer_wraps_and_round_trips():
    buf = ReplayBuffer(5, 2, 1, seed=0)
    for i in range(3):
        buf.add(np.full((2, 2), i), np.zeros((2, 1)), np.array([i, i]), np.ones((2, 2)), np.array([0, 1]))
    assert len(buf) == 5 and buf.pos == 1
    assert buf.data["obs"][0, 0] == 2  # the oldest slot was overwritten
    state = buf.state_dict()
    other = ReplayBuffer(5, 2, 1, seed=123)
    other.load_state_dict(state)
    assert torch.equal(other.sample(4)["rew"], buf.sample(4)["rew"])
    with pytest.raises(ValueError, match="capacity"):
        ReplayBuffer(4, 2, 1).load_state_dict(state)  # 5 stored transitions do not fit
    with pytest.raises(ValueError, match="obs"):
        ReplayBuffer(5, 3, 1).load_state_dict(state)
    bigger = ReplayBuffer(8, 2, 1)
    bigger.load_state_dict(state)
    assert len(bigger) == 5 and bigger.pos == 5


def test_actor_delay_keeps_the_actor_still_while_the_critic_learns():
    torch.manual_seed(0)
    agent = _agent(actor_delay=3)
    before = [p.detach().clone() for p in agent.actor.parameters()]
    critic_before = [p.detach().clone() for p in agent.critic.parameters()]
    for _ in range(3):
        agent.update(_batch())
    assert all(torch.equal(a, b) for a, b in zip(before, agent.actor.parameters()))
    assert not all(torch.equal(a, b) for a, b in zip(critic_before, agent.critic.parameters()))
    agent.update(_batch())
    assert not all(torch.equal(a, b) for a, b in zip(before, agent.actor.parameters()))


def test_anchor_is_the_initial_actor_and_pulls_back_to_it():
    """anchor_weight > 0: a frozen copy of the starting actor; its penalty is zero at the start and, dominating
    the loss, drags a perturbed actor's mean action back toward the anchor's."""
    agent = _agent(anchor_weight=1e4, autotune_alpha=False, actor_lr=3e-3)
    obs = torch.randn(B, OBS)
    assert all(not p.requires_grad for p in agent.anchor_actor.parameters())
    plain = _agent()
    assert plain.anchor_actor is None
    torch.manual_seed(1)
    loss_anchor, _ = agent.actor_loss(obs)
    torch.manual_seed(1)
    loss_plain, _ = plain.actor_loss(obs)
    assert torch.allclose(loss_anchor, loss_plain)  # identical actors: no drift, no penalty
    with torch.no_grad():
        for p in agent.actor.parameters():
            p.add_(0.3 * torch.randn_like(p))

    def drift():
        with torch.no_grad():
            return (agent.actor.act(obs, True) - agent.anchor_actor.act(obs, True)).pow(2).sum(-1).mean().item()

    before = drift()
    for i in range(30):
        agent.update({**_batch(i), "obs": obs})
    assert drift() < 0.5 * before


def test_anchor_weight_decays_linearly_to_zero():
    agent = _agent(anchor_weight=2.0, anchor_decay=10)
    assert agent.anchor_weight_now() == 2.0
    for _ in range(5):
        agent.update(_batch())
    assert agent.anchor_weight_now() == pytest.approx(1.0)
    for _ in range(10):
        agent.update(_batch())
    assert agent.anchor_weight_now() == 0.0
    assert _agent(anchor_weight=2.0).anchor_weight_now() == 2.0  # no decay: constant
