"""``genrob render``: an MP4 (and optionally PNG frames) of an episode, headless, with a progress bar."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import tyro


@dataclass
class RenderArgs:
    """Render one episode of a policy on a task."""

    policy: str = "scripted"
    """'scripted' (the expert), 'random', 'shipped', a base policy folder, an adapter folder (rendered on the base
    it records) or a fine-tuning run folder (its ``policy/`` adapter on its base)."""
    adapter: str | None = None
    """An adapter folder to load onto the base policy given by ``--policy``."""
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
    """Show a whole-body robot (name from `genrob robots list`, or a robot spec file); default: the robot the
    adapter was trained for, if any."""
    embodiment: str | None = None
    """With a robot: 'kinematic' (the robot drawn following the hand by IK) or 'physical' (the robot itself acts);
    default: the adapter's own, else kinematic."""
    objects: str | None = None
    """A furniture catalog (`genrob scenes import`) to draw the object from instead of the procedural set."""


def main(argv: list[str], prog: str = "genrob render") -> int:
    args = tyro.cli(RenderArgs, args=argv, prog=prog)
    return render(args)


def render(args: RenderArgs) -> int:
    from tqdm import tqdm

    import genrob  # noqa: F401  (registers tasks)
    from genrob.io import ensure_writable_file
    from genrob.policies import CallablePolicy, make_policy
    from genrob.rl.policy_env import make_policy_env
    from genrob.rollout import run_episode
    from genrob.sim.video import write_mp4, write_pngs
    from genrob.tasks.registry import resolve_task

    out = ensure_writable_file(args.out)
    task = resolve_task(args.task)
    loaded = None
    if args.adapter is not None or args.policy not in ("scripted", "random"):
        from genrob.rl.policy import as_action_fn, load_policy, policy_obs_dim, resolve_policy

        loaded = (load_policy(args.policy, args.adapter, task) if args.adapter is not None
                  else resolve_policy(args.policy))
        policy = CallablePolicy(as_action_fn(loaded, policy_obs_dim(loaded)))
    else:
        policy = make_policy(args.policy, seed=args.seed)
    robot = args.robot or (loaded.robot if loaded is not None and loaded.robot != "hand" else None)
    # A named cabinet may be from either split.
    kwargs = dict(split="all" if args.cabinet else args.split, render_mode="rgb_array", width=args.width,
                  height=args.height, camera=args.camera or ("overview" if robot else "front"))
    if args.objects is not None:  # the task's own option: the env reads the catalog (genrob.scenes.objects)
        kwargs["objects"] = args.objects
    embodiment = args.embodiment or (loaded.embodiment if loaded is not None else None) or "kinematic"
    if robot is not None and embodiment == "kinematic":
        kwargs["visualize"] = True
    env = make_policy_env(task, robot or "hand", kwargs, loaded.alignment if loaded else "none",
                          loaded.extra_obs if loaded else (), embodiment=embodiment)
    options = {"object_id": args.cabinet} if args.cabinet else None
    with tqdm(total=env.unwrapped.max_episode_steps, desc=f"render {args.policy}", unit="step") as bar:
        ep = run_episode(env, policy, seed=args.seed, options=options, render=True, progress=bar)
    write_mp4(ep.frames, out, fps=int(env.metadata.get("render_fps", 20)))
    print(f"{ep.object_id}: success={ep.success} length={ep.length} reward={ep.reward:.1f}")
    print(f"video: {out}")
    if args.frames is not None:
        paths = write_pngs(ep.frames, args.frames, every=max(1, args.frame_every))
        print(f"frames: {len(paths)} PNG files in {args.frames}")
    env.close()
    return 0
