"""``genrob report``: the paper's result tables and figures (§IV) computed from run folders.

Reads only the runs/ layout (docs/architecture.md): ``eval.json`` for the tables, ``metrics.jsonl`` for the
curves, ``eval_cross.json`` for the cross-robot matrix, ``media/`` for rollouts, ``config.json`` / ``spec.json`` /
``runner.log`` for provenance. Whatever is missing is reported as missing, never invented; the paper's numbers sit
in their own column so a disagreement is visible rather than tuned away.

Statistics: each seed contributes its final evaluation on the test split; a table cell is the mean over seeds
± the sample standard deviation (ddof = 1; a single seed shows the mean alone).
"""

from __future__ import annotations

import re
import shutil
import statistics
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from genrob.experiments import doc, plots
from genrob.experiments import runs as layout
from genrob.experiments.grid import NO_TRAINING

DRAWER = "OpenDrawer-v0"
ROBOT_ORDER = ("hand", "a2single", "aliengo_z1", "hsr")
ROBOT_LABEL = {"hand": "Hand", "a2single": "A2Single", "aliengo_z1": "AliengoZ1", "hsr": "HSR"}
METHOD_LABEL = {"sac": "SAC", "direct": "Direct-Transfer", "full": "Full-Finetune", "lora": "LoRA Adapter",
                "resadapter": "ResAdapter", "gated_resadapter": "Adapter (gated ResAdapter)",
                "direct_align": "Direct-Align", "dora": "DoRA", "ia3": "IA3", "loha": "LoHa", "lokr": "LoKr"}
TASK_LABEL = {"OpenDrawer-v0": "Opening Drawer", "OpenDoor-v0": "Opening Door", "PushChair-v0": "Push Chair"}
TABLE1_METHODS = ("direct", "full", "lora")
TABLE2_METHODS = ("resadapter", "lora")
TABLE3_METHODS = ("direct_align", "full", "gated_resadapter", "lora")

#: The paper's Tables I–III: (task, robot, method) -> (success %, episode length, episode reward).
PAPER = {
    (DRAWER, "hand", "sac"): (68, 115.85, -1084.91),
    (DRAWER, "a2single", "direct"): (32, 155.64, -1500.25), (DRAWER, "a2single", "full"): (25, 168.19, -1563.99),
    (DRAWER, "a2single", "lora"): (36, 150.61, -1452.61), (DRAWER, "a2single", "resadapter"): (28, 160.18, -1476.89),
    (DRAWER, "aliengo_z1", "direct"): (27, 164.98, -1652.33), (DRAWER, "aliengo_z1", "full"): (22, 169.26, -1702.40),
    (DRAWER, "aliengo_z1", "lora"): (37, 150.85, -1503.93),
    (DRAWER, "aliengo_z1", "resadapter"): (27, 162.07, -1558.45),
    (DRAWER, "hsr", "direct"): (26, 163.20, -1508.26), (DRAWER, "hsr", "full"): (23, 170.51, -1619.22),
    (DRAWER, "hsr", "lora"): (37, 148.29, -1410.24), (DRAWER, "hsr", "resadapter"): (32, 156.35, -1481.21),
    ("OpenDoor-v0", "hand", "direct_align"): (0, 200.00, -2026.08),
    ("OpenDoor-v0", "hand", "full"): (23, 174.76, -1807.69),
    ("OpenDoor-v0", "hand", "gated_resadapter"): (31, 172.09, -1735.80),
    ("PushChair-v0", "hand", "direct_align"): (3, 196.61, -3794.65),
    ("PushChair-v0", "hand", "full"): (39, 166.17, -2267.71),
    ("PushChair-v0", "hand", "gated_resadapter"): (54, 152.77, -1954.63),
}
MIN_EPISODES = 100  # the bar for a test-set evaluation
SUCCESS_KEYS = ("charts/success_rate", "eval/success_rate")
RETURN_KEYS = ("charts/episodic_return", "eval/episode_reward")


# ---- reading runs -----------------------------------------------------------------------------------------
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

    def curve(self, keys: tuple[str, ...]) -> plots.Series | None:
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
    config = layout.read_json(path / layout.CONFIG) or {}
    spec = layout.read_json(path / layout.SPEC)
    ident = layout.parse_run_name(path.name)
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
        task = layout.short_task(task)
    media_dir = path / layout.MEDIA
    media = sorted(p for p in media_dir.rglob("*") if doc.is_image(p.name) or doc.is_video(p.name)) if media_dir.is_dir() else []
    return Run(path=path, task=task, robot=robot, method=method, seed=int(seed), budget=budget, config=config,
               evaluation=layout.read_json(path / layout.EVAL), cross=layout.read_json(path / layout.EVAL_CROSS),
               metrics=layout.read_metrics(path / layout.METRICS), spec=spec, done=(path / layout.DONE).exists(),
               media=media)


def load_runs(paths: list[Path]) -> tuple[list[Run], list[str]]:
    """Every run under ``paths`` plus warnings about folders that could not be read as runs."""
    found, warnings = [], []
    for path in layout.discover_runs([Path(p) for p in paths]):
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
    if not found and budget is not None and (method in NO_TRAINING or (robot == "hand" and method == "sac")):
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


def robot_key(robot: str) -> tuple:
    return (ROBOT_ORDER.index(robot) if robot in ROBOT_ORDER else len(ROBOT_ORDER), robot)


def label_robot(robot: str) -> str:
    return ROBOT_LABEL.get(robot, robot)


def label_method(method: str) -> str:
    return METHOD_LABEL.get(method, method)


def label_task(task: str) -> str:
    return TASK_LABEL.get(task, task)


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
    claims = [("lora", "direct"), ("lora", "full"), ("direct", "full"), ("lora", "resadapter")]
    rows = []
    for robot in robots:
        for a, b in claims:
            sa, sb = (aggregate(runs_of(groups, DRAWER, robot, m, budget)) for m in (a, b))
            pa, pb = PAPER.get((DRAWER, robot, a)), PAPER.get((DRAWER, robot, b))
            if sa is None or sb is None:
                continue
            ma, mb = statistics.fmean(sa.success), statistics.fmean(sb.success)
            paper = f"{pa[0]} vs {pb[0]} %" if pa and pb else "—"
            holds_paper = (pa[0] > pb[0]) if pa and pb else None
            ours = ma > mb
            verdict = "agrees" if holds_paper is None or ours == holds_paper else "**disagrees**"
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
#: Which run's rollout a figure shows, most preferred first: Fig 8 (robots) and Fig 13 (tasks).
ROBOT_MEDIA_PREFERENCE = ("lora", "resadapter", "gated_resadapter", "full", "direct", "sac")
TASK_MEDIA_PREFERENCE = ("gated_resadapter", "lora", "full", "direct_align", "resadapter", "direct", "sac")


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
        copied = []
        for src in files:
            rel = Path("media") / run.name / src.relative_to(run.path / layout.MEDIA)
            (out / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, out / rel)
            copied.append(rel.as_posix())
        result.append((f"{label} ({label_method(run.method)}, seed {run.seed})", copied))
    return result


def _evenly(items: list, k: int) -> list:
    if len(items) <= k:
        return items
    idx = np.linspace(0, len(items) - 1, k).round().astype(int)
    return [items[i] for i in idx]


# ---- the report -------------------------------------------------------------------------------------------
def build(runs: list[Run], out: Path, command: str, warnings: list[str] | None = None) -> list[doc.Section]:
    """All sections of the report; figures and media are written under ``out``."""
    groups = group_runs(runs)
    budgets = sorted({b for (_, r, m, b) in groups if m not in NO_TRAINING and not (r == "hand" and m == "sac")},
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
    from genrob.experiments.runner import git_commit

    grids = sorted({(r.spec or {}).get("spec", {}).get("grid", "") for r in runs} - {""})
    blocks = [
        f"Generated {datetime.now(timezone.utc):%Y-%m-%d %H:%M UTC} by `{command}` at commit "
        f"`{git_commit()}` from {len(runs)} run folder(s) ({sum(r.done for r in runs)} finished)"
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
                     key=lambda m: (list(METHOD_LABEL).index(m) if m in METHOD_LABEL else 99, m))
    blocks: list = []
    t1 = results_table("Table I: cross-robot generalization" + suffix, groups, cross_robot_rows(robots, TABLE1_METHODS),
                       budget, ("lora", "full"), "table1")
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
                     key=lambda m: (list(METHOD_LABEL).index(m) if m in METHOD_LABEL else 99, m))
    ordered = tuple(m for m in TABLE3_METHODS if m in methods) + tuple(m for m in methods if m not in TABLE3_METHODS)
    blocks: list = []
    t3 = results_table("Table III: cross-task generalization" + suffix, groups, cross_task_rows(tasks, ordered),
                       budget, ("gated_resadapter", "full"), "table3")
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
