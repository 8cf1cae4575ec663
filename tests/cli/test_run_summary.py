"""What pretrain / finetune print at the end of a run (scripts parse the JSON line)."""

import json
from pathlib import Path

import numpy as np

from genrob.cli.run_summary import print_run_result


def test_finished_run_prints_its_evaluation_then_its_folders(capsys):
    result = {"success_rate": np.float64(0.25), "episode_length": 8.0, "episode_reward": -1.5, "episodes": 4,
              "per_episode": {"success": [True, False, False, False]}}
    assert print_run_result(Path("runs/x"), result, "adapter") == 0
    lines = capsys.readouterr().out.splitlines()
    assert json.loads(lines[0]) == {"success_rate": 0.25, "episode_length": 8.0, "episode_reward": -1.5, "episodes": 4}
    assert lines[1:] == ["run: runs/x", "adapter: runs/x/policy"]


def test_stopped_run_says_how_to_resume(capsys):
    assert print_run_result(Path("runs/y"), None, "base policy") == 0
    assert capsys.readouterr().out == "stopped early; resume with the same command. run: runs/y\n"
