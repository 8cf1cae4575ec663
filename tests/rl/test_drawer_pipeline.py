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
    out_json = tmp_path / "eval.json"
    assert main(["evaluate", "--base", str(base), "--adapter", str(run / "policy"), "--episodes", "2",
                 "--num-envs", "2", "--per-object", "--out", str(out_json)]) == 0
    lines = capsys.readouterr().out.splitlines()
    out = [json.loads(x) for x in lines if x.startswith("{")]
    assert out[0]["robot"] == "a2single" and out[0]["episodes"] == 2
    # every episode names its held-out cabinet; the per-object rows add up to the episodes run
    result = json.loads(out_json.read_text())[str(run / "policy")]
    objects = result["per_episode"]["object"]
    assert len(objects) == 2 and all(o.startswith("cab-") for o in objects)
    assert sum(row["episodes"] for row in result["per_object"].values()) == 2
    assert sum(1 for x in lines if x.startswith("  cab-")) == len(result["per_object"])
