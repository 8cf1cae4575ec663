"""``genrob report``: the paper's result tables and figures (§IV) computed from run folders, as one document.

Reads only the runs/ layout (docs/architecture.md) through ``genrob.experiments.runs``: ``eval.json`` for the
tables, ``metrics.jsonl`` for the curves, ``eval_cross.json`` for the cross-robot matrix, ``media/`` for
rollouts, ``config.json`` / ``spec.json`` / ``runner.log`` for provenance. Whatever is missing is reported as
missing, never invented; the paper's numbers (``genrob.experiments.paper``) sit in their own column so a
disagreement is visible rather than tuned away. Tables are built in ``tables.py``, figures in ``figures.py``;
this module assembles the sections and writes report.md and report.html (``doc.py``).
"""

from __future__ import annotations

import shutil
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from genrob.experiments import doc, plots
from genrob.experiments.figures import figure_curves, figure_overview, pick_media
from genrob.experiments.grid import PRETRAIN_METHOD, trains
from genrob.experiments.paper import (
    DRAWER,
    ROBOT_MEDIA_PREFERENCE,
    TABLE1_DELTA,
    TABLE1_METHODS,
    TABLE2_METHODS,
    TABLE3_DELTA,
    TABLE3_METHODS,
    TASK_MEDIA_PREFERENCE,
    label_method,
    label_robot,
    label_task,
    method_key,
    robot_key,
)
from genrob.experiments.runs import Run, load_runs
from genrob.experiments.tables import (
    claims_table,
    cross_matrix,
    cross_robot_rows,
    cross_task_rows,
    group_runs,
    params_table,
    results_table,
    runs_table,
)

__all__ = ["Run", "build", "load_runs", "write_report"]


# ---- the report -------------------------------------------------------------------------------------------
def build(runs: list[Run], out: Path, command: str, warnings: list[str] | None = None) -> list[doc.Section]:
    """All sections of the report; figures and media are written under ``out``."""
    groups = group_runs(runs)
    budgets = sorted({b for (_, r, m, b) in groups if trains(m) and not (r == "hand" and m == PRETRAIN_METHOD)},
                     key=lambda b: (b is not None, b or 0)) or [None]
    sections = [_header(runs, command, warnings or [])]
    for budget in budgets:
        suffix = "" if budget is None else f" (budget {budget:,} steps)"
        tag = "" if budget is None else f"_b{budget}"
        sections += _cross_robot(groups, budget, suffix, tag, out)
        sections += _cross_task(groups, budget, suffix, tag, out)
        params = params_table(groups, budget)
        if params is not None:
            sections.append(doc.Section("Trainable parameters" + suffix, [params]))
    sections.append(doc.Section("Runs", [runs_table(runs)]))
    return sections


def _header(runs: list[Run], command: str, warnings: list[str]) -> doc.Section:
    from genrob.rl.provenance import git_commit

    grids = sorted({(r.spec or {}).get("spec", {}).get("grid", "") for r in runs} - {""})
    blocks = [
        f"Generated {datetime.now(timezone.utc):%Y-%m-%d %H:%M UTC} by `{command}` at commit "
        f"`{git_commit(short=12)}` from {len(runs)} run folder(s) ({sum(r.done for r in runs)} finished)"
        + (f", grid(s): {', '.join(grids)}." if grids else "."),
        "Tables: each seed's final evaluation on the test cabinets; mean ± sample std over seeds. The paper's "
        "numbers are in the last column for comparison, not as targets.",
    ]
    if warnings:
        blocks.append(("details", f"{len(warnings)} folder(s) skipped", warnings))
    return doc.Section("About this report", blocks)


def _cross_robot(groups: dict, budget, suffix: str, tag: str, out: Path) -> list[doc.Section]:
    robots = sorted({r for (t, r, m, b) in groups if t == DRAWER and r != "hand" and b in (budget, None)}, key=robot_key)
    if not robots:
        return []
    methods = sorted({m for (t, r, m, b) in groups if t == DRAWER and r != "hand" and b in (budget, None)},
                     key=method_key)
    blocks: list = []
    t1 = results_table("Table I: cross-robot generalization" + suffix, groups, cross_robot_rows(robots, TABLE1_METHODS),
                       budget, TABLE1_DELTA, "table1")
    t2 = results_table("Table II: ResAdapter vs LoRA" + suffix, groups, cross_robot_rows(robots, TABLE2_METHODS),
                       budget, None, "table2")
    others = [m for m in methods if m not in TABLE1_METHODS + TABLE2_METHODS]
    extra = results_table("Other methods" + suffix, groups, cross_robot_rows(robots, tuple(others)), budget, None,
                          "table_other") if others else None
    blocks += [t for t in (t1, t2, extra, claims_table(groups, robots, budget)) if t is not None]

    media = pick_media(groups, [(label_robot(r), DRAWER, r) for r in robots], budget, out, ROBOT_MEDIA_PREFERENCE)
    if media:
        blocks.append(doc.Media("Fig 8: rollouts of each robot", media, "From each run's `media/` folder.", id="fig8"))
    fig9 = figure_curves(groups, [(label_robot(r), DRAWER, r) for r in robots], methods, budget,
                         out / "figures" / f"fig9_training_curves{tag}.png", "Training curves per robot")
    if fig9:
        blocks.append(doc.Figure("Fig 9: training curves per robot", fig9.relative_to(out).as_posix(),
                                 "Mean over seeds (band: ±1 std) of `charts/success_rate` and `charts/episodic_return` "
                                 "from metrics.jsonl; dashed: methods that do not train, at their test success.",
                                 id="fig9"))
    fig10 = figure_overview(groups, robots, methods, budget, out / "figures" / f"fig10_methods{tag}.png")
    if fig10:
        blocks.append(doc.Figure("Fig 10: methods averaged over robots", fig10.relative_to(out).as_posix(),
                                 "Left: training success averaged over robots. Right: test success, mean over robots "
                                 "of each robot's mean over seeds (error bar: std over robots).", id="fig10"))
    for method in methods:
        matrix = cross_matrix(groups, method, budget)
        if matrix is None:
            continue
        m, rows, cols = matrix
        path = plots.heatmap(m, [label_robot(r) for r in rows], [label_robot(c) for c in cols],
                             out / "figures" / f"fig11_cross_{method}{tag}.png", f"{label_method(method)}: cross-robot")
        blocks.append(doc.Figure(f"Fig 11: cross-robot evaluation ({label_method(method)})",
                                 path.relative_to(out).as_posix(),
                                 "Rows: the robot the adapter was trained on; columns: the robot it is evaluated on "
                                 "(test success, mean over seeds; diagonal from eval.json, the rest from "
                                 "eval_cross.json).", id=f"fig11_{method}"))
        blocks.append(doc.Table(f"Fig 11 as numbers ({label_method(method)}, test success %)",
                                ["trained on \\ evaluated on", *[label_robot(c) for c in cols]],
                                [[label_robot(r), *["—" if np.isnan(v) else f"{v:.1f}" for v in m[i]]]
                                 for i, r in enumerate(rows)]))
    return [doc.Section("Cross-robot transfer (§IV-B, §IV-C)" + suffix, blocks)]


def _cross_task(groups: dict, budget, suffix: str, tag: str, out: Path) -> list[doc.Section]:
    tasks = sorted({t for (t, r, m, b) in groups if t != DRAWER and b in (budget, None)})
    if not tasks:
        return []
    methods = sorted({m for (t, r, m, b) in groups if t in tasks and b in (budget, None)},
                     key=method_key)
    ordered = tuple(m for m in TABLE3_METHODS if m in methods) + tuple(m for m in methods if m not in TABLE3_METHODS)
    blocks: list = []
    t3 = results_table("Table III: cross-task generalization" + suffix, groups, cross_task_rows(tasks, ordered),
                       budget, TABLE3_DELTA, "table3")
    if t3 is not None:
        blocks.append(t3)
    robots = sorted({r for (t, r, m, b) in groups if t in tasks}, key=robot_key)
    panels = [(label_task(t) + ("" if r == "hand" else f" ({label_robot(r)})"), t, r) for t in tasks for r in robots
              if any(k[0] == t and k[1] == r for k in groups)]
    fig12 = figure_curves(groups, panels, list(ordered), budget, out / "figures" / f"fig12_cross_task{tag}.png",
                          "Training curves per task")
    if fig12:
        blocks.append(doc.Figure("Fig 12: training curves per task", fig12.relative_to(out).as_posix(),
                                 "Mean over seeds (band: ±1 std).", id="fig12"))
    media = pick_media(groups, panels, budget, out, TASK_MEDIA_PREFERENCE)
    if media:
        blocks.append(doc.Media("Fig 13: rollouts of each task", media,
                                "From each run's `media/` folder (the gated adapter's run where there is one).",
                                id="fig13"))
    return [doc.Section("Cross-task transfer (§IV-D)" + suffix, blocks)] if blocks else []


def write_report(paths: list[Path | str], out: Path | str, command: str | None = None) -> Path:
    """Read the runs under ``paths``; write ``out/report.md``, ``out/report.html``, ``out/figures/``, ``out/media/``.

    ``command``: what to state as the report's origin (default: the equivalent ``genrob report`` command line)."""
    out = Path(out)
    runs, warnings = load_runs([Path(p) for p in paths])
    if not runs:
        raise ValueError(f"no run folders under {', '.join(map(str, paths))} (a run folder holds config.json, "
                         "metrics.jsonl or eval.json)")
    out.mkdir(parents=True, exist_ok=True)
    for stale in ("figures", "media"):
        shutil.rmtree(out / stale, ignore_errors=True)
    command = command or " ".join(["genrob report", *map(str, paths), "--out", str(out)])
    sections = build(runs, out, command, warnings)
    title = "genrob results: skill transfer across robots and tasks"
    (out / "report.md").write_text(doc.to_markdown(title, sections))
    (out / "report.html").write_text(doc.to_html(title, sections, out))
    return out / "report.html"
