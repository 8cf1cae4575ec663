"""``genrob deploy``: run an export (``genrob export``) with the torch-free runtime on a simulated robot.

A real robot is driven from Python through ``genrob.deploy.interface.RobotInterface`` (docs/deploy.md); this
command runs the same loop against a simulated one and reports success like ``genrob evaluate``.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

import tyro


@dataclass
class DeployArgs:
    """Run an exported policy in the runtime against a simulated robot; print success, length, refusals."""

    export: Path
    """Export folder (policy.onnx + policy.json)."""
    sim: bool = False
    """Drive the physically simulated robot (the only target this command has; real robots: the Python API)."""
    robot: str | None = None
    """Robot to simulate; must be the export's (checked); None = the export's."""
    episodes: int = 50
    """Episodes to run."""
    num_envs: int = 5
    """Env copies the episodes are split over, seeded as ``genrob evaluate`` seeds its vector env."""
    seed: int = 10_000
    """Seed (``genrob evaluate``'s default, so the two see the same objects and starts)."""
    env_kwargs: str = '{"split": "test"}'
    """JSON keyword arguments of the task env (default: the held-out objects)."""
    follower_kwargs: str = "{}"
    """JSON FollowerConfig fields for base placement at reset (as ``genrob evaluate --embodiment physical``)."""
    max_faults: int = 5
    """Consecutive refused steps after which the runtime stops an episode."""
    ik_pos_bound: float = 0.02
    """Largest IK miss (m) still sent as a best-effort step."""
    ik_rot_bound: float = 0.2
    """Largest IK orientation miss (rad) still sent as a best-effort step."""
    out: Path | None = None
    """Write the results (with per-episode lists) here as JSON."""
    verbose: bool = False
    """Log every refused step."""


def main(argv: list[str], prog: str = "genrob deploy") -> int:
    args = tyro.cli(DeployArgs, args=argv, prog=prog)
    from genrob.deploy.manifest import read_manifest
    from genrob.deploy.safety import SafetyConfig
    from genrob.deploy.sim import run_sim_episodes
    from genrob.io import json_object

    if not args.sim:
        raise ValueError("genrob deploy drives simulated robots only (--sim); wire a real robot through "
                         "genrob.deploy.interface.RobotInterface, see docs/deploy.md")
    spec = read_manifest(args.export)
    named = args.robot
    if named is not None and named.lower().endswith(".json"):
        from genrob.robots.spec import read_spec

        named = read_spec(named)["name"]
    if named is not None and named != spec["robot"]["name"]:
        raise ValueError(f"export {args.export} was made for robot {spec['robot']['name']!r}, not {args.robot!r}")
    logging.basicConfig(level=logging.WARNING if args.verbose else logging.ERROR, format="%(name)s: %(message)s")
    safety = SafetyConfig(max_faults=args.max_faults, ik_pos_bound=args.ik_pos_bound,
                          ik_rot_bound=args.ik_rot_bound)
    result = run_sim_episodes(args.export, args.episodes, args.num_envs, args.seed,
                              json_object(args.env_kwargs, "env_kwargs"),
                              json_object(args.follower_kwargs, "follower_kwargs"), safety)
    per = result["per_episode"]
    print(json.dumps({"policy": str(args.export), "robot": spec["robot"]["name"], "runtime": "onnx",
                      "success_rate": result["success_rate"], "episode_length": result["episode_length"],
                      "episodes": result["episodes"],
                      "success_strict_rate": sum(per["success_strict"]) / max(1, len(per["success_strict"])),
                      "infeasible_steps": sum(per["infeasible_steps"]), "refused_steps": sum(per["refused_steps"]),
                      "stopped_episodes": sum(per["stopped"])}))
    if args.out is not None:
        from genrob.io import atomic_write_bytes  # not rl.checkpoint: that one imports torch

        atomic_write_bytes(args.out, (json.dumps(result, indent=2) + "\n").encode())
    return 0
