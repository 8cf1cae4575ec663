"""The report's figures, drawn with matplotlib's Agg backend (no display needed).

Every function takes plain numbers (already grouped by the report) and writes one PNG, so plots can be checked
and restyled without touching how runs are read. One colour per method throughout the report, so a reader who has
learnt "blue is LoRA" in Fig 9 can read Fig 10 at a glance.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from genrob.experiments.paper import METHOD_COLORS

_EXTRA = ["#ff7f0e", "#aec7e8", "#98df8a", "#ff9896"]

Series = tuple[np.ndarray, np.ndarray]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def color(method: str) -> str:
    return METHOD_COLORS.get(method, _EXTRA[sum(map(ord, method)) % len(_EXTRA)])


def mean_curve(series: list[Series]) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Mean and std over seeds of curves logged at possibly different steps.

    Curves are interpolated onto the union of their steps, restricted to the range every seed covers, so the band
    never averages a finished seed with a missing one.
    """
    series = [(np.asarray(s, float), np.asarray(v, float)) for s, v in series if len(s)]
    if not series:
        return None
    lo, hi = max(s[0] for s, _ in series), min(s[-1] for s, _ in series)
    grid = np.unique(np.concatenate([s for s, _ in series]))
    grid = grid[(grid >= lo) & (grid <= hi)]
    if grid.size == 0:  # seeds that do not overlap: show the first one alone
        grid = series[0][0]
        series = series[:1]
    ys = np.stack([np.interp(grid, s, v) for s, v in series])
    return grid, ys.mean(0), ys.std(0)


def curves(rows: list[tuple[str, list[tuple[str, dict]]]], path: Path, title: str = "") -> Path:
    """A grid of training-curve panels: one row per metric, one column per panel (robot or task).

    ``rows``: [(ylabel, [(panel title, {method: {"label": str, "series": [Series], "hline": float | None}})])].
    ``series`` are per-seed curves (mean line, ±std band); ``hline`` draws a method that does not train (direct
    transfer) as a dashed level at its test value.
    """
    plt = _pyplot()
    ncols = max(len(panels) for _, panels in rows)
    # Shared y per row: the methods of different robots are compared at a glance on one scale.
    fig, axes = plt.subplots(len(rows), ncols, figsize=(4.2 * ncols, 3.2 * len(rows)), squeeze=False, sharey="row")
    handles: dict = {}
    for r, (ylabel, panels) in enumerate(rows):
        for c in range(ncols):
            ax = axes[r][c]
            if c >= len(panels):
                ax.set_visible(False)
                continue
            panel_title, methods = panels[c]
            _draw_curves(ax, methods, handles)
            if r == 0:
                ax.set_title(panel_title)
            if c == 0:
                ax.set_ylabel(ylabel)
            if r == len(rows) - 1:
                ax.set_xlabel("environment steps")
    return _finish(fig, handles, title, path)


def overview(methods: dict, groups: list[tuple[str, float, float | None, str]], path: Path, ylabel: str,
             bar_label: str, title: str = "") -> Path:
    """Fig 10: training curves of each method (left) beside its test success as bars with error bars (right).

    ``methods`` as one panel of ``curves``; ``groups``: [(label, mean, std or None, method for the colour)].
    """
    plt = _pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(10.5, 3.8), gridspec_kw={"width_ratios": [3, 2]})
    handles: dict = {}
    _draw_curves(left, methods, handles)
    left.set_ylabel(ylabel)
    left.set_xlabel("environment steps")
    x = np.arange(len(groups))
    right.bar(x, [g[1] for g in groups], yerr=[g[2] or 0 for g in groups], color=[color(g[3]) for g in groups],
              capsize=4, alpha=0.9)
    for i, g in enumerate(groups):
        right.text(i, g[1] + (g[2] or 0) + 1, f"{g[1]:.0f}", ha="center", va="bottom", fontsize=9)
    right.set_xticks(x, [g[0] for g in groups], rotation=20, ha="right")
    right.set_ylabel(bar_label)
    right.set_ylim(0, max([100.0] + [g[1] + (g[2] or 0) + 8 for g in groups]))
    right.grid(axis="y", alpha=0.3)
    return _finish(fig, handles, title, path)


def _draw_curves(ax, methods: dict, handles: dict) -> None:
    for method, entry in methods.items():
        col = color(method)
        curve = mean_curve(entry.get("series", []))
        if curve is not None:
            x, m, s = curve
            (line,) = ax.plot(x, m, color=col, lw=1.8, label=entry["label"])
            ax.fill_between(x, m - s, m + s, color=col, alpha=0.18, lw=0)
            handles[entry["label"]] = line
        if entry.get("hline") is not None:
            line = ax.axhline(entry["hline"], color=col, ls="--", lw=1.4, label=entry["label"])
            handles.setdefault(entry["label"], line)
    ax.grid(alpha=0.3)
    ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 3))


def _finish(fig, handles: dict, title: str, path: Path) -> Path:
    """Shared legend (one entry per method, titled with the figure's title) just above the panels; save."""
    fig.tight_layout()
    if handles:
        fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=min(len(handles), 6),
                   bbox_to_anchor=(0.5, 1.0), frameon=False, title=title or None, title_fontsize=12)
    elif title:
        fig.suptitle(title, y=1.02)
    return _save(fig, path)


def heatmap(matrix: np.ndarray, rows: list[str], cols: list[str], path: Path, title: str = "",
            xlabel: str = "evaluated on", ylabel: str = "adapter trained on") -> Path:
    """An annotated matrix of percentages (NaN cells are blank and marked 'n/a')."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(1.3 * len(cols) + 2.2, 1.0 * len(rows) + 1.6))
    masked = np.ma.masked_invalid(matrix)
    im = ax.imshow(masked, cmap="viridis", vmin=0, vmax=100)
    for i in range(len(rows)):
        for j in range(len(cols)):
            v = matrix[i, j]
            text = "n/a" if np.isnan(v) else f"{v:.0f}%"
            ax.text(j, i, text, ha="center", va="center", fontsize=11,
                    color="white" if np.isnan(v) or v < 55 else "black", fontweight="bold" if i == j else None)
    ax.set_xticks(range(len(cols)), cols)
    ax.set_yticks(range(len(rows)), rows)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    fig.colorbar(im, ax=ax, label="test success (%)", fraction=0.046, pad=0.04)
    fig.tight_layout()
    return _save(fig, path)


def _save(fig, path: Path, dpi: int = 110) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    _pyplot().close(fig)
    return path
