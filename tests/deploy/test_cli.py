"""``genrob export`` and ``genrob deploy --sim`` end to end, and their one-line errors."""

from __future__ import annotations

import json

from genrob.cli import main
from tests.deploy.conftest import make_adapter


def test_export_then_deploy_in_simulation(tmp_path, capsys):
    adapter = make_adapter(tmp_path / "adapter", "resadapter")
    assert main(["export", str(tmp_path / "out"), "--base", "shipped", "--adapter", str(adapter),
                 "--robot", "a2single"]) == 0
    line = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert line["method"] == "resadapter" and line["max_abs_diff_fp32"] <= 1e-5
    spec = json.loads((tmp_path / "out" / "policy.json").read_text())
    assert spec["provenance"]["command"][:2] == ["genrob", "export"]
    assert main(["deploy", "--export", str(tmp_path / "out"), "--sim", "--robot", "a2single", "--episodes", "2",
                 "--num-envs", "2", "--out", str(tmp_path / "r.json")]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["episodes"] == 2 and summary["runtime"] == "onnx" and 0.0 <= summary["success_rate"] <= 1.0
    saved = json.loads((tmp_path / "r.json").read_text())
    assert len(saved["per_episode"]["success"]) == 2


def test_deploy_errors_are_one_line(base_export, tmp_path, capsys):
    assert main(["deploy", "--export", str(base_export), "--robot", "a2single"]) == 2
    assert "drives simulated robots only (--sim)" in capsys.readouterr().err
    assert main(["deploy", "--export", str(base_export), "--sim", "--robot", "hsr"]) == 2
    assert "was made for robot 'a2single', not 'hsr'" in capsys.readouterr().err
    assert main(["deploy", "--export", str(tmp_path / "nothing"), "--sim"]) == 2
    assert "export folder not found" in capsys.readouterr().err
