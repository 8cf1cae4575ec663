"""``genrob report RUNS... [--out DIR]``: the paper's tables and figures from run folders (report.md + report.html)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import tyro


@dataclass
class ReportArgs:
    """Write report.md and a static report.html (Tables I-III, Figs 8-12, parameter counts, provenance)."""

    runs: tyro.conf.Positional[list[Path]] = field(default_factory=lambda: [Path("runs")])
    """Run folders, or folders to search for them (default: runs)."""
    out: Path = Path("report")
    """Output folder: report.md, report.html, figures/, media/."""


def main(argv: list[str], prog: str = "genrob report") -> int:
    args = tyro.cli(ReportArgs, args=argv, prog=prog)
    from genrob.experiments.report import write_report

    html = write_report(args.runs, args.out)
    print(f"wrote {args.out / 'report.md'} and {html}")
    return 0
