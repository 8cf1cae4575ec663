"""CLI smoke: pretrain -> finetune -> evaluate -> adapters list on a tiny budget; clear errors for bad inputs."""

from __future__ import annotations

import json

import pytest

from genrob.cli import main
from genrob.rl import checkpoint as ckpt

from .tiny_env import register

COMMON = ["--env.num-envs", "2", "--env.eval-num-envs", "2", "--net.hidden", "16", "16", "--sac.batch-size", "32",
          "--train.learning-starts", "32", "--train.buffer-size", "2000", "--run.final-eval-episodes", "4",
          "--run.no-progress", "--run.no-tensorboard", "--run.log-every", "50"]


def test_pretrain_finetune_evaluate_list(tmp_path, capsys):
    task = register()
    runs = str(tmp_path / "runs")
    assert main(["pretrain", "--env.task", task, "--train.total-steps", "120", "--run.runs-dir", runs, *COMMON]) == 0
    base = tmp_path / "runs" / "Tiny-v0__hand__sac__s0" / "policy"
    assert (base / "model.safetensors").is_file() and (base / "config.json").is_file()

    for method in ("lora", "resadapter", "direct"):
        args = ["finetune", "--robot", "hand", "--method", method, "--base", str(base), "--env.task", task,
                "--train.total-steps", "80", "--run.runs-dir", runs, *[a for a in COMMON if a != "--net.hidden"
                                                                      and a != "16"]]
        assert main(args) == 0, method
        run = tmp_path / "runs" / f"Tiny-v0__hand__{method}__s0"
        assert (run / "done").is_file() and (run / "eval.json").is_file()
    lora = tmp_path / "runs" / "Tiny-v0__hand__lora__s0" / "policy"
    assert (lora / "adapter_model.safetensors").is_file() and (lora / "adapter_config.json").is_file()

    capsys.readouterr()
    out_file = tmp_path / "eval.json"
    res = tmp_path / "runs" / "Tiny-v0__hand__resadapter__s0" / "policy"
    assert main(["evaluate", "--base", str(base), "--adapter", str(lora), str(res), "--episodes", "4",
                 "--num-envs", "2", "--out", str(out_file)]) == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines() if x.startswith("{")]
    assert [x["episodes"] for x in lines] == [4, 4]
    assert len(json.loads(out_file.read_text())) == 2

    assert main(["adapters", "list", "--runs-dir", runs]) == 0
    listing = capsys.readouterr().out
    assert "method=lora" in listing and "method=resadapter" in listing and "gated_resadapter" in listing


def test_cli_errors_are_one_line(tmp_path, capsys):
    register()
    assert main(["finetune", "--robot", "hand", "--method", "nope", "--base", str(tmp_path)]) == 2
    assert "unknown adapter method" in capsys.readouterr().err
    assert main(["evaluate", "--base", str(tmp_path / "missing")]) == 2
    assert "not found" in capsys.readouterr().err
    assert main(["pretrain", "--env.task", "NoSuchTask-v9", "--run.runs-dir", str(tmp_path)]) == 2
    assert "unknown task" in capsys.readouterr().err


def test_corrupt_or_foreign_base_is_refused(tmp_path):
    from genrob.nn.networks import Actor, NetConfig, TwinCritic
    import torch

    net = NetConfig(hidden=(8,))
    actor, critic = Actor(3, 1, net), TwinCritic(3, 1, net)
    meta = {"obs_dim": 3, "act_dim": 1, "net": {"hidden": [8], "critic_layer_norm": False, "bf16": True,
                                                  "log_std_min": -5.0, "log_std_max": 2.0}, "task": "x"}
    ckpt.save_base(tmp_path / "ok", actor, critic, torch.zeros(()), meta)
    ckpt.load_base(tmp_path / "ok")

    ckpt.save_base(tmp_path / "bad", actor, critic, torch.zeros(()), meta)
    data = (tmp_path / "bad" / "model.safetensors").read_bytes()
    (tmp_path / "bad" / "model.safetensors").write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="corrupt"):
        ckpt.load_base(tmp_path / "bad")

    ckpt.save_base(tmp_path / "shape", actor, critic, torch.zeros(()), {**meta, "obs_dim": 4})
    with pytest.raises(ValueError, match="does not fit"):
        ckpt.load_base(tmp_path / "shape")

    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "config.json").write_text("{}")
    with pytest.raises(ValueError, match="not a genrob base"):
        ckpt.load_base(tmp_path / "other")
