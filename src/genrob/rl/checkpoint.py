"""Checkpoints on disk, all written atomically (temp file in the same folder + ``os.replace``).

Three kinds:

* **base policy** ``{dir}/model.safetensors`` + ``{dir}/config.json``: actor and twin-critic weights of a
  pre-trained (un-adapted) SAC agent and what is needed to rebuild it (dims, network config, action bounds,
  learned temperature). Small; this is what gets shipped and fine-tuned.
* **adapter** one folder per (robot, task), see ``genrob.nn.adapters`` (PEFT's own format for PEFT methods).
* **training state** ``checkpoints/step_XXXXXXXXX/``: ``trainer.pt`` (all weights incl. targets, optimizer
  moments, counters, RNG states; loaded with ``weights_only=True``), ``replay.safetensors`` and the policy in its
  deployable form. ``checkpoints/latest.json`` names the newest complete one and is replaced last, so a run killed
  mid-write resumes from the previous checkpoint.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import torch

# The file helpers live in genrob.io (so genrob.nn need not import genrob.rl); re-exported for this module's callers.
from genrob.io import (  # noqa: F401
    atomic_save_safetensors,
    atomic_torch_save,
    atomic_write_bytes,
    atomic_write_json,
    load_safetensors,
    load_state_strict,
    read_json,
)

FORMAT = "genrob-sac-base/1"


# ---- base policy ---------------------------------------------------------------------------------------
def save_base(directory: str | Path, actor, critic, log_alpha: torch.Tensor, meta: dict) -> None:
    """Write an un-adapted actor + twin critic as ``model.safetensors`` + ``config.json``."""
    directory = Path(directory)
    tensors = {f"actor.{k}": v for k, v in actor.state_dict().items()}
    tensors |= {f"critic.{k}": v for k, v in critic.state_dict().items()}
    tensors["log_alpha"] = log_alpha.detach().reshape(())
    atomic_save_safetensors(directory / "model.safetensors", tensors, metadata={"format": FORMAT})
    atomic_write_json(directory / "config.json", {"format": FORMAT, **meta})


def load_base(directory: str | Path, dtype: str = "auto"):
    """Rebuild (actor, critic, log_alpha, meta) from a base folder; every mismatch is a ValueError. ``dtype``: the
    networks' arithmetic here (``NetConfig.dtype``), whatever the base was trained in (recorded in its meta)."""
    from genrob.nn.networks import Actor, NetConfig, TwinCritic

    directory = Path(directory)
    if not directory.is_dir():
        raise FileNotFoundError(f"base policy folder not found: {directory}")
    meta = read_json(directory / "config.json")
    if meta.get("format") != FORMAT:
        raise ValueError(f"{directory} is not a genrob base policy (format {meta.get('format')!r}, expected {FORMAT!r})")
    net_fields = dict(meta["net"])
    net_fields["hidden"] = tuple(net_fields["hidden"])
    net_fields.pop("bf16", None)  # how older bases recorded their training dtype
    net_fields["dtype"] = dtype
    net = NetConfig(**net_fields)
    actor = Actor(meta["obs_dim"], meta["act_dim"], net, meta.get("action_low"), meta.get("action_high"))
    critic = TwinCritic(meta["obs_dim"], meta["act_dim"], net)
    tensors = load_safetensors(directory / "model.safetensors")
    split = {"actor": {}, "critic": {}}
    for key, value in tensors.items():
        head, _, rest = key.partition(".")
        if head in split:
            split[head][rest] = value
    load_state_strict(actor, split["actor"], f"actor weights in {directory}")
    load_state_strict(critic, split["critic"], f"critic weights in {directory}")
    if "log_alpha" not in tensors:
        raise ValueError(f"{directory}/model.safetensors lacks log_alpha")
    return actor, critic, tensors["log_alpha"], meta


# ---- training state ------------------------------------------------------------------------------------
def checkpoint_root(run_dir: str | Path) -> Path:
    return Path(run_dir) / "checkpoints"


def latest_checkpoint(run_dir: str | Path) -> Path | None:
    """The newest complete training checkpoint of a run, or None."""
    root = checkpoint_root(run_dir)
    pointer = root / "latest.json"
    if not pointer.is_file():
        return None
    path = root / read_json(pointer)["dir"]
    if not path.is_dir():
        raise ValueError(f"{pointer} names {path.name}, which is missing: the run's checkpoints are damaged")
    return path


def commit_checkpoint(run_dir: str | Path, write, step: int, keep: int = 2) -> Path:
    """Write a checkpoint folder via ``write(tmp_dir)``, publish it with one rename, then prune old ones."""
    root = checkpoint_root(run_dir)
    root.mkdir(parents=True, exist_ok=True)
    final = root / f"step_{step:09d}"
    tmp = Path(tempfile.mkdtemp(dir=root, prefix=f".{final.name}."))
    try:
        write(tmp)
        if final.exists():
            shutil.rmtree(final)
        os.replace(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    atomic_write_json(root / "latest.json", {"dir": final.name, "step": step})
    done = sorted(p for p in root.glob("step_*") if p.is_dir())
    for old in done[: max(0, len(done) - keep)]:
        shutil.rmtree(old, ignore_errors=True)
    for stale in root.glob(".step_*"):  # temp folders of a run killed mid-write
        shutil.rmtree(stale, ignore_errors=True)
    return final
