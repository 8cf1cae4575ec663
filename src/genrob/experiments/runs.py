"""The runs/ on-disk layout, as the experiment machinery reads it (docs/architecture.md, "Runs on disk").

One place knows how a run folder is named and when it counts as finished, so the runner (which skips finished
runs) and the report (which reads them) cannot disagree.

A run folder is ``{task}__{robot}__{method}__s{seed}`` (``task`` is the short Gymnasium id, e.g.
``OpenDrawer-v0``), optionally followed by ``__b{steps}`` when a grid sweeps several training budgets.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from genrob.embodiment.registry import DEFAULT, run_suffix
from genrob.experiments import doc
from genrob.io import json_object

DONE = "done"
CONFIG = "config.json"
METRICS = "metrics.jsonl"
EVAL = "eval.json"
EVAL_CROSS = "eval_cross.json"
SPEC = "spec.json"
MEDIA = "media"

_SEED = re.compile(r"^s(\d+)$")
_BUDGET = re.compile(r"^b(\d+)$")


@dataclass(frozen=True)
class RunName:
    """The identity a run folder's name carries."""

    task: str
    robot: str
    method: str
    seed: int
    budget: int | None = None

    def __str__(self) -> str:
        return format_run_name(self.task, self.robot, self.method, self.seed, self.budget)


#: Appended to a run's robot when its config says ``embodiment: physical`` (the robot physically simulated):
#: tables, figures and seeds then keep the two modes apart, even for run folders of the same name (every
#: embodiment but the default has its suffix, ``genrob.embodiment.registry.run_suffix``).
PHYSICAL_SUFFIX = run_suffix("physical")


def short_task(task: str) -> str:
    """``genrob/OpenDrawer-v0`` -> ``OpenDrawer-v0`` (the run-folder prefix, as the trainer writes it)."""
    return task.split("/")[-1]


def format_run_name(task: str, robot: str, method: str, seed: int, budget: int | None = None) -> str:
    name = f"{short_task(task)}__{robot}__{method}__s{seed}"
    return name if budget is None else f"{name}__b{budget}"


def parse_run_name(name: str) -> RunName | None:
    """The identity in a folder name, or None when the name does not follow the convention."""
    parts = name.split("__")
    if len(parts) not in (4, 5) or not all(parts):
        return None
    seed = _SEED.match(parts[3])
    if seed is None:
        return None
    budget = None
    if len(parts) == 5:
        b = _BUDGET.match(parts[4])
        if b is None:
            return None
        budget = int(b.group(1))
    return RunName(parts[0], parts[1], parts[2], int(seed.group(1)), budget)


def read_json(path: Path) -> dict | None:
    """A JSON object from ``path``; None when the file is missing. A corrupt file is an error naming it."""
    try:
        text = Path(path).read_text()
    except FileNotFoundError:
        return None
    return json_object(text, str(path))


def read_metrics(path: Path) -> list[dict]:
    """Rows of a metrics.jsonl; a torn last line (a run killed mid-write) is ignored, any other bad line is an error."""
    try:
        lines = Path(path).read_text().splitlines()
    except FileNotFoundError:
        return []
    rows = []
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError as err:
            if i == len(lines) - 1:
                break
            raise ValueError(f"{path}:{i + 1} is not valid JSON: {err}") from err
    return rows


def is_run_dir(path: Path) -> bool:
    """A folder that holds (or held the start of) a run: any of the files learning or the runner writes."""
    return path.is_dir() and any((path / f).exists() for f in (CONFIG, METRICS, EVAL, DONE, SPEC))


def discover_runs(paths: list[Path], max_depth: int = 3) -> list[Path]:
    """Run folders under ``paths``: each path is a run folder itself or is searched (to ``max_depth``) for them.

    A path that does not exist is an error: a mistyped ``genrob report`` argument should not yield an empty report.
    """
    found: dict[Path, None] = {}
    for root in paths:
        root = Path(root)
        if not root.exists():
            raise FileNotFoundError(f"no such runs folder: {root}")
        _walk(root, max_depth, found)
    return list(found)


def _walk(path: Path, depth: int, found: dict) -> None:
    if is_run_dir(path):
        found[path.resolve()] = None
        return
    if depth <= 0 or not path.is_dir():
        return
    for child in sorted(path.iterdir()):
        if child.is_dir() and not child.name.startswith("."):
            _walk(child, depth - 1, found)


def write_json(path: Path, obj: dict) -> None:
    """Write ``obj`` atomically (temp file + rename): a reader never sees half a file, even if we are killed."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(obj, indent=2) + "\n")
    os.replace(tmp, path)


# ---- reading a run folder once -------------------------------------------------------------------------
@dataclass
class Run:
    """One run folder, read once."""

    path: Path
    task: str
    robot: str
    method: str
    seed: int
    budget: int | None
    config: dict = field(default_factory=dict)
    evaluation: dict | None = None
    cross: dict | None = None
    metrics: list[dict] = field(default_factory=list)
    spec: dict | None = None
    done: bool = False
    media: list[Path] = field(default_factory=list)

    @property
    def name(self) -> str:
        return self.path.name

    @property
    def trainable_params(self):
        """``trainable_params`` of config.json or eval.json, else config.json's ``parameters`` (as the learner
        writes it: ``{"trainable": n, "total": m}``)."""
        for source in (self.config, self.evaluation or {}):
            if source.get("trainable_params") is not None:
                return source["trainable_params"]
        return self.config.get("parameters")

    @property
    def commit(self) -> str:
        """The commit the run was made at (12 hex digits are plenty to find it)."""
        commit = str(self.config.get("commit") or (self.spec or {}).get("commit") or "unknown")
        return commit[:12] if re.fullmatch(r"[0-9a-f]{40}", commit) else commit

    @property
    def command(self) -> str:
        """The exact command the runner started (runner.log), else what config.json records."""
        log = self.path / "runner.log"
        if log.exists():
            for line in log.read_text(errors="replace").splitlines():
                if line.startswith("$ "):
                    return _shorten_python(line[2:])
        cmd = self.config.get("command")
        if isinstance(cmd, str) and cmd:
            return cmd if " " in cmd else f"genrob {cmd} (arguments in config.json)"
        return "unknown"

    @property
    def last_step(self) -> int | None:
        return self.metrics[-1].get("step") if self.metrics else None

    def curve(self, keys: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray] | None:
        """(steps, values) of the first key in ``keys`` this run logged."""
        for key in keys:
            pts = [(r["step"], r[key]) for r in self.metrics if r.get(key) is not None and "step" in r]
            if len(pts) > 1:  # one point (e.g. direct transfer's step-0 evaluation) is not a curve
                steps, values = zip(*pts)
                return np.array(steps, float), np.array(values, float)
        return None


def _shorten_python(cmd: str) -> str:
    """``/path/to/python -m genrob finetune ...`` -> ``genrob finetune ...`` (no machine paths in a report)."""
    cmd = re.sub(r"^\S*python[\d.]*\s+-m\s+genrob\.cli\b", "genrob", cmd)
    return re.sub(r"^\S*python[\d.]*\s+-m\s+", "python -m ", cmd)


def load_run(path: Path) -> Run | None:
    """A run folder, or None when its identity (task, robot, method, seed) cannot be told."""
    path = Path(path)
    config = read_json(path / CONFIG) or {}
    spec = read_json(path / SPEC)
    ident = parse_run_name(path.name)
    if ident is not None:
        task, robot, method, seed, budget = ident.task, ident.robot, ident.method, ident.seed, ident.budget
    else:
        s = (spec or {}).get("spec", {})
        task = config.get("task") or config.get("env", {}).get("task") or s.get("task")
        robot, method = config.get("robot") or s.get("robot"), config.get("method") or s.get("method")
        seed = config.get("seed", config.get("train", {}).get("seed", s.get("seed")))
        budget = None
        if None in (task, robot, method, seed):
            return None
        task = short_task(task)
    media_dir = path / MEDIA
    media = (sorted(p for p in media_dir.rglob("*") if doc.is_image(p.name) or doc.is_video(p.name))
             if media_dir.is_dir() else [])
    suffix = run_suffix(config.get("embodiment", DEFAULT))
    if not robot.endswith(suffix):
        robot += suffix  # its own rows: a physical run is not one more seed of the kinematic one
    return Run(path=path, task=task, robot=robot, method=method, seed=int(seed), budget=budget, config=config,
               evaluation=read_json(path / EVAL), cross=read_json(path / EVAL_CROSS),
               metrics=read_metrics(path / METRICS), spec=spec, done=(path / DONE).exists(),
               media=media)


def load_runs(paths: list[Path]) -> tuple[list[Run], list[str]]:
    """Every run under ``paths`` plus warnings about folders that could not be read as runs."""
    found, warnings = [], []
    for path in discover_runs([Path(p) for p in paths]):
        try:
            run = load_run(path)
        except ValueError as err:
            warnings.append(f"skipped {path.name}: {err}")
            continue
        if run is None:
            warnings.append(f"skipped {path.name}: neither its name nor its config.json says task, robot, method and seed")
        else:
            found.append(run)
    return found, warnings
