"""Fine-tuning: adapt a pre-trained base to a robot (or task) with one adapter method, base frozen (eq. 10).

The env comes from a factory so the follower plugs in: for ``robot != "hand"`` the default factory is
``genrob.embodiment.make_follower_env(task, robot, ...)`` (IK feedback reward R = w_ms R_ms + w_ik R_ik and
feasibility-aware success); callers may pass any other factory.
"""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass, field
from pathlib import Path

import torch

from genrob import compute
from genrob.assets import resolve_base
from genrob.io import json_safe
from genrob.nn import adapters
from genrob.nn.adapters import AdapterConfig
from genrob.rl import checkpoint as ckpt
from genrob.rl import recipe as recipes
from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
from genrob.rl.envs import EnvFactory, make_vector_env, task_short_name
from genrob.rl.policy import load_policy
from genrob.rl.policy_env import default_factory
from genrob.rl.evaluate import EvalProgress, evaluate_policy
from genrob.rl.sac import DEFAULT_GAMMA, SACAgent, SACConfig
from genrob.rl.provenance import git_commit
from genrob.rl.recipe import RecipeConfig
from genrob.rl.selection import ValidationPlan
from genrob.rl.shaping import follower_kwargs_for, shaped_factory
from genrob.rl.run_compute import compute_record, planned_updates, run_dtype
from genrob.rl.trainer import Trainer


@dataclass
class NetDtype:
    """The networks' arithmetic (the architecture is the base's)."""

    dtype: compute.DtypeRequest = "auto"
    """'auto' (bf16 only where the CPU multiplies it natively and it measured faster, else fp32), 'fp32' or
    'bf16'; as ``genrob pretrain --net.dtype`` (``genrob.compute``)."""


def _finetune_train() -> TrainConfig:
    return TrainConfig(total_steps=200_000, learning_starts=5_000, random_warmup=False)


@dataclass
class FinetuneConfig:
    """Adapt a base policy to a robot with an adapter method; writes runs/{task}__{robot}__{method}__s{seed}/."""

    robot: str
    """Robot to adapt to (``hand`` = no follower, e.g. for cross-task tuning); see ``genrob robots list``."""
    method: str
    """Adapter method (``genrob adapters list``): direct, full, lora, dora, ia3, loha, lokr, resadapter, ..."""
    base: str
    """Folder of the base policy (``runs/.../policy`` of a pre-training run), or ``shipped`` for the hand policy
    that comes with genrob (``genrob.assets``)."""
    adapter: AdapterConfig = field(default_factory=AdapterConfig)
    adapter_name: str | None = None
    """Name of the adapter inside the model; None = ``{task}__{robot}``."""
    follower_kwargs: str = "{}"
    """JSON keyword arguments of ``genrob.embodiment.FollowerConfig`` (w_ms, w_ik, max_dev, tol, ...)."""
    embodiment: str = "kinematic"
    """How the robot acts, a name in genrob.embodiment.registry: 'kinematic' (the paper's follower: the hand acts,
    the robot shadows it by IK) or 'physical' (the robot itself is simulated and acts: genrob.embodiment.physical).
    ``--robot`` may also be a robot spec file (genrob.robots.spec) in both."""
    extra_obs: tuple[str, ...] = ()
    """Info keys appended to the observation as extra inputs; () = the method's default (gated_resadapter:
    ('handle_distance',), its gate signal)."""
    reset_alpha: bool = False
    """Start the temperature at ``sac.init_alpha`` instead of the base's learned value."""
    recipe: RecipeConfig = field(default_factory=RecipeConfig)
    net: NetDtype = field(default_factory=lambda: NetDtype())
    env: EnvConfig = field(default_factory=EnvConfig)
    sac: SACConfig = field(default_factory=SACConfig)
    train: TrainConfig = field(default_factory=_finetune_train)
    run: RunConfig = field(default_factory=RunConfig)


def extra_obs_keys(cfg: FinetuneConfig, alignment: str = "none") -> tuple[str, ...]:
    """Info keys appended to the observation; an aligned gated run reads its extras from the alignment instead."""
    if cfg.extra_obs:
        return tuple(cfg.extra_obs)
    return adapters.default_extra_obs(cfg.method) if alignment == "none" else ()


def with_alignment(cfg: FinetuneConfig, alignment: str) -> FinetuneConfig:
    """An aligned gated run: the adapter's extra block is the task's (door 18, chair 15 columns; d is the last)."""
    if alignment != "obs+extra":
        return cfg
    from genrob.tasks.alignment import extra_dim

    n = extra_dim(cfg.env.task) + len(cfg.extra_obs)
    return dataclasses.replace(cfg, adapter=dataclasses.replace(cfg.adapter, extra_obs_dim=n))


def with_base_gamma(cfg: FinetuneConfig, meta: dict | None = None) -> FinetuneConfig:
    """Fill an unset discount with the base's own (its critic's values only fit that discount)."""
    if cfg.sac.gamma is not None:
        return cfg
    if meta is None:
        meta = ckpt.read_json(resolve_base(cfg.base) / "config.json")
    gamma = float(meta.get("sac_gamma", DEFAULT_GAMMA))
    return dataclasses.replace(cfg, sac=dataclasses.replace(cfg.sac, gamma=gamma))


def adapter_name_for(task: str, robot: str) -> str:
    """``{task}__{robot}``, the adapter's default name inside the model: a spec file's robot by its name, and
    only characters PEFT accepts in a module name (letters, digits, ``_`` and ``-``)."""
    import re

    from genrob.embodiment import robot_label

    return re.sub(r"[^0-9A-Za-z_-]", "_", f"{task_short_name(task)}__{robot_label(robot)}")


def build_agent(cfg: FinetuneConfig, obs_dim: int | None = None, dtype: str | None = None):
    """Load the base, inject the adapter into actor and critic, then build SAC (targets + optimizers) on top.
    ``dtype``: the networks' arithmetic (default ``cfg.net.dtype``)."""
    adapters.check_method(cfg.method)
    base = load_policy(cfg.base, dtype=dtype or cfg.net.dtype)
    meta, container = base.meta, base.container
    cfg = with_base_gamma(cfg, meta)
    if obs_dim is not None:
        extra = adapters.extra_obs_dim(cfg.method, cfg.adapter)
        if obs_dim != meta["obs_dim"] + extra:
            raise ValueError(f"env observations have {obs_dim} columns; base {cfg.base} expects {meta['obs_dim']}"
                             + (f" + {extra} extra" if extra else ""))
    name = cfg.adapter_name or adapter_name_for(cfg.env.task, cfg.robot)
    torch.manual_seed(cfg.train.seed)  # adapter initialisation is part of the seeded run
    mcfg = adapters.inject(container, cfg.method, cfg.adapter, name)
    agent = SACAgent(container.actor, container.critic, cfg.sac,
                     log_alpha=None if cfg.reset_alpha else float(base.log_alpha),
                     planned_updates=planned_updates(cfg.train) if adapters.trains(cfg.method) else 0)
    return agent, container, mcfg, name, meta


def finetune(cfg: FinetuneConfig, factory: EnvFactory | None = None, use_default_factory: bool = True):
    """Run (or resume) a fine-tuning run; returns (run folder, final evaluation or None if stopped early)."""
    adapters.check_method(cfg.method)  # the cheapest mistake is reported first
    from genrob.tasks.alignment import alignment_mode

    meta = ckpt.read_json(resolve_base(cfg.base) / "config.json")
    cfg = with_base_gamma(cfg, meta)
    # how the policy reads the task
    alignment = alignment_mode(cfg.env.task, int(meta["obs_dim"]), adapters.reads_extra_inputs(cfg.method))
    cfg = with_alignment(cfg, alignment)
    env_cfg, recipe = cfg.env, cfg.recipe
    if factory is None and use_default_factory:
        follower_kwargs = follower_kwargs_for(recipe.reward, cfg.follower_kwargs, cfg.embodiment)
        factory = default_factory(env_cfg.task, cfg.robot, follower_kwargs, alignment, cfg.embodiment)
    train_factory = shaped_factory(factory, env_cfg.task, recipe.shaping, recipe.shaping_scale, cfg.sac.gamma)
    train_kwargs, val_kwargs = recipes.env_kwargs(recipe, env_cfg.task, env_cfg.train_kwargs(), env_cfg.eval_kwargs(),
                                                  cfg.train.seed)
    eval_kwargs = env_cfg.eval_kwargs()
    extra = extra_obs_keys(cfg, alignment)

    def make_envs():
        return make_vector_env(env_cfg.task, env_cfg.num_envs, train_kwargs, env_cfg.vectorization, train_factory,
                               extra)

    final = [False]  # set when the final policy is saved: the evaluation that follows is the final one

    def make_eval_envs():
        envs = make_vector_env(env_cfg.task, env_cfg.eval_num_envs, eval_kwargs, "sync", factory, extra)
        if not cfg.run.progress:
            return envs
        return EvalProgress(envs, lambda: (cfg.run.final_eval_episodes if final[0] else cfg.run.eval_episodes,
                                           f"{'final ' if final[0] else ''}evaluation ({cfg.robot}, test cabinets)",
                                           final[0]))

    probe = make_vector_env(env_cfg.task, 1, train_kwargs, "sync", train_factory, extra)
    obs_dim = int(probe.single_observation_space.shape[0])
    probe.close()
    from genrob.embodiment import robot_label

    label = robot_label(cfg.robot, cfg.embodiment)
    run_dir = Path(cfg.run.runs_dir) / (cfg.run.name or
                                         f"{task_short_name(env_cfg.task)}__{label}__{cfg.method}__s{cfg.train.seed}")
    dtype = run_dtype(run_dir, cfg.net.dtype, cfg.run.resume)
    agent, container, mcfg, name, meta = build_agent(cfg, obs_dim, dtype.dtype)
    counts = adapters.count_parameters(container)
    info = {"robot": cfg.robot, "embodiment": cfg.embodiment, "task": env_cfg.task, "adapter_name": name,
            "base": str(cfg.base),
            "base_sha256": adapters.base_fingerprint(resolve_base(cfg.base)), "obs_dim": obs_dim, "parameters": counts,
            "extra_obs": list(extra), "alignment": alignment,
            "train_base": adapters.tunes_own_weights(cfg.method, cfg.adapter.train_base)}

    def save_policy(directory: Path) -> None:
        adapters.save_adapter(directory, container, cfg.method, mcfg, name, info)
        final[0] = final[0] or Path(directory) == run_dir / "policy"

    config = {"command": "finetune", **dataclasses.asdict(cfg), "obs_dim": obs_dim, "alignment": alignment,
              "parameters": counts,
              "commit": git_commit(), "argv": sys.argv, "compute": compute_record(dtype, agent, cfg.train.threads)}
    if not adapters.trains(cfg.method):  # Direct-Transfer / -Align: nothing to train, evaluate the base as it is
        return run_dir, _evaluate_only(run_dir, agent, make_eval_envs, cfg, config, save_policy)
    validation = None
    if val_kwargs is not None:
        def make_val_envs():
            envs = make_vector_env(env_cfg.task, env_cfg.eval_num_envs, val_kwargs, "sync", factory, extra)
            if not cfg.run.progress:
                return envs
            return EvalProgress(envs, lambda: (recipe.validation_episodes,
                                               f"validation ({cfg.robot}, validation cabinets)", False))

        validation = ValidationPlan(make_val_envs, recipe.validation_every, recipe.validation_episodes,
                                    cfg.train.seed + recipes.VALIDATION_SEED_OFFSET,
                                    tuple(val_kwargs["cabinet_seeds"]), recipe.selection_margin,
                                    recipe.confirm_episodes)
    trainer = Trainer(agent, make_envs, make_eval_envs, cfg.train, cfg.run, run_dir, save_policy, config,
                      prior=recipes.prior_plan(recipe), validation=validation)
    return run_dir, trainer.run()


def _evaluate_only(run_dir: Path, agent, make_eval_envs, cfg: FinetuneConfig, config: dict, save_policy) -> dict:
    run_dir.mkdir(parents=True, exist_ok=True)
    ckpt.atomic_write_json(run_dir / "config.json", config)
    save_policy(run_dir / "policy")
    envs = make_eval_envs()
    result = evaluate_policy(agent.actor, envs, cfg.run.final_eval_episodes, seed=cfg.train.seed + 10_000)
    envs.close()
    (run_dir / "metrics.jsonl").write_text(
        __import__("json").dumps({"step": 0, **{f"eval/{k}": result[k] for k in
                                               ("success_rate", "episode_length", "episode_reward")}}) + "\n")
    ckpt.atomic_write_json(run_dir / "eval.json", json_safe(result))
    ckpt.atomic_write_bytes(run_dir / "done", b"")
    return result
