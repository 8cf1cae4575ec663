"""``genrob expert-demo`` (also ``genrob demo --expert``): the scripted expert on the held-out cabinets.

A success table and a video in about a minute: proves the simulation stack (procedural scenes, physics, reward,
success, rendering) works on this machine without any learning.

With ``--robot R`` the robot follows the expert's hand (strict feasibility, the follower's defaults) and the
table shows robot success and the infeasible steps by reward stage: what a robot can do with a competent hand
policy, i.e. a kinematic ceiling for its adapters. ``--gain`` slows the expert down (0.6 is its default).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import tyro


@dataclass
class DemoArgs:
    """Run the scripted expert on the test cabinets, print a success table and write a video."""

    episodes: int = 3
    """Episodes per test cabinet."""
    out: Path = Path("out/expert-demo")
    """Output folder (video and table)."""
    seed: int = 0
    """First episode seed."""
    video: bool = True
    """Write a video of the first episode of each of a few cabinets."""
    robot: str = "hand"
    """Robot that follows the expert's hand (``hand``: none); see ``genrob robots list``."""
    embodiment: str = "kinematic"
    """With --robot: 'kinematic' (the robot follows the expert's hand by IK) or 'physical' (the robot itself
    executes the expert's actions with its own body and fingers; success = the drawer opened by the robot)."""
    gain: float = 0.6
    """Expert speed: the fraction of the remaining joint error servoed per step (lower is slower)."""
    objects: str | None = None
    """A furniture catalog (`genrob scenes import`): its test-split cabinets instead of the procedural ones."""
    split: str = "test"
    """Which split's cabinets: 'test' (default), 'train', 'all', or for a catalog also 'val'."""


def main(argv: list[str], prog: str = "genrob expert-demo") -> int:
    args = tyro.cli(DemoArgs, args=argv, prog=prog)
    if args.episodes < 1:
        raise ValueError(f"episodes={args.episodes} must be >= 1")
    if not 0 < args.gain <= 1:
        raise ValueError(f"gain={args.gain} must be in (0, 1]")
    import numpy as np
    from tqdm import tqdm

    from collections import Counter

    from genrob.io import atomic_write_text, ensure_writable_dir
    from genrob.policies import ScriptedPolicy
    from genrob.rollout import run_episode
    from genrob.scenes.procedural.named_cabinets import cabinet_ids
    from genrob.sim.video import write_mp4
    from genrob.tasks.cabinet_reward import STAGE_NAMES
    from genrob.tasks.drawer import OpenDrawerEnv

    out = ensure_writable_dir(args.out)
    ids = cabinet_ids(args.split) if args.objects is None else []
    render = dict(render_mode="rgb_array" if args.video else None, width=480, height=360)
    if args.objects is not None:
        from genrob.scenes.imported.furniture_catalog import read_catalog

        ids = read_catalog(args.objects).ids(args.split, "drawer")
        render["objects"] = args.objects
    if args.robot == "hand":
        env = OpenDrawerEnv(split=args.split, **render)
    elif args.embodiment == "physical":
        from genrob.embodiment import make_physical_env

        env = make_physical_env("genrob/OpenDrawer-v0", args.robot, camera="robot", split=args.split, **render)
    else:
        from genrob.embodiment import make_follower_env

        env = make_follower_env("genrob/OpenDrawer-v0", args.robot, visualize=args.video, camera="overview",
                                split=args.split, **render)
    policy = ScriptedPolicy(gain=args.gain)
    stage_counts = Counter()
    rows, frames = [], []
    with tqdm(total=len(ids) * args.episodes, desc="demo: scripted expert, test cabinets", unit="ep") as bar:
        for k, cid in enumerate(ids):
            eps = []
            for e in range(args.episodes):
                keep = args.video and e == 0 and k < 4
                eps.append(run_episode(env, policy, seed=args.seed + 1000 * k + e, options={"cabinet_id": cid},
                                       render=keep, infeasible=stage_counts))
                if keep:
                    frames += eps[-1].frames
                bar.update(1)
            rows.append((cid, env.unwrapped.scene.spec.handle_kind(0), np.mean([x.success for x in eps]),
                         np.mean([x.length for x in eps]), np.mean([x.reward for x in eps])))
    lines = ["| cabinet | handle | success | length | reward |", "|---|---|---|---|---|"]
    lines += [f"| {c} | {h} | {s:.0%} | {ln:.1f} | {r:.1f} |" for c, h, s, ln, r in rows]
    total = np.mean([r[2] for r in rows])
    lines.append(f"| **all** | | **{total:.0%}** | {np.mean([r[3] for r in rows]):.1f} | "
                 f"{np.mean([r[4] for r in rows]):.1f} |")
    if args.robot != "hand":
        stages = ", ".join(f"{STAGE_NAMES[k]} {v}" for k, v in sorted(stage_counts.items())) or "none"
        rule = ("the drawer opened by the physically simulated robot" if args.embodiment == "physical" else
                "task success with a feasible trajectory")
        mode = " (physical)" if args.embodiment == "physical" else ""
        lines.append(f"\nrobot {args.robot}{mode}, expert gain {args.gain}: success = {rule}; "
                     f"infeasible steps by reward stage: {stages}")
    table = "\n".join(lines)
    print(table)
    atomic_write_text(out / "demo_table.md", table + "\n")
    if frames:
        path = write_mp4(frames, out / "demo.mp4")
        print(f"video: {path}")
    env.close()
    return 0
