"""The hand-written SAC update against the autograd one: the same steps, to float64 rounding.

Two agents start from the same weights and draw the same random numbers; one updates through autograd
(``hand_gradients=False``), the other by hand. In float64 every parameter, optimizer moment and metric must agree
after several updates, for every setting the hand path claims (LayerNorm critics, delayed and late actor, n-step
discounts, a fixed temperature, the fine-tuning anchor). Where it does not apply, the agent keeps autograd.
"""

from __future__ import annotations

import pytest
import torch
from torch import nn

from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl import sac_by_hand
from genrob.rl.sac import SACAgent, SACConfig

OBS, ACT, B = 7, 3, 16


def _pair(layer_norm=False, **cfg):
    torch.manual_seed(0)
    net = NetConfig(hidden=(24, 20), bf16=False, critic_layer_norm=layer_norm)
    low, high = torch.tensor([-1.0, -2.0, 0.0]), torch.tensor([1.0, 0.5, 3.0])  # scale and bias matter
    agents = []
    for hand in (False, True):
        actor = Actor(OBS, ACT, net, low, high).double()
        critic = TwinCritic(OBS, ACT, net).double()
        if agents:
            actor.load_state_dict(agents[0].actor.state_dict())
            critic.load_state_dict(agents[0].critic.state_dict())
        agents.append(SACAgent(actor, critic, SACConfig(batch_size=B, hand_gradients=hand, **cfg)))
    if layer_norm:  # move the LayerNorms off scale 1 / shift 0 in both, identically
        for agent in agents:
            torch.manual_seed(1)
            with torch.no_grad():
                for q in (*agent.critic.qs, *agent.critic_target.qs):
                    for m in q.body:
                        if isinstance(m, nn.LayerNorm):
                            m.weight.uniform_(0.5, 1.5)
                            m.bias.uniform_(-0.3, 0.3)
    autograd, by_hand = agents
    assert autograd._by_hand is None and by_hand._by_hand is not None
    return autograd, by_hand


def _batch(seed, steps=False):
    g = torch.Generator().manual_seed(seed)
    batch = {"obs": torch.randn(B, OBS, generator=g), "act": torch.rand(B, ACT, generator=g) * 2 - 1,
             "rew": torch.randn(B, generator=g) * 3, "next_obs": torch.randn(B, OBS, generator=g),
             "term": (torch.rand(B, generator=g) < 0.25).float()}
    if steps:
        batch["steps"] = torch.randint(1, 4, (B,), generator=g).float()
    return {k: v.double() for k, v in batch.items()}


def _assert_same(a: SACAgent, b: SACAgent):
    for (name, p), q in zip(a.state_dict().items(), b.state_dict().values()):
        assert torch.allclose(p, q, rtol=1e-9, atol=1e-11), name
    for key, opt in a.optimizers().items():
        other = b.optimizers()[key]
        for pa, pb in zip(opt.param_groups[0]["params"], other.param_groups[0]["params"]):
            for moment in ("exp_avg", "exp_avg_sq"):
                assert torch.allclose(opt.state[pa][moment], other.state[pb][moment], rtol=1e-8, atol=1e-14), key


CASES = {
    "defaults": ({}, {}),
    "layer norm critics": ({"layer_norm": True}, {}),
    "delayed actor": ({"actor_update_interval": 2}, {}),
    "late actor": ({"actor_delay": 3}, {}),
    "fixed temperature": ({"autotune_alpha": False, "init_alpha": 0.3}, {}),
    "anchor (full fine-tuning)": ({"anchor_weight": 0.7, "anchor_decay": 4}, {}),
    "n-step discounts": ({"gamma": 0.9}, {"steps": True}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_every_parameter_follows_the_autograd_update(case):
    settings, batch_kw = CASES[case]
    autograd, by_hand = _pair(**settings)
    if case.startswith("anchor"):  # the anchor only pulls once the actor has moved away from it
        with torch.no_grad():
            for agent in (autograd, by_hand):
                for p in agent.actor.parameters():
                    p.add_(0.05)
    for i in range(6):
        batch = _batch(i, **batch_kw)
        torch.manual_seed(100 + i)
        m_auto = autograd.update(batch)
        torch.manual_seed(100 + i)
        m_hand = by_hand.update(batch)
        assert m_auto.keys() == m_hand.keys()
        for k in m_auto:
            assert torch.allclose(m_auto[k], m_hand[k], rtol=1e-9, atol=1e-12), (i, k)
    assert autograd.n_updates == by_hand.n_updates == 6
    _assert_same(autograd, by_hand)


def test_the_update_is_not_a_copy_of_the_previous_weights():
    """The comparison above bites: one update moves actor, critics, target and temperature."""
    _, by_hand = _pair()
    before = {k: v.clone() for k, v in by_hand.state_dict().items()}
    by_hand.update(_batch(0))
    moved = {k for k, v in by_hand.state_dict().items() if not torch.equal(v, before[k])}
    assert {"log_alpha", "actor.net.head.weight", "critic.qs.1.body.0.weight", "critic_target.qs.0.head.bias"} <= moved


def test_bf16_networks_follow_autograd_to_bf16_rounding():
    torch.manual_seed(0)
    net = NetConfig(hidden=(64, 64))
    agents = []
    for hand in (False, True):
        torch.manual_seed(0)
        agents.append(SACAgent(Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net), SACConfig(batch_size=B, hand_gradients=hand)))
    batch = {k: v.float() for k, v in _batch(0).items()}
    torch.manual_seed(5)
    m_auto = agents[0].update(batch)
    torch.manual_seed(5)
    m_hand = agents[1].update(batch)
    for k in m_auto:
        assert torch.allclose(m_auto[k], m_hand[k], rtol=1e-4, atol=1e-5), k
    for p, q in zip(agents[0].parameters(), agents[1].parameters()):
        assert torch.allclose(p, q, rtol=0, atol=1e-6)  # Adam's first step moves each weight by lr = 3e-4


def _adapted_agent():
    net = NetConfig(hidden=(16, 16), bf16=False)
    actor, critic = Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net)
    return actor, critic


def test_it_refuses_what_autograd_must_run_and_the_agent_falls_back():
    actor, critic = _adapted_agent()
    actor.net.body[0] = nn.Sequential(actor.net.body[0])  # an injected layer
    agent = SACAgent(actor, critic, SACConfig(batch_size=B))
    assert "adapter" in sac_by_hand.supported(agent) and agent._by_hand is None

    actor, critic = _adapted_agent()
    actor.register_forward_pre_hook(lambda module, args: None)  # the gated adapter's input split is such a hook
    agent = SACAgent(actor, critic, SACConfig(batch_size=B))
    assert "hook" in sac_by_hand.supported(agent) and agent._by_hand is None

    actor, critic = _adapted_agent()
    critic.qs[0].body[0].weight.requires_grad_(False)  # a frozen base layer
    agent = SACAgent(actor, critic, SACConfig(batch_size=B))
    assert "every weight" in sac_by_hand.supported(agent) and agent._by_hand is None
    agent.update({k: v.float() for k, v in _batch(0).items()})  # autograd still trains the rest

    actor, critic = _adapted_agent()
    assert SACAgent(actor, critic, SACConfig(batch_size=B, hand_gradients=False))._by_hand is None
    with pytest.raises(ValueError, match="does not apply"):
        sac_by_hand.HandWrittenUpdate(agent)


def test_a_layer_replaced_after_the_agent_was_built_is_an_error_not_a_silent_skip():
    actor, critic = _adapted_agent()
    agent = SACAgent(actor, critic, SACConfig(batch_size=B))
    agent.update({k: v.float() for k, v in _batch(0).items()})
    actor.net.body[2] = nn.Sequential(actor.net.body[2])  # e.g. an adapter injected too late
    with pytest.raises(RuntimeError, match="layers changed"):
        agent.update({k: v.float() for k, v in _batch(1).items()})
