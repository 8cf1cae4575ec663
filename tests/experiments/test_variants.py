"""Grid variants (the rows of an ablation): one folder per variant, the variant's arguments between the grid's and
the method's, a filter on the command line, the ablation table; and the issue-28 grids parse as finetune commands."""

from __future__ import annotations

import pytest
import tyro

from genrob.cli import main as cli
from genrob.cli.experiment import only_variants, with_embodiment
from genrob.experiments.ablation import ablation_markdown
from genrob.experiments.commands import train_command
from genrob.experiments.grid import GridError, load_grid, parse_grid

GRID = {"name": "abl", "robots": ["hsr", "a2single"], "methods": ["direct", "lora"], "seeds": [0, 1], "budget": 50,
        "eval_episodes": 4, "base": "unused", "args": ["--grid-arg"], "method_args": {"lora": ["--lora-arg"]},
        "variants": {"paper": [], "floor": ["--sac.anchor-floor", "0.25"]}}


def test_every_run_exists_once_per_variant_in_its_own_folder():
    specs = parse_grid(dict(GRID)).expand()
    assert len(specs) == 2 * 2 * 2 * 2
    floor = [s for s in specs if s.variant == "floor"]
    assert {s.runs_dir for s in floor} == {"runs/floor"} and {s.runs_dir for s in specs} == {"runs/paper", "runs/floor"}
    lora = next(s for s in floor if s.method == "lora")
    assert lora.args == ("--grid-arg", "--sac.anchor-floor", "0.25", "--lora-arg")
    assert len({s.run_dir for s in specs}) == len(specs)  # same names, distinct folders
    assert [s.variant for s in parse_grid({k: v for k, v in GRID.items() if k != "variants"}).expand()] == [""] * 8


def test_the_variant_filter_and_bad_variants_name_the_problem():
    grid = parse_grid(dict(GRID))
    assert {s.variant for s in only_variants(grid, ["floor"]).expand()} == {"floor"}
    assert only_variants(grid, None) is grid
    with pytest.raises(GridError, match="no variant 'flor'"):
        only_variants(grid, ["flor"])
    with pytest.raises(GridError, match="variant name"):
        parse_grid({**GRID, "variants": {"a/b": []}})
    with pytest.raises(GridError, match="variants.x"):
        parse_grid({**GRID, "variants": {"x": "--not-a-list"}})


def test_an_ablation_grid_runs_through_the_cli_and_writes_its_table(tmp_path):
    import json

    grid = tmp_path / "abl.toml"
    grid.write_text('name = "abl"\nrobots = ["hsr"]\nmethods = ["lora"]\nseeds = [0, 1]\nbudget = 50\n'
                    'eval_episodes = 4\nbase = "unused"\nmedia = false\n[variants]\npaper = []\nfloor = ["--x"]\n')
    runs, report = tmp_path / "runs", tmp_path / "report"
    assert cli(["experiment", str(grid), "--run-fn", "fake", "--workers", "1", "--runs-dir", str(runs),
                "--report", str(report)]) == 0
    assert (runs / "floor" / "OpenDrawer-v0__hsr__lora__s1" / "done").exists()
    table = (report / "ablation.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| paper") or line.startswith("| floor")]
    assert len(rows) == 2 and all("%" in r for r in rows)
    # a run that selected its policy by validation shows the step it chose
    ev = runs / "floor" / "OpenDrawer-v0__hsr__lora__s0" / "eval.json"
    ev.write_text(json.dumps({**json.loads(ev.read_text()), "success_rate": 0.5, "selection": {"selected_step": 0}}))
    specs = only_variants(load_grid(grid, runs_dir=str(runs)), ["floor"]).expand()
    assert "| floor | " in ablation_markdown(specs) and "50 " in ablation_markdown(specs)
    assert "@ 0" in ablation_markdown(specs)


@pytest.mark.parametrize("name", ["adapt-recipe", "adapt-ablation"])
@pytest.mark.parametrize("embodiment", ["kinematic", "physical"])
def test_the_issue_28_grids_are_valid_finetune_commands(name, embodiment):
    from genrob.rl.finetune import FinetuneConfig

    grid = with_embodiment(load_grid(name), embodiment)
    for spec in grid.expand():
        cfg = tyro.cli(FinetuneConfig, args=train_command(spec)[4:])  # after: python -m genrob.cli finetune
        assert cfg.robot == spec.robot and cfg.embodiment == embodiment
        if spec.variant in ("", "recipe"):
            assert cfg.recipe.early_stopping and cfg.recipe.prior_steps == 5000 and cfg.sac.anchor_floor == 0.25
            assert cfg.recipe.reward == "by-mode" and cfg.recipe.fresh_cabinets == 100
        if spec.variant == "paper":
            assert cfg.recipe == type(cfg.recipe)() and cfg.sac.anchor_floor == 0.0
