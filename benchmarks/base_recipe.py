"""Issue 14's learning goals, read from pre-training run folders: held-out success against env steps and
wall-clock per seed, the steps and minutes to a level (68 % by default), and the mean over seeds per recipe.

    python benchmarks/base_recipe.py LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--level 0.68] [--plot curves.png]

Several folders under one label are seeds of one recipe. Prints one markdown table per recipe (the evaluation
points of every seed side by side) and a summary table; ``--plot`` draws success vs env steps and vs wall-clock.
Wall-clock is the run's own ``charts/elapsed_s`` (summed over resumes), so it depends on what else the machine
ran: say so beside the numbers.
"""

from __future__ import annotations

import argparse
import statistics
from collections import defaultdict
from pathlib import Path

from genrob.experiments.learning_curves import first_reaching, read_eval_curve


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+", help="LABEL=RUN_DIR (repeat a label for more seeds of one recipe)")
    ap.add_argument("--level", type=float, default=0.68, help="held-out success level to time (fraction)")
    ap.add_argument("--plot", type=Path, help="write a PNG: success vs env steps and vs wall-clock")
    ap.add_argument("--max-step", type=int, help="only evaluations up to this env step (e.g. a shipped checkpoint)")
    args = ap.parse_args()
    recipes: dict[str, list[Path]] = defaultdict(list)
    for item in args.runs:
        label, sep, folder = item.partition("=")
        if not sep:
            ap.error(f"{item!r}: expected LABEL=RUN_DIR")
        recipes[label].append(Path(folder))
    limit = args.max_step if args.max_step is not None else float("inf")
    curves = {label: [(d.name, [p for p in read_eval_curve(d) if p.step <= limit]) for d in dirs]
              for label, dirs in recipes.items()}

    for label, seeds in curves.items():
        steps = sorted({p.step for _, points in seeds for p in points})
        print(f"\n### {label}\n")
        print("| run | " + " | ".join(f"{s // 1000}k" for s in steps) + " |")
        print("|---|" + "---|" * len(steps))
        for name, points in seeds:
            at = {p.step: p for p in points}
            cells = [_cell(at.get(s)) for s in steps]
            print(f"| {name} | " + " | ".join(cells) + " |")

    pct = f"{100 * args.level:.0f} %"
    print(f"\n| recipe | seeds | steps to {pct} (each) | minutes to {pct} (each) | last held-out (each) |")
    print("|---|---|---|---|---|")
    for label, seeds in curves.items():
        hits = [first_reaching(points, args.level) for _, points in seeds]
        steps = ", ".join(f"{h.step // 1000}k" if h else "not reached" for h in hits)
        mins = ", ".join(f"{h.elapsed_s / 60:.1f}" if h and h.elapsed_s is not None else "—" for h in hits)
        # The last evaluation, not the best: the best of many test-set evaluations is an optimistic pick.
        last = [points[-1].success if points else 0.0 for _, points in seeds]
        mean = f" (mean {100 * statistics.fmean(last):.0f} %)" if len(last) > 1 else ""
        print(f"| {label} | {len(seeds)} | {steps} | {mins} | {', '.join(f'{100 * b:.0f} %' for b in last)}{mean} |")

    if args.plot:
        _plot(curves, args.level, args.plot)
        print(f"\nwrote {args.plot}")


def _cell(p) -> str:
    if p is None:
        return "—"
    clock = f" ({p.elapsed_s / 60:.0f} min)" if p.elapsed_s is not None else ""
    return f"{100 * p.success:.0f} %{clock}"


def _plot(curves: dict, level: float, path: Path) -> None:
    from genrob.experiments.plots import _pyplot, _save  # the report's Agg set-up and PNG writer

    plt = _pyplot()
    fig, (by_steps, by_time) = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for (label, seeds), colour in zip(curves.items(), colours * 4):
        for i, (_, points) in enumerate(seeds):
            kw = {"color": colour, "alpha": 0.8, "label": label if i == 0 else None, "marker": "."}
            by_steps.plot([p.step / 1000 for p in points], [100 * p.success for p in points], **kw)
            timed = [p for p in points if p.elapsed_s is not None]
            by_time.plot([p.elapsed_s / 60 for p in timed], [100 * p.success for p in timed], **kw)
    for ax, xlabel in ((by_steps, "env steps (thousands)"), (by_time, "wall-clock (min)")):
        ax.axhline(100 * level, color="grey", linestyle=":", linewidth=1)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
    by_steps.set_ylabel("held-out success (%)")
    by_steps.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)


if __name__ == "__main__":
    main()
