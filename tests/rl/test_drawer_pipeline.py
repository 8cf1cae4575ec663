"""The real pipeline on the drawer task on a tiny budget: pretrain -> LoRA on a robot through the follower ->
evaluate with the adapter (~10 s)."""

from __future__ import annotations

import json

from genrob.cli import main

TINY = ["--env.num-envs", "2", "--env.eval-num-envs", "2", "--sac.batch-size", "64", "--train.buffer-size", "5000",
        "--run.final-eval-episodes", "2", "--run.no-progress", "--run.no-tensorboard", "--run.log-every", "200"]


def test_drawer_pretrain_finetune_evaluate(tmp_path, capsys):
    runs = str(tmp_path)
    assert main(["pretrain", "--net.hidden", "32", "32", "--train.total-steps", "400", "--train.learning-starts", "200",
                 "--run.runs-dir", runs, *TINY]) == 0
    base = tmp_path / "OpenDrawer-v0__hand__sac__s0" / "policy"
    assert main(["finetune", "--robot", "a2single", "--method", "lora", "--base", str(base), "--train.total-steps",
                 "400", "--train.learning-starts", "200", "--run.runs-dir", runs, *TINY]) == 0
    run = tmp_path / "OpenDrawer-v0__a2single__lora__s0"
    assert (run / "done").exists()
    rows = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert any("losses/qf_loss" in r for r in rows)
    capsys.readouterr()
    assert main(["evaluate", "--base", str(base), "--adapter", str(run / "policy"), "--episodes", "2",
                 "--num-envs", "2"]) == 0
    out = [json.loads(x) for x in capsys.readouterr().out.splitlines() if x.startswith("{")]
    assert out[0]["robot"] == "a2single" and out[0]["episodes"] == 2
