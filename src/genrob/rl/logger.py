"""Metrics to ``metrics.jsonl`` (one JSON object per log step) and TensorBoard, with cleanrl-style tags."""

from __future__ import annotations

import json
import math
from pathlib import Path


class MetricsLogger:
    """Appends rows ``{"step": s, "charts/...": x, "losses/...": y, "eval/...": z}``.

    On resume, rows after the checkpoint's step are dropped (they belong to the lost part of the run) and
    TensorBoard purges the same steps, so a resumed run's logs read like an uninterrupted one.
    """

    def __init__(self, run_dir: Path, tensorboard: bool = True, resume_step: int | None = None):
        self.path = Path(run_dir) / "metrics.jsonl"
        if resume_step is None:
            self.path.write_text("")
        elif self.path.exists():
            kept = [line for line in self.path.read_text().splitlines() if line and json.loads(line)["step"] <= resume_step]
            self.path.write_text("".join(line + "\n" for line in kept))
        self._file = self.path.open("a")
        self._tb = None
        if tensorboard:
            from torch.utils.tensorboard import SummaryWriter

            self._tb = SummaryWriter(str(Path(run_dir) / "tb"), purge_step=None if resume_step is None else resume_step + 1)

    def log(self, step: int, values: dict[str, float]) -> None:
        row = {"step": int(step)}
        row.update({k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in values.items()})
        self._file.write(json.dumps(row) + "\n")
        self._file.flush()
        if self._tb is not None:
            for key, value in values.items():
                if isinstance(value, (int, float)) and not (isinstance(value, float) and math.isnan(value)):
                    self._tb.add_scalar(key, value, step)

    def close(self) -> None:
        self._file.close()
        if self._tb is not None:
            self._tb.close()
