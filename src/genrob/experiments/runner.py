"""Run a grid's specs: a local pool of worker processes (this module) or a Ray cluster (``ray_runner``).

The unit of work is one call of a **run function** ``fn(spec: RunSpec) -> None``. It must leave ``spec.run_dir``
holding ``config.json``, ``metrics.jsonl``, ``eval.json`` (and ``eval_cross.json`` when ``spec.cross_eval`` is
non-empty), writing ``done`` last; called on an unfinished run folder it must resume it. Everything else —
skipping finished runs, not running one folder twice at once, recording what was asked (``spec.json``), catching a
failed run so the rest of the grid goes on — lives here, so any run function (the learning CLI, or the synthetic one
the tests use) gets it for free.

Run functions are named by reference (``"module:function"`` or a short name in ``RUN_FUNCTIONS``) so they can be
imported inside a worker process or a Ray worker instead of being pickled.
"""

from __future__ import annotations

import importlib
import os
import socket
import time
import traceback
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path

from genrob.experiments import runs as layout
from genrob.experiments.grid import RunSpec
from genrob.rl.provenance import git_commit

RunFn = Callable[[RunSpec], None]

#: Short names for the run functions genrob ships.
RUN_FUNCTIONS = {
    "cli": "genrob.experiments.commands:cli_run",
    "fake": "genrob.experiments.fake:fake_run",
}
LOCK = ".lock"
ERROR = "error.txt"


@dataclass
class RunResult:
    name: str
    status: str  # "done" | "skipped" | "busy" | "failed"
    seconds: float = 0.0
    error: str = ""

    def to_dict(self) -> dict:
        return dict(name=self.name, status=self.status, seconds=self.seconds, error=self.error)


# ---- run functions ----------------------------------------------------------------------------------------
def resolve_run_fn(ref: str | RunFn) -> RunFn:
    """A callable from ``"module:function"``, a short name (``cli``, ``fake``) or a callable itself."""
    if callable(ref):
        return ref
    ref = RUN_FUNCTIONS.get(ref, ref)
    module_name, sep, attr = ref.partition(":")
    if not sep or not module_name or not attr:
        raise ValueError(f"run function {ref!r} must be 'module:function' or one of {', '.join(RUN_FUNCTIONS)}")
    try:
        module = importlib.import_module(module_name)
    except ImportError as err:
        raise ValueError(f"run function {ref!r}: cannot import {module_name}: {err}") from err
    fn = getattr(module, attr, None)
    if not callable(fn):
        raise ValueError(f"run function {ref!r}: {module_name} has no callable {attr!r}")
    return fn


def run_fn_ref(fn: str | RunFn) -> str:
    """The importable reference of a run function (what travels to workers)."""
    if isinstance(fn, str):
        resolve_run_fn(fn)  # fail here, in the parent, not in every worker
        return RUN_FUNCTIONS.get(fn, fn)
    module, name = getattr(fn, "__module__", None), getattr(fn, "__qualname__", "")
    if not module or "<" in name or module == "__main__":
        raise ValueError(f"run function {fn!r} must be a module-level function importable by workers")
    return f"{module}:{name}"


# ---- state of a run folder --------------------------------------------------------------------------------
def is_complete(spec: RunSpec) -> bool:
    """Finished: ``done`` written, and every cross-robot evaluation the spec asks for is in eval_cross.json."""
    run_dir = spec.run_dir
    if not (run_dir / layout.DONE).exists():
        return False
    if not spec.cross_eval:
        return True
    try:
        cross = layout.read_json(run_dir / layout.EVAL_CROSS) or {}
    except ValueError:
        return False
    return all(r in cross.get("results", {}) for r in spec.cross_eval)


def plan(specs: Iterable[RunSpec]) -> tuple[list[RunSpec], list[RunSpec]]:
    """Split specs into (to run, already finished)."""
    todo, finished = [], []
    for spec in specs:
        (finished if is_complete(spec) else todo).append(spec)
    return todo, finished


def plan_and_skip(specs: Iterable[RunSpec], log: Callable[[str], None]) -> tuple[list[RunSpec], list[RunResult]]:
    """``plan``, with a "skipped" result for each finished spec (logged): what every runner starts with."""
    todo, finished = plan(specs)
    if finished:
        log(f"skipping {len(finished)} finished run(s)")
    return todo, [RunResult(s.name, "skipped") for s in finished]


def waves(specs: list[RunSpec]) -> list[list[RunSpec]]:
    """Pre-training runs (method ``sac``) first: fine-tuning runs may start from their policy."""
    first = [s for s in specs if s.method == "sac"]
    rest = [s for s in specs if s.method != "sac"]
    return [w for w in (first, rest) if w]


# ---- one run ----------------------------------------------------------------------------------------------
def execute(spec_dict: dict, fn_ref: str) -> dict:
    """Run one spec in this process: skip if finished, lock the folder, call the run function, check the result.

    Takes and returns plain dicts so it can be the task of a process pool or a Ray remote function.
    """
    spec = RunSpec.from_dict(spec_dict)
    if is_complete(spec):
        return RunResult(spec.name, "skipped").to_dict()
    run_dir = spec.run_dir
    run_dir.mkdir(parents=True, exist_ok=True)
    if not _acquire(run_dir / LOCK):
        return RunResult(spec.name, "busy", error=f"{run_dir / LOCK} is held by another live process").to_dict()
    start = time.monotonic()
    try:
        _write_spec(run_dir, spec, fn_ref)
        resolve_run_fn(fn_ref)(spec)
        if not is_complete(spec):
            missing = "done" if not (run_dir / layout.DONE).exists() else f"{layout.EVAL_CROSS} for {', '.join(spec.cross_eval)}"
            raise RuntimeError(f"run function {fn_ref} returned but the run is not finished (missing {missing})")
        (run_dir / ERROR).unlink(missing_ok=True)
        return RunResult(spec.name, "done", time.monotonic() - start).to_dict()
    except Exception as err:  # noqa: BLE001 - one failed run must not stop the grid
        (run_dir / ERROR).write_text(traceback.format_exc())
        return RunResult(spec.name, "failed", time.monotonic() - start, f"{type(err).__name__}: {err}").to_dict()
    finally:
        (run_dir / LOCK).unlink(missing_ok=True)


def _write_spec(run_dir: Path, spec: RunSpec, fn_ref: str) -> None:
    """spec.json: what the runner asked for (config.json stays the run function's, which compares it on resume)."""
    layout.write_json(run_dir / layout.SPEC, {"spec": spec.to_dict(), "run_fn": fn_ref, "host": socket.gethostname(),
                                               "commit": git_commit(short=12)})


def _acquire(lock: Path) -> bool:
    """Create ``lock`` exclusively; a lock left by a dead process on this host is taken over."""
    me = f"{socket.gethostname()} {os.getpid()}"
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            host, _, pid = lock.read_text().partition(" ") if lock.exists() else ("", "", "")
            if host == socket.gethostname() and pid.strip().isdigit() and not _alive(int(pid)):
                lock.unlink(missing_ok=True)
                continue
            return False
        with os.fdopen(fd, "w") as f:
            f.write(me)
        return True
    return False


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


# ---- the local pool ---------------------------------------------------------------------------------------
def default_workers(cores_per_run: int = 1) -> int:
    """Workers that fit the cores this process may use, each run taking ``cores_per_run`` of them."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    return max(1, cores // max(1, cores_per_run))


def run_local(specs: list[RunSpec], run_fn: str | RunFn = "cli", workers: int | None = None,
              cores_per_run: int = 1, log: Callable[[str], None] = print) -> list[RunResult]:
    """Run every unfinished spec on a pool of ``workers`` processes (``workers=1``: in this process)."""
    ref = run_fn_ref(run_fn)
    todo, results = plan_and_skip(specs, log)
    if not todo:
        return results
    n = workers or default_workers(cores_per_run)
    log(f"running {len(todo)} run(s) on {min(n, len(todo))} local worker(s) with {ref}")
    counter = Progress(len(todo), log)
    for wave in waves(todo):
        if n == 1:
            for spec in wave:
                results.append(counter.finished(execute(spec.to_dict(), ref)))
            continue
        # spawn, not fork: the parent may hold torch threads or a Ray connection that must not be forked.
        with ProcessPoolExecutor(max_workers=min(n, len(wave)), mp_context=get_context("spawn")) as pool:
            pending = {pool.submit(execute, spec.to_dict(), ref): spec for spec in wave}
            try:
                while pending:
                    done, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in done:
                        spec = pending.pop(fut)
                        try:
                            outcome = fut.result()
                        except Exception as err:  # noqa: BLE001 - a worker that died (e.g. killed for memory)
                            outcome = RunResult(spec.name, "failed", error=f"worker died: {err}").to_dict()
                        results.append(counter.finished(outcome))
            except KeyboardInterrupt:
                for fut in pending:
                    fut.cancel()
                raise
    return results


class Progress:
    """One line per finished run: position, status, name, duration."""

    def __init__(self, total: int, log: Callable[[str], None]):
        self.total, self.n, self.log = total, 0, log

    def finished(self, outcome: dict) -> RunResult:
        self.n += 1
        r = RunResult(**outcome)
        extra = f"  {r.error}" if r.error else ""
        self.log(f"[{self.n:>{len(str(self.total))}}/{self.total}] {r.status:<7} {r.name}  ({r.seconds:.0f} s){extra}")
        return r


def summarize(results: list[RunResult]) -> str:
    counts: dict[str, int] = {}
    for r in results:
        counts[r.status] = counts.get(r.status, 0) + 1
    return ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
