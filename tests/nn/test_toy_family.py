"""A new kind of adapter needs no edit outside its own module: this test module alone registers a toy family,
then trains it, saves it, loads it and evaluates it through the normal entry points (``finetune``,
``genrob evaluate``, ``genrob adapters list``, grid validation) and merges it into a plain network."""

from __future__ import annotations

import json
from dataclasses import dataclass

import pytest
import torch
from torch import nn

from genrob.nn import adapters
from genrob.nn.adapters import AdapterFamily, MethodSpec
from genrob.nn.networks import MLP

PREFIX = "toyshift_"


@dataclass
class ShiftConfig:
    scale: float = 1.0


class ShiftLinear(nn.Module):
    """A linear layer plus, per named adapter, a learned shift of its output (zero at init)."""

    def __init__(self, base_layer: nn.Linear):
        super().__init__()
        self.base_layer = base_layer
        self.toyshift_bias = nn.ParameterDict()
        self.active: str | None = None
        self.on = True

    def forward(self, x):
        y = self.base_layer(x)
        return y + self.toyshift_bias[self.active] if self.on and self.active else y


class ShiftFamily(AdapterFamily):
    """The toy family: a shift of every linear's output. Merges: a shift folds into the linear's bias."""

    methods = {"toyshift": MethodSpec("toy: learned output shift after every linear", "Toy shift")}
    prefix = PREFIX

    def _layers(self, container):
        return [m for m in container.modules() if isinstance(m, ShiftLinear)]

    def inject(self, container, method, cfg, adapter_name):
        targets = [n for n, m in container.named_modules() if type(m) is nn.Linear]
        for name in targets:
            parent, _, child = name.rpartition(".")
            setattr(container.get_submodule(parent) if parent else container, child,
                    ShiftLinear(container.get_submodule(name)))
        for layer in self._layers(container):
            layer.toyshift_bias[adapter_name] = nn.Parameter(torch.zeros(layer.base_layer.out_features))
        return ShiftConfig()

    def load(self, directory, container, method, raw_config, state, adapter_name):
        self.inject(container, method, None, adapter_name)
        for key, value in state.items():
            dict(container.named_parameters())[key.replace(".toyshift_bias", f".toyshift_bias.{adapter_name}")].data \
                .copy_(value)

    def state_dict(self, container, adapter_name):
        return {n.replace(f".{adapter_name}", ""): p.detach() for n, p in container.named_parameters()
                if PREFIX in n and n.endswith(f".{adapter_name}")}

    def present(self, container):
        return bool(self._layers(container))

    def adapter_names(self, container):
        return sorted(self._layers(container)[0].toyshift_bias) if self.present(container) else []

    def active_name(self, container):
        return self._layers(container)[0].active if self.present(container) else None

    def set_active(self, container, adapter_name):
        for layer in self._layers(container):
            layer.active = adapter_name

    def enable(self, container, on):
        for layer in self._layers(container):
            layer.on = on

    def merge(self, module):
        import copy

        plain = copy.deepcopy(module)
        for name, layer in [(n, m) for n, m in plain.named_modules() if isinstance(m, ShiftLinear)]:
            base = layer.base_layer
            with torch.no_grad():
                base.bias += layer.toyshift_bias[layer.active]
            parent, _, child = name.rpartition(".")
            setattr(plain.get_submodule(parent) if parent else plain, child, base)
        return plain


@pytest.fixture
def toy_family():
    family = adapters.register(ShiftFamily())
    yield family
    adapters.unregister(family)


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    from rl.helpers import tiny_config

    from genrob.rl.pretrain import pretrain

    run_dir, _ = pretrain(tiny_config(tmp_path_factory.mktemp("toy_pre"), total_steps=200))
    return run_dir / "policy"


def test_a_toy_family_trains_saves_loads_and_evaluates_through_the_entry_points(toy_family, base, tmp_path, capsys):
    from rl.helpers import tiny_config

    from genrob.cli import main as cli
    from genrob.experiments.grid import known_methods
    from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
    from genrob.rl.finetune import FinetuneConfig, finetune
    from genrob.rl.sac import SACConfig

    assert "toyshift" in known_methods()  # grids accept it
    cfg = FinetuneConfig(
        robot="hand", method="toyshift", base=str(base), env=EnvConfig(task=tiny_config(tmp_path).env.task,
                                                                        num_envs=2, eval_num_envs=2),
        sac=SACConfig(batch_size=32, gamma=0.5),
        train=TrainConfig(total_steps=120, learning_starts=32, utd=1.0, buffer_size=5000, random_warmup=False),
        run=RunConfig(runs_dir=str(tmp_path), log_every=100, eval_every=0, checkpoint_every=0,
                      final_eval_episodes=4, progress=False, tensorboard=False))
    run_dir, result = finetune(cfg)
    info = json.loads((run_dir / "policy" / "genrob_adapter.json").read_text())
    assert info["method"] == "toyshift"
    # Only the shifts trained: one per output of every linear, the actor's (32, 32, mean + log-std 2 + 2) and
    # each critic's (32, 32, 1).
    assert info["parameters"]["trainable"] == (32 + 32 + 4) + 2 * (32 + 32 + 1)

    out = tmp_path / "eval.json"
    assert cli(["evaluate", "--base", str(base), "--adapter", str(run_dir / "policy"), "--episodes", "4",
                "--num-envs", "2", "--out", str(out)]) == 0
    evaluated = json.loads(out.read_text())[str(run_dir / "policy")]
    assert evaluated["per_episode"] == result["per_episode"]  # the loaded adapter is the trained policy
    assert cli(["adapters", "list", "--runs-dir", str(tmp_path)]) == 0
    assert "toyshift" in capsys.readouterr().out


def test_the_toy_family_merges_into_a_plain_network(toy_family, base):
    from genrob.rl.policy import load_policy

    container = load_policy(base).container
    adapters.inject(container, "toyshift", adapters.AdapterConfig(), "toy")
    with torch.no_grad():
        for p in container.parameters():
            if PREFIX in "".join(n for n, q in container.named_parameters() if q is p):
                p.uniform_(-0.5, 0.5)
    for m in container.modules():  # fp32 hidden layers: a bias folded in before a bf16 matmul rounds differently
        if isinstance(m, MLP):
            m.bf16 = False
    obs = torch.randn(5, 2)
    plain = adapters.merge(container.actor)
    assert not any(isinstance(m, ShiftLinear) for m in plain.modules())
    assert torch.allclose(plain.act(obs, deterministic=True), container.actor.act(obs, deterministic=True), atol=1e-6)
    with adapters.disabled(container):
        assert not torch.allclose(plain.act(obs, deterministic=True), container.actor.act(obs, deterministic=True))
