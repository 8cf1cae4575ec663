"""Grid files: expansion into run specs, finished-run skipping, and clear errors for bad files."""

from __future__ import annotations

import pytest

from genrob.experiments.grid import GridError, RunSpec, load_grid, parse_grid
from genrob.experiments.runner import is_complete, plan

GRID = """
name = "t"
task = "drawer"
base = "base/policy"
robots = ["a2single", "hsr"]
methods = ["direct", "full", "lora"]
seeds = [0, 1]
budget = { default = 1000, lora = 500 }
eval_episodes = 7
cross_eval = ["lora"]
args = ["--env.num-envs", "2"]
[method_args]
lora = ["--adapter.rank", "4"]
"""


def write(tmp_path, text, name="grid.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_expansion_names_budgets_and_arguments(tmp_path):
    grid = load_grid(write(tmp_path, GRID), runs_dir=str(tmp_path / "runs"))
    specs = grid.expand()
    assert len(specs) == 2 * 3 * 2
    names = [s.name for s in specs]
    assert names[0] == "OpenDrawer-v0__a2single__direct__s0"
    assert "OpenDrawer-v0__hsr__lora__s1" in names and len(set(names)) == len(names)
    by_name = {s.name: s for s in specs}
    direct, full, lora = (by_name[f"OpenDrawer-v0__hsr__{m}__s1"] for m in ("direct", "full", "lora"))
    assert (direct.budget, full.budget, lora.budget) == (0, 1000, 500)
    assert lora.cross_eval == ("a2single",) and full.cross_eval == ()
    assert lora.args == ("--env.num-envs", "2", "--adapter.rank", "4") and full.args == ("--env.num-envs", "2")
    assert lora.task == "genrob/OpenDrawer-v0" and lora.base == "base/policy" and lora.eval_episodes == 7
    assert lora.run_dir == tmp_path / "runs" / lora.name
    assert RunSpec.from_dict(lora.to_dict()) == lora


def test_budget_sweep_is_an_axis_with_suffixed_names(tmp_path):
    grid = parse_grid({"robots": ["hsr"], "methods": ["direct", "lora"], "budget": [100, 200]})
    names = [s.name for s in grid.expand()]
    assert names == ["OpenDrawer-v0__hsr__direct__s0", "OpenDrawer-v0__hsr__lora__s0__b100",
                     "OpenDrawer-v0__hsr__lora__s0__b200"]


def test_builtin_grids():
    grid = load_grid("paper-cross-robot")
    specs = grid.expand()
    assert len(specs) == 3 * 4 * 3
    assert {s.robot for s in specs} == {"a2single", "aliengo_z1", "hsr"}
    assert {s.method for s in specs} == {"direct", "full", "lora", "resadapter"}
    assert all(s.eval_episodes >= 100 for s in specs)
    assert {s.cross_eval for s in specs if s.method == "lora" and s.robot == "hsr"} == {("a2single", "aliengo_z1")}
    small = load_grid("paper-cross-robot", budget=10, seeds=[5], eval_episodes=3)
    assert {(s.seed, s.eval_episodes) for s in small.expand()} == {(5, 3)}
    assert {s.budget for s in small.expand() if s.method == "lora"} == {10}
    task_grid = load_grid("paper-cross-task").expand()
    assert {s.task for s in task_grid} == {"genrob/OpenDoor-v0", "genrob/PushChair-v0"}


def test_skipping_finished_runs(tmp_path):
    specs = load_grid(write(tmp_path, GRID), runs_dir=str(tmp_path / "runs")).expand()
    finished = [s for s in specs if s.method == "full"]
    for s in finished:
        s.run_dir.mkdir(parents=True)
        (s.run_dir / "done").touch()
    unfinished = next(s for s in specs if s.method == "direct")
    unfinished.run_dir.mkdir(parents=True)
    (unfinished.run_dir / "config.json").write_text("{}")  # started, not done: must run (resume)
    lora = next(s for s in specs if s.method == "lora")
    lora.run_dir.mkdir(parents=True)
    (lora.run_dir / "done").touch()  # done, but its cross-robot evaluation is missing: not finished
    todo, done = plan(specs)
    assert {s.name for s in done} == {s.name for s in finished}
    assert unfinished in todo and lora in todo and not is_complete(lora)
    (lora.run_dir / "eval_cross.json").write_text('{"results": {"hsr": {"success_rate": 0.5}}}')
    assert is_complete(lora)


@pytest.mark.parametrize("text, message", [
    ('robots = ["a2single", "r2d2"]\nmethods = ["lora"]', "unknown robot 'r2d2'"),
    ('robots = ["hsr"]\nmethods = ["lora", "magic"]', "unknown method 'magic'"),
    ('robots = ["hsr"]\nmethods = ["lora"]\nrobts = ["hsr"]', "unknown key 'robts'"),
    ('methods = ["lora"]', "missing key 'robots'"),
    ('robots = ["hsr"]\nmethods = ["lora"]\nseeds = [0, 0]', "lists a seed twice"),
    ('robots = ["hsr"]\nmethods = ["lora"]\nseeds = 3', "'seeds' must be"),
    ('robots = ["hsr"]\nmethods = ["lora"]\nbudget = -5', "'budget' must be >= 0"),
    ('robots = ["hsr"]\nmethods = ["lora"]\nbudget = { full = 5 }', "'budget' names method 'full'"),
    ('robots = ["hsr"]\nmethods = ["lora", "full"]\nbudget = { full = 5 }', "no entry for lora"),
    ('robots = ["hsr"]\nmethods = ["lora"]\ncross_eval = ["full"]', "'cross_eval' names method 'full'"),
    ('robots = ["hsr"]\nmethods = ["lora"]\neval_episodes = 0', "'eval_episodes' must be a positive integer"),
    ('robots = ["hsr"]\nmethods = ["lora"]\ntask = "sandwich"', "unknown task 'sandwich'"),
    ('robots = ["hsr"\nmethods = ["lora"]', "not valid TOML"),
])
def test_bad_grid_files_name_the_problem(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(GridError, match=message) as err:
        load_grid(path)
    assert str(path) in str(err.value)


def test_unknown_grid_name_lists_the_builtin_ones():
    with pytest.raises(GridError, match="paper-cross-robot"):
        load_grid("no-such-grid")
