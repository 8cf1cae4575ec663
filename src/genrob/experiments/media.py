"""Fig 8 media of a finished run: one deterministic test episode as a short MP4 plus a few PNG frames.

The report shows, per robot, what the tables summarise: the whole-body robot drawn following the hand while the
run's policy (its adapter on its base, or the base alone for Direct-Transfer) opens a held-out drawer. One episode
at 320x240 costs about as much as one evaluation episode plus rendering, so it runs after every fine-tuning run by
default and can be switched off (grid key ``media = false``, ``genrob experiment --no-media``).

Which episode: the final evaluation resets env copy ``i`` with seed ``seed0 + i`` (``genrob.rl.evaluate``), so the
first episode of each copy can be replayed alone with the same seed and deterministic action. We replay the first
of those whose evaluation succeeded (a picture of the skill working), else copy 0's. ``media/info.json`` records
the seed, cabinet and outcome; it is written last and marks the media as complete.

Run as ``python -m genrob.experiments.media --run RUN_DIR`` (the experiment run function does so, in a subprocess).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from genrob.experiments import runs as layout

VIDEO = "rollout.mp4"
INFO = "info.json"
WIDTH, HEIGHT = 320, 240


def media_complete(run_dir: Path) -> bool:
    """True once ``write_media`` finished for this run (its info.json exists)."""
    return (Path(run_dir) / layout.MEDIA / INFO).is_file()


def replay_seed(config: dict, evaluation: dict | None) -> tuple[int, bool | None]:
    """(seed, success the evaluation recorded for it or None) of the episode worth replaying.

    Mirrors ``evaluate_policy``'s split of episodes over env copies: copy ``i`` runs ``quota[i]`` episodes, listed
    after those of the copies before it, and its first one starts from ``seed0 + i``.
    """
    seed0 = int(config.get("train", {}).get("seed", 0)) + 10_000
    n = int(config.get("env", {}).get("eval_num_envs", 1)) or 1
    per = (evaluation or {}).get("per_episode", {}).get("success") or []
    episodes = len(per)
    if not episodes:
        return seed0, None
    quota = [episodes // n + (1 if i < episodes % n else 0) for i in range(n)]
    first, index = [], 0
    for q in quota:
        if q:
            first.append(index)
        index += q
    for i, idx in enumerate(first):
        if per[idx]:
            return seed0 + i, True
    return seed0, bool(per[0]) if per[0] is not None else None


def write_media(run_dir: Path | str, width: int = WIDTH, height: int = HEIGHT, frames: int = 3,
                seed: int | None = None) -> list[Path]:
    """Render one test episode of ``run_dir``'s policy into ``run_dir/media/``; returns the files written."""
    import numpy as np
    import torch

    from genrob.experiments.cross_eval import load_run_actor
    from genrob.policies import CallablePolicy
    from genrob.rollout import run_episode
    from genrob.sim.video import write_mp4

    run_dir = Path(run_dir)
    if frames < 0 or width < 16 or height < 16:
        raise ValueError(f"media: frames must be >= 0 and the size at least 16x16, got {frames}, {width}x{height}")
    config = layout.read_json(run_dir / layout.CONFIG)
    if config is None:
        raise FileNotFoundError(f"{run_dir} has no {layout.CONFIG}: not a run folder")
    actor, extra = load_run_actor(run_dir)
    chosen, expected = replay_seed(config, layout.read_json(run_dir / layout.EVAL))
    seed = chosen if seed is None else seed
    env = _render_env(config, extra, width, height)
    torch.set_num_threads(1)

    def act(obs):
        with torch.no_grad():
            return actor.act(torch.as_tensor(obs, dtype=torch.float32)[None], deterministic=True)[0].numpy()

    actor.eval()
    try:
        ep = run_episode(env, CallablePolicy(act), seed=seed, render=True)
        fps = int(env.metadata.get("render_fps", 20))
    finally:
        env.close()
    out = run_dir / layout.MEDIA
    out.mkdir(parents=True, exist_ok=True)
    (out / INFO).unlink(missing_ok=True)
    written = [write_mp4(ep.frames, out / VIDEO, fps=fps)]
    import imageio.v2 as imageio

    picks = np.linspace(0, len(ep.frames) - 1, frames).round().astype(int) if frames else []
    for k, i in enumerate(dict.fromkeys(int(i) for i in picks)):
        path = out / f"frame_{k}.png"
        imageio.imwrite(path, ep.frames[i])
        written.append(path)
    layout.write_json(out / INFO, {
        "seed": seed, "cabinet_id": ep.cabinet_id, "success": bool(ep.success), "length": ep.length,
        "reward": round(float(ep.reward), 2), "evaluation_success": expected, "robot": config.get("robot"),
        "method": config.get("method"), "size": [width, height], "files": [p.name for p in written],
    })
    return written


def _render_env(config: dict, extra: tuple[str, ...], width: int, height: int):
    """The run's task on the test cabinets, rendering; for a robot the follower draws the robot too."""
    import gymnasium as gym

    import genrob  # noqa: F401  (registers the tasks)
    from genrob.rl.config import _json_object
    from genrob.tasks.registry import resolve_task

    task = resolve_task(config["env"]["task"])
    robot = config.get("robot", "hand")
    kwargs = dict(split="test", render_mode="rgb_array", width=width, height=height)
    if robot == "hand":
        env = gym.make(task, camera="front", **kwargs)
    else:
        from genrob.embodiment import make_follower_env
        from genrob.embodiment.follower import FollowerConfig

        follower = FollowerConfig(**_json_object(config.get("follower_kwargs", "{}"), "follower_kwargs"))
        env = make_follower_env(task, robot, follower, visualize=True, camera="overview", **kwargs)
    if extra:
        from genrob.rl.envs import InfoToObservation

        env = InfoToObservation(env, extra)
    return env


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m genrob.experiments.media", description=__doc__.split("\n")[0])
    parser.add_argument("--run", type=Path, required=True, help="finished run folder (config.json, policy/)")
    parser.add_argument("--width", type=int, default=WIDTH)
    parser.add_argument("--height", type=int, default=HEIGHT)
    parser.add_argument("--frames", type=int, default=3, help="PNG frames besides the video (evenly spaced)")
    parser.add_argument("--seed", type=int, default=None, help="episode seed (default: see the module doc)")
    args = parser.parse_args(argv)
    files = write_media(args.run, args.width, args.height, args.frames, args.seed)
    info = json.loads((args.run / layout.MEDIA / INFO).read_text())
    print(f"media: {len(files)} files in {args.run / layout.MEDIA} ({info['cabinet_id']}, seed {info['seed']}, "
          f"success={info['success']}, {info['length']} steps)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
