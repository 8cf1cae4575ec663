"""Fixture run folders written by hand, in the runs/ layout the learner writes (docs/architecture.md)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest


def write_run(root: Path, name: str, success: float | None = None, length: float = 150.0, reward: float = -1500.0,
              episodes: int = 100, metrics: list[dict] | None = None, config: dict | None = None,
              cross: dict | None = None, done: bool = True, media: dict[str, bytes] | None = None) -> Path:
    """One run folder: config.json, metrics.jsonl, eval.json (if ``success`` is given), eval_cross.json, done."""
    run = root / name
    run.mkdir(parents=True)
    (run / "config.json").write_text(json.dumps(config or {"command": "finetune", "commit": "abc123"}))
    rows = metrics if metrics is not None else [{"step": s, "charts/success_rate": (success or 0) * s / 1000,
                                                 "charts/episodic_return": reward * (2 - s / 1000)}
                                                for s in (250, 500, 750, 1000)]
    (run / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    if success is not None:
        (run / "eval.json").write_text(json.dumps({"success_rate": success, "episode_length": length,
                                                   "episode_reward": reward, "episodes": episodes}))
    if cross is not None:
        (run / "eval_cross.json").write_text(json.dumps(cross))
    for rel, data in (media or {}).items():
        (run / "media" / rel).parent.mkdir(parents=True, exist_ok=True)
        (run / "media" / rel).write_bytes(data)
    if done:
        (run / "done").touch()
    return run


@pytest.fixture
def make_run():
    return write_run


def png_bytes(color=(1.0, 0.0, 0.0)) -> bytes:
    """A small valid PNG (so the report can embed it and a browser can decode it)."""
    import io

    import numpy as np
    from matplotlib import image

    buf = io.BytesIO()
    img = np.zeros((24, 32, 3))
    img[...] = color
    image.imsave(buf, img, format="png")
    return buf.getvalue()
