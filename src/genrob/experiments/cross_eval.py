"""Evaluate a finished run's policy on another robot: one cell of Fig 11 (the cross-robot matrix).

``genrob evaluate`` runs an adapter on the robot it was trained for; the cross-robot study needs the same adapter
driven through another robot's follower. This module does exactly that with the learning code's own pieces (the policy
loader ``genrob.rl.policy``, the env builder ``genrob.rl.policy_env``, deterministic evaluation), so the numbers are comparable with the
run's eval.json. Run as ``python -m genrob.experiments.cross_eval --run RUN_DIR --robot ROBOT --episodes N --out F``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path


def evaluate_on(run_dir: Path, robot: str, episodes: int, seed: int, num_envs: int = 5) -> dict:
    """Success / length / reward of ``run_dir``'s policy (its ``policy/`` adapter on its base) on ``robot``."""
    from genrob.io import read_json
    from genrob.rl.evaluate import evaluate_policy
    from genrob.rl.policy import load_run_policy
    from genrob.rl.policy_env import make_policy_envs

    config = read_json(Path(run_dir) / "config.json")
    policy = load_run_policy(run_dir)
    envs = make_policy_envs(config["env"]["task"], robot, num_envs, {"split": "test"}, config.get("alignment", "none"),
                            policy.extra_obs, config.get("follower_kwargs", "{}"),
                            embodiment=config.get("embodiment", "kinematic"))
    try:
        result = evaluate_policy(policy.actor, envs, episodes, seed=seed)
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
