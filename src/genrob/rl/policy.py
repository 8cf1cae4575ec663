"""The one policy loader: a base policy, alone or with its adapter, and what its env must look like.

``genrob evaluate``, ``genrob render``, the report's media, the cross-robot evaluation and fine-tuning all load
through :func:`load_policy` / :func:`load_run_policy`, so a policy is the same object everywhere: the base from
its folder (``shipped`` = the one genrob ships), the adapter injected and loaded onto it (fingerprint-checked),
and, from the adapter's record, the robot it was trained for, the info keys appended to its observation and
how it reads another task's observations (alignment). :func:`as_action_fn` turns it into ``obs -> action``.
Loading goes through :func:`genrob.rl.checkpoint.load_base`, so a corrupt or mismatched folder gets the same
clear errors as in training.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import torch
from torch import nn


@dataclass
class LoadedPolicy:
    """A base with (optionally) one adapter loaded, and the env settings it was trained with."""

    container: nn.Module
    """``genrob.nn.adapters.ActorCritic`` holding the (adapted) actor and critic."""
    base: Path
    meta: dict
    """The base's config.json."""
    info: dict | None
    """The adapter's genrob_adapter.json (None for a base alone)."""
    alignment: str
    """How it reads the task (``genrob.tasks.alignment``): 'none', 'obs' or 'obs+extra'."""
    log_alpha: torch.Tensor | None = None
    """The base's learned SAC temperature (fine-tuning starts from it)."""

    @property
    def actor(self) -> nn.Module:
        return self.container.actor

    @property
    def task(self) -> str:
        return (self.info or {}).get("task") or self.meta["task"]

    @property
    def robot(self) -> str | None:
        """The robot the adapter was trained for (None for a base alone: the caller's choice)."""
        return (self.info or {}).get("robot")

    @property
    def extra_obs(self) -> tuple[str, ...]:
        return tuple((self.info or {}).get("extra_obs") or ())

    @property
    def embodiment(self) -> str | None:
        """How the adapter's robot acted in training, 'kinematic' or 'physical' (None for a base alone)."""
        return (self.info or {}).get("embodiment")


def base_alignment(task: str, meta: dict) -> str:
    """How a base alone reads ``task``: a drawer policy on a door or chair reads aligned observations
    (Direct-Align); it has no extra inputs."""
    from genrob.tasks.alignment import alignment_mode

    return alignment_mode(task, int(meta["obs_dim"]), False)


def load_policy(base: str | Path, adapter: str | Path | None = None, task: str | None = None,
                container: nn.Module | None = None, adapter_name: str = "policy", dtype: str = "auto") -> LoadedPolicy:
    """``base`` (a base folder or ``shipped``) with the adapter folder ``adapter`` loaded onto it.

    ``dtype``: the networks' arithmetic (``NetConfig.dtype``: auto, fp32 or bf16), whatever the base trained in.
    ``container``: load into this copy of the base instead of a fresh one (adapters of one family share a copy
    and are switched by name). ``task``: where a base alone will run (for its alignment); default its own.
    """
    from genrob.assets import resolve_base
    from genrob.nn import adapters
    from genrob.rl import checkpoint as ckpt

    base_dir = resolve_base(base)
    actor, critic, log_alpha, meta = ckpt.load_base(base_dir, dtype)
    if container is None:
        container = adapters.ActorCritic(actor, critic)
    info = None
    alignment = base_alignment(task or meta["task"], meta)
    if adapter is not None:
        info = adapters.load_adapter(adapter, container, adapter_name, base_dir=base_dir)
        alignment = info.get("alignment", "none")
    return LoadedPolicy(container, base_dir, meta, info, alignment, log_alpha)


def load_run_policy(run_dir: str | Path) -> LoadedPolicy:
    """A finished run's policy: its ``policy/`` adapter on the base its config.json names.

    The base may be ``shipped`` (``genrob.assets``); the adapter's fingerprint check guards against a base that
    changed since the run was trained. A run that recorded ``extra_obs`` only in config.json keeps it.
    """
    from genrob.io import read_json

    run_dir = Path(run_dir)
    config = read_json(run_dir / "config.json")
    policy = load_policy(config["base"], run_dir / "policy", adapter_name="run")
    if not policy.extra_obs and config.get("extra_obs"):
        policy.info = {**policy.info, "extra_obs": list(config["extra_obs"])}
    return policy


def resolve_policy(path: str | Path) -> LoadedPolicy:
    """A policy named by one folder: a base folder (or ``shipped``), an adapter folder (its base is the one its
    genrob_adapter.json records; ``shipped:<name>`` for a shipped one) or a run folder (``config.json`` +
    ``policy/``)."""
    from genrob.assets import SHIPPED_PREFIX, shipped_adapters

    if str(path).startswith(SHIPPED_PREFIX):  # shipped:NAME, an adapter, or else shipped:TASK, a task's base
        path = shipped_adapters().get(str(path)[len(SHIPPED_PREFIX):], path)
    path_ = Path(path)
    if (path_ / "genrob_adapter.json").is_file():
        from genrob.nn.adapters import read_adapter_info

        return load_policy(read_adapter_info(path_)["base"], path_)
    if (path_ / "config.json").is_file() and (path_ / "policy" / "genrob_adapter.json").is_file():
        return load_run_policy(path_)
    if (path_ / "config.json").is_file() and (path_ / "policy" / "model.safetensors").is_file():
        return load_policy(path_ / "policy")  # a pre-training run folder
    return load_policy(path)


def as_action_fn(policy: LoadedPolicy | nn.Module, obs_dim: int | None = None) -> Callable[[np.ndarray], np.ndarray]:
    """Deterministic ``obs -> action`` (the squashed mean) of a loaded policy or an actor, for one observation or
    a batch; an observation of the wrong size is a ValueError naming both sizes."""
    actor = policy.actor if isinstance(policy, LoadedPolicy) else policy
    actor.eval()

    def act(obs: np.ndarray) -> np.ndarray:
        o = np.asarray(obs, dtype=np.float32)
        if obs_dim is not None and o.shape[-1] != obs_dim:
            raise ValueError(f"policy expects observations of size {obs_dim}, got shape {o.shape}")
        with torch.no_grad():
            a = actor.act(torch.from_numpy(o).reshape(-1, o.shape[-1]), deterministic=True)
        return a.numpy().reshape(o.shape[:-1] + (-1,))

    return act


def policy_obs_dim(policy: LoadedPolicy) -> int:
    """Observation columns the policy reads: the base's, plus the adapter's extra inputs."""
    return int((policy.info or {}).get("obs_dim") or policy.meta["obs_dim"])
