"""A training run's compute path: the dtype it keeps across resumes, and the record in its config.json.

A run computes in the dtype ``genrob.compute`` picks for its request, except that a resumed run keeps the dtype its
config.json records (a run started in bf16 on one machine and resumed on another stays bf16) unless the request
names another dtype explicitly; either way one line says what happened. The record (``compute_record``) is the
``compute`` block of config.json: dtype, compiled update, learner threads, CPU model and flags, each with the
reason it was chosen.
"""

from __future__ import annotations

import sys
from pathlib import Path

from genrob import compute
from genrob.io import read_json
from genrob.rl import checkpoint as ckpt


def recorded_dtype(config: dict) -> str | None:
    """The dtype a run's config.json says it computed in: ``compute.dtype``, or an older run's ``net.bf16``."""
    rec = (config.get("compute") or {}).get("dtype")
    if rec in ("fp32", "bf16"):
        return rec
    net = config.get("net") or {}
    if isinstance(net.get("bf16"), bool):
        return "bf16" if net["bf16"] else "fp32"
    return None


def run_dtype(run_dir: str | Path, request: str, resume: bool, choose=compute.dtype_for) -> compute.DtypeChoice:
    """The dtype for a run in ``run_dir`` asked for as ``request`` (``choose``: the machine's pick for a request)."""
    choice = choose(request)
    run_dir = Path(run_dir)
    if not resume or not (run_dir / "config.json").is_file() or ckpt.latest_checkpoint(run_dir) is None:
        return choice
    recorded = recorded_dtype(read_json(run_dir / "config.json"))
    if recorded is None or recorded == choice.dtype:
        return choice
    if request == "auto":
        print(f"resuming {run_dir.name} in the dtype it recorded, {recorded} (auto would pick {choice.dtype} on this "
              f"CPU: {choice.reason}); pass --net.dtype {choice.dtype} to switch", file=sys.stderr)
        return compute.DtypeChoice(recorded, request, f"recorded by the resumed run (auto here: {choice.dtype})")
    print(f"resuming {run_dir.name}, recorded in {recorded}, in {choice.dtype} as asked", file=sys.stderr)
    return choice


def compute_record(dtype: compute.DtypeChoice, agent, threads_request: int) -> dict:
    """The ``compute`` block of config.json for a run of ``agent`` (``genrob.rl.sac.SACAgent``), with the update
    backend it runs (``sac_backend``: ``genrob.rl.sac_backend``)."""
    threads = compute.choose_threads(threads_request, compute.cpu_info())
    return {**compute.record(dtype, agent.compile_choice, threads), "sac_backend": agent.backend_name}


def planned_updates(train) -> int:
    """Gradient updates a run of ``train`` (``TrainConfig``) plans: (steps after learning starts) x UTD."""
    return int(max(0, train.total_steps - train.learning_starts) * train.utd)
