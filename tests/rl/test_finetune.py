"""Fine-tuning through the Python API: frozen base, adapter checkpoints, resume, env-factory plug-in."""

from __future__ import annotations

import dataclasses
import json

import pytest
import torch

from genrob.nn import adapters
from genrob.rl import checkpoint as ckpt
from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
from genrob.rl.finetune import FinetuneConfig, finetune
from genrob.rl.pretrain import pretrain
from genrob.rl.sac import SACConfig

from .helpers import tiny_config
from .tiny_env import TinyEnv


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    run_dir, _ = pretrain(tiny_config(tmp_path_factory.mktemp("pre"), total_steps=200))
    return run_dir / "policy"


def _ft(base, runs_dir, method="lora", total=200, **run):
    task = tiny_config(runs_dir).env.task
    run_cfg = dict(runs_dir=str(runs_dir), log_every=100, eval_every=0, checkpoint_every=0, final_eval_episodes=4,
                   progress=False, tensorboard=False)
    run_cfg.update(run)
    return FinetuneConfig(robot="hand", method=method, base=str(base),
                          adapter=adapters.AdapterConfig(rank=2, alpha=2, bottleneck=4, extra_obs_dim=1),
                          env=EnvConfig(task=task, num_envs=2, eval_num_envs=2),
                          sac=SACConfig(batch_size=32, gamma=0.5),
                          train=TrainConfig(total_steps=total, learning_starts=32, utd=1.0, buffer_size=5000,
                                            random_warmup=False),
                          run=RunConfig(**run_cfg))


def test_lora_finetune_keeps_the_base_and_resumes_exactly(base, tmp_path):
    base_before = (base / "model.safetensors").read_bytes()
    full_dir, full = finetune(_ft(base, tmp_path / "full", checkpoint_every=100))
    cfg = _ft(base, tmp_path / "cut", checkpoint_every=100)
    assert finetune(dataclasses.replace(cfg, run=dataclasses.replace(cfg.run, stop_after=150)))[1] is None
    cut_dir, resumed = finetune(cfg)
    assert resumed == full
    assert (full_dir / "policy" / "adapter_model.safetensors").read_bytes() == \
        (cut_dir / "policy" / "adapter_model.safetensors").read_bytes()
    assert (base / "model.safetensors").read_bytes() == base_before
    info = json.loads((full_dir / "policy" / "genrob_adapter.json").read_text())
    assert info["method"] == "lora" and 0 < info["parameters"]["trainable"] < info["parameters"]["total"]


def test_adapter_loads_back_onto_its_base(base, tmp_path):
    run_dir, _ = finetune(_ft(base, tmp_path, method="resadapter", total=100))
    actor, critic, _, _ = ckpt.load_base(base)
    container = adapters.ActorCritic(actor, critic)
    adapters.load_adapter(run_dir / "policy", container, "tiny", base_dir=base)
    obs = torch.randn(5, 2)
    with adapters.disabled(container):
        plain = actor.act(obs, deterministic=True)
    assert not torch.allclose(actor.act(obs, deterministic=True), plain)


def test_env_factory_plugs_in_and_obs_must_fit(base, tmp_path):
    calls = []

    def factory(**kwargs):
        calls.append(kwargs)
        return TinyEnv(**kwargs)

    _, result = finetune(_ft(base, tmp_path, method="full", total=64), factory=factory)
    assert calls and result["episodes"] == 4
    # gated_resadapter reads d from info (default key handle_distance, which the tiny env lacks) ...
    with pytest.raises(KeyError, match="handle_distance"):
        finetune(_ft(base, tmp_path / "g", method="gated_resadapter", total=64), factory=factory)
    # ... and the extra columns must match the adapter's extra_obs_dim.
    cfg = dataclasses.replace(_ft(base, tmp_path / "g2", method="gated_resadapter", total=64), extra_obs=())
    cfg.adapter.extra_obs_dim = 2
    with pytest.raises((ValueError, KeyError)):
        finetune(cfg, factory=factory)


class _WithDistance(TinyEnv):
    """The tiny task plus a 'distance' in info, so the gated adapter has a d to gate on."""

    def reset(self, **kw):
        obs, info = super().reset(**kw)
        return obs, {**info, "d": float(abs(obs[0]))}

    def step(self, action):
        obs, r, te, tr, info = super().step(action)
        return obs, r, te, tr, {**info, "d": float(abs(obs[0]))}


def test_gated_resadapter_finetunes_with_a_task_supplied_distance(base, tmp_path):
    cfg = dataclasses.replace(_ft(base, tmp_path, method="gated_resadapter", total=100), extra_obs=("d",))
    run_dir, result = finetune(cfg, factory=_WithDistance)
    assert result["episodes"] == 4
    info = json.loads((run_dir / "policy" / "genrob_adapter.json").read_text())
    assert info["obs_dim"] == 3 and info["method"] == "gated_resadapter"


def test_finetune_takes_the_base_discount_unless_given():
    import tyro

    from genrob.rl.finetune import FinetuneConfig, with_base_gamma

    cfg = tyro.cli(FinetuneConfig, args=["--robot", "hsr", "--method", "lora", "--base", "shipped"])
    assert cfg.sac.gamma is None and with_base_gamma(cfg).sac.gamma == 0.95  # the shipped base's sac_gamma
    assert with_base_gamma(cfg, {"obs_dim": 53}).sac.gamma == 0.99  # a base that records none
    given = tyro.cli(FinetuneConfig, args=["--robot", "hsr", "--method", "lora", "--base", "shipped",
                                           "--sac.gamma", "0.9"])
    assert with_base_gamma(given).sac.gamma == 0.9


@pytest.mark.parametrize("task", ["genrob/OpenDoor-v0", "genrob/PushChair-v0"])
def test_cross_task_runs_read_aligned_observations(task, tmp_path):
    """The shipped drawer base on doors and chairs: Direct-Align evaluates it on aligned inputs; the gated adapter
    reads the task's extra block (its last column is d) and records the alignment, which cross evaluation reuses."""
    from genrob.experiments.cross_eval import evaluate_on
    from genrob.tasks.alignment import extra_dim

    run = dict(runs_dir=str(tmp_path), log_every=50, eval_every=0, checkpoint_every=0, final_eval_episodes=1,
               progress=False, tensorboard=False)
    common = dict(robot="hand", base="shipped", env=EnvConfig(task=task, num_envs=2, eval_num_envs=1),
                  sac=SACConfig(batch_size=16), run=RunConfig(**run),
                  train=TrainConfig(total_steps=48, learning_starts=32, utd=0.5, buffer_size=500))
    run_dir, result = finetune(FinetuneConfig(method="direct_align", **common))
    config = json.loads((run_dir / "config.json").read_text())
    assert config["alignment"] == "obs" and config["obs_dim"] == 53 and result["episodes"] == 1
    run_dir, _ = finetune(FinetuneConfig(method="gated_resadapter", **common))
    config = json.loads((run_dir / "config.json").read_text())
    assert config["alignment"] == "obs+extra" and config["obs_dim"] == 53 + extra_dim(task)
    assert config["adapter"]["extra_obs_dim"] == extra_dim(task)
    info = adapters.read_adapter_info(run_dir / "policy")
    assert info["alignment"] == "obs+extra" and info["extra_obs"] == []
    assert evaluate_on(run_dir, "hand", episodes=1, seed=0, num_envs=1)["episodes"] == 1
