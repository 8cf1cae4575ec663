"""Held-out success of a pre-training run against env steps and wall-clock, and when it first reaches a level.

A run's ``metrics.jsonl`` has two kinds of rows: training rows every ``log_every`` steps (with
``charts/elapsed_s``, the run's wall-clock summed over resumes) and evaluation rows (``eval/success_rate`` on the
held-out split). An evaluation row carries no clock of its own; it is written right after the training row of the
same step, so its wall-clock is that row's (the evaluation's own few seconds are counted in the next row).
The time to a level (e.g. 68 % held-out) is the wall-clock of the first evaluation at or above it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class EvalPoint:
    step: int
    elapsed_s: float | None  # None when no training row of that step (or before it) records a clock
    success: float  # fraction of held-out episodes, 0..1
    train_success: float | None  # training episodes' success in the last logging window, when logged


def read_eval_curve(run_dir: Path | str) -> list[EvalPoint]:
    """The evaluation points of a run folder, in step order (a resumed run's repeated steps: the last row wins)."""
    path = Path(run_dir) / "metrics.jsonl"
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir}: no metrics.jsonl (not a genrob run folder?)")
    clock: dict[int, float] = {}
    train: dict[int, float] = {}
    evals: dict[int, float] = {}
    lines = path.read_text().splitlines()
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError as err:
            if n == len(lines):
                continue  # a run killed mid-write leaves at most its last line torn
            raise ValueError(f"{path}:{n}: not a JSON row ({err})") from err
        step = int(row["step"])
        if "charts/elapsed_s" in row:
            clock[step] = float(row["charts/elapsed_s"])
        if "charts/success_rate" in row:
            train[step] = float(row["charts/success_rate"])
        if "eval/success_rate" in row:
            evals[step] = float(row["eval/success_rate"])
    points = []
    for step in sorted(evals):
        earlier = [s for s in clock if s <= step]
        elapsed = clock[max(earlier)] if earlier else None
        points.append(EvalPoint(step, elapsed, evals[step], train.get(step)))
    return points


def first_reaching(points: list[EvalPoint], level: float) -> EvalPoint | None:
    """The first evaluation with success >= ``level`` (a fraction), or None if the run never got there."""
    for p in points:
        if p.success >= level - 1e-12:
            return p
    return None


__all__ = ["EvalPoint", "first_reaching", "read_eval_curve"]
