"""End-to-end learning on the tiny task: it solves, it is deterministic, and a killed run resumes exactly."""

from __future__ import annotations

import dataclasses
import json

import pytest
import torch

from genrob.rl.pretrain import pretrain

from .helpers import tiny_config


def _weights(run_dir) -> bytes:
    return (run_dir / "policy" / "model.safetensors").read_bytes()


def test_tiny_env_is_solved_in_a_few_hundred_steps(tmp_path):
    run_dir, result = pretrain(tiny_config(tmp_path, total_steps=600))
    # Random actions score about -0.67 per step (-5.3 per 8-step episode); the optimum is 0.
    assert result["episode_reward"] > -0.8, result
    assert result["success_rate"] >= 0.5
    rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    assert rows[-1]["eval/success_rate"] == result["success_rate"]
    assert any("losses/qf_loss" in r for r in rows) and any("charts/episodic_return" in r for r in rows)
    assert (run_dir / "done").exists() and (run_dir / "eval.json").exists()
    assert json.loads((run_dir / "eval.json").read_text())["episodes"] == 8
    prov = json.loads((run_dir / "policy" / "provenance.json").read_text())
    assert prov["seed"] == 0 and prov["final_eval"]["success_rate"] == result["success_rate"]
    assert prov["eval_curve"][-1]["step"] == 600 and prov["train_curve"]


def test_same_seed_same_result(tmp_path):
    a, ra = pretrain(tiny_config(tmp_path / "a", total_steps=200))
    b, rb = pretrain(tiny_config(tmp_path / "b", total_steps=200))
    assert _weights(a) == _weights(b)
    assert ra == rb


def test_resume_after_interruption_equals_uninterrupted(tmp_path):
    full_cfg = tiny_config(tmp_path / "full", total_steps=300, checkpoint_every=100)
    full_dir, full = pretrain(full_cfg)

    cfg = tiny_config(tmp_path / "cut", total_steps=300, checkpoint_every=100)
    killed = dataclasses.replace(cfg, run=dataclasses.replace(cfg.run, stop_after=250))
    cut_dir, stopped = pretrain(killed)  # "killed" at 250: the last checkpoint is at step 200
    assert stopped is None and not (cut_dir / "done").exists()
    assert json.loads((cut_dir / "checkpoints" / "latest.json").read_text())["step"] == 200
    _, resumed = pretrain(cfg)
    assert _weights(cut_dir) == _weights(full_dir)
    assert resumed == full
    steps = [json.loads(line)["step"] for line in (cut_dir / "metrics.jsonl").read_text().splitlines()]
    assert steps == sorted(steps) and len(steps) == len(set(steps)) + 1  # one train row per step + final eval row


def test_finished_run_is_refused(tmp_path):
    pretrain(tiny_config(tmp_path, total_steps=100))
    with pytest.raises(ValueError, match="already finished"):
        pretrain(tiny_config(tmp_path, total_steps=100))


def test_resume_with_other_config_is_refused(tmp_path):
    cfg = tiny_config(tmp_path, total_steps=300, checkpoint_every=100)
    pretrain(dataclasses.replace(cfg, run=dataclasses.replace(cfg.run, stop_after=150)))
    other = dataclasses.replace(cfg, sac=dataclasses.replace(cfg.sac, gamma=0.9))
    with pytest.raises(ValueError, match=r"config.json differs .*sac.gamma"):
        pretrain(other)
    anyway = dataclasses.replace(other, run=dataclasses.replace(other.run, resume_any_config=True))
    assert pretrain(anyway)[1] is not None


def test_corrupt_training_checkpoint_is_a_clear_error(tmp_path):
    cfg = tiny_config(tmp_path, total_steps=300, checkpoint_every=100)
    run_dir, _ = pretrain(dataclasses.replace(cfg, run=dataclasses.replace(cfg.run, stop_after=150)))
    latest = run_dir / "checkpoints" / json.loads((run_dir / "checkpoints" / "latest.json").read_text())["dir"]
    (latest / "trainer.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="corrupt checkpoint"):
        pretrain(cfg)


def test_wall_clock_budget_ends_the_run_cleanly(tmp_path):
    run_dir, result = pretrain(tiny_config(tmp_path, total_steps=10_000, max_hours=1e-9))
    assert result is not None and (run_dir / "done").exists()
    info = json.loads((run_dir / "eval.json").read_text())
    assert info["stopped_by_time"] and info["steps"] < 10_000


def test_stopping_a_killed_run_early_still_finishes_it(tmp_path):
    """Kill a long run, then finish it at its last checkpoint: final evaluation, policy, done."""
    cfg = tiny_config(tmp_path, total_steps=1000, checkpoint_every=100)
    pretrain(dataclasses.replace(cfg, run=dataclasses.replace(cfg.run, stop_after=250)))
    short = dataclasses.replace(cfg, train=dataclasses.replace(cfg.train, total_steps=200),
                                run=dataclasses.replace(cfg.run, resume_any_config=True))
    run_dir, result = pretrain(short)
    assert result is not None and (run_dir / "done").exists()
    assert json.loads((run_dir / "eval.json").read_text())["steps"] == 200


def test_action_noise_perturbs_collected_actions_inside_the_box(tmp_path):
    """train.action_noise: the replayed actions are the policy's plus noise, clipped to the action box; the run
    stays deterministic given its seed."""
    from genrob.rl import checkpoint as ckpt

    def run(name, noise):
        cfg = tiny_config(tmp_path / name, total_steps=300, checkpoint_every=200, stop_after=250)  # keeps step 200
        cfg = dataclasses.replace(cfg, train=dataclasses.replace(cfg.train, random_warmup=False, action_noise=noise))
        run_dir, _ = pretrain(cfg)
        return ckpt.load_safetensors(next((run_dir / "checkpoints").glob("step_*")) / "replay.safetensors")["act"]

    plain, noisy, again = run("plain", 0.0), run("noisy", 0.5), run("again", 0.5)
    n = 200
    assert not torch.equal(plain[:n], noisy[:n]) and torch.equal(noisy[:n], again[:n])
    assert noisy[:n].abs().max() <= 1.0 and (noisy[:n].abs() == 1.0).any()  # clipped at the bounds
