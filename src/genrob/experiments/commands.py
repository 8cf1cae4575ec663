"""The run function that drives the learning CLI: one run spec -> ``genrob pretrain|finetune`` (+ cross evaluation).

This is the only place that knows the learning commands' flags. If they change, edit ``train_command`` (and
``cross_eval_command``, which runs ``genrob.experiments.cross_eval``); the runner, the grids and the report do not care how a run folder gets written.

Each command runs as a subprocess of the same Python (``python -m genrob.cli ...``), so a crashed or killed training
run takes down only its own process, and its output goes to ``runs/{name}/runner.log`` (and to this terminal
as well when the run executes in the main process, i.e. ``--workers 1``).
"""

from __future__ import annotations

import io
import multiprocessing
import os
import shutil
import subprocess
import sys
from pathlib import Path

from genrob.experiments import runs as layout
from genrob.experiments.grid import PRETRAIN_METHOD, RunSpec, trains

LOG = "runner.log"
#: Set to "1" where a run's output must not be echoed (Ray workers: it would interleave on the driver).
QUIET = "GENROB_RUN_QUIET"


def train_command(spec: RunSpec) -> list[str]:
    """The command that writes (or resumes) ``spec.run_dir``: config, metrics, checkpoints, eval.json, done.

    Flags are those of ``genrob.rl.pretrain.PretrainConfig`` / ``genrob.rl.finetune.FinetuneConfig`` (tyro).
    """
    common = ["--env.task", spec.task, "--train.seed", str(spec.seed)]
    if trains(spec.method):
        common += ["--train.total-steps", str(spec.budget)]
    common += ["--run.runs-dir", spec.runs_dir, "--run.name", spec.name,
               "--run.final-eval-episodes", str(spec.eval_episodes)]
    if spec.method == PRETRAIN_METHOD:
        return [sys.executable, "-m", "genrob.cli", "pretrain", *common, *spec.args]
    if not spec.base:
        raise ValueError(f"run {spec.name}: method {spec.method!r} needs a base checkpoint (grid key 'base')")
    return [sys.executable, "-m", "genrob.cli", "finetune", "--robot", spec.robot, "--method", spec.method,
            "--base", spec.base, *common, *spec.args]


def cross_eval_command(spec: RunSpec, robot: str, out: Path) -> list[str]:
    """The command that evaluates the finished run's policy on ``robot`` and writes an eval.json-like file ``out``."""
    return [sys.executable, "-m", "genrob.experiments.cross_eval", "--run", str(spec.run_dir), "--robot", robot,
            "--episodes", str(spec.eval_episodes), "--out", str(out)]


def media_command(spec: RunSpec) -> list[str]:
    """The command that renders the finished run's rollout video and frames into ``run_dir/media/`` (Fig 8)."""
    return [sys.executable, "-m", "genrob.experiments.media", "--run", str(spec.run_dir)]


def base_path(base: str) -> Path:
    """The folder a grid's ``base`` names (``shipped`` = the policy genrob ships); FileNotFoundError if absent."""
    from genrob.assets import resolve_base

    path = resolve_base(base)
    if not path.exists():
        raise FileNotFoundError(f"base checkpoint {base} does not exist (pre-train one with `genrob pretrain`, "
                                "pass --base PATH, or --base shipped for the policy genrob ships)")
    return path


def cli_run(spec: RunSpec) -> None:
    """Run function for the real learning code (see ``genrob.experiments.runner`` for the contract)."""
    run_dir = spec.run_dir
    run_dir.mkdir(parents=True, exist_ok=True)
    if spec.base and spec.method != PRETRAIN_METHOD:
        try:
            base_path(spec.base)
        except (ValueError, FileNotFoundError) as err:
            raise FileNotFoundError(f"run {spec.name}: {err}") from None
    if not (run_dir / layout.DONE).exists():
        _call(train_command(spec), run_dir)
    if spec.media and spec.method != PRETRAIN_METHOD:
        _media(spec)
    if spec.cross_eval:
        _cross_eval(spec)


def _media(spec: RunSpec) -> None:
    """Best effort: a run whose video cannot be rendered (e.g. no OpenGL here) is still a finished run."""
    from genrob.experiments.media import media_complete

    if media_complete(spec.run_dir):
        return
    try:
        _call(media_command(spec), spec.run_dir)
    except RuntimeError as err:
        with open(spec.run_dir / LOG, "a") as log:
            log.write(f"warning: no media for {spec.name}: {err}\n")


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
        # Unbuffered, and as wide as this terminal: the child's output is a pipe, where Python would hold lines
        # back and tqdm would not know the width.
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        if echo:
            env["COLUMNS"] = str(shutil.get_terminal_size().columns)
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env)
        assert proc.stdout is not None
        # newline="": keep a progress bar's carriage returns, so the terminal redraws one line instead of
        # printing every refresh; the log keeps only completed lines and the bar's last state.
        stream = io.TextIOWrapper(proc.stdout, encoding="utf-8", errors="replace", newline="")
        pending = ""
        for line in stream:
            if echo:
                sys.stdout.write(line)
                sys.stdout.flush()
            if line.endswith("\r"):  # a progress refresh: keep only the latest for the log
                pending = line[:-1] or pending
                continue
            log.write(line)
            pending = ""
        if pending:
            log.write(pending + "\n")
        code = proc.wait()
    if code != 0:
        raise RuntimeError(f"`{' '.join(cmd[2:5])} ...` exited with {code}; see {run_dir / LOG}")
