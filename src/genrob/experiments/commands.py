"""The run function that drives the learning CLI: one run spec -> ``genrob pretrain|finetune`` (+ cross evaluation).

This is the only place that knows the learning commands' flags. If they change, edit ``train_command`` (and
``cross_eval_command``, which runs ``genrob.experiments.cross_eval``); the runner, the grids and the report do not care how a run folder gets written.

Each command runs as a subprocess of the same Python (``python -m genrob.cli ...``), so a crashed or killed training
run takes down only its own process, and its output goes to ``runs/{name}/runner.log`` (and to this terminal
as well when the run executes in the main process, i.e. ``--workers 1``).
"""

from __future__ import annotations

import multiprocessing
import os
import subprocess
import sys
from pathlib import Path

from genrob.experiments import runs as layout
from genrob.experiments.grid import NO_TRAINING, RunSpec

LOG = "runner.log"
#: Set to "1" where a run's output must not be echoed (Ray workers: it would interleave on the driver).
QUIET = "GENROB_RUN_QUIET"


def train_command(spec: RunSpec) -> list[str]:
    """The command that writes (or resumes) ``spec.run_dir``: config, metrics, checkpoints, eval.json, done.

    Flags are those of ``genrob.rl.pretrain.PretrainConfig`` / ``genrob.rl.finetune.FinetuneConfig`` (tyro).
    """
    common = ["--env.task", spec.task, "--train.seed", str(spec.seed)]
    if spec.method not in NO_TRAINING:
        common += ["--train.total-steps", str(spec.budget)]
    common += ["--run.runs-dir", spec.runs_dir, "--run.name", spec.name,
               "--run.final-eval-episodes", str(spec.eval_episodes)]
    if spec.method == "sac":
        return [sys.executable, "-m", "genrob.cli", "pretrain", *common, *spec.args]
    if not spec.base:
        raise ValueError(f"run {spec.name}: method {spec.method!r} needs a base checkpoint (grid key 'base')")
    return [sys.executable, "-m", "genrob.cli", "finetune", "--robot", spec.robot, "--method", spec.method,
            "--base", spec.base, *common, *spec.args]


def cross_eval_command(spec: RunSpec, robot: str, out: Path) -> list[str]:
    """The command that evaluates the finished run's policy on ``robot`` and writes an eval.json-like file ``out``."""
    return [sys.executable, "-m", "genrob.experiments.cross_eval", "--run", str(spec.run_dir), "--robot", robot,
            "--episodes", str(spec.eval_episodes), "--out", str(out)]


def cli_run(spec: RunSpec) -> None:
    """Run function for the real learning code (see ``genrob.experiments.runner`` for the contract)."""
    run_dir = spec.run_dir
    run_dir.mkdir(parents=True, exist_ok=True)
    if spec.base and spec.method != "sac" and not Path(spec.base).exists():
        raise FileNotFoundError(f"run {spec.name}: base checkpoint {spec.base} does not exist "
                                "(pre-train one with `genrob pretrain`, or pass --base)")
    if not (run_dir / layout.DONE).exists():
        _call(train_command(spec), run_dir)
    if spec.cross_eval:
        _cross_eval(spec)


def _cross_eval(spec: RunSpec) -> None:
    """Evaluate on each missing robot, merging into eval_cross.json one robot at a time (so it resumes)."""
    path = spec.run_dir / layout.EVAL_CROSS
    cross = layout.read_json(path) or {"trained_on": spec.robot, "method": spec.method, "task": spec.task, "results": {}}
    for robot in spec.cross_eval:
        if robot in cross["results"]:
            continue
        out = spec.run_dir / "eval_cross" / f"{robot}.json"
        out.parent.mkdir(exist_ok=True)
        _call(cross_eval_command(spec, robot, out), spec.run_dir)
        result = layout.read_json(out)
        if result is None:
            raise RuntimeError(f"run {spec.name}: cross evaluation on {robot} wrote no {out}")
        cross["results"][robot] = {k: result[k] for k in ("success_rate", "episode_length", "episode_reward", "episodes")
                                   if k in result}
        layout.write_json(path, cross)


def _call(cmd: list[str], run_dir: Path) -> None:
    echo = multiprocessing.parent_process() is None and os.environ.get(QUIET) != "1"
    with open(run_dir / LOG, "a") as log:
        log.write("$ " + " ".join(cmd) + "\n")
        log.flush()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
        assert proc.stdout is not None
        for line in proc.stdout:
            log.write(line)
            if echo:
                sys.stdout.write(line)
        code = proc.wait()
    if code != 0:
        raise RuntimeError(f"`{' '.join(cmd[2:5])} ...` exited with {code}; see {run_dir / LOG}")
