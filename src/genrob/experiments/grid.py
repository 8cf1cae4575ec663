"""Experiment grids: a TOML file listing tasks × robots × methods × seeds × budgets, expanded into run specs.

A grid is data, not code, so a study can be re-run, extended by a seed, or shrunk to a smoke test by editing one
file (or overriding a key on the command line). Validation is strict and names the offending key, robot or method:
a typo in a grid would otherwise surface hours later as a missing table row.

Format (every key optional except ``robots`` and ``methods``; see docs/experiments.md)::

    name = "paper-cross-robot"
    task = "genrob/OpenDrawer-v0"         # or a list: one more grid axis
    base = "runs/OpenDrawer-v0__hand__sac__s0/policy"
    robots = ["a2single", "aliengo_z1", "hsr"]
    methods = ["direct", "full", "lora", "resadapter"]
    seeds = [0, 1, 2]
    budget = 300000                       # env steps; a list is an axis; a table sets it per method
    eval_episodes = 100
    cross_eval = ["lora"]                 # these methods are also evaluated on the grid's other robots (Fig 11)
    runs_dir = "runs"
    cores_per_run = 1
    media = true                          # a rollout video + frames per run after its final evaluation (Fig 8)
    args = []                             # extra arguments for every run command
    [method_args]                         # extra arguments per method
    lora = ["--adapter.rank", "8"]
    [variants]                            # optional: one more axis, the rows of an ablation (below)
    paper = []
    floor = ["--sac.anchor-floor", "0.25"]

``variants``: each entry is a name (letters, digits, ``-``, ``_``) and the arguments it adds after ``args`` (and
before ``method_args``). Every run then exists once per variant, in ``{runs_dir}/{variant}/`` under its usual
name, so the report and resuming work per variant folder (``genrob.experiments.ablation`` tables them).

``base = "shipped"`` names the hand policy that comes with genrob (``genrob.assets.resolve_base``).
Relative paths (``base``, ``runs_dir``) are relative to the working directory the experiment is started from.
"""

from __future__ import annotations

import dataclasses
import itertools
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from genrob.experiments.runs import format_run_name

#: Robots known without importing the robot registry (used when it is not importable).
FALLBACK_ROBOTS = ("hand", "a2single", "hsr", "aliengo_z1")
#: The grid's one method that is not an adapter method: the hand's SAC pre-training (``genrob pretrain``).
PRETRAIN_METHOD = "sac"

DEFAULT_TASK = "genrob/OpenDrawer-v0"
DEFAULT_BASE = "runs/OpenDrawer-v0__hand__sac__s0/policy"

_KEYS = ("name", "description", "task", "base", "robots", "methods", "seeds", "budget", "eval_episodes",
         "cross_eval", "runs_dir", "cores_per_run", "media", "args", "method_args", "variants")
_VARIANT_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]*$")


class GridError(ValueError):
    """A grid file that cannot be expanded; the message names the file and the offending entry."""


@dataclass(frozen=True)
class RunSpec:
    """Everything a run function needs to produce one run folder. Plain data, so it crosses process boundaries."""

    name: str
    """Run folder name ``{task}__{robot}__{method}__s{seed}`` (plus ``__b{budget}`` in a budget sweep)."""
    task: str
    """Full Gymnasium id of the task, e.g. ``genrob/OpenDrawer-v0``."""
    robot: str
    method: str
    seed: int
    budget: int
    """Environment steps to train for (0 for methods that do not train)."""
    base: str | None
    """Base (hand) checkpoint the run starts from; None for pre-training."""
    eval_episodes: int
    """Episodes of the final evaluation on the test split (eval.json)."""
    runs_dir: str
    cross_eval: tuple[str, ...] = ()
    """Other robots to evaluate the finished policy on (eval_cross.json, Fig 11)."""
    args: tuple[str, ...] = ()
    """Extra command-line arguments for this run (grid ``args`` then ``method_args[method]``)."""
    grid: str = ""
    """Name of the grid this spec came from (provenance)."""
    media: bool = True
    """Write a rollout video and frames into ``run_dir/media/`` after the final evaluation (Fig 8)."""
    variant: str = ""
    """The grid variant (ablation row) this run belongs to; '' for a grid without ``variants``."""

    @property
    def run_dir(self) -> Path:
        return Path(self.runs_dir) / self.name

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "RunSpec":
        data = dict(data)
        data["cross_eval"] = tuple(data.get("cross_eval", ()))
        data["args"] = tuple(data.get("args", ()))
        return cls(**data)


@dataclass
class Grid:
    """A validated grid file."""

    name: str
    robots: list[str]
    methods: list[str]
    tasks: list[str] = field(default_factory=lambda: [DEFAULT_TASK])
    seeds: list[int] = field(default_factory=lambda: [0])
    budget: int | list[int] | dict[str, int] = 100_000
    base: str | None = DEFAULT_BASE
    eval_episodes: int = 100
    cross_eval: list[str] = field(default_factory=list)
    runs_dir: str = "runs"
    cores_per_run: int = 1
    media: bool = True
    args: list[str] = field(default_factory=list)
    method_args: dict[str, list[str]] = field(default_factory=dict)
    description: str = ""
    source: str = ""
    variants: dict[str, list[str]] = field(default_factory=dict)

    def budgets_for(self, method: str) -> list[int]:
        """Training budgets of ``method``: one unless the grid sweeps a list of budgets."""
        if not trains(method):
            return [0]
        if isinstance(self.budget, dict):
            return [self.budget.get(method, self.budget.get("default", 100_000))]
        if isinstance(self.budget, list):
            return list(self.budget)
        return [self.budget]

    def expand(self) -> list[RunSpec]:
        """All run specs, in a stable order (variant, task, robot, method, seed, budget); duplicates collapsed."""
        sweep = isinstance(self.budget, list) and len(self.budget) > 1
        specs: dict[Path, RunSpec] = {}
        variants = self.variants.items() if self.variants else [("", [])]
        for (variant, variant_args), task, robot, method, seed in itertools.product(
                variants, self.tasks, self.robots, self.methods, self.seeds):
            runs_dir = f"{self.runs_dir}/{variant}" if variant else self.runs_dir
            for budget in self.budgets_for(method):
                name = format_run_name(task, _robot_name(robot), method, seed,
                                       budget if sweep and trains(method) else None)
                cross = tuple(r for r in self.robots if r != robot) if method in self.cross_eval else ()
                spec = RunSpec(
                    name=name, task=task, robot=robot, method=method, seed=seed, budget=budget,
                    base=None if method == PRETRAIN_METHOD else self.base, eval_episodes=self.eval_episodes,
                    runs_dir=runs_dir, cross_eval=cross,
                    args=tuple(self.args) + tuple(variant_args) + tuple(self.method_args.get(method, ())),
                    grid=self.name, media=self.media, variant=variant,
                )
                specs.setdefault(spec.run_dir, spec)
        return list(specs.values())


def _is_robot_spec(robot: str) -> bool:
    return robot.lower().endswith(".json") and Path(robot).is_file()


def _robot_name(robot: str) -> str:
    """A run folder's robot part: a spec file's robot by its name (its path would not make a folder name)."""
    if not _is_robot_spec(robot):
        return robot
    from genrob.embodiment import robot_label

    return robot_label(robot)


# ---- known names ------------------------------------------------------------------------------------------
def known_robots() -> tuple[str, ...]:
    """``hand`` plus the robot registry's names (the fallback list when the registry cannot be imported)."""
    try:
        from genrob.robots.registry import ROBOTS
    except ImportError:
        return FALLBACK_ROBOTS
    return ("hand", *ROBOTS)


def known_methods() -> tuple[str, ...]:
    """Pre-training plus the adapter registry's methods (``genrob.nn.adapters.methods``)."""
    from genrob.nn import adapters

    return (PRETRAIN_METHOD, *adapters.methods())


def trains(method: str) -> bool:
    """Whether ``method`` trains (else its budget is 0 whatever the grid says); the adapter family decides."""
    if method == PRETRAIN_METHOD:
        return True
    from genrob.nn import adapters

    return adapters.trains(method)


def builtin_grids() -> dict[str, Path]:
    """Grids shipped as package data: name -> file."""
    folder = resources.files("genrob.experiments").joinpath("grids")
    return {Path(str(p)).stem: Path(str(p)) for p in folder.iterdir() if str(p).endswith(".toml")}


# ---- loading ----------------------------------------------------------------------------------------------
def load_grid(grid: str | Path, **overrides) -> Grid:
    """Load a grid from a TOML file or a built-in name, apply ``overrides`` (grid keys) and validate it."""
    path = Path(grid)
    if not path.is_file():
        shipped = builtin_grids()
        if str(grid) not in shipped:
            raise GridError(f"no grid file or built-in grid named {str(grid)!r}; built-in grids: {', '.join(sorted(shipped))}")
        path = shipped[str(grid)]
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise GridError(f"grid {path}: not valid TOML: {err}") from err
    data.update({k: v for k, v in overrides.items() if v is not None})
    return parse_grid(data, source=str(path), default_name=path.stem)


def parse_grid(data: dict, source: str = "<grid>", default_name: str = "grid") -> Grid:
    """Validate a grid's key/value table; every error names ``source`` and the offending entry."""

    def fail(msg: str) -> GridError:
        return GridError(f"grid {source}: {msg}")

    unknown = [k for k in data if k not in _KEYS]
    if unknown:
        raise fail(f"unknown key {unknown[0]!r}; known keys: {', '.join(_KEYS)}")
    for required in ("robots", "methods"):
        if required not in data:
            raise fail(f"missing key {required!r}")

    robots = _names(data["robots"], "robots", fail)
    methods = _names(data["methods"], "methods", fail)
    allowed_robots, allowed_methods = known_robots(), known_methods()
    for r in robots:
        if r not in allowed_robots and not _is_robot_spec(r):
            raise fail(f"unknown robot {r!r} in 'robots'; known robots: {', '.join(allowed_robots)} (or a robot "
                       "spec file *.json, genrob.robots.spec)")
    for m in methods:
        if m not in allowed_methods:
            raise fail(f"unknown method {m!r} in 'methods'; known methods: {', '.join(allowed_methods)}")

    tasks = data.get("task", DEFAULT_TASK)
    tasks = _names([tasks] if isinstance(tasks, str) else tasks, "task", fail)
    tasks = [_resolve_task(t, fail) for t in tasks]

    seeds = data.get("seeds", [0])
    if not isinstance(seeds, list) or not seeds or not all(_is_int(s) and s >= 0 for s in seeds):
        raise fail(f"'seeds' must be a non-empty list of non-negative integers, got {seeds!r}")
    if len(set(seeds)) != len(seeds):
        raise fail(f"'seeds' lists a seed twice: {seeds!r}")

    budget = _budget(data.get("budget", 100_000), methods, fail)
    eval_episodes = _positive_int(data.get("eval_episodes", 100), "eval_episodes", fail)
    cores = _positive_int(data.get("cores_per_run", 1), "cores_per_run", fail)

    cross = _names(data.get("cross_eval", []), "cross_eval", fail, allow_empty=True)
    for m in cross:
        if m not in methods:
            raise fail(f"'cross_eval' names method {m!r}, which is not in 'methods' ({', '.join(methods)})")

    args = _strings(data.get("args", []), "args", fail)
    method_args = data.get("method_args", {})
    if not isinstance(method_args, dict):
        raise fail("'method_args' must be a table: method = [arguments...]")
    for m, a in method_args.items():
        if m not in methods:
            raise fail(f"'method_args' names method {m!r}, which is not in 'methods' ({', '.join(methods)})")
        _strings(a, f"method_args.{m}", fail)

    variants = data.get("variants", {})
    if not isinstance(variants, dict):
        raise fail("'variants' must be a table: name = [arguments...]")
    for v, a in variants.items():
        if not _VARIANT_NAME.match(v):
            raise fail(f"variant name {v!r} must be letters, digits, '-' or '_' (it names a folder)")
        _strings(a, f"variants.{v}", fail)

    base = data.get("base", DEFAULT_BASE)
    if base is not None and not (isinstance(base, str) and base):
        raise fail(f"'base' must be a path string, got {base!r}")
    media = data.get("media", True)
    if not isinstance(media, bool):
        raise fail(f"'media' must be true or false, got {media!r}")
    for key in ("name", "runs_dir", "description"):
        if key in data and not isinstance(data[key], str):
            raise fail(f"{key!r} must be a string, got {data[key]!r}")

    return Grid(
        name=data.get("name", default_name), robots=robots, methods=methods, tasks=tasks, seeds=list(seeds),
        budget=budget, base=base, eval_episodes=eval_episodes, cross_eval=cross,
        runs_dir=data.get("runs_dir", "runs"), cores_per_run=cores, media=media, args=args,
        method_args={m: list(a) for m, a in method_args.items()}, description=data.get("description", ""),
        source=source, variants={v: list(a) for v, a in variants.items()},
    )


def _is_int(x) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _names(value, key: str, fail, allow_empty: bool = False) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value) or (not value and not allow_empty):
        raise fail(f"{key!r} must be a {'' if allow_empty else 'non-empty '}list of names, got {value!r}")
    if len(set(value)) != len(value):
        raise fail(f"{key!r} lists a name twice: {value!r}")
    return list(value)


def _strings(value, key: str, fail) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise fail(f"{key!r} must be a list of strings, got {value!r}")
    return list(value)


def _positive_int(value, key: str, fail) -> int:
    if not _is_int(value) or value <= 0:
        raise fail(f"{key!r} must be a positive integer, got {value!r}")
    return value


def _budget(value, methods: list[str], fail):
    """An int (all methods), a list of ints (an axis) or a table method -> int (with an optional ``default``)."""
    if _is_int(value):
        if value < 0:
            raise fail(f"'budget' must be >= 0, got {value}")
        return value
    if isinstance(value, list):
        if not value or not all(_is_int(v) and v > 0 for v in value) or len(set(value)) != len(value):
            raise fail(f"'budget' as a list must hold distinct positive integers, got {value!r}")
        return list(value)
    if isinstance(value, dict):
        for m, v in value.items():
            if m != "default" and m not in methods:
                raise fail(f"'budget' names method {m!r}, which is not in 'methods' ({', '.join(methods)})")
            if not _is_int(v) or v < 0:
                raise fail(f"'budget.{m}' must be a non-negative integer, got {v!r}")
        missing = [m for m in methods if m not in value and trains(m)]
        if missing and "default" not in value:
            raise fail(f"'budget' has no entry for {', '.join(missing)} and no 'default'")
        return dict(value)
    raise fail(f"'budget' must be an integer, a list of integers or a table method = steps, got {value!r}")


def _resolve_task(task: str, fail) -> str:
    """A task alias (``drawer``) or id to the full id; tasks not registered yet are accepted as ``genrob/...`` ids."""
    try:
        from genrob.tasks.registry import resolve_task
    except ImportError:
        resolve_task = None
    if resolve_task is not None:
        try:
            return resolve_task(task)
        except ValueError:
            pass
    if "/" in task and all(task.split("/")):
        return task  # a full id of a task another module registers (e.g. genrob/OpenDoor-v0)
    aliases = {"drawer": "genrob/OpenDrawer-v0", "door": "genrob/OpenDoor-v0", "chair": "genrob/PushChair-v0"}
    if task.lower() in aliases:
        return aliases[task.lower()]
    raise fail(f"unknown task {task!r}; use a Gymnasium id such as genrob/OpenDrawer-v0 or one of {', '.join(aliases)}")
