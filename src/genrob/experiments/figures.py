"""The report's figures: training curves (Fig 9, Fig 12), methods averaged over robots (Fig 10) and the rollouts
(Fig 8, Fig 13) picked from the runs' ``media/`` folders. Drawing is ``genrob.experiments.plots``."""

from __future__ import annotations

import shutil
import statistics
from pathlib import Path

import numpy as np

from genrob.experiments import doc, plots
from genrob.experiments import runs as layout
from genrob.experiments.paper import DRAWER, label_method
from genrob.experiments.tables import aggregate, mean_std, runs_of

SUCCESS_KEYS = ("charts/success_rate", "eval/success_rate")
RETURN_KEYS = ("charts/episodic_return", "eval/episode_reward")


# ---- figures ----------------------------------------------------------------------------------------------
def _panel(groups: dict, task: str, robot: str, methods: list[str], budget, keys: tuple[str, ...],
           percent: bool) -> dict:
    """One curves panel: per method, the per-seed curves, or (no curves: e.g. direct transfer) a dashed test level.

    ``percent``: the metric is a success rate, shown in % (and direct transfer's test success is comparable)."""
    panel = {}
    for method in methods:
        runs = runs_of(groups, task, robot, method, budget)
        series = [(s, v * 100 if percent else v) for s, v in (c for c in (r.curve(keys) for r in runs) if c is not None)]
        stats = aggregate(runs)
        hline = None
        if not series and stats is not None and percent:
            hline = statistics.fmean(stats.success)
        if series or hline is not None:
            panel[method] = {"label": label_method(method), "series": series, "hline": hline}
    return panel


def figure_curves(groups: dict, panels: list[tuple[str, str, str]], methods: list[str], budget, path: Path,
                  title: str) -> Path | None:
    """Fig 9 / Fig 12: success and return during training, one column per (label, task, robot)."""
    rows = []
    for ylabel, keys, percent in (("training success (%)", SUCCESS_KEYS, True), ("episodic return", RETURN_KEYS, False)):
        cols = [(label, _panel(groups, task, robot, methods, budget, keys, percent)) for label, task, robot in panels]
        if any(p for _, p in cols):
            rows.append((ylabel, cols))
    if not rows:
        return None
    return plots.curves(rows, path, title)


def figure_overview(groups: dict, robots: list[str], methods: list[str], budget, path: Path) -> Path | None:
    """Fig 10: each method's curve averaged over robots (per robot: mean over seeds), and its test success."""
    curve_methods, bars = {}, []
    for method in methods:
        per_robot = []
        successes = []
        for robot in robots:
            runs = runs_of(groups, DRAWER, robot, method, budget)
            curve = plots.mean_curve([c for c in (r.curve(SUCCESS_KEYS) for r in runs) if c is not None])
            if curve is not None:
                per_robot.append((curve[0], 100 * curve[1]))
            stats = aggregate(runs)
            if stats is not None:
                successes.append(statistics.fmean(stats.success))
        hline = statistics.fmean(successes) if successes and not per_robot else None
        if per_robot or hline is not None:
            curve_methods[method] = {"label": label_method(method), "series": per_robot, "hline": hline}
        if successes:
            m, s = mean_std(successes)
            bars.append((label_method(method), m, s, method))
    if not bars:
        return None
    return plots.overview(curve_methods, bars, path, "training success (%), mean over robots",
                          "test success (%), mean ± std over robots", "Methods averaged over robots")


# ---- media ------------------------------------------------------------------------------------------------
def pick_media(groups: dict, panels: list[tuple[str, str, str]], budget, out: Path,
               preference: tuple[str, ...], per_panel: int = 4) -> list[tuple[str, list[str]]]:
    """Fig 8 / Fig 13: per panel (label, task, robot), up to ``per_panel`` images/videos, preferring methods in
    ``preference`` order and then the lowest seed; copied under ``out/media/`` so the report folder stands alone."""
    result = []
    for label, task, robot in panels:
        candidates = [(preference.index(m) if m in preference else len(preference), run.seed, run)
                      for (t, r, m, b), rs in groups.items() if t == task and r == robot and b in (budget, None)
                      for run in rs if run.media]
        if not candidates:
            continue
        run = min(candidates, key=lambda c: c[:2])[2]
        files = [p for p in run.media if doc.is_video(p.name)][:1] + [p for p in run.media if doc.is_image(p.name)]
        files = _evenly(files, per_panel)
        # By identity, not folder name: a kinematic and a physical grid name their runs alike, and their media
        # must not overwrite each other (the robot carries the physical suffix, see ``runs.PHYSICAL_SUFFIX``).
        folder = layout.format_run_name(run.task, run.robot, run.method, run.seed, run.budget)
        copied = []
        for src in files:
            rel = Path("media") / folder / src.relative_to(run.path / layout.MEDIA)
            (out / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, out / rel)
            copied.append(rel.as_posix())
        result.append((f"{label} ({label_method(run.method)}, seed {run.seed}{_shown_as(run)})", copied))
    return result


def _shown_as(run) -> str:
    """A label suffix where the media show the robot in another embodiment than the run trained in
    (``genrob.experiments.media``: a kinematic run's policy executed by the physically simulated robot)."""
    info = layout.read_json(run.path / layout.MEDIA / "info.json") or {}
    shown, trained = info.get("embodiment"), info.get("trained_embodiment")
    if shown and trained and shown != trained:
        return f", trained {trained}, executed by the {shown} robot"
    return ""


def _evenly(items: list, k: int) -> list:
    if len(items) <= k:
        return items
    idx = np.linspace(0, len(items) - 1, k).round().astype(int)
    return [items[i] for i in idx]
