"""Evaluate a finished run's policy on another robot: one cell of Fig 11 (the cross-robot matrix).

``genrob evaluate`` runs an adapter on the robot it was trained for; the cross-robot study needs the same adapter
driven through another robot's follower. This module does exactly that with the learning code's own pieces (base
loading, adapter injection, the follower factory, deterministic evaluation), so the numbers are comparable with the
run's eval.json. Run as ``python -m genrob.experiments.cross_eval --run RUN_DIR --robot ROBOT --episodes N --out F``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path


def load_run_actor(run_dir: Path):
    """(actor, extra observation keys) of a finished run: its ``policy/`` adapter loaded on its base.

    The base may be ``shipped`` (``genrob.assets``); the adapter's fingerprint check guards against a base that
    changed since the run was trained.
    """
    from genrob.assets import resolve_base
    from genrob.nn import adapters
    from genrob.rl import checkpoint as ckpt

    run_dir = Path(run_dir)
    config = ckpt.read_json(run_dir / "config.json")
    base = resolve_base(config["base"])
    actor, critic, _, _ = ckpt.load_base(base)
    container = adapters.ActorCritic(actor, critic)
    info = adapters.load_adapter(run_dir / "policy", container, "run", base_dir=base)
    return container.actor, tuple(info.get("extra_obs") or config.get("extra_obs") or ())


def evaluate_on(run_dir: Path, robot: str, episodes: int, seed: int, num_envs: int = 5) -> dict:
    """Success / length / reward of ``run_dir``'s policy (its ``policy/`` adapter on its base) on ``robot``."""
    from genrob.rl import checkpoint as ckpt
    from genrob.rl.envs import make_vector_env
    from genrob.rl.evaluate import evaluate_policy
    from genrob.rl.finetune import default_factory

    config = ckpt.read_json(run_dir / "config.json")
    actor, extra = load_run_actor(run_dir)
    task = config["env"]["task"]
    factory = default_factory(task, robot, config.get("follower_kwargs", "{}"), config.get("alignment", "none"),
                              config.get("embodiment", "kinematic"))
    envs = make_vector_env(task, num_envs, {"split": "test"}, "sync", factory, extra)
    try:
        result = evaluate_policy(actor, envs, episodes, seed=seed)
    finally:
        envs.close()
    result.pop("per_episode", None)
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in result.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m genrob.experiments.cross_eval", description=__doc__.split("\n")[0])
    parser.add_argument("--run", type=Path, required=True, help="finished run folder (with policy/ and config.json)")
    parser.add_argument("--robot", required=True, help="robot to evaluate on")
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=None, help="evaluation seed (default: the run's seed + 10000)")
    parser.add_argument("--out", type=Path, required=True, help="JSON file to write")
    args = parser.parse_args(argv)
    import torch

    torch.set_num_threads(1)  # small-batch inference: one thread is fastest (see genrob.cli.evaluate)
    from genrob.experiments.runs import read_json, write_json

    config = read_json(args.run / "config.json") or {}
    seed = args.seed if args.seed is not None else int(config.get("train", {}).get("seed", 0)) + 10_000
    result = evaluate_on(args.run, args.robot, args.episodes, seed)
    write_json(args.out, {"robot": args.robot, **result})
    print(json.dumps({"robot": args.robot, **{k: result.get(k) for k in ("success_rate", "episodes")}}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
