"""Two SAC agents with the same float64 weights and settings but one, and a batch to feed both: what the tests of
an alternative update path (hand-written gradients, the compiled graph) compare against the path it replaces."""

from __future__ import annotations

import torch
from torch import nn

from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl.sac import SACAgent, SACConfig

OBS, ACT, B = 7, 3, 16


def twin_agents(first: dict, second: dict, layer_norm: bool = False, **cfg) -> tuple[SACAgent, SACAgent]:
    """Agents with ``SACConfig(batch_size=B, **cfg, **first)`` and ``(... **second)``, the second a copy of the
    first's weights; float64, an action range off [-1, 1] so scale and bias matter, LayerNorms (if any) moved off
    scale 1 / shift 0 identically in both."""
    torch.manual_seed(0)
    net = NetConfig(hidden=(24, 20), bf16=False, critic_layer_norm=layer_norm)
    low, high = torch.tensor([-1.0, -2.0, 0.0]), torch.tensor([1.0, 0.5, 3.0])
    agents = []
    for which in (first, second):
        actor = Actor(OBS, ACT, net, low, high).double()
        critic = TwinCritic(OBS, ACT, net).double()
        if agents:
            actor.load_state_dict(agents[0].actor.state_dict())
            critic.load_state_dict(agents[0].critic.state_dict())
        agents.append(SACAgent(actor, critic, SACConfig(batch_size=B, **cfg, **which)))
    if layer_norm:
        for agent in agents:
            torch.manual_seed(1)
            with torch.no_grad():
                for q in (*agent.critic.qs, *agent.critic_target.qs):
                    for m in q.body:
                        if isinstance(m, nn.LayerNorm):
                            m.weight.uniform_(0.5, 1.5)
                            m.bias.uniform_(-0.3, 0.3)
    return agents[0], agents[1]


def batch(seed: int, steps: bool = False) -> dict[str, torch.Tensor]:
    """A float64 batch of B transitions (with n-step ``steps`` of 1-3 if asked)."""
    g = torch.Generator().manual_seed(seed)
    out = {"obs": torch.randn(B, OBS, generator=g), "act": torch.rand(B, ACT, generator=g) * 2 - 1,
           "rew": torch.randn(B, generator=g) * 3, "next_obs": torch.randn(B, OBS, generator=g),
           "term": (torch.rand(B, generator=g) < 0.25).float()}
    if steps:
        out["steps"] = torch.randint(1, 4, (B,), generator=g).float()
    return {k: v.double() for k, v in out.items()}


def close(x: torch.Tensor, y: torch.Tensor, float32_ok: bool = False) -> bool:
    """Equal to float64 rounding; to float32 rounding where ``float32_ok`` or the tensor is float32 (the
    log-temperature stays float32 in a float64 agent, and so does its optimizer state)."""
    if float32_ok or x.dtype == torch.float32:
        return torch.allclose(x, y, rtol=1e-6, atol=1e-9)
    return torch.allclose(x, y, rtol=1e-9, atol=1e-12)


def assert_same(a: SACAgent, b: SACAgent, moments: tuple[str, ...] = ("exp_avg", "exp_avg_sq")) -> None:
    """Every parameter and buffer, and the named Adam state of every optimizer, equal to rounding (``close``)."""
    for (name, p), q in zip(a.state_dict().items(), b.state_dict().values(), strict=True):
        assert close(p, q), name
    for key, opt in a.optimizers().items():
        other = b.optimizers()[key]
        for pa, pb in zip(opt.param_groups[0]["params"], other.param_groups[0]["params"], strict=True):
            for moment in moments:
                x, y = opt.state[pa][moment], other.state[pb][moment]
                assert close(x, y) if x.dtype == torch.float32 else torch.allclose(x, y, rtol=1e-8, atol=1e-14), key
