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


def main(argv: list[str], prog: str = "genrob evaluate") -> int:
    args = tyro.cli(EvaluateArgs, args=argv, prog=prog)
    import torch

    # Evaluation runs the actor on a handful of observations at a time: one intra-op thread is fastest, and a
    # second one spinning against other jobs on a 2-core machine made evaluation several times slower.
    torch.set_num_threads(1)
    from genrob.assets import resolve_base
    from genrob.nn import adapters
    from genrob.nn.adapters import ActorCritic
    from genrob.rl import checkpoint as ckpt
    from genrob.rl.config import _json_object
    from genrob.rl.envs import make_vector_env
    from genrob.rl.evaluate import evaluate_policy
    from genrob.rl.finetune import default_factory
    from genrob.tasks.alignment import alignment_mode

    base = resolve_base(args.base)
    _, _, _, meta = ckpt.load_base(base)
    task = args.task or meta["task"]
    kwargs = _json_object(args.env_kwargs, "env_kwargs")
    if not task.startswith("genrob/") and args.env_kwargs == EvaluateArgs.env_kwargs:
        kwargs = {}
    results = {}
    # A drawer policy on a door or chair reads aligned observations (Direct-Align; adapters record their own).
    base_alignment = alignment_mode(task, int(meta["obs_dim"]), "direct_align")
    # Adapters of one method share one copy of the base and are switched by name; each method gets its own copy.
    bases: dict[str, ActorCritic] = {}
    jobs = [(str(a), adapters.read_adapter_info(a)) for a in args.adapter] or [("base", None)]
    for i, (label, info) in enumerate(jobs):
        family = "base" if info is None else info["method"]
        if info is not None and info.get("train_base"):
            family = f"{family}:{label}"  # it brings its own tuned base: a copy of its own
        if family in ("full", *adapters.NO_ADAPTER) or family not in bases:
            actor, critic, _, _ = ckpt.load_base(base)
            bases[family] = ActorCritic(actor, critic)
        container = bases[family]
        robot, extra, alignment, embodiment = args.robot, (), base_alignment, args.embodiment
        if info is not None:
            robot, extra = info.get("robot", args.robot), tuple(info.get("extra_obs", ()))
            embodiment = info.get("embodiment", args.embodiment)
            alignment = info.get("alignment", "none")
            adapters.load_adapter(label, container, f"a{i}", base_dir=base)
        factory = default_factory(task, robot, args.follower_kwargs, alignment, embodiment)
        envs = make_vector_env(task, args.num_envs, kwargs, "sync", factory, extra)
        result = evaluate_policy(container.actor, envs, args.episodes, seed=args.seed)
        envs.close()
        results[label] = result
        from genrob.rl.trainer import _json_safe

        print(json.dumps(_json_safe({"policy": label, "robot": robot, **{
            k: result[k] for k in ("success_rate", "episode_length", "episode_reward", "episodes")}})))
        if args.per_object:
            for oid, row in result["per_object"].items():
                print(f"  {oid}: {row['success_rate']:.0%} of {row['episodes']} episodes")
    if args.out is not None:
        from genrob.rl.trainer import _json_safe

        ckpt.atomic_write_json(args.out, _json_safe(results))
    return 0
