"""A user's robot from a spec file, as published (example-robot-data's UR3), the whole way like a built-in: fine-tune
in both modes, evaluate, render, export and run the export in the torch-free runtime on the simulated robot."""

from __future__ import annotations

import json

import pytest

from genrob.cli import main
from tests.robots.conftest import upstream_urdf

TINY = ["--train.total-steps", "96", "--train.learning-starts", "64", "--env.num-envs", "2", "--env.eval-num-envs",
        "2", "--run.final-eval-episodes", "2", "--run.eval-every", "0", "--run.checkpoint-every", "0",
        "--run.no-progress", "--run.no-tensorboard", "--sac.batch-size", "32"]


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    pytest.importorskip("collada", reason="the UR3's COLLADA visuals need pycollada")
    path = tmp_path_factory.mktemp("robot") / "ur3.json"
    path.write_text(json.dumps({"urdf": str(upstream_urdf("ur_description/urdf/ur3_robot.urdf")),
                                "base": "xy_yaw", "ee_link": "tool0"}))
    return path


@pytest.mark.parametrize("embodiment", ["kinematic", "physical"])
def test_a_user_robot_finetunes_evaluates_renders_exports_and_deploys(spec, embodiment, tmp_path, capsys):
    runs = tmp_path / "runs"
    assert main(["finetune", "--robot", str(spec), "--method", "lora", "--base", "shipped", "--embodiment",
                 embodiment, "--run.runs-dir", str(runs), *TINY]) == 0
    (run,) = [p for p in runs.iterdir() if p.is_dir()]
    result = json.loads((run / "eval.json").read_text())
    assert result["episodes"] == 2 and 0.0 <= result["success_rate"] <= 1.0
    adapter = run / "policy"
    assert json.loads((adapter / "genrob_adapter.json").read_text())["robot"] == str(spec)

    capsys.readouterr()
    assert main(["evaluate", "--base", "shipped", "--adapter", str(adapter), "--episodes", "2", "--num-envs",
                 "2"]) == 0
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1])["episodes"] == 2

    video = tmp_path / "ep.mp4"
    assert main(["render", "--policy", str(run), "--out", str(video), "--width", "160", "--height", "120"]) == 0
    assert video.stat().st_size > 1000

    export = tmp_path / "export"
    assert main(["export", str(export), "--base", "shipped", "--adapter", str(adapter), "--robot", str(spec)]) == 0
    capsys.readouterr()
    assert main(["deploy", "--export", str(export), "--sim", "--robot", str(spec), "--episodes", "2",
                 "--num-envs", "2"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["episodes"] == 2 and summary["runtime"] == "onnx"


def test_the_adapter_of_a_spec_robot_is_named_by_the_robot(spec, tmp_path):
    from genrob.rl.finetune import adapter_name_for

    assert adapter_name_for("genrob/OpenDrawer-v0", str(spec)) == "OpenDrawer-v0__ur3"
    assert adapter_name_for("genrob/OpenDrawer-v0", "hsr") == "OpenDrawer-v0__hsr"
    named = tmp_path / "arm.json"
    named.write_text(json.dumps({**json.loads(spec.read_text()), "name": "ur3 v1.2"}))
    assert adapter_name_for("genrob/OpenDrawer-v0", str(named)) == "OpenDrawer-v0__ur3_v1_2"
