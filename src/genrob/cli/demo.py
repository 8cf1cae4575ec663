"""``genrob demo``: the main job. From the hand policy genrob ships, adapt the drawer skill to one whole-body robot
with LoRA on a short budget, compare it with Direct-Transfer on the test cabinets, and write the report.

It is the built-in experiment grid ``quickstart`` (robots [a2single], methods [direct, lora], one seed, base
``shipped``) run by the same machinery as the full study (``genrob experiment``), so its run folders, resuming and
report are those of the paper reproduction, only small. Running it again skips what is finished and rewrites the
report. ``genrob demo --expert`` is the older learning-free demo (the scripted expert, ``genrob expert-demo``).

By default the robot is simulated physically (``--embodiment physical``): its own base, arm and fingers open the
drawer, in training and in the evaluation, with the physical recipe of docs/results.md (the scripted expert's
demonstrations cloned into the adapter, then SAC with a BC term on them; the grid file says which options).
``--embodiment kinematic`` fine-tunes on the paper's kinematic follower instead. Fig 8 shows each run's policy
executed once more by the physically simulated robot (``--show physical``, camera ``robot``) at 640x480.

Time on a 2-core laptop CPU (the job's parts; ``make demo`` adds the install): Direct-Transfer evaluation, LoRA
fine-tuning (capped in wall-clock by ``--minutes``), LoRA's evaluation, one rendered episode per run, the report.
"""

from __future__ import annotations

import shlex
import time
from dataclasses import dataclass
from pathlib import Path

import tyro

from genrob.experiments.media import HEIGHT, WIDTH

GRID = "quickstart"
SHOWN = ("physical", "kinematic")
#: Fig 8's size: the grid media's own (large enough to see the fingers on the handle).
MEDIA_SIZE = (WIDTH, HEIGHT)


@dataclass
class DemoArgs:
    """Fine-tune LoRA from the shipped hand policy on one robot; Direct-Transfer vs LoRA; report with table,
    training curve and rollout video."""

    robot: str = "a2single"
    """Robot to adapt to (`genrob robots list`); a2single is the built-in robot where the shipped policy leaves
    most room physically (Direct-Transfer 66 % on the test cabinets; hsr 90 %)."""
    budget: int | None = None
    """LoRA fine-tuning budget in environment steps (default: the quickstart grid's)."""
    minutes: float | None = None
    """Wall-clock cap on LoRA training in minutes (default: the grid's); training then stops early, evaluates and
    says so in the report. 0 = no cap."""
    eval_episodes: int | None = None
    """Test episodes per method (default: the grid's)."""
    base: str = "shipped"
    """Base hand policy: ``shipped`` (the one genrob ships) or a policy folder from `genrob pretrain`."""
    seed: int = 0
    """Training seed (evaluation uses seed + 10000, as every run)."""
    runs_dir: Path | None = None
    """Where the run folders go (default: the grid's, runs/quickstart)."""
    out: Path = Path("reports/quickstart")
    """Report folder: report.md, report.html, figures/, media/."""
    media: bool = True
    """Render one test episode per run (video + frames, Fig 8 of the report)."""
    show: str = "physical"
    """How Fig 8's episodes show the robot: 'physical' (the physically simulated robot executes each run's policy
    with its own body: the robot itself opens the drawer) or 'kinematic' (drawn following the hand by IK)."""
    run_args: str = ""
    """Extra `genrob finetune` arguments for both runs, as one string after '=' (they win over the grid's), e.g.
    --run-args='--env.num-envs 4 --adapter.rank 8'."""
    embodiment: str = "physical"
    """'physical' (the robot itself is simulated and opens the drawer, in training and evaluation) or 'kinematic'
    (the robot follows the hand by IK, the paper's scheme); physical runs go to {runs_dir}/physical unless
    --runs-dir is given."""
    expert: bool = False
    """Run the learning-free demo instead: the scripted expert on the test cabinets (`genrob expert-demo`)."""


def main(argv: list[str], prog: str = "genrob demo") -> int:
    args = tyro.cli(DemoArgs, args=argv, prog=prog)
    if args.expert:
        from genrob.cli import expert_demo

        return expert_demo.main([], prog=f"{prog} --expert")
    return run_demo(args, command=" ".join([prog, *argv]))


def build_grid(args: DemoArgs):
    """The quickstart grid with the demo's options applied (validated like any grid file)."""
    from genrob.experiments import grid as grids

    if args.robot == "hand":
        raise ValueError("--robot hand: the demo adapts the hand skill to a whole-body robot; pick one of "
                         f"{', '.join(r for r in grids.known_robots() if r != 'hand')}")
    if args.budget is not None and args.budget <= 0:
        raise ValueError(f"--budget must be a positive number of environment steps, got {args.budget}")
    if args.minutes is not None and args.minutes < 0:
        raise ValueError(f"--minutes must be >= 0, got {args.minutes}")
    if args.show not in SHOWN:
        raise ValueError(f"--show must be one of {', '.join(SHOWN)}, got {args.show!r}")
    # The demo renders its media itself (render_media), after the runs, so the grid's runs render none.
    grid = grids.load_grid(GRID, robots=[args.robot], base=args.base, budget=args.budget,
                           eval_episodes=args.eval_episodes, seeds=[args.seed],
                           runs_dir=None if args.runs_dir is None else str(args.runs_dir), media=False)
    extra_args = shlex.split(args.run_args)
    if extra_args and not extra_args[0].startswith("--"):
        raise ValueError(f"--run-args must be finetune options (starting with --), got {args.run_args!r}")
    if args.minutes is not None:
        for method, extra in grid.method_args.items():
            extra[:] = _without_option(extra, "--run.max-hours")
            if args.minutes > 0 and grids.trains(method):
                extra += ["--run.max-hours", f"{args.minutes / 60:.6g}"]
    for method in grid.methods:  # after the grid's own per-method arguments, so they take precedence
        grid.method_args.setdefault(method, []).extend(extra_args)
    from genrob.cli.experiment import with_embodiment

    grid = with_embodiment(grid, args.embodiment, keep_runs_dir=args.runs_dir is not None)
    return grid


def _shown(show: str) -> str:
    return ("the physically simulated robot itself executes the policy" if show == "physical"
            else "the robot drawn following the hand")


def render_media(run_dirs: list[Path], show: str, say) -> None:
    """Fig 8: one test episode of each finished run, the robot shown as ``show``, at :data:`MEDIA_SIZE`; a run
    whose media already show it so is kept (the demo resumes)."""
    from genrob.experiments import runs as layout
    from genrob.experiments.media import INFO, media_complete, write_media

    for run_dir in run_dirs:
        info = layout.read_json(run_dir / layout.MEDIA / INFO) if media_complete(run_dir) else None
        if info and info.get("embodiment") == show and info.get("size") == list(MEDIA_SIZE):
            continue
        say(f"rendering {run_dir.name}: {_shown(show)}")
        write_media(run_dir, *MEDIA_SIZE, embodiment=show)
        info = layout.read_json(run_dir / layout.MEDIA / INFO)
        say(f"  {info['object_id']}: {'opened' if info['success'] else 'not opened'} in {info['length']} steps")


def _without_option(argv: list[str], flag: str) -> list[str]:
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a == flag:
            skip = True
        elif not a.startswith(flag + "="):
            out.append(a)
    return out


def _max_minutes(spec) -> float | None:
    args = list(spec.args)
    for i, a in enumerate(args[:-1]):
        if a == "--run.max-hours":
            return float(args[i + 1]) * 60
    return None


def run_demo(args: DemoArgs, command: str = "genrob demo") -> int:
    from genrob.experiments import runs as layout
    from genrob.experiments.commands import base_path
    from genrob.experiments.grid import trains
    from genrob.experiments.paper import label_method
    from genrob.experiments.report import write_report
    from genrob.experiments.runner import is_complete, run_local

    start = time.monotonic()
    grid = build_grid(args)
    specs = grid.expand()
    base = base_path(grid.base)

    def say(msg: str) -> None:
        minutes, seconds = divmod(int(time.monotonic() - start), 60)
        print(f"[demo {minutes:02d}:{seconds:02d}] {msg}", flush=True)

    say(f"the main job: adapt the drawer skill from the hand to {args.robot} with LoRA")
    say(f"base: {grid.base} ({base})")
    for i, spec in enumerate(specs, 1):
        if not trains(spec.method):
            how = ("executed by the physically simulated robot" if args.embodiment == "physical"
                   else "driven through its IK follower")
            what = f"Direct-Transfer: the base as it is, {spec.robot} {how}"
        else:
            cap = _max_minutes(spec)
            what = (f"{spec.method}: fine-tune for {spec.budget:,} env steps"
                    + (f" (at most {cap:.0f} min of training)" if cap else ""))
        state = "finished, kept" if is_complete(spec) else "to run"
        say(f"  {i}. {what}; then {spec.eval_episodes} test episodes"
            + (f" and a rollout video ({_shown(args.show)})" if args.media else "") + f"  [{state}]")
    say(f"runs in {grid.runs_dir}/, report in {args.out}/ (run again to resume; delete the runs to start over)")

    results = run_local(specs, "cli", workers=1, log=say)
    failed = [r for r in results if r.status in ("failed", "busy")]
    existing = [s.run_dir for s in specs if s.run_dir.exists()]
    if not existing:
        say("nothing ran; no report")
        return 1
    if args.media:
        render_media([s.run_dir for s in specs if is_complete(s)], args.show, say)
    say("writing the report")
    html = write_report(existing, args.out, command=command)

    print()
    print(f"{'method':<18}{'test success':>13}{'episode length':>16}{'reward':>10}{'episodes':>10}")
    for spec in specs:
        ev = layout.read_json(spec.run_dir / layout.EVAL) or {}
        label = label_method(spec.method)
        if not ev:
            print(f"{label:<18}{'(no result)':>13}")
            continue
        note = ""
        if ev.get("stopped_by_time"):
            note = f"  (time cap: trained {ev.get('steps', 0):,} of {spec.budget:,} steps)"
        print(f"{label:<18}{ev['success_rate']:>12.0%} {ev['episode_length']:>15.1f} {ev['episode_reward']:>10.1f}"
              f"{ev['episodes']:>10}{note}")
    print()
    videos = sorted((args.out / "media").rglob("*.mp4")) if (args.out / "media").is_dir() else []
    say(f"report: {args.out / 'report.md'} and {html}")
    for video in videos:
        say(f"video:  {video}")
    if failed:
        for r in failed:
            say(f"{r.status}: {r.name}: {r.error}")
        return 1
    return 0
