"""``genrob evaluate``: a base policy, alone or with one or more adapters (switched at run time), on held-out
objects with the deterministic (mean) action."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import tyro


@dataclass
class EvaluateArgs:
    """Evaluate a base policy (optionally with adapters) and print success / length / reward."""

    base: str
    """Base policy folder (``runs/.../policy`` of a pre-training run), or ``shipped`` for the one genrob ships."""
    adapter: tuple[str, ...] = ()
    """Adapter folders to evaluate one after another on the same base (switching adapters at run time)."""
    robot: str = "hand"
    """Robot whose follower wraps the env (``hand`` = the plain hand task); ignored for adapters that name one."""
    task: str | None = None
    """Task id; None = the base's task."""
    episodes: int = 100
    """Episodes per policy."""
    num_envs: int = 5
    """Parallel evaluation envs."""
    env_kwargs: str = '{"split": "test"}'
    """JSON keyword arguments of the evaluation env (default: the held-out cabinets)."""
    follower_kwargs: str = "{}"
    """JSON keyword arguments of the follower (FollowerConfig)."""
    embodiment: str = "kinematic"
    """'kinematic' (the follower) or 'physical' (the robot simulated); ignored for adapters that name one."""
    seed: int = 10_000
    """Evaluation seed."""
    out: Path | None = None
    """Write the results here as JSON."""
    per_object: bool = False
    """Also print each object's (cabinet, door or chair id) success rate: which objects a policy fails on."""
    dtype: str = "auto"
    """The networks' arithmetic: 'auto' (bf16 only where the CPU multiplies it natively and it measured faster),
    'fp32' or 'bf16' (``genrob.compute``; ``genrob doctor`` shows the pick)."""


def main(argv: list[str], prog: str = "genrob evaluate") -> int:
    args = tyro.cli(EvaluateArgs, args=argv, prog=prog)
    import torch

    # Evaluation runs the actor on a handful of observations at a time: one intra-op thread is fastest, and a
    # second one spinning against other jobs on a 2-core machine made evaluation several times slower.
    torch.set_num_threads(1)
    from genrob.io import atomic_write_json, json_object, json_safe
    from genrob.nn import adapters
    from genrob.rl.evaluate import evaluate_policy
    from genrob.rl.policy import load_policy
    from genrob.rl.policy_env import make_policy_envs

    import sys

    from genrob.compute import check_dtype, describe, dtype_for, record

    check_dtype(args.dtype)
    base = load_policy(args.base, dtype=args.dtype)
    task = args.task or base.meta["task"]
    kwargs = json_object(args.env_kwargs, "env_kwargs")
    if not task.startswith("genrob/") and args.env_kwargs == EvaluateArgs.env_kwargs:
        kwargs = {}
    results = {}
    # Adapters of one method share one copy of the base and are switched by name; each method gets its own copy,
    # and so does an adapter that brings its own tuned base or that is the whole network (full, direct).
    shared: dict[str, object] = {}
    jobs = [(str(a), adapters.read_adapter_info(a)) for a in args.adapter] or [("base", None)]
    for i, (label, info) in enumerate(jobs):
        if info is None:
            policy = load_policy(args.base, task=task, dtype=args.dtype)
        else:
            own = info.get("train_base") or not adapters.family_of(info["method"]).adds_layers
            key = info["method"] + (f":{label}" if own else "")
            policy = load_policy(args.base, label, container=shared.get(key), adapter_name=f"a{i}", dtype=args.dtype)
            shared[key] = policy.container
        robot = policy.robot or args.robot
        embodiment = policy.embodiment or args.embodiment
        envs = make_policy_envs(task, robot, args.num_envs, kwargs, policy.alignment, policy.extra_obs,
                                args.follower_kwargs, embodiment=embodiment)
        result = evaluate_policy(policy.actor, envs, args.episodes, seed=args.seed)
        envs.close()
        results[label] = result
        print(json.dumps(json_safe({"policy": label, "robot": robot, **{
            k: result[k] for k in ("success_rate", "episode_length", "episode_reward", "episodes")}})))
        if args.per_object:
            for oid, row in result["per_object"].items():
                print(f"  {oid}: {row['success_rate']:.0%} of {row['episodes']} episodes")
    if args.out is not None:
        atomic_write_json(args.out, json_safe(results))
    print(describe(record(dtype_for(args.dtype))), file=sys.stderr)  # how these numbers were computed
    return 0
