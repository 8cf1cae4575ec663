"""The hand-written SAC update against the autograd one: the same steps, to float64 rounding.

Two agents start from the same weights and draw the same random numbers; one updates through autograd
(``hand_gradients=False``), the other by hand. In float64 every parameter, optimizer moment and metric must agree
after several updates, for every setting the hand path claims (LayerNorm critics, delayed and late actor, n-step
discounts, a fixed temperature, the fine-tuning anchor, the prior rows' BC term). Where it does not apply, the agent keeps autograd.
"""

from __future__ import annotations

import pytest
import torch
from torch import nn

from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl import sac_by_hand
from genrob.rl.sac import SACAgent, SACConfig

from .sac_pairs import ACT, B, OBS, assert_same as _assert_same, batch as _batch, move_actors, step_both, twin_agents


def _pair(layer_norm=False, **cfg):
    autograd, by_hand = twin_agents({"hand_gradients": False}, {"hand_gradients": True}, layer_norm, **cfg)
    assert autograd.backend_name == "autograd" and by_hand.backend_name != "autograd"
    return autograd, by_hand


CASES = {
    "defaults": ({}, {}),
    "layer norm critics": ({"layer_norm": True}, {}),
    "delayed actor": ({"actor_update_interval": 2}, {}),
    "late actor": ({"actor_delay": 3}, {}),
    "fixed temperature": ({"autotune_alpha": False, "init_alpha": 0.3}, {}),
    "anchor (full fine-tuning)": ({"anchor_weight": 0.7, "anchor_decay": 4}, {}),
    "n-step discounts": ({"gamma": 0.9}, {"steps": True}),
    "BC on the prior rows": ({"prior_bc_weight": 0.7}, {"prior": "half"}),
    "BC with the anchor": ({"prior_bc_weight": 0.7, "anchor_weight": 0.5, "anchor_decay": 4}, {"prior": "half"}),
    "BC, a batch without prior rows": ({"prior_bc_weight": 0.7}, {"prior": "none"}),
    "BC, one prior row": ({"prior_bc_weight": 0.7}, {"prior": "one"}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_every_parameter_follows_the_autograd_update(case):
    settings, batch_kw = CASES[case]
    autograd, by_hand = _pair(**settings)
    if case.startswith("anchor") or "anchor" in settings:
        move_actors(autograd, by_hand)
    step_both(autograd, by_hand, 6, batch_kw)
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
    net = NetConfig(hidden=(64, 64), dtype="bf16")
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
    net = NetConfig(hidden=(16, 16), dtype="fp32")
    actor, critic = Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net)
    return actor, critic


def test_it_refuses_what_autograd_must_run_and_the_agent_falls_back():
    actor, critic = _adapted_agent()
    actor.net.body[0] = nn.Sequential(actor.net.body[0])  # an injected layer
    agent = SACAgent(actor, critic, SACConfig(batch_size=B))
    assert "adapter" in sac_by_hand.supported(agent.state) and agent.backend_name == "autograd"

    actor, critic = _adapted_agent()
    actor.register_forward_pre_hook(lambda module, args: None)  # the gated adapter's input split is such a hook
    agent = SACAgent(actor, critic, SACConfig(batch_size=B))
    assert "hook" in sac_by_hand.supported(agent.state) and agent.backend_name == "autograd"

    actor, critic = _adapted_agent()
    critic.qs[0].body[0].weight.requires_grad_(False)  # a frozen base layer
    agent = SACAgent(actor, critic, SACConfig(batch_size=B))
    assert "every weight" in sac_by_hand.supported(agent.state) and agent.backend_name == "autograd"
    agent.update({k: v.float() for k, v in _batch(0).items()})  # autograd still trains the rest

    actor, critic = _adapted_agent()
    assert SACAgent(actor, critic, SACConfig(batch_size=B, hand_gradients=False)).backend_name == "autograd"
    with pytest.raises(ValueError, match="does not apply"):
        sac_by_hand.HandWrittenUpdate(agent.state)


def test_a_layer_replaced_after_the_agent_was_built_is_an_error_not_a_silent_skip():
    actor, critic = _adapted_agent()
    agent = SACAgent(actor, critic, SACConfig(batch_size=B))
    agent.update({k: v.float() for k, v in _batch(0).items()})
    actor.net.body[2] = nn.Sequential(actor.net.body[2])  # e.g. an adapter injected too late
    with pytest.raises(RuntimeError, match="layers changed"):
        agent.update({k: v.float() for k, v in _batch(1).items()})
