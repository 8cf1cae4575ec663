"""Pre-training: SAC from scratch on the disembodied hand (or any Gymnasium task with a Box action space)."""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl import checkpoint as ckpt
from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
from genrob.rl.envs import canonical_task, make_vector_env, task_short_name
from genrob.rl.provenance import git_commit
from genrob.rl.run_compute import compute_record, planned_updates, run_dtype
from genrob.rl.sac import DEFAULT_GAMMA, SACAgent, SACConfig
from genrob.rl.trainer import Trainer


@dataclass
class PretrainConfig:
    """Pre-train the hand skill with SAC; writes runs/{task}__hand__sac__s{seed}/ (policy/ is the base)."""

    env: EnvConfig = field(default_factory=EnvConfig)
    net: NetConfig = field(default_factory=NetConfig)
    sac: SACConfig = field(default_factory=SACConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    run: RunConfig = field(default_factory=RunConfig)


def base_meta(actor: Actor, net: NetConfig, task: str, gamma: float) -> dict:
    return {
        "sac_gamma": gamma,
        "obs_dim": actor.obs_dim,
        "act_dim": actor.act_dim,
        "net": dataclasses.asdict(net),
        "action_low": (actor.action_bias - actor.action_scale).tolist(),
        "action_high": (actor.action_bias + actor.action_scale).tolist(),
        "task": canonical_task(task),
    }


def pretrain(cfg: PretrainConfig) -> tuple[Path, dict | None]:
    """Run (or resume) a pre-training run; returns (run folder, final evaluation or None if stopped early)."""
    if cfg.sac.gamma is None:
        cfg = dataclasses.replace(cfg, sac=dataclasses.replace(cfg.sac, gamma=DEFAULT_GAMMA))
    env_cfg = cfg.env
    train_kwargs, eval_kwargs = env_cfg.train_kwargs(), env_cfg.eval_kwargs()

    def make_envs():
        return make_vector_env(env_cfg.task, env_cfg.num_envs, train_kwargs, env_cfg.vectorization)

    def make_eval_envs():
        return make_vector_env(env_cfg.task, env_cfg.eval_num_envs, eval_kwargs, "sync")

    probe = make_vector_env(env_cfg.task, 1, train_kwargs, "sync")
    obs_space, act_space = probe.single_observation_space, probe.single_action_space
    probe.close()
    obs_dim, act_dim = int(np.prod(obs_space.shape)), int(np.prod(act_space.shape))

    import torch

    name = cfg.run.name or f"{task_short_name(env_cfg.task)}__hand__sac__s{cfg.train.seed}"
    run_dir = Path(cfg.run.runs_dir) / name
    dtype = run_dtype(run_dir, cfg.net.dtype, cfg.run.resume)
    net = dataclasses.replace(cfg.net, dtype=dtype.dtype)  # the networks compute in the dtype chosen for the run

    torch.manual_seed(cfg.train.seed)  # network initialisation is part of the seeded run
    actor = Actor(obs_dim, act_dim, net, act_space.low, act_space.high)
    critic = TwinCritic(obs_dim, act_dim, net)
    agent = SACAgent(actor, critic, cfg.sac, planned_updates=planned_updates(cfg.train))
    meta = base_meta(actor, net, env_cfg.task, cfg.sac.gamma)

    def save_policy(directory: Path) -> None:
        ckpt.save_base(directory, agent.actor, agent.critic, agent.log_alpha, meta)

    config = {"command": "pretrain", "method": "sac", "robot": "hand", **dataclasses.asdict(cfg),
              "obs_dim": obs_dim, "act_dim": act_dim, "commit": git_commit(), "argv": sys.argv,
              "compute": compute_record(dtype, agent, cfg.train.threads)}
    trainer = Trainer(agent, make_envs, make_eval_envs, cfg.train, cfg.run, run_dir, save_policy, config)
    return run_dir, trainer.run()
