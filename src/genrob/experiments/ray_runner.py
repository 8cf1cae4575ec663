"""Run a grid's specs on a Ray cluster (``genrob experiment ... --ray-address ADDR``).

Each run is one Ray task that calls the same ``runner.execute`` the local pool uses, so skipping, locking and
failure handling are identical. What Ray adds is placement: a task asks for ``cores_per_run`` CPUs and Ray starts it
on whichever node has them free.

Requirements on a cluster: every node has genrob installed (``pip install 'genrob[ray]'``) and sees ``runs_dir``
at the same path (a shared filesystem), because run folders are written by the node that runs them and read by the
report afterwards. Ray is an optional dependency, imported only here.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from genrob.experiments.grid import RunSpec
from genrob.experiments.runner import Progress, RunResult, execute, plan_and_skip, run_fn_ref, waves


def _import_ray():
    try:
        import ray
    except ImportError as err:
        raise ValueError("the Ray runner needs Ray: pip install 'genrob[ray]'") from err
    return ray


def _remote_execute(spec_dict: dict, fn_ref: str) -> dict:
    from genrob.experiments.commands import QUIET

    os.environ[QUIET] = "1"  # a Ray worker's stdout is forwarded to the driver: keep training logs in runner.log
    return execute(spec_dict, fn_ref)


def run_ray(specs: list[RunSpec], run_fn: str | Callable = "cli", address: str | None = None,
            cores_per_run: int = 1, log: Callable[[str], None] = print) -> list[RunResult]:
    """Run every unfinished spec as a Ray task. ``address``: a cluster (``ray://host:10001``, ``host:6379``,
    ``auto``); None connects to the Ray instance this process already started (``ray.init()``) or starts one."""
    ray = _import_ray()
    ref = run_fn_ref(run_fn)
    todo, results = plan_and_skip(specs, log)
    if not todo:
        return results
    if not ray.is_initialized():
        ray.init(address=address, log_to_driver=False)
    # Run folders are paths on the shared filesystem: make them absolute so a worker's working directory is moot.
    # The same for a base given as a path (``shipped`` is resolved by each worker's own genrob install).
    todo = [RunSpec.from_dict({**s.to_dict(), "runs_dir": str(Path(s.runs_dir).resolve()),
                               "base": s.base if not s.base or s.base.startswith("shipped")
                               else str(Path(s.base).resolve())}) for s in todo]
    task = ray.remote(num_cpus=cores_per_run, max_retries=0)(_remote_execute)
    log(f"running {len(todo)} run(s) on Ray ({int(ray.cluster_resources().get('CPU', 0))} CPUs) with {ref}")
    progress = Progress(len(todo), log)
    for wave in waves(todo):
        pending = {task.remote(s.to_dict(), ref): s for s in wave}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for obj in ready:
                spec = pending.pop(obj)
                try:
                    outcome = ray.get(obj)
                except Exception as err:  # noqa: BLE001 - the worker process died
                    outcome = RunResult(spec.name, "failed", error=f"Ray task failed: {err}").to_dict()
                results.append(progress.finished(outcome))
    return results
