"""Experiment machinery: grids of runs, runners that execute them, and the report that reads them back.

- ``grid``: TOML grid files -> validated ``Grid`` -> ``RunSpec`` per run folder.
- ``runs``: the runs/ on-disk layout (names, finished-ness, reading files), shared by runner and report.
- ``runner`` / ``ray_runner``: skip, lock, run, record - on a local process pool or a Ray cluster.
- ``commands`` (the learning CLI) / ``fake`` (synthetic): the pluggable run functions; ``cross_eval``: Fig 11 cells.
- ``report`` / ``plots`` / ``doc``: Tables I-III and Figs 8-12 as report.md and a static report.html.

See docs/experiments.md.
"""
