"""Fig 8 media of a finished run: one deterministic test episode as a short MP4 plus a few PNG frames.

The report shows, per robot, what the tables summarise: the whole-body robot drawn following the hand while the
run's policy (its adapter on its base, or the base alone for Direct-Transfer) opens a held-out drawer. One episode
at 640x480 (large enough to see the fingers on the handle, as in `genrob demo`) costs about as
much as one evaluation episode plus rendering, so it runs after every fine-tuning run by default and can be
switched off (grid key ``media = false``, ``genrob experiment --no-media``).

Which episode: one the final evaluation counted, replayed alone with the same seeds and the deterministic action
(see ``replay_plan``): a successful one if there was any, else the first. ``media/info.json`` records the seed,
cabinet, outcome and whether it matched the evaluation's record; it is written last and marks the media complete.

``embodiment="physical"`` renders a run trained on the kinematic follower with the robot physically simulated
instead (the robot's own body and fingers execute the run's policy; ``genrob demo`` does so by default, so its
Fig 8 shows the robot itself opening the drawer). ``info.json`` then records ``embodiment: physical`` beside the
run's own, the report labels the panel so, and the replayed episode's outcome is the physical one (it is not
compared with the kinematic evaluation's record; up to :data:`OTHER_EMBODIMENT_TRIES` episodes from the chosen
one on are played and the first the robot opens is kept).

Run as ``python -m genrob.experiments.media --run RUN_DIR`` (the experiment run function does so, in a subprocess).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from genrob.experiments import runs as layout

VIDEO = "rollout.mp4"
INFO = "info.json"
WIDTH, HEIGHT = 640, 480
#: Episodes tried when the robot is shown in another embodiment than it trained in: the evaluation's record does
#: not say which episodes the other embodiment succeeds on, so the first success of a few is shown (else the last).
OTHER_EMBODIMENT_TRIES = 3


def media_complete(run_dir: Path) -> bool:
    """True once ``write_media`` finished for this run (its info.json exists)."""
    return (Path(run_dir) / layout.MEDIA / INFO).is_file()


def replay_plan(config: dict, evaluation: dict | None) -> dict:
    """Which evaluated episode to replay: ``{"seed", "skip", "success", "length"}``.

    ``evaluate_policy`` splits the episodes over its env copies: copy ``i`` runs ``quota[i]`` of them, listed after
    those of the copies before it; it starts from seed ``seed0 + i`` and later episodes continue that env's random
    stream. So the ``k``-th episode of copy ``i`` replays alone as: reset with ``seed0 + i``, run ``skip = k``
    episodes unrendered (each next reset unseeded), then render one. We take the successful episode that needs the
    fewest skipped episodes (a picture of the skill working), else copy 0's first episode.
    """
    from genrob.rl.evaluate import episode_quota

    seed0 = int(config.get("train", {}).get("seed", 0)) + 10_000
    n = int(config.get("env", {}).get("eval_num_envs", 1)) or 1
    per = (evaluation or {}).get("per_episode", {})
    success, length = per.get("success") or [], per.get("length") or []
    if not success:
        return {"seed": seed0, "skip": 0, "success": None, "length": None}
    start, best = 0, None
    for i, q in enumerate(episode_quota(len(success), n)):
        for k in range(q):
            if success[start + k] and (best is None or k < best[2]):
                best = (start + k, i, k)
        start += q
    index, copy, skip = best if best is not None else (0, 0, 0)
    return {"seed": seed0 + copy, "skip": skip, "success": success[index],
            "length": length[index] if index < len(length) else None}


def write_media(run_dir: Path | str, width: int = WIDTH, height: int = HEIGHT, frames: int = 3,
                seed: int | None = None, embodiment: str | None = None) -> list[Path]:
    """Render one test episode of ``run_dir``'s policy into ``run_dir/media/``; returns the files written.

    ``embodiment``: how the robot is shown (``None``: as the run was trained, else ``kinematic`` or ``physical``).
    """
    import numpy as np
    import torch

    from genrob.policies import CallablePolicy
    from genrob.rl.policy import as_action_fn, load_run_policy
    from genrob.rollout import run_episode
    from genrob.sim.video import write_mp4

    run_dir = Path(run_dir)
    if frames < 0 or width < 16 or height < 16:
        raise ValueError(f"media: frames must be >= 0 and the size at least 16x16, got {frames}, {width}x{height}")
    config = layout.read_json(run_dir / layout.CONFIG)
    if config is None:
        raise FileNotFoundError(f"{run_dir} has no {layout.CONFIG}: not a run folder")
    from genrob.embodiment.registry import DEFAULT, names

    trained = config.get("embodiment", DEFAULT)
    shown = embodiment or trained
    if shown not in names():
        raise ValueError(f"media: embodiment must be one of {', '.join(names())}, got {shown!r}")
    if shown != trained and config.get("robot", "hand") == "hand":
        raise ValueError(f"media: {run_dir} is a hand run; only a whole-body robot can be shown {shown}")
    policy = load_run_policy(run_dir)
    plan = replay_plan(config, layout.read_json(run_dir / layout.EVAL))
    if seed is not None:
        plan = {"seed": seed, "skip": 0, "success": None, "length": None}
    env = _render_env({**config, "embodiment": shown}, policy.extra_obs, width, height)
    torch.set_num_threads(1)
    try:
        act = CallablePolicy(as_action_fn(policy))
        tries = 1 if shown == trained else OTHER_EMBODIMENT_TRIES
        for shown_episode in range(plan["skip"] + tries):  # the episodes before the chosen one, unrendered, then it
            ep = run_episode(env, act, seed=plan["seed"] if shown_episode == 0 else None,
                             render=shown_episode >= plan["skip"])
            if shown_episode >= plan["skip"] and ep.success:
                break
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
    # Success is what must agree; lengths after an autoreset may differ by a step in the evaluation's count.
    # A different embodiment is a different episode: nothing to match.
    matches = None if plan["success"] is None or shown != trained else bool(ep.success) == bool(plan["success"])
    layout.write_json(out / INFO, {
        "seed": plan["seed"], "episode_after_seed": shown_episode, "object_id": ep.object_id,
        "success": bool(ep.success), "length": ep.length, "reward": round(float(ep.reward), 2),
        "matches_evaluation": matches, "evaluation_length": plan["length"], "robot": config.get("robot"),
        "method": config.get("method"), "size": [width, height], "files": [p.name for p in written],
        "embodiment": shown, "trained_embodiment": trained,
    })
    return written


def _render_env(config: dict, extra: tuple[str, ...], width: int, height: int):
    """The run's env (``genrob.rl.policy_env``: follower, alignment, extra inputs) on the test split, rendering;
    for a robot the follower draws the robot too; a physical robot is filmed by the ``robot`` camera (robot and
    drawer fronts; the ``overview`` one sees the drawers edge-on)."""
    from genrob.rl.policy_env import make_policy_env

    robot = config.get("robot", "hand")
    embodiment = config.get("embodiment", "kinematic")
    view = dict(camera="front") if robot == "hand" else dict(camera="overview", visualize=True)
    if embodiment == "physical":  # the robot is in the scene itself: nothing to draw on top
        view = dict(camera="robot")
    return make_policy_env(config["env"]["task"], robot,
                           dict(split="test", render_mode="rgb_array", width=width, height=height, **view),
                           config.get("alignment", "none"), extra, config.get("follower_kwargs", "{}"),
                           embodiment=embodiment)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m genrob.experiments.media", description=__doc__.split("\n")[0])
    parser.add_argument("--run", type=Path, required=True, help="finished run folder (config.json, policy/)")
    parser.add_argument("--width", type=int, default=WIDTH)
    parser.add_argument("--height", type=int, default=HEIGHT)
    parser.add_argument("--frames", type=int, default=3, help="PNG frames besides the video (evenly spaced)")
    parser.add_argument("--seed", type=int, default=None, help="episode seed (default: see the module doc)")
    parser.add_argument("--embodiment", choices=("kinematic", "physical"), default=None,
                        help="show the robot this way (default: as the run was trained)")
    args = parser.parse_args(argv)
    files = write_media(args.run, args.width, args.height, args.frames, args.seed, args.embodiment)
    info = json.loads((args.run / layout.MEDIA / INFO).read_text())
    print(f"media: {len(files)} files in {args.run / layout.MEDIA} ({info['object_id']}, seed {info['seed']} + "
          f"{info['episode_after_seed']} episodes, success={info['success']}, {info['length']} steps)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
