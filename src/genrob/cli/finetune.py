"""``genrob finetune --robot R --method M --base PATH``: adapt a base policy to a robot (IK feedback reward)."""

from __future__ import annotations

import tyro

from genrob.cli.run_summary import print_run_result


def main(argv: list[str], prog: str = "genrob finetune") -> int:
    from genrob.rl.finetune import FinetuneConfig, finetune

    cfg = tyro.cli(FinetuneConfig, args=argv, prog=prog)
    return print_run_result(*finetune(cfg), "adapter")
