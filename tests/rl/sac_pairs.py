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
    net = NetConfig(hidden=(24, 20), dtype="fp32", critic_layer_norm=layer_norm)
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


def move_actors(*agents: SACAgent) -> None:
    """Shift every actor weight by 0.05, identically: the fine-tuning anchor only pulls once the actor has moved
    away from it (its copy of the starting weights)."""
    with torch.no_grad():
        for agent in agents:
            for p in agent.actor.parameters():
                p.add_(0.05)


def batch(seed: int, steps: bool = False, prior: str | None = None) -> dict[str, torch.Tensor]:
    """A float64 batch of B transitions (with n-step ``steps`` of 1-3 if asked; with a ``prior`` mask, as the
    trainer marks prior rows for ``sac.prior_bc_weight``: ``"half"`` the first B // 2 rows, ``"one"`` the first, ``"none"`` no row)."""
    g = torch.Generator().manual_seed(seed)
    out = {"obs": torch.randn(B, OBS, generator=g), "act": torch.rand(B, ACT, generator=g) * 2 - 1,
           "rew": torch.randn(B, generator=g) * 3, "next_obs": torch.randn(B, OBS, generator=g),
           "term": (torch.rand(B, generator=g) < 0.25).float()}
    if steps:
        out["steps"] = torch.randint(1, 4, (B,), generator=g).float()
    if prior is not None:
        out["prior"] = (torch.arange(B) < {"half": B // 2, "one": 1, "none": 0}[prior]).float()
    return {k: v.double() for k, v in out.items()}


def close(x: torch.Tensor, y: torch.Tensor, loose: bool = False) -> bool:
    """Equal to float64 rounding, or to float32 rounding where ``loose``."""
    if loose:
        return torch.allclose(x, y, rtol=1e-6, atol=1e-9)
    return torch.allclose(x, y, rtol=1e-9, atol=1e-12)


def step_both(a: SACAgent, b: SACAgent, updates: int, batch_kw: dict, start: int = 0,
              loose_temperature: bool = False) -> None:
    """``updates`` updates of both agents on the same batches and random draws, their metrics compared each time.
    ``loose_temperature``: the temperature's metrics to float32 rounding (the log-temperature is float32 in any
    agent, and two paths that round it differently part there)."""
    for i in range(start, start + updates):
        batch_i = batch(i, **batch_kw)
        torch.manual_seed(100 + i)
        m_a = a.update(batch_i)
        torch.manual_seed(100 + i)
        m_b = b.update(batch_i)
        assert m_a.keys() == m_b.keys()
        for k in m_a:
            assert close(m_a[k], m_b[k], loose_temperature and k.startswith("losses/alpha")), (i, k)


def assert_same(a: SACAgent, b: SACAgent, moments: tuple[str, ...] = ("exp_avg", "exp_avg_sq"),
                loose_temperature: bool = False) -> None:
    """Every parameter and buffer, and the named Adam state of every optimizer, equal to float64 rounding (the
    log-temperature and its optimizer's state to float32 rounding where ``loose_temperature``)."""
    for (name, p), q in zip(a.state_dict().items(), b.state_dict().values(), strict=True):
        assert close(p, q, loose_temperature and name == "log_alpha"), name
    for key, opt in a.optimizers().items():
        other = b.optimizers()[key]
        for pa, pb in zip(opt.param_groups[0]["params"], other.param_groups[0]["params"], strict=True):
            for moment in moments:
                x, y = opt.state[pa][moment], other.state[pb][moment]
                if loose_temperature and key == "alpha":
                    assert close(x, y, loose=True), key
                else:
                    assert torch.allclose(x, y, rtol=1e-8, atol=1e-14), key
