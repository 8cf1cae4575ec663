"""``genrob pretrain``: SAC on the disembodied hand; the run folder's ``policy/`` is the base for fine-tuning."""

from __future__ import annotations

import json

import tyro


def main(argv: list[str], prog: str = "genrob pretrain") -> int:
    from genrob.rl.pretrain import PretrainConfig, pretrain

    cfg = tyro.cli(PretrainConfig, args=argv, prog=prog)
    run_dir, result = pretrain(cfg)
    if result is None:
        print(f"stopped early; resume with the same command. run: {run_dir}")
        return 0
    from genrob.io import json_safe

    print(json.dumps(json_safe({k: result[k] for k in ("success_rate", "episode_length", "episode_reward", "episodes")})))
    print(f"run: {run_dir}\nbase policy: {run_dir / 'policy'}")
    return 0
