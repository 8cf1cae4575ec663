"""Provenance: the checkout's commit (:func:`git_commit`, recorded in every run's config.json and report) and
``policy/provenance.json``: how a shipped policy was made (command, seed, commit, wall-clock, curve, result).

Written at the end of every training run; for a run made before this existed, or to refresh it:

    python -m genrob.rl.provenance runs/OpenDrawer-v0__hand__sac__s0
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from genrob import io as ckpt

SUMMARY = ("success_rate", "episode_length", "episode_reward", "episodes")


def git_commit(short: int | None = None) -> str:
    """The genrob checkout's commit (``short`` hex digits, or all 40), ``unknown`` outside a git checkout."""
    try:
        out = subprocess.run(["git", "rev-parse", *([f"--short={short}"] if short else []), "HEAD"],
                             capture_output=True, text=True, timeout=5, cwd=Path(__file__).parent)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def write_provenance(run_dir: str | Path) -> Path:
    run_dir = Path(run_dir)
    config = ckpt.read_json(run_dir / "config.json")
    final = ckpt.read_json(run_dir / "eval.json")
    rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines() if line.strip()]
    evals = [{"step": r["step"], **{k.removeprefix("eval/"): v for k, v in r.items() if k.startswith("eval/")}}
             for r in rows if any(k.startswith("eval/") for k in r)]
    train = [{"step": r["step"], "success_rate": r.get("charts/success_rate"),
              "episodic_return": r.get("charts/episodic_return"), "elapsed_s": r.get("charts/elapsed_s")}
             for r in rows if "charts/SPS" in r]
    argv = config.get("argv") or []
    from_cli = len(argv) > 1 and argv[1] == config.get("command")  # else it ran through the Python API
    info = {
        "command": " ".join(["genrob", *argv[1:]]) if from_cli else None,
        "argv": config.get("argv"),
        "seed": config.get("train", {}).get("seed"),
        "commit": config.get("commit"),
        "task": config.get("env", {}).get("task"),
        "eval_env_kwargs": config.get("env", {}).get("eval_env_kwargs"),
        "steps": final.get("steps"),
        "wall_clock_s": final.get("wall_clock_s"),
        "final_eval": {k: final.get(k) for k in SUMMARY},
        "eval_curve": evals,
        "train_curve": train,
    }
    path = run_dir / "policy" / "provenance.json"
    ckpt.atomic_write_json(path, info)
    return path


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        print(write_provenance(arg))
