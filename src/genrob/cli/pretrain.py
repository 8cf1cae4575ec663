"""``genrob pretrain``: SAC on the disembodied hand; the run folder's ``policy/`` is the base for fine-tuning."""

from __future__ import annotations

import tyro

from genrob.cli.run_summary import print_run_result


def main(argv: list[str], prog: str = "genrob pretrain") -> int:
    from genrob.rl.pretrain import PretrainConfig, pretrain

    cfg = tyro.cli(PretrainConfig, args=argv, prog=prog)
    return print_run_result(*pretrain(cfg), "base policy")
