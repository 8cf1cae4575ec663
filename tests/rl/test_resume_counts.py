"""A resumed run does only the work that is left: counted, not inferred from equal results.

Training is deterministic, so "resumed == uninterrupted" (tests/rl/test_training.py) also holds for a resume that
ignores its checkpoint and retrains from step 0. Here the resumed process counts its own gradient updates and env
steps, and checks that the first update continues the update counter where the checkpoint left it.
"""

from __future__ import annotations

import dataclasses
import json

import pytest

from genrob.rl.pretrain import pretrain
from genrob.rl.sac import SACAgent

from .helpers import tiny_config

TOTAL, EVERY, KILLED_AT = 300, 100, 250  # the last checkpoint before the kill is at step 200
NUM_ENVS, LEARNING_STARTS = 2, 64  # tiny_config: utd 1, so each iteration past learning_starts does 2 updates


def _updates_between(start: int, end: int) -> int:
    """Updates the loop does from env step ``start`` to ``end``: num_envs * utd per iteration past learning_starts."""
    return sum(NUM_ENVS for step in range(start, end, NUM_ENVS) if step >= LEARNING_STARTS)


@pytest.fixture
def counted(monkeypatch):
    """Record agent.n_updates at every call of SACAgent.update (the counter before that update)."""
    seen: list[int] = []
    original = SACAgent.update

    def update(self, batch):
        seen.append(self.n_updates)
        return original(self, batch)

    monkeypatch.setattr(SACAgent, "update", update)
    return seen


def test_resume_does_only_the_remaining_updates(tmp_path, counted):
    cfg = tiny_config(tmp_path, total_steps=TOTAL, checkpoint_every=EVERY)
    pretrain(dataclasses.replace(cfg, run=dataclasses.replace(cfg.run, stop_after=KILLED_AT)))
    assert len(counted) == _updates_between(0, KILLED_AT)  # 186: the killed process went on past its checkpoint
    counted.clear()

    run_dir, result = pretrain(cfg)
    assert result is not None
    done_before = _updates_between(0, 200)
    assert len(counted) == _updates_between(200, TOTAL) == 100
    assert counted[0] == done_before == 136 and counted == list(range(136, 236))  # the counter continues
    rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    assert max(r.get("charts/updates", 0) for r in rows) == _updates_between(0, TOTAL) == 236
    assert json.loads((run_dir / "eval.json").read_text())["steps"] == TOTAL


def test_resume_steps_the_envs_only_for_the_remaining_steps(tmp_path, monkeypatch):
    cfg = tiny_config(tmp_path, total_steps=TOTAL, checkpoint_every=EVERY)
    pretrain(dataclasses.replace(cfg, run=dataclasses.replace(cfg.run, stop_after=KILLED_AT)))
    from .tiny_env import TinyEnv

    steps = []
    original = TinyEnv.step
    monkeypatch.setattr(TinyEnv, "step", lambda self, action: steps.append(1) or original(self, action))
    pretrain(cfg)
    evaluation = 8 * 8  # final_eval_episodes * episode length: the evaluation envs step too
    assert len(steps) == (TOTAL - 200) + evaluation


def test_a_finished_run_resumed_at_its_last_checkpoint_trains_no_more(tmp_path, counted):
    cfg = tiny_config(tmp_path, total_steps=TOTAL, checkpoint_every=EVERY)
    pretrain(dataclasses.replace(cfg, run=dataclasses.replace(cfg.run, stop_after=KILLED_AT)))
    counted.clear()
    short = dataclasses.replace(cfg, train=dataclasses.replace(cfg.train, total_steps=200),
                                run=dataclasses.replace(cfg.run, resume_any_config=True))
    _, result = pretrain(short)
    assert result is not None and counted == []
