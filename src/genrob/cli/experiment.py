"""``genrob experiment GRID_OR_NAME``: run an experiment grid (local worker pool or Ray), then write its report.

Finished runs are skipped and unfinished ones resumed, so the same command continues a study after an interruption.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import tyro


@dataclass
class ExperimentArgs:
    """Run every run of a grid that is not finished yet, then write the grid's report."""

    grid: tyro.conf.Positional[str | None] = None
    """A grid TOML file or a built-in grid name (none: list the built-in grids)."""
    workers: int | None = None
    """Local worker processes (default: the machine's cores / the grid's cores_per_run; 1 runs in this process)."""
    ray_address: str | None = None
    """Run on a Ray cluster at this address (e.g. ray://head:10001, or 'auto') instead of the local pool."""
    dry_run: bool = False
    """Print the plan (each run: finished / resume / new, and its command) without running anything."""
    run_fn: str = "cli"
    """Run function: 'cli' (the learning CLI), 'fake' (synthetic runs, to preview the machinery) or module:function."""
    runs_dir: str | None = None
    """Override the grid's runs_dir."""
    base: str | None = None
    """Override the grid's base checkpoint (a policy folder, or ``shipped`` for the one genrob ships)."""
    budget: int | None = None
    """Override the grid's budget (environment steps per training run)."""
    eval_episodes: int | None = None
    """Override the grid's number of final test episodes."""
    seeds: list[int] | None = None
    """Override the grid's seeds."""
    variants: list[str] | None = None
    """Run only these of the grid's variants (ablation rows, grid key ``variants``); None = all of them."""
    media: bool = True
    """--no-media: no rollout video and frames per run (Fig 8), whatever the grid's media key says."""
    report: Path | None = None
    """Report folder (default: reports/{grid name}); see also --no-write-report."""
    write_report: bool = True
    """Write the report when the grid has run."""
    embodiment: str = "kinematic"
    """'kinematic' (the follower, the paper's scheme) or 'physical' (every robot run simulates the robot itself:
    `genrob finetune --embodiment physical`); physical runs go to {runs_dir}/physical unless --runs-dir is given."""


def main(argv: list[str], prog: str = "genrob experiment") -> int:
    args = tyro.cli(ExperimentArgs, args=argv, prog=prog)
    from genrob.experiments import grid as grids

    if args.grid is None:
        for name, path in sorted(grids.builtin_grids().items()):
            g = grids.load_grid(path)
            print(f"{name:<20} {len(g.expand()):>3} runs  {g.description}")
        return 0
    grid = grids.load_grid(args.grid, runs_dir=args.runs_dir, base=args.base, budget=args.budget,
                           eval_episodes=args.eval_episodes, seeds=args.seeds,
                           media=None if args.media else False)
    grid = with_embodiment(grid, args.embodiment, keep_runs_dir=args.runs_dir is not None)
    grid = only_variants(grid, args.variants)
    specs = grid.expand()
    if args.dry_run:
        return _dry_run(grid, specs, args.run_fn)
    _check_base(grid, specs, args.run_fn)
    if args.ray_address is not None:
        from genrob.experiments.ray_runner import run_ray

        results = run_ray(specs, args.run_fn, address=args.ray_address, cores_per_run=grid.cores_per_run)
    else:
        from genrob.experiments.runner import run_local

        results = run_local(specs, args.run_fn, workers=args.workers, cores_per_run=grid.cores_per_run)
    from genrob.experiments.runner import summarize

    print(f"grid {grid.name}: {summarize(results)}")
    if args.write_report and grid.variants:  # runs of the same name in several folders: the ablation table
        from genrob.experiments.ablation import write_ablation

        path = write_ablation(specs, args.report or Path("reports") / grid.name, grid.name)
        print(f"ablation table: {path}")
    elif args.write_report:
        from genrob.experiments.report import write_report

        existing = [s.run_dir for s in specs if s.run_dir.exists()]
        if existing:
            out = args.report or Path("reports") / grid.name
            html = write_report(existing, out, command=f"genrob experiment {args.grid}")
            print(f"report: {out / 'report.md'} and {html}")
    return 1 if any(r.status in ("failed", "busy") for r in results) else 0


def with_embodiment(grid, embodiment: str, keep_runs_dir: bool = False):
    """The grid with ``--embodiment`` (a registered name, ``genrob.embodiment.registry``) passed to every robot's
    runs (the hand's pre-training runs have none); the default embodiment leaves the grid as it is."""
    import dataclasses

    from genrob.embodiment.registry import DEFAULT, canonical

    embodiment = canonical(embodiment)
    if embodiment == DEFAULT:
        return grid
    method_args = {m: list(a) for m, a in grid.method_args.items()}
    for m in grid.methods:
        if m != "sac":
            method_args.setdefault(m, []).extend(["--embodiment", embodiment])
    runs_dir = grid.runs_dir if keep_runs_dir else f"{grid.runs_dir}/{embodiment}"
    return dataclasses.replace(grid, method_args=method_args, runs_dir=runs_dir)


def only_variants(grid, names: list[str] | None):
    """The grid with only the variants ``names`` (None: unchanged); an unknown name is an error."""
    if names is None:
        return grid
    import dataclasses

    from genrob.experiments.grid import GridError

    unknown = [n for n in names if n not in grid.variants]
    if unknown:
        raise GridError(f"grid {grid.name} has no variant {unknown[0]!r}; its variants: "
                        f"{', '.join(grid.variants) or '(none)'}")
    return dataclasses.replace(grid, variants={n: grid.variants[n] for n in names})


def _check_base(grid, specs, run_fn: str) -> None:
    """Fail before starting dozens of runs that would each fail for want of the base checkpoint."""
    needs = [s for s in specs if s.base and s.method != "sac"]
    pretrains = any(s.method == "sac" for s in specs)
    if run_fn == "cli" and needs and not pretrains:
        from genrob.experiments.commands import base_path

        try:
            base_path(needs[0].base)
        except (ValueError, FileNotFoundError) as err:
            raise FileNotFoundError(f"grid {grid.name}: {err}") from None


def _dry_run(grid, specs, run_fn: str) -> int:
    from genrob.experiments import runs as layout
    from genrob.experiments.runner import is_complete, resolve_run_fn

    resolve_run_fn(run_fn)
    print(f"grid {grid.name} ({grid.source}): {len(specs)} runs in {grid.runs_dir}")
    for spec in specs:
        if is_complete(spec):
            state = "finished"
        elif (spec.run_dir / layout.CONFIG).exists() or (spec.run_dir / layout.DONE).exists():
            state = "resume"
        else:
            state = "new"
        line = f"  {state:<8} {spec.name}  budget={spec.budget}"
        if run_fn == "cli":
            from genrob.experiments.commands import train_command

            try:
                line += "\n           " + " ".join(["genrob", *train_command(spec)[3:]])
            except ValueError as err:
                line += f"  ({err})"
        print(line)
    return 0
