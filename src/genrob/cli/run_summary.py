"""What ``genrob pretrain`` and ``genrob finetune`` print when a run ends: its final evaluation as one JSON line
(scripts read it), then where the run and its policy are."""

from __future__ import annotations

import json
from pathlib import Path


def print_run_result(run_dir: Path, result: dict | None, policy_label: str) -> int:
    """Print the result of a learning run (``result`` None: it stopped early and can be resumed); exit code 0."""
    if result is None:
        print(f"stopped early; resume with the same command. run: {run_dir}")
        return 0
    from genrob.io import json_safe

    keys = ("success_rate", "episode_length", "episode_reward", "episodes")
    print(json.dumps(json_safe({k: result[k] for k in keys})))
    print(f"run: {run_dir}\n{policy_label}: {run_dir / 'policy'}")
    return 0
