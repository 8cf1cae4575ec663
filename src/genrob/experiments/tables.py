"""The report's tables: per (task, robot, method) the final test evaluations over seeds, formatted as the paper's
Tables I–III (with the paper's numbers beside ours), the claims check, the Fig 11 matrix, parameters and runs.

Statistics: each seed contributes its final evaluation on the test split; a table cell is the mean over seeds
± the sample standard deviation (ddof = 1; a single seed shows the mean alone).
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field

import numpy as np

from genrob.experiments import doc
from genrob.experiments.grid import PRETRAIN_METHOD, trains
from genrob.experiments.paper import (
    CLAIMS,
    DRAWER,
    MIN_EPISODES,
    PAPER,
    label_method,
    label_robot,
    label_task,
    robot_key,
)
from genrob.experiments.runs import Run

# ---- statistics -------------------------------------------------------------------------------------------
@dataclass
class Stats:
    """One table cell group: the final test evaluations of one (task, robot, method) over its seeds."""

    seeds: list[int]
    success: list[float]  # percent, one per seed
    length: list[float]
    reward: list[float]
    episodes: list[int]
    params: object = None
    runs: list[Run] = field(default_factory=list)

    @property
    def n(self) -> int:
        return len(self.seeds)


def mean_std(values: list[float]) -> tuple[float, float | None]:
    """Mean and sample std (ddof = 1); std is None for a single value."""
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else None)


def aggregate(runs: list[Run]) -> Stats | None:
    """Stats over the runs that have an eval.json (finished or not: unfinished ones are flagged in notes)."""
    evaluated = sorted((r for r in runs if r.evaluation), key=lambda r: r.seed)
    if not evaluated:
        return None
    ev = [r.evaluation for r in evaluated]
    return Stats(seeds=[r.seed for r in evaluated], success=[100.0 * e["success_rate"] for e in ev],
                 length=[float(e["episode_length"]) for e in ev], reward=[float(e["episode_reward"]) for e in ev],
                 episodes=[int(e.get("episodes", len(e.get("per_episode", {}).get("success", [])))) for e in ev],
                 params=evaluated[0].trainable_params, runs=evaluated)


def group_runs(runs: list[Run]) -> dict[tuple, list[Run]]:
    """(task, robot, method, budget) -> runs (one per seed)."""
    groups: dict[tuple, list[Run]] = {}
    for r in runs:
        groups.setdefault((r.task, r.robot, r.method, r.budget), []).append(r)
    return groups


def runs_of(groups: dict, task: str, robot: str, method: str, budget) -> list[Run]:
    """The runs of one cell. Runs that do not train (direct transfer, the pre-trained hand) carry no budget tag
    in a budget sweep, so they are shared by every budget's tables."""
    found = groups.get((task, robot, method, budget), [])
    if not found and budget is not None and (not trains(method) or (robot == "hand" and method == PRETRAIN_METHOD)):
        found = groups.get((task, robot, method, None), [])
    return found


def fmt(values: list[float], digits: int = 1, unit: str = "") -> str:
    m, s = mean_std(values)
    return f"{m:.{digits}f}{unit}" if s is None else f"{m:.{digits}f} ± {s:.{digits}f}{unit}"


def fmt_params(params) -> str:
    if params is None:
        return "—"
    if isinstance(params, dict) and "trainable" in params:
        total = f" of {int(params['total']):,}" if isinstance(params.get("total"), (int, float)) else ""
        return f"{int(params['trainable']):,}{total}"
    if isinstance(params, dict):
        parts = {k: v for k, v in params.items() if isinstance(v, (int, float))}
        total = parts.pop("total", None)
        if total is None:
            total = sum(parts.values())
        detail = " + ".join(f"{k} {int(v):,}" for k, v in parts.items())
        return f"{int(total):,}" + (f" ({detail})" if detail else "")
    return f"{int(params):,}"


# ---- tables -----------------------------------------------------------------------------------------------
RESULT_HEADER = ["Success ↑", "Length ↓", "Reward ↑", "Seed ids", "Episodes / seed", "Trainable params", "Paper (S / L / R)"]


def _result_cells(stats: Stats | None, paper: tuple | None) -> list[str]:
    paper_cell = f"{paper[0]}% / {paper[1]:.2f} / {paper[2]:.2f}" if paper else "—"
    if stats is None:
        return ["—", "—", "—", "—", "—", "—", paper_cell]
    eps = f"{min(stats.episodes)}" if min(stats.episodes) == max(stats.episodes) else f"{min(stats.episodes)}–{max(stats.episodes)}"
    return [fmt(stats.success, 1, " %"), fmt(stats.length, 1), fmt(stats.reward, 1),
            ", ".join(map(str, stats.seeds)), eps, fmt_params(stats.params), paper_cell]


def results_table(title: str, groups: dict, rows: list[tuple[str, str, str, str]], budget, delta: tuple[str, str] | None,
                  table_id: str) -> doc.Table | None:
    """A Table I/II/III-style table. ``rows``: (first column, task, robot, method); rows without any run show '—'.

    ``delta = (method, baseline)`` adds the success difference in percentage points, as the paper's arrows do.
    Returns None when no row has data.
    """
    header = ["Robot / task", "Method", *RESULT_HEADER[:1], *(["Δ success"] if delta else []), *RESULT_HEADER[1:]]
    out_rows, stats_used, missing = [], [], []
    for first, task, robot, method in rows:
        stats = aggregate(runs_of(groups, task, robot, method, budget))
        cells = _result_cells(stats, PAPER.get((task, robot, method)))
        if delta:
            d = "—"
            if method == delta[0] and stats is not None:
                base = aggregate(runs_of(groups, task, robot, delta[1], budget))
                if base is not None:
                    diff = statistics.fmean(stats.success) - statistics.fmean(base.success)
                    d = f"{'↑' if diff >= 0 else '↓'} {abs(diff):.1f} pts vs {label_method(delta[1])}"
            cells.insert(1, d)
        out_rows.append([first, label_method(method), *cells])
        if stats is None:
            missing.append(f"{first or _prev_first(out_rows)} / {label_method(method)}")
        else:
            stats_used.append(stats)
    if not stats_used:
        return None
    return doc.Table(title, header, out_rows, notes=_provenance(stats_used, missing), id=table_id)


def _prev_first(rows: list[list[str]]) -> str:
    for row in reversed(rows):
        if row[0]:
            return row[0]
    return ""


def _provenance(stats: list[Stats], missing: list[str]) -> list[str]:
    runs = [r for s in stats for r in s.runs]
    seeds = sorted({r.seed for r in runs})
    episodes = [e for s in stats for e in s.episodes]
    commits = sorted({r.commit for r in runs})
    eps = str(min(episodes)) if min(episodes) == max(episodes) else f"{min(episodes)}–{max(episodes)}"
    notes = [
        "Each seed's final evaluation on the test cabinets (`eval.json`); cells are mean ± sample std over seeds.",
        f"Seeds: {', '.join(map(str, seeds))}; episodes per seed: {eps}; "
        f"commit(s): {', '.join(f'`{c}`' for c in commits)}.",
        f"Command (e.g. `{runs[0].name}`): `{runs[0].command}`; every run's command is in the Runs table.",
    ]
    if min(episodes) < MIN_EPISODES:
        notes.append(f"**Fewer than {MIN_EPISODES} test episodes** in some runs (min {min(episodes)}): a preview, "
                     "not a result.")
    unfinished = [r.name for r in runs if not r.done]
    if unfinished:
        notes.append(f"**Unfinished runs** (eval.json without `done`): {', '.join(unfinished)}.")
    if missing:
        notes.append(f"No runs yet for: {'; '.join(missing)}.")
    return notes


def cross_robot_rows(robots: list[str], methods: tuple[str, ...]) -> list[tuple[str, str, str, str]]:
    rows = [(label_robot("hand"), DRAWER, "hand", "sac")]
    for robot in robots:
        rows += [(label_robot(robot) if i == 0 else "", DRAWER, robot, m) for i, m in enumerate(methods)]
    return rows


def cross_task_rows(tasks: list[str], methods: tuple[str, ...]) -> list[tuple[str, str, str, str]]:
    rows = [(label_task(DRAWER), DRAWER, "hand", "sac")]
    for task in tasks:
        rows += [(label_task(task) if i == 0 else "", task, "hand", m) for i, m in enumerate(methods)]
    return rows


def cross_matrix(groups: dict, method: str, budget) -> tuple[np.ndarray, list[str], list[str]] | None:
    """Fig 11: success (%) of ``method`` trained on row robot, evaluated on column robot; mean over seeds.

    Off-diagonal cells come from each run's eval_cross.json, the diagonal from its own eval.json.
    """
    trained = sorted({r for (t, r, m, b) in groups if t == DRAWER and m == method and r != "hand"
                      and runs_of(groups, t, r, m, budget)}, key=robot_key)
    cells: dict[tuple[str, str], list[float]] = {}
    for robot in trained:
        for run in runs_of(groups, DRAWER, robot, method, budget):
            if run.evaluation:
                cells.setdefault((robot, robot), []).append(100 * run.evaluation["success_rate"])
            for other, res in ((run.cross or {}).get("results") or {}).items():
                if "success_rate" in res:
                    cells.setdefault((robot, other), []).append(100 * res["success_rate"])
    if not any(a != b for a, b in cells):
        return None
    cols = sorted({b for _, b in cells}, key=robot_key)
    matrix = np.full((len(trained), len(cols)), np.nan)
    for i, a in enumerate(trained):
        for j, b in enumerate(cols):
            if (a, b) in cells:
                matrix[i, j] = statistics.fmean(cells[(a, b)])
    return matrix, trained, cols


def claims_table(groups: dict, robots: list[str], budget) -> doc.Table | None:
    """The paper's qualitative claims (§IV-B/C), checked on our runs robot by robot."""
    rows = []
    for robot in robots:
        for a, b in CLAIMS:
            sa, sb = (aggregate(runs_of(groups, DRAWER, robot, m, budget)) for m in (a, b))
            pa, pb = PAPER.get((DRAWER, robot, a)), PAPER.get((DRAWER, robot, b))
            if sa is None or sb is None:
                continue
            ma, mb = statistics.fmean(sa.success), statistics.fmean(sb.success)
            paper = f"{pa[0]} vs {pb[0]} %" if pa and pb else "—"
            holds_paper = (pa[0] > pb[0]) if pa and pb else None
            ours = ma > mb
            # No paper numbers (a physical robot, a robot the paper did not run): nothing to agree with.
            verdict = "not in the paper" if holds_paper is None else "agrees" if ours == holds_paper else "**disagrees**"
            rows.append([label_robot(robot), f"{label_method(a)} > {label_method(b)}", f"{ma:.1f} vs {mb:.1f} %",
                         "yes" if ours else "no", paper, verdict])
    if not rows:
        return None
    return doc.Table("Claims of the paper checked on our runs (test success, mean over seeds)",
                     ["Robot", "Claim", "Ours", "Holds here", "Paper", "Verdict"], rows, id="claims")


def runs_table(runs: list[Run]) -> doc.Table:
    rows = []
    for r in sorted(runs, key=lambda r: (r.task, robot_key(r.robot), r.method, r.seed, r.budget or 0)):
        ev = r.evaluation or {}
        status = "done" if r.done else ("failed" if (r.path / "error.txt").exists() else "unfinished")
        rows.append([f"`{r.name}`", status, str(r.last_step if r.last_step is not None else "—"),
                     f"{100 * ev['success_rate']:.1f} %" if "success_rate" in ev else "—",
                     f"{ev['episode_length']:.1f}" if "episode_length" in ev else "—",
                     f"{ev['episode_reward']:.1f}" if "episode_reward" in ev else "—",
                     str(ev.get("episodes", "—")), fmt_params(r.trainable_params), f"`{r.commit}`", f"`{r.command}`"])
    return doc.Table("Runs", ["Run", "Status", "Last step", "Success", "Length", "Reward", "Episodes",
                              "Trainable params", "Commit", "Command"], rows, id="runs")


def params_table(groups: dict, budget) -> doc.Table | None:
    """Trainable parameters per method (and robot, where they differ)."""
    rows = []
    for (task, robot, method, b), runs in sorted(groups.items(), key=lambda kv: (kv[0][0], robot_key(kv[0][1]), kv[0][2])):
        if b not in (budget, None):
            continue
        params = next((r.trainable_params for r in runs if r.trainable_params is not None), None)
        if params is not None:
            rows.append([label_task(task), label_robot(robot), label_method(method), fmt_params(params)])
    if not rows:
        return None
    return doc.Table("Trainable parameters", ["Task", "Robot", "Method", "Trainable params"], rows, id="params",
                     notes=["From each run's config.json or eval.json field `trainable_params` (actor and critics "
                            "as the learner counts them)."])
