"""``genrob finetune --robot R --method M --base PATH``: adapt a base policy to a robot (IK feedback reward)."""

from __future__ import annotations

import json

import tyro


def main(argv: list[str], prog: str = "genrob finetune") -> int:
    from genrob.rl.finetune import FinetuneConfig, finetune

    cfg = tyro.cli(FinetuneConfig, args=argv, prog=prog)
    run_dir, result = finetune(cfg)
    if result is None:
        print(f"stopped early; resume with the same command. run: {run_dir}")
        return 0
    from genrob.io import json_safe

    print(json.dumps(json_safe({k: result[k] for k in ("success_rate", "episode_length", "episode_reward", "episodes")})))
    print(f"run: {run_dir}\nadapter: {run_dir / 'policy'}")
    return 0
