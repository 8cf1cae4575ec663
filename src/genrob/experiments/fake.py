"""A synthetic run function: writes a plausible run folder in milliseconds, without training anything.

It exists so the grid → runner → report machinery can be exercised (in tests, or to preview a report layout with
``genrob experiment GRID --run-fn fake``) independently of the learning code. Numbers are a pure function of
(task, robot, method, seed) and mean nothing. It honours the run-function contract exactly as the real one must:
``config.json`` / ``metrics.jsonl`` / ``checkpoints/`` / ``eval.json`` / ``eval_cross.json``, ``done`` last, and
resuming from the last checkpoint of an unfinished folder.

``spec.args`` understands ``--fake-crash-at STEP``: the first attempt raises after checkpointing STEP (a killed
run), the next one resumes.
"""

from __future__ import annotations

import json
import zlib
from pathlib import Path

from genrob.experiments import runs as layout
from genrob.experiments.grid import RunSpec

#: Synthetic test success by method (then nudged per robot and seed).
_LEVEL = {"sac": 0.7, "direct": 0.3, "full": 0.25, "lora": 0.4, "resadapter": 0.3, "gated_resadapter": 0.35,
          "direct_align": 0.02}
_CHUNKS = 5  # metrics rows / checkpoints per run


def fake_run(spec: RunSpec) -> None:
    run_dir = spec.run_dir
    run_dir.mkdir(parents=True, exist_ok=True)
    crash_at = _crash_step(spec.args)
    budget = max(spec.budget, 0)
    every = max(budget // _CHUNKS, 1)
    start = _last_checkpoint(run_dir)
    layout.write_json(run_dir / layout.CONFIG, {
        "command": f"fake {spec.method} --robot {spec.robot} --seed {spec.seed}", "method": spec.method,
        "robot": spec.robot, "task": spec.task, "seed": spec.seed, "total_steps": budget, "commit": "fake",
        "trainable_params": _params(spec.method),
    })
    rows = [r for r in layout.read_metrics(run_dir / layout.METRICS) if r["step"] <= start]
    with open(run_dir / layout.METRICS, "w") as f:
        for row in rows:
            f.write(json.dumps(row) + "\n")
        step = start
        while step < budget:
            step = min(step + every, budget)
            f.write(json.dumps(_row(spec, step, budget)) + "\n")
            f.flush()
            (run_dir / "checkpoints" / f"step_{step:09d}").mkdir(parents=True, exist_ok=True)
            if crash_at is not None and step >= crash_at and not (run_dir / ".crashed").exists():
                (run_dir / ".crashed").touch()
                raise RuntimeError(f"synthetic crash at step {step}")
    layout.write_json(run_dir / layout.EVAL, _evaluation(spec, spec.robot, spec.eval_episodes))
    if spec.cross_eval:
        results = {r: _evaluation(spec, r, spec.eval_episodes) for r in spec.cross_eval}
        for result in results.values():
            result.pop("per_episode")
        layout.write_json(run_dir / layout.EVAL_CROSS, {"trained_on": spec.robot, "method": spec.method, "task": spec.task,
                                                  "results": results})
    _write_frame(run_dir / layout.MEDIA / "rollout.png", _unit(spec.robot))
    (run_dir / layout.DONE).touch()


def _crash_step(args: tuple[str, ...]) -> int | None:
    if "--fake-crash-at" in args:
        i = args.index("--fake-crash-at")
        return int(args[i + 1])
    return None


def _last_checkpoint(run_dir: Path) -> int:
    steps = [int(p.name.removeprefix("step_")) for p in (run_dir / "checkpoints").glob("step_*")]
    return max(steps, default=0)


def _unit(*key) -> float:
    """A number in [0, 1) that is a pure function of ``key``."""
    return (zlib.crc32("|".join(map(str, key)).encode()) % 10_000) / 10_000


def _success(spec: RunSpec, robot: str) -> float:
    level = _LEVEL.get(spec.method, 0.3) + 0.1 * (_unit(spec.robot) - 0.5) + 0.06 * (_unit(spec.seed, spec.method) - 0.5)
    if robot != spec.robot:
        level -= 0.08
    return min(max(level, 0.0), 1.0)


def _row(spec: RunSpec, step: int, budget: int) -> dict:
    progress = step / max(budget, 1)
    success = _success(spec, spec.robot) * (0.5 + 0.5 * progress)
    return {"step": step, "charts/success_rate": success, "charts/episodic_return": -2000 + 1000 * success,
            "charts/episodic_length": 200 - 80 * success, "losses/qf_loss": 1.0 / (1 + progress)}


def _evaluation(spec: RunSpec, robot: str, episodes: int) -> dict:
    p = _success(spec, robot)
    succ = [_unit(spec.name, robot, i) < p for i in range(episodes)]
    length = [100 + int(60 * _unit(spec.name, "len", i)) if s else 200 for i, s in enumerate(succ)]
    reward = [-5.0 * n - (0 if s else 500) for n, s in zip(length, succ)]
    return {"episodes": episodes, "success_rate": sum(succ) / episodes, "episode_length": sum(length) / episodes,
            "episode_reward": sum(reward) / episodes,
            "per_episode": {"success": succ, "length": length, "reward": reward},
            "trainable_params": _params(spec.method)}


def _params(method: str) -> int:
    return {"direct": 0, "direct_align": 0, "full": 135_698, "sac": 135_698, "lora": 9_232}.get(method, 20_480)


def _write_frame(path: Path, hue: float) -> None:
    """A 48×64 PNG standing in for a rollout frame (matplotlib writes it; no renderer needed)."""
    import numpy as np
    from matplotlib import image

    path.parent.mkdir(parents=True, exist_ok=True)
    img = np.zeros((48, 64, 3))
    img[..., 0], img[..., 1], img[..., 2] = hue, 0.5, 1 - hue
    img[16:32, 24:40] = 1.0
    image.imsave(path, img)
