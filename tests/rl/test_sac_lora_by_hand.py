"""The hand-written SAC update on LoRA-adapted networks against the autograd one (PEFT's modules), float64.

Two agents start from the same base and the same LoRA initialisation and draw the same random numbers; one updates
through autograd and PEFT's layers (``hand_gradients=False``), the other by hand (``W + s B A`` forward, thin
products for dA and dB). After several updates every parameter (LoRA A and B of actor, critics, target critic and
anchor; the frozen base), every Adam moment, the temperature and every metric must agree in float64: with B at its
zero init (it moves at the first step, and A's gradient then follows) and with B moved off it, with and without
LayerNorm critics, with the fine-tuning anchor. What the hand-written update does not cover keeps autograd, and
``supported`` says why. The compiled update runs the same arithmetic (one case, compiling is slow).
"""

from __future__ import annotations

import copy
import warnings

import pytest
import torch
from torch import nn

from genrob.nn import adapters
from genrob.nn.adapters import ActorCritic, AdapterConfig
from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl import sac_by_hand, sac_compiled
from genrob.rl.sac import SACAgent, SACConfig

from .sac_pairs import ACT, B, OBS, assert_same, batch as _batch, step_both

#: rank 4, alpha 6: scaling 1.5, so a dropped or doubled scaling shows.
LORA = AdapterConfig(rank=4, alpha=6.0)


def _base(layer_norm: bool) -> tuple[Actor, TwinCritic]:
    """A float64 actor and twin critic (an action range off [-1, 1]; LayerNorms, if any, off scale 1 / shift 0)."""
    torch.manual_seed(0)
    net = NetConfig(hidden=(24, 20), dtype="fp32", critic_layer_norm=layer_norm)
    low, high = torch.tensor([-1.0, -2.0, 0.0]), torch.tensor([1.0, 0.5, 3.0])
    actor, critic = Actor(OBS, ACT, net, low, high).double(), TwinCritic(OBS, ACT, net).double()
    with torch.no_grad():
        for m in critic.modules():
            if isinstance(m, nn.LayerNorm):
                m.weight.uniform_(0.5, 1.5)
                m.bias.uniform_(-0.3, 0.3)
    return actor, critic


def _adapted(layer_norm: bool = False, method: str = "lora", cfg: AdapterConfig = LORA,
             moved_b: bool = False) -> tuple[Actor, TwinCritic]:
    """The base with ``method`` injected as genrob injects it (every linear, base frozen), the same in every call;
    ``moved_b``: every LoRA B moved off its zero init."""
    actor, critic = _base(layer_norm)
    torch.manual_seed(1)
    adapters.inject(ActorCritic(actor, critic), method, cfg, "robot")
    actor.double(), critic.double()  # what an injector adds in its own dtype (ResAdapter's layers)
    if moved_b:
        torch.manual_seed(2)
        with torch.no_grad():
            for name, p in (*actor.named_parameters(), *critic.named_parameters()):
                if "lora_B" in name:
                    p.normal_(0.0, 0.2)
    return actor, critic


def lora_pair(first: dict, second: dict, layer_norm: bool = False, moved_b: bool = False,
              **cfg) -> tuple[SACAgent, SACAgent]:
    """Two agents on identical LoRA-adapted networks, ``SACConfig(batch_size=B, **cfg, **first / second)``."""
    agents = []
    for which in (first, second):
        actor, critic = _adapted(layer_norm, moved_b=moved_b)
        agents.append(SACAgent(actor, critic, SACConfig(batch_size=B, **cfg, **which)))
    return agents[0], agents[1]


def _pair(layer_norm=False, moved_b=False, **cfg):
    autograd, by_hand = lora_pair({"hand_gradients": False}, {"hand_gradients": True}, layer_norm, moved_b, **cfg)
    assert autograd.backend_name == "autograd" and type(by_hand.backend) is sac_by_hand.HandWrittenUpdate
    return autograd, by_hand


def _move_actor_adapters(*agents: SACAgent) -> None:
    """Shift every trained actor weight (its LoRA A and B) by 0.05, identically: the anchor pulls only once the
    actor has moved away from it."""
    with torch.no_grad():
        for agent in agents:
            for p in agent.actor.parameters():
                if p.requires_grad:
                    p.add_(0.05)


def _lora_tensors(agent: SACAgent) -> dict[str, torch.Tensor]:
    return {k: v.clone() for k, v in agent.state_dict().items() if "lora_" in k}


CASES = {
    "B at its zero init": ({}, {}),
    "B moved": ({"moved_b": True}, {}),
    "layer norm critics": ({"layer_norm": True}, {}),
    "layer norm, B moved, delayed and late actor, n-step": (
        {"layer_norm": True, "moved_b": True, "actor_update_interval": 2, "actor_delay": 1, "gamma": 0.9},
        {"steps": True}),
    "fixed temperature": ({"autotune_alpha": False, "init_alpha": 0.3}, {}),
    "anchor": ({"moved_b": True, "anchor_weight": 0.7, "anchor_decay": 5}, {}),
    "anchor, layer norm critics": ({"layer_norm": True, "anchor_weight": 0.7}, {}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_every_lora_parameter_follows_the_autograd_update(case):
    settings, batch_kw = CASES[case]
    autograd, by_hand = _pair(**settings)
    if "anchor" in case:
        _move_actor_adapters(autograd, by_hand)
    before = _lora_tensors(by_hand)
    step_both(autograd, by_hand, 6, batch_kw)
    assert autograd.n_updates == by_hand.n_updates == 6
    assert_same(autograd, by_hand)  # every parameter and buffer (anchor, target), Adam moments, log alpha
    after = _lora_tensors(by_hand)
    trained = [k for k in after if not k.startswith("anchor_actor.")]
    assert all(not torch.equal(after[k], before[k]) for k in trained)  # every A and B moved, the target's too
    assert all(after[k].abs().max() > 0 for k in trained if "lora_B" in k)  # B is off zero after the first steps


def test_the_base_stays_frozen_and_the_target_averages_only_the_adapters():
    _, by_hand = _pair(layer_norm=True)
    state = {k: v.clone() for k, v in by_hand.state_dict().items()}
    for i in range(3):
        torch.manual_seed(i)
        by_hand.update(_batch(i))
    now = by_hand.state_dict()
    frozen = [k for k in state if "lora_" not in k and k not in ("log_alpha",)]
    assert frozen and all(torch.equal(now[k], state[k]) for k in frozen), "a frozen base weight moved"
    assert {id(p) for p in by_hand.state.target_params} == \
        {id(p) for n, p in by_hand.critic_target.named_parameters() if "lora_" in n}


def test_the_compiled_update_runs_lora_as_the_eager_one_does():
    """One case covering LayerNorm critics, the anchor and moved B (each compile takes ~10 s)."""
    from torch._dynamo.utils import counters

    eager, compiled = lora_pair({"compile": False}, {"compile": True}, layer_norm=True, moved_b=True,
                                anchor_weight=0.7, anchor_decay=8)
    assert type(eager.backend) is sac_by_hand.HandWrittenUpdate
    assert type(compiled.backend) is sac_compiled.CompiledUpdate
    _move_actor_adapters(eager, compiled)
    counters.clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        step_both(eager, compiled, 6, {}, loose_temperature=True)
    assert not [w for w in caught if "runs eager" in str(w.message)]  # no fallback
    assert counters["stats"]["unique_graphs"] >= 1 and compiled.backend._compiled is not None
    assert_same(eager, compiled, moments=("exp_avg", "exp_avg_sq", "step"), loose_temperature=True)


# ---------------------------------------------------------------- what keeps autograd, and why
def _agent(actor, critic, **cfg) -> SACAgent:
    return SACAgent(actor, critic, SACConfig(batch_size=B, **cfg))


def _refused(agent: SACAgent, reason: str) -> None:
    said = sac_by_hand.supported(agent.state)
    assert said is not None and reason in said, said
    assert agent.backend_name == "autograd"
    agent.update(_batch(0))  # autograd still runs it


@pytest.mark.parametrize("method", ["ia3", "loha", "lokr", "resadapter"])
def test_other_adapters_keep_autograd(method):
    _refused(_agent(*_adapted(method=method)), "an adapter is injected")


def test_dora_and_lora_dropout_keep_autograd():
    _refused(_agent(*_adapted(method="dora")), "DoRA")
    _refused(_agent(*_adapted(cfg=AdapterConfig(rank=4, alpha=6.0, dropout=0.1))), "LoRA dropout > 0")


def test_trained_weights_that_are_not_exactly_the_lora_ones_keep_autograd():
    actor, critic = _adapted(cfg=AdapterConfig(rank=4, alpha=6.0, train_base=True))  # base trained beside LoRA
    _refused(_agent(actor, critic), "exactly the LoRA A and B")

    actor, critic = _adapted(layer_norm=True)
    critic.qs[1].body[1].weight.requires_grad_(True)  # a LayerNorm trained with a LoRA critic
    _refused(_agent(actor, critic), "exactly the LoRA A and B")

    actor, critic = _adapted()
    actor.net.body[0].lora_A["robot"].weight.requires_grad_(False)  # one LoRA weight frozen
    _refused(_agent(actor, critic), "exactly the LoRA A and B")


def test_lora_layers_it_does_not_cover_keep_autograd():
    actor, critic = _adapted(moved_b=True)
    actor.net.body[2].merge()
    _refused(_agent(actor, critic), "merged")

    actor, critic = _adapted()
    actor.net.head = actor.net.head.base_layer  # LoRA everywhere but the actor's head
    _refused(_agent(actor, critic), "mixes PEFT LoRA layers with other layers")

    actor, critic = _adapted()
    for layer in _lora_layers(actor):
        _add_adapter(layer, "second")
        layer.set_adapter(["robot", "second"])
    _refused(_agent(actor, critic), "2 active LoRA adapters")


def _lora_layers(module: nn.Module) -> list[nn.Module]:
    return [m for m in module.modules() if hasattr(m, "lora_A")]


def _add_adapter(layer: nn.Module, name: str) -> None:
    """A second named LoRA adapter in ``layer`` (another robot's), rank 2."""
    from genrob.nn.adapters.peft_methods import peft_config

    layer.update_layer(name, 2, 2.0, config=peft_config("lora", [], 2, 2.0, 0.0))


def test_a_lora_adapter_switched_after_the_agent_was_built_is_an_error():
    actor, critic = _adapted()
    container = ActorCritic(actor, critic)
    agent = _agent(actor, critic)
    assert agent.backend_name != "autograd"
    agent.update(_batch(0))
    for layer in _lora_layers(container):
        _add_adapter(layer, "other")
    adapters.set_active(container, "other")  # another robot's adapter, now the active one
    with pytest.raises(RuntimeError, match="layers changed"):
        agent.update(_batch(1))


# ---------------------------------------------------------------- fine-tuning takes it
def test_lora_finetuning_runs_the_hand_written_update(tmp_path, monkeypatch):
    """``genrob.rl.finetune`` with method lora: every update of a run goes through the hand-written update, and
    the shipped base's LoRA agent (the demo's) gets it too, compiled where ``compile`` says so."""
    from genrob.rl import finetune as ft
    from genrob.rl.pretrain import pretrain

    from .helpers import tiny_config
    from .test_finetune import _ft

    base_dir, _ = pretrain(tiny_config(tmp_path / "pre", total_steps=100))
    seen = []
    update = SACAgent.update

    def spy(self, batch):
        seen.append(type(self.backend))
        return update(self, batch)

    monkeypatch.setattr(SACAgent, "update", spy)
    ft.finetune(_ft(base_dir / "policy", tmp_path / "ft", total=80))
    assert seen and set(seen) == {sac_by_hand.HandWrittenUpdate}

    shipped = ft.FinetuneConfig(robot="hsr", method="lora", base="shipped")
    for compile_, kind in (("off", sac_by_hand.HandWrittenUpdate), ("on", sac_compiled.CompiledUpdate)):
        cfg = copy.deepcopy(shipped)
        cfg.sac.compile = compile_
        agent = ft.build_agent(cfg, dtype="fp32")[0]
        assert type(agent.backend) is kind
        assert agent.compile_choice.compiled == (compile_ == "on")
