"""``genrob render``: an MP4 (and optionally PNG frames) of an episode, headless, with a progress bar."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import tyro


@dataclass
class RenderArgs:
    """Render one episode of a policy on a task."""

    policy: str = "scripted"
    """'scripted' (the expert), 'random', or a checkpoint path."""
    task: str = "genrob/OpenDrawer-v0"
    """Task id."""
    split: str = "test"
    """Cabinet split to draw from: train, test or all."""
    cabinet: str | None = None
    """A specific cabinet id (e.g. cab-17); default: drawn from the split by the seed."""
    seed: int = 0
    """Episode seed."""
    out: Path = Path("out/render/episode.mp4")
    """Output MP4 path."""
    frames: Path | None = None
    """Also write PNG frames into this folder."""
    frame_every: int = 1
    """Keep every n-th frame as PNG."""
    width: int = 640
    height: int = 480
    camera: str | None = None
    """Camera name: front, side or overview (default: front, or overview when a robot is shown)."""
    robot: str | None = None
    """Show a whole-body robot following the hand (name from `genrob robots list`)."""
    objects: str | None = None
    """A furniture catalog (`genrob scenes import`) to draw the object from instead of the procedural set."""


def main(argv: list[str], prog: str = "genrob render") -> int:
    args = tyro.cli(RenderArgs, args=argv, prog=prog)
    return render(args)


def render(args: RenderArgs) -> int:
    import gymnasium as gym
    from tqdm import tqdm

    import genrob  # noqa: F401  (registers tasks)
    from genrob.io import ensure_writable_file
    from genrob.policies import make_policy
    from genrob.rollout import run_episode
    from genrob.sim.video import write_mp4, write_pngs
    from genrob.tasks.registry import resolve_task

    out = ensure_writable_file(args.out)
    task = resolve_task(args.task)
    # A named cabinet may be from either split.
    kwargs = dict(split="all" if args.cabinet else args.split, render_mode="rgb_array", width=args.width, height=args.height, camera=args.camera or ("overview" if args.robot else "front"))
    if args.objects is not None:  # the task's own option: the env reads the catalog (genrob.scenes.objects)
        kwargs["objects"] = args.objects
    if args.robot is not None:
        from genrob.embodiment import make_follower_env

        env = make_follower_env(task, args.robot, visualize=True, **kwargs)
    else:
        env = gym.make(task, **kwargs)
    policy = make_policy(args.policy, seed=args.seed)
    options = {"cabinet_id": args.cabinet} if args.cabinet else None
    with tqdm(total=env.unwrapped.max_episode_steps, desc=f"render {args.policy}", unit="step") as bar:
        ep = run_episode(env, policy, seed=args.seed, options=options, render=True, progress=bar)
    write_mp4(ep.frames, out, fps=int(env.metadata.get("render_fps", 20)))
    print(f"{ep.cabinet_id}: success={ep.success} length={ep.length} reward={ep.reward:.1f}")
    print(f"video: {out}")
    if args.frames is not None:
        paths = write_pngs(ep.frames, args.frames, every=max(1, args.frame_every))
        print(f"frames: {len(paths)} PNG files in {args.frames}")
    env.close()
    return 0
