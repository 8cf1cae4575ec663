"""The adapter contract, for every method, on tiny actor/critic MLPs."""

from __future__ import annotations

import pytest
import torch

from genrob.nn import adapters
from genrob.nn.adapters import ActorCritic, AdapterConfig
from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl import checkpoint as ckpt
from genrob.rl.sac import SACAgent, SACConfig

OBS, ACT = 6, 2
#: Every registered method that adds adapter layers (the registry is the one list of methods).
ADAPTERS = [m for m in adapters.methods() if adapters.family_of(m).adds_layers]
CFG = AdapterConfig(rank=4, alpha=8, bottleneck=8, extra_obs_dim=2, gate_column=-1, gate_threshold=0.5)


def _base(hidden=(16, 16), seed=0) -> ActorCritic:
    torch.manual_seed(seed)
    net = NetConfig(hidden=hidden, dtype="fp32")
    return ActorCritic(Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net))


def _inputs(method, seed=1, n=16):
    g = torch.Generator().manual_seed(seed)
    obs = torch.randn(n, OBS, generator=g)
    act = torch.rand(n, ACT, generator=g) * 2 - 1
    if adapters.reads_extra_inputs(method):  # [base_obs, extra_obs]; last column = d, half the rows near (d < d_ths)
        d = torch.where(torch.arange(n) % 2 == 0, 0.1, 2.0).unsqueeze(1)
        obs = torch.cat([obs, torch.randn(n, 1, generator=g), d], dim=1)
    return obs, act


def _outputs(model: ActorCritic, obs, act):
    mean, log_std = model.actor(obs)
    return torch.cat([mean, log_std, model.critic(obs, act).T], dim=1)


def _base_outputs(base: ActorCritic, obs, act):
    return _outputs(base, obs[:, :OBS], act)


def _train_a_little(model: ActorCritic, obs, act, steps=5):
    params = [p for p in model.parameters() if p.requires_grad]
    opt = torch.optim.Adam(params, lr=1e-2)
    for _ in range(steps):
        loss = _outputs(model, obs, act).pow(2).mean() + (_outputs(model, obs, act) - 1).abs().mean()
        opt.zero_grad()
        loss.backward()
        opt.step()


@pytest.mark.parametrize("method", ADAPTERS)
def test_equals_base_at_init_and_only_adapters_train(method):
    ref = _base()
    model = _base()
    obs, act = _inputs(method)
    adapters.inject(model, method, CFG, "r1")
    assert torch.allclose(_outputs(model, obs, act), _base_outputs(ref, obs, act), atol=1e-6)

    counts = adapters.count_parameters(model)
    assert 0 < counts["trainable"] < counts["total"]
    before = {n: p.detach().clone() for n, p in model.named_parameters()}
    _train_a_little(model, obs, act)
    changed = {n for n, p in model.named_parameters() if not torch.equal(p, before[n])}
    trainable = {n for n, p in model.named_parameters() if p.requires_grad}
    assert changed and changed <= trainable
    prefix = adapters.prefix(method)
    assert all(any(part.startswith(prefix) for part in n.split(".")) for n in trainable)
    assert not torch.allclose(_outputs(model, obs, act), _base_outputs(ref, obs, act), atol=1e-4)

    with adapters.disabled(model):  # the frozen base is still exactly the base
        assert torch.allclose(_outputs(model, obs, act), _base_outputs(ref, obs, act), atol=1e-6)
    assert {n for n, p in model.named_parameters() if p.requires_grad} == trainable


@pytest.mark.parametrize("method", ADAPTERS)
def test_save_load_round_trip_and_switching(method, tmp_path):
    model = _base()
    obs, act = _inputs(method)
    mcfg = adapters.inject(model, method, CFG, "robot_a")
    _train_a_little(model, obs, act)
    expected = _outputs(model, obs, act).detach()
    adapters.save_adapter(tmp_path / "a", model, method, mcfg, "robot_a", {"robot": "a"})
    assert (tmp_path / "a" / "adapter_model.safetensors").is_file()
    assert (tmp_path / "a" / "adapter_config.json").is_file()

    fresh = _base()
    adapters.load_adapter(tmp_path / "a", fresh, "A")
    assert torch.allclose(_outputs(fresh, obs, act), expected, atol=1e-6)

    # A second robot's adapter on the same base, switched at run time.
    model_b = _base()
    mcfg_b = adapters.inject(model_b, method, CFG, "robot_b")
    _train_a_little(model_b, obs, act, steps=8)
    expected_b = _outputs(model_b, obs, act).detach()
    adapters.save_adapter(tmp_path / "b", model_b, method, mcfg_b, "robot_b", {"robot": "b"})
    adapters.load_adapter(tmp_path / "b", fresh, "B")
    assert adapters.adapter_names(fresh) == ["A", "B"]
    assert torch.allclose(_outputs(fresh, obs, act), expected_b, atol=1e-6)
    adapters.set_active(fresh, "A")
    assert torch.allclose(_outputs(fresh, obs, act), expected, atol=1e-6)
    with pytest.raises(ValueError, match="no adapter named"):
        adapters.set_active(fresh, "C")


@pytest.mark.parametrize("method", ["lora", "resadapter"])
def test_adapter_that_does_not_fit_is_refused(method, tmp_path):
    model = _base(hidden=(16, 16))
    mcfg = adapters.inject(model, method, CFG, "x")
    adapters.save_adapter(tmp_path / "x", model, method, mcfg, "x", {})
    with pytest.raises(ValueError, match="does not fit|targets layers"):
        adapters.load_adapter(tmp_path / "x", _base(hidden=(32, 32)), "x")
    with pytest.raises(ValueError, match="does not fit|targets layers"):
        adapters.load_adapter(tmp_path / "x", _base(hidden=(16, 16, 16)), "x")


def test_adapter_from_another_base_is_refused(tmp_path):
    model = _base()
    mcfg = adapters.inject(model, "lora", CFG, "x")
    for name, seed in (("base1", 0), ("base2", 1)):
        b = _base(seed=seed)
        ckpt.save_base(tmp_path / name, b.actor, b.critic, torch.zeros(()), {"obs_dim": OBS, "act_dim": ACT})
    info = {"base_sha256": adapters.base_fingerprint(tmp_path / "base1")}
    adapters.save_adapter(tmp_path / "x", model, "lora", mcfg, "x", info)
    adapters.load_adapter(tmp_path / "x", _base(), "x", base_dir=tmp_path / "base1")
    with pytest.raises(ValueError, match="another base"):
        adapters.load_adapter(tmp_path / "x", _base(), "x", base_dir=tmp_path / "base2")


@pytest.mark.parametrize("method", [m for m in adapters.methods() if adapters.family_of(m).can_merge])
def test_merge_gives_a_plain_network_with_the_adapted_forward(method):
    model = _base()
    obs, act = _inputs(method)
    adapters.inject(model, method, CFG, "r")
    if adapters.trains(method):
        _train_a_little(model, obs, act)
    adapted = _outputs(model, obs, act).detach()
    plain = adapters.merge(model)
    assert {type(m) for m in plain.modules()} <= {type(m) for m in _base().modules()}  # no adapter layers left
    assert torch.allclose(_outputs(plain, obs, act), adapted, atol=1e-5)
    assert torch.equal(_outputs(model, obs, act), adapted)  # the adapted model itself is untouched


@pytest.mark.parametrize("method", [m for m in adapters.methods() if not adapters.family_of(m).can_merge])
def test_families_that_cannot_merge_say_why(method):
    model = _base()
    adapters.inject(model, method, CFG, "r")
    with pytest.raises(ValueError, match="cannot merge: .*ReLU"):
        adapters.merge(model)


def test_gate_switches_the_residual_off_far_from_the_part():
    ref, model = _base(), _base()
    obs, act = _inputs("gated_resadapter")
    adapters.inject(model, "gated_resadapter", CFG, "door")
    _train_a_little(model, obs, act)
    out, base = _outputs(model, obs, act), _base_outputs(ref, obs, act)
    far = obs[:, -1] >= CFG.gate_threshold
    assert torch.allclose(out[far], base[far], atol=1e-6)
    assert not torch.allclose(out[~far], base[~far], atol=1e-4)
    with pytest.raises(ValueError, match="more than"):
        model.actor(obs[:, :OBS])


def test_direct_and_full():
    model = _base()
    adapters.inject(model, "direct", CFG)
    assert adapters.count_parameters(model)["trainable"] == 0
    adapters.inject(model, "full", CFG)
    counts = adapters.count_parameters(model)
    assert counts["trainable"] == counts["total"]


def test_unknown_method_is_refused():
    with pytest.raises(ValueError, match="unknown adapter method"):
        adapters.inject(_base(), "qlora9000", CFG)


@pytest.mark.parametrize("method", ["lora", "resadapter", "gated_resadapter"])
def test_targets_mirror_the_adapted_critic(method):
    model = _base()
    adapters.inject(model, method, CFG, "r")
    agent = SACAgent(model.actor, model.critic, SACConfig())
    obs, act = _inputs(method)
    assert torch.allclose(agent.critic_target(obs, act), agent.critic(obs, act))
    if method == "gated_resadapter":  # the deep-copied target has its own context, fed by its own hook
        assert agent.critic_target._gate_ctx is not agent.critic._gate_ctx
        layer = next(m for m in agent.critic_target.modules() if hasattr(m, "ctx"))
        assert layer.ctx is agent.critic_target._gate_ctx and layer.ctx.extra is not None
    online = dict(agent.critic.named_parameters())
    target = dict(agent.critic_target.named_parameters())
    assert online.keys() == target.keys()
    assert all(not p.requires_grad for p in target.values())
    # The optimizers hold exactly the adapter parameters.
    held = {id(p) for g in agent.critic_opt.param_groups for p in g["params"]}
    assert held == {id(p) for p in online.values() if p.requires_grad}


def test_peft_is_not_imported_by_the_learner():
    import subprocess
    import sys

    code = "import genrob.rl.pretrain, genrob.nn.adapters, sys; print('peft' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("method", ["lora", "gated_resadapter"])
def test_an_adapter_trained_with_its_base_brings_the_tuned_base(method, tmp_path):
    import dataclasses

    model = _base()
    obs, act = _inputs(method)
    mcfg = adapters.inject(model, method, dataclasses.replace(CFG, train_base=True), "task")
    _train_a_little(model, obs, act)
    expected = _outputs(model, obs, act).detach()
    adapters.save_adapter(tmp_path / "t", model, method, mcfg, "task", {"train_base": True})
    assert (tmp_path / "t" / adapters.TUNED_BASE_FILE).is_file()
    fresh = _base()
    adapters.load_adapter(tmp_path / "t", fresh, "T")
    assert torch.allclose(_outputs(fresh, obs, act), expected, atol=1e-6)

    # the adapter alone on the original base is another policy: that is why the tuned base is saved
    adapters.save_adapter(tmp_path / "no_base", model, method, mcfg, "task", {})
    alone = _base()
    adapters.load_adapter(tmp_path / "no_base", alone, "T")
    assert not torch.allclose(_outputs(alone, obs, act), expected, atol=1e-4)

    (tmp_path / "t" / adapters.TUNED_BASE_FILE).unlink()
    with pytest.raises(ValueError, match="train_base"):
        adapters.load_adapter(tmp_path / "t", _base(), "T")
