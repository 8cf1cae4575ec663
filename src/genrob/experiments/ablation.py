"""The table of a grid with variants (an ablation): one row per variant, one column per robot and method.

Each cell is the mean final test success over the seeds that finished, then each seed's (seed order), then, for
runs that selected their policy by validation ("do no harm" early stopping), the selected steps. A run that has
not finished is a ``-``. ``genrob experiment GRID`` writes it to ``reports/{grid}/ablation.md`` when the grid has
variants; ``python -m genrob.experiments.ablation GRID [--runs-dir D] [--embodiment physical]`` writes it again
from the run folders.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from genrob.experiments import runs as layout
from genrob.experiments.grid import RunSpec


def _cell(specs: list[RunSpec]) -> str:
    results = [(s, layout.read_json(s.run_dir / layout.EVAL)) for s in sorted(specs, key=lambda s: s.seed)]
    done = [(s, r) for s, r in results if r is not None and (s.run_dir / layout.DONE).exists()]
    if not done:
        return "-"
    rates = [100.0 * r["success_rate"] for _, r in done]
    text = f"{sum(rates) / len(rates):.1f} % ({' / '.join(f'{x:.0f}' for x in rates)})"
    selected = [r["selection"]["selected_step"] for _, r in done if "selection" in r]
    if selected:
        text += " @ " + " / ".join(str(s) for s in selected)
    return text + ("" if len(done) == len(specs) else f" [{len(done)}/{len(specs)} seeds]")


def ablation_markdown(specs: list[RunSpec], title: str = "") -> str:
    """The table (Markdown) over ``specs``, rows in the grid's variant order."""
    variants = list(dict.fromkeys(s.variant for s in specs))
    columns = list(dict.fromkeys((s.robot, s.method) for s in specs))
    lines = [f"# {title}", ""] if title else []
    lines += ["Final test success (mean over seeds, then each seed); `@` the steps early stopping selected "
              "(0 = the base).", "",
              "| variant | " + " | ".join(f"{r} {m}" for r, m in columns) + " |",
              "|---|" + "---|" * len(columns)]
    for v in variants:
        cells = [_cell([s for s in specs if s.variant == v and (s.robot, s.method) == c]) for c in columns]
        lines.append(f"| {v or '(none)'} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_ablation(specs: list[RunSpec], out: Path, title: str = "") -> Path:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "ablation.md"
    path.write_text(ablation_markdown(specs, title))
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m genrob.experiments.ablation", description=__doc__.split("\n")[0])
    parser.add_argument("grid", help="grid file or built-in name")
    parser.add_argument("--runs-dir", default=None, help="the runs_dir the grid ran with (default: the grid's)")
    parser.add_argument("--embodiment", default="kinematic", help="as given to genrob experiment")
    parser.add_argument("--out", type=Path, default=None, help="folder (default: reports/{grid name})")
    args = parser.parse_args(argv)
    from genrob.cli.experiment import with_embodiment
    from genrob.experiments.grid import load_grid

    grid = with_embodiment(load_grid(args.grid, runs_dir=args.runs_dir), args.embodiment,
                           keep_runs_dir=args.runs_dir is not None)
    path = write_ablation(grid.expand(), args.out or Path("reports") / grid.name, grid.name)
    print(path.read_text(), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
