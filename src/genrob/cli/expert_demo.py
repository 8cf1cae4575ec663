"""``genrob expert-demo`` (also ``genrob demo --expert``): the scripted expert on the held-out cabinets.

A success table and a video in about a minute: proves the simulation stack (procedural scenes, physics, reward,
success, rendering) works on this machine without any learning.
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


def main(argv: list[str], prog: str = "genrob expert-demo") -> int:
    args = tyro.cli(DemoArgs, args=argv, prog=prog)
    if args.episodes < 1:
        raise ValueError(f"episodes={args.episodes} must be >= 1")
    import numpy as np
    from tqdm import tqdm

    from genrob.io import atomic_write_text, ensure_writable_dir
    from genrob.policies import ScriptedPolicy
    from genrob.rollout import run_episode
    from genrob.scenes.catalog import cabinet_ids
    from genrob.sim.video import write_mp4
    from genrob.tasks.drawer import OpenDrawerEnv

    out = ensure_writable_dir(args.out)
    ids = cabinet_ids("test")
    env = OpenDrawerEnv(split="test", render_mode="rgb_array" if args.video else None, width=480, height=360)
    policy = ScriptedPolicy()
    rows, frames = [], []
    with tqdm(total=len(ids) * args.episodes, desc="demo: scripted expert, test cabinets", unit="ep") as bar:
        for k, cid in enumerate(ids):
            eps = []
            for e in range(args.episodes):
                keep = args.video and e == 0 and k < 4
                eps.append(run_episode(env, policy, seed=args.seed + 1000 * k + e, options={"cabinet_id": cid},
                                       render=keep))
                if keep:
                    frames += eps[-1].frames
                bar.update(1)
            rows.append((cid, env.scene.spec.handle.kind, np.mean([x.success for x in eps]),
                         np.mean([x.length for x in eps]), np.mean([x.reward for x in eps])))
    lines = ["| cabinet | handle | success | length | reward |", "|---|---|---|---|---|"]
    lines += [f"| {c} | {h} | {s:.0%} | {ln:.1f} | {r:.1f} |" for c, h, s, ln, r in rows]
    total = np.mean([r[2] for r in rows])
    lines.append(f"| **all** | | **{total:.0%}** | {np.mean([r[3] for r in rows]):.1f} | "
                 f"{np.mean([r[4] for r in rows]):.1f} |")
    table = "\n".join(lines)
    print(table)
    atomic_write_text(out / "demo_table.md", table + "\n")
    if frames:
        path = write_mp4(frames, out / "demo.mp4")
        print(f"video: {path}")
    env.close()
    return 0
