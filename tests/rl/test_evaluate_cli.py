"""`genrob evaluate` refuses an adapter trained on another base: through the command line, exit code 2.

The library check (``adapters.load_adapter``) has its own test in tests/nn; this one drives the CLI, so a CLI that
stopped passing the base folder to the check (or caught the error) fails here.
"""

from __future__ import annotations

import json

import pytest
import torch

from genrob.cli import main
from genrob.rl import checkpoint as ckpt

from .tiny_env import register

COMMON = ["--env.num-envs", "2", "--env.eval-num-envs", "2", "--sac.batch-size", "32",
          "--train.learning-starts", "32", "--train.buffer-size", "2000", "--run.final-eval-episodes", "2",
          "--run.no-progress", "--run.no-tensorboard", "--run.log-every", "50"]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A tiny base, a LoRA adapter trained on it, and a second base of the same shape with other weights."""
    tmp = tmp_path_factory.mktemp("evaluate_cli")
    task, runs = register(), str(tmp / "runs")
    assert main(["pretrain", "--env.task", task, "--train.total-steps", "64", "--run.runs-dir", runs,
                 "--net.hidden", "16", "16", *COMMON]) == 0
    base = tmp / "runs" / "Tiny-v0__hand__sac__s0" / "policy"
    assert main(["finetune", "--robot", "hand", "--method", "lora", "--base", str(base), "--env.task", task,
                 "--train.total-steps", "40", "--run.runs-dir", runs, *COMMON]) == 0
    adapter = tmp / "runs" / "Tiny-v0__hand__lora__s0" / "policy"
    actor, critic, log_alpha, meta = ckpt.load_base(base)
    with torch.no_grad():
        next(actor.parameters()).add_(0.01)  # same architecture and task, different weights
    meta = {k: v for k, v in meta.items() if k != "format"}
    ckpt.save_base(tmp / "other_base", actor, critic, log_alpha, meta)
    return base, adapter, tmp / "other_base"


def test_evaluate_refuses_an_adapter_from_another_base(trained, capsys):
    base, adapter, other = trained
    capsys.readouterr()
    code = main(["evaluate", "--base", str(other), "--adapter", str(adapter), "--episodes", "2", "--num-envs", "1"])
    err = capsys.readouterr().err
    assert code == 2
    assert "another base" in err and str(adapter) in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_evaluate_accepts_the_adapter_on_its_own_base(trained, capsys, tmp_path):
    base, adapter, _ = trained
    out = tmp_path / "eval.json"
    assert main(["evaluate", "--base", str(base), "--adapter", str(adapter), "--episodes", "2", "--num-envs", "1",
                 "--out", str(out)]) == 0
    assert json.loads(out.read_text())[str(adapter)]["episodes"] == 2
