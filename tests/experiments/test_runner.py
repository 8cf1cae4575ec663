"""The local runner with the synthetic run function: end to end, idempotence, resume, failures, locks."""

from __future__ import annotations

import json
import os

from genrob.cli import main as cli
from genrob.experiments.grid import RunSpec, parse_grid
from genrob.experiments.runner import execute, resolve_run_fn, run_fn_ref, run_local

TINY = """
name = "tiny"
robots = ["a2single", "hsr"]
methods = ["direct", "lora"]
seeds = [0]
budget = 50
eval_episodes = 4
cross_eval = ["lora"]
base = "unused"
"""


def test_tiny_grid_end_to_end_through_the_cli(tmp_path, capsys):
    """Two robots × two methods × one seed on a pool of two workers, then the report; a rerun skips everything."""
    grid = tmp_path / "tiny.toml"
    grid.write_text(TINY)
    runs, report = tmp_path / "runs", tmp_path / "report"
    argv = ["experiment", str(grid), "--run-fn", "fake", "--workers", "2", "--runs-dir", str(runs), "--report", str(report)]
    assert cli(argv) == 0
    out = capsys.readouterr().out
    assert "4 done" in out
    names = sorted(p.name for p in runs.iterdir())
    assert names == ["OpenDrawer-v0__a2single__direct__s0", "OpenDrawer-v0__a2single__lora__s0",
                     "OpenDrawer-v0__hsr__direct__s0", "OpenDrawer-v0__hsr__lora__s0"]
    for name in names:
        run = runs / name
        for f in ("config.json", "metrics.jsonl", "eval.json", "spec.json", "done"):
            assert (run / f).exists(), (name, f)
        assert not (run / ".lock").exists()
    cross = json.loads((runs / "OpenDrawer-v0__hsr__lora__s0" / "eval_cross.json").read_text())
    assert set(cross["results"]) == {"a2single"}
    md = (report / "report.md").read_text()
    assert "Table I" in md and "| A2Single | Direct-Transfer |" in md and "Fig 11" in md
    assert (report / "report.html").exists() and (report / "figures" / "fig9_training_curves.png").exists()

    assert cli(argv) == 0
    assert "4 skipped" in capsys.readouterr().out


def test_dry_run_lists_the_plan_without_running(tmp_path, capsys):
    grid = tmp_path / "tiny.toml"
    grid.write_text(TINY)
    assert cli(["experiment", str(grid), "--dry-run", "--runs-dir", str(tmp_path / "runs")]) == 0
    out = capsys.readouterr().out
    assert "4 runs" in out and "new      OpenDrawer-v0__hsr__lora__s0" in out
    assert "genrob finetune --robot hsr --method lora --base unused" in out and "--train.total-steps 50" in out
    assert not (tmp_path / "runs").exists()


def test_missing_base_checkpoint_fails_before_any_run(tmp_path, capsys):
    grid = tmp_path / "tiny.toml"
    grid.write_text(TINY)
    assert cli(["experiment", str(grid), "--runs-dir", str(tmp_path / "runs"), "--base", str(tmp_path / "nope")]) == 2
    assert "base checkpoint" in capsys.readouterr().err and not (tmp_path / "runs").exists()


def test_bad_grid_is_a_one_line_cli_error(tmp_path, capsys):
    grid = tmp_path / "bad.toml"
    grid.write_text('robots = ["wall-e"]\nmethods = ["lora"]\n')
    assert cli(["experiment", str(grid), "--dry-run"]) == 2
    assert "unknown robot 'wall-e'" in capsys.readouterr().err


def _spec(tmp_path, **kw) -> RunSpec:
    grid = parse_grid({"robots": ["hsr"], "methods": ["lora"], "budget": 100, "eval_episodes": 3,
                       "runs_dir": str(tmp_path / "runs"), **kw})
    return grid.expand()[0]


def test_an_interrupted_run_resumes_from_its_checkpoint(tmp_path):
    spec = _spec(tmp_path, args=["--fake-crash-at", "60"])
    first = run_local([spec], "fake", workers=1, log=lambda _: None)
    assert first[0].status == "failed" and "synthetic crash" in first[0].error
    assert (spec.run_dir / "error.txt").exists() and not (spec.run_dir / "done").exists()
    steps = [json.loads(line)["step"] for line in (spec.run_dir / "metrics.jsonl").read_text().splitlines()]
    assert steps == [20, 40, 60]
    second = run_local([spec], "fake", workers=1, log=lambda _: None)
    assert second[0].status == "done" and not (spec.run_dir / "error.txt").exists()
    steps = [json.loads(line)["step"] for line in (spec.run_dir / "metrics.jsonl").read_text().splitlines()]
    assert steps == [20, 40, 60, 80, 100]  # continued, not restarted, and no row twice


def test_a_run_function_that_does_not_finish_is_a_failure(tmp_path):
    spec = _spec(tmp_path)
    result = execute(spec.to_dict(), f"{__name__}:_lazy_run")  # runs in this process: our module is importable
    assert result["status"] == "failed" and "missing done" in result["error"]


def _lazy_run(spec: RunSpec) -> None:
    spec.run_dir.mkdir(parents=True, exist_ok=True)


def test_a_run_held_by_a_live_process_is_left_alone(tmp_path):
    spec = _spec(tmp_path, cross_eval=[])
    spec.run_dir.mkdir(parents=True)
    lock = spec.run_dir / ".lock"
    import socket

    lock.write_text(f"{socket.gethostname()} {os.getpid()}")  # this very process: alive
    assert execute(spec.to_dict(), "fake")["status"] == "busy"
    assert not (spec.run_dir / "done").exists()
    lock.write_text(f"{socket.gethostname()} 999999999")  # a pid that cannot exist: a stale lock
    assert execute(spec.to_dict(), "fake")["status"] == "done"
    assert not lock.exists()


def test_run_function_references():
    assert run_fn_ref("fake") == "genrob.experiments.fake:fake_run"
    assert resolve_run_fn("genrob.experiments.fake:fake_run").__name__ == "fake_run"
    for bad in ("nope", "genrob.experiments.fake:missing", "no.such.module:fn"):
        try:
            resolve_run_fn(bad)
        except ValueError as err:
            assert bad.split(":")[0] in str(err)
        else:
            raise AssertionError(bad)
