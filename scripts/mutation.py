#!/usr/bin/env python
"""Mutation testing of one core module with mutmut: how many small deliberate bugs its fast tests catch.

    python scripts/mutation.py sac            # or: buffer trainer checkpoint cabinet_reward door chair_reward
                                              #     ik_verdict follower
    python scripts/mutation.py --list         # the targets, their source and the tests they run

Why a script: mutmut mutates a copy of the source tree and runs the tests once per mutant, so which file, which
functions and which tests matter per target is the whole configuration. Each target names the functions that
carry the behaviour (e.g. only the IK verdict in ``robots/ik.py``, only the reward and success of the follower)
and the fast tests that check them. The run happens in a scratch copy of ``src/``, ``tests/`` and
``pyproject.toml`` (with a generated ``[tool.mutmut]`` section), so the working tree is never touched; it is
niced, and mutation runs are not part of CI. Results: a summary line, the surviving mutants' diffs (judge each:
a real gap in the tests, or equivalent), and ``mutation-<target>.json`` in the scratch folder. Record scores and
equivalent survivors in docs/testing.md.

``trainer`` is restricted to the lines that store transitions (between the ``# 3. store`` and ``# 4. log``
comments of ``Trainer.run``): the rest of the loop (logging, progress bar) is covered elsewhere and would
multiply the run time. ``door`` likewise takes the lines of ``OpenDoorEnv.evaluate`` that turn the hinge state
into the reward input and the success flag (from ``ang_speed = abs(qdot)`` to the ``open_angle`` entry); the
handle geometry above them (finger distances, angle error) is left out: docs/testing.md lists it as a gap.
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: mutmut's exit-code meanings (mutmut/stats.py): 1 and 3 kill a mutant, 0 lets it survive.
KILLED, SURVIVED, NO_TESTS, TIMEOUT = {1, 3}, {0}, {5, 33}, {24, 36, -24, 152, 255}


@dataclass
class Target:
    source: str  # path under the repository root
    tests: list[str]  # pytest selection (fast tests only)
    functions: list[str] = field(default_factory=lambda: ["*"])  # mutmut name globs after the module prefix
    #: (start, end) marker pairs: in a function that contains a start marker, only mutants whose changed lines all
    #: lie inside one such range (inclusive) count; functions without any marker count whole.
    lines: list[tuple[str, str]] = field(default_factory=list)

    @property
    def module(self) -> str:
        return self.source.removeprefix("src/").removesuffix(".py").replace("/", ".")


TARGETS = {
    "sac": Target("src/genrob/rl/sac.py", ["tests/rl/test_sac_target.py", "tests/rl/test_sac.py",
                                           "tests/rl/test_sac_backend.py", "tests/rl/test_prior_bc.py"]),
    "sac_backend": Target("src/genrob/rl/sac_backend.py", ["tests/rl/test_sac_backend.py"]),
    "buffer": Target("src/genrob/rl/buffer.py", ["tests/rl/test_buffer.py", "tests/rl/test_sac.py::"
                                                 "test_replay_buffer_wraps_and_round_trips"]),
    "trainer": Target("src/genrob/rl/trainer.py", ["tests/rl/test_buffer_transitions.py"],
                      functions=["xǁTrainerǁrun__mutmut_*"], lines=[("# 3. store", "# 4. log")]),
    "checkpoint": Target("src/genrob/rl/checkpoint.py", ["tests/rl/test_checkpoint.py"]),
    "compute": Target("src/genrob/compute.py", ["tests/test_compute.py"]),
    "run_compute": Target("src/genrob/rl/run_compute.py", ["tests/rl/test_run_compute.py::"
                                                           "test_run_dtype_reads_older_runs_and_ignores_fresh_ones",
                                                           "tests/rl/test_run_compute.py::test_planned_updates"]),
    "selection": Target("src/genrob/rl/selection.py", ["tests/rl/test_selection.py"]),
    "cabinet_sets": Target("src/genrob/rl/cabinet_sets.py", ["tests/rl/test_cabinet_sets.py"]),
    "shaping": Target("src/genrob/rl/shaping.py", ["tests/rl/test_shaping.py"]),
    "prior": Target("src/genrob/rl/prior.py", ["tests/rl/test_prior.py", "tests/rl/test_prior_bc.py"]),
    "demo_clone": Target("src/genrob/rl/demo_clone.py", ["tests/rl/test_demo_clone.py"]),
    "cabinet_reward": Target("src/genrob/tasks/cabinet_reward.py", ["tests/tasks/test_staged_rewards.py",
                                                                    "tests/tasks/test_cabinet_reward.py"]),
    "door": Target("src/genrob/tasks/door.py", ["tests/tasks/test_staged_rewards.py", "tests/tasks/test_door.py::"
                                                "test_success_at_the_pi_over_4_boundary_and_only_when_static"],
                   functions=["xǁOpenDoorEnvǁevaluate__mutmut_*"], lines=[("ang_speed = abs(qdot)", '"open_angle": q,')]),
    "chair_reward": Target("src/genrob/tasks/chair_reward.py", ["tests/tasks/test_staged_rewards.py",
                                                                "tests/tasks/test_chair.py::"
                                                                "test_reward_stages_on_hand_made_inputs"]),
    "ik_verdict": Target("src/genrob/robots/ik.py", ["tests/robots/test_ik_verdict.py"],
                         functions=["x_judge__mutmut_*", "x_feasibility__mutmut_*", "x__tolerances__mutmut_*"]),
    "follower": Target("src/genrob/embodiment/follower.py", ["tests/embodiment/test_follower_reward.py"],
                       functions=["xǁFollowerCoreǁr_ik__mutmut_*", "xǁFollowerCoreǁtrajectory_feasible__mutmut_*",
                                  "xǁFollowerCoreǁfollow__mutmut_*", "xǁRobotFollowerǁstep__mutmut_*",
                                  "xǁVecRobotFollowerǁstep__mutmut_*"],
                       # the vector step without its 'move_hand' re-placement branch (placement, not reward)
                       lines=[("tcp = np.asarray(infos", "restarted = np.flatnonzero"),
                              ("live = np.flatnonzero(~self._ended)", "return obs, total, terminated")]),
}


def _config(target: Target) -> str:
    tests = json.dumps(target.tests)
    return (
        "\n[tool.mutmut]\n"
        'source_paths = ["src"]\n'
        f'only_mutate = ["{target.source}"]\n'
        f"pytest_add_cli_args_test_selection = {tests}\n"
        'pytest_add_cli_args = ["-p", "no:cacheprovider", "-q", "-x"]\n'
        "use_git_change_detection = false\n"
    )


def _scratch(target: Target, workdir: Path) -> None:
    for name in ("src", "tests"):
        shutil.copytree(ROOT / name, workdir / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    text = (ROOT / "pyproject.toml").read_text()
    (workdir / "pyproject.toml").write_text(text + _config(target))


def _mutmut(workdir: Path, *args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # the scratch copy is what gets imported
    env.update(OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", MUJOCO_GL=env.get("MUJOCO_GL", "egl"))
    exe = Path(sys.executable).with_name("mutmut")
    cmd = ["nice", "-n", "10", str(exe), *args]
    return subprocess.run(cmd, cwd=workdir, env=env, text=True, capture_output=True)


def _mutated_file(workdir: Path, target: Target) -> Path:
    return workdir / "mutants" / target.source


def _functions(text: str) -> dict[str, list[str]]:
    """name -> source lines of each function variant mutmut wrote (``def x..._mutmut_N`` / ``_orig``; methods
    are indented in their class)."""
    out, name, indent = {}, None, 0
    for line in text.splitlines():
        m = re.match(r"(\s*)def (x\S*?__mutmut_(?:orig|\d+))\(", line)
        if m:
            name, indent = m.group(2), len(m.group(1))
            out[name] = []
        elif name and line.strip() and len(line) - len(line.lstrip()) <= indent:
            name = None  # back at (or above) the def's own indentation: the function ended
        if name:
            out[name].append(line)
    return out


def _changed_lines(orig: list[str], mutant: list[str]) -> list[int]:
    """Indices (into ``orig``) of the lines the mutant changes."""
    sm = difflib.SequenceMatcher(a=orig[1:], b=mutant[1:], autojunk=False)  # the def line differs by name
    return [i + 1 for tag, i1, i2, _, _ in sm.get_opcodes() if tag != "equal" for i in range(i1, max(i2, i1 + 1))]


def _select_by_lines(workdir: Path, target: Target) -> list[str]:
    """Mutant names (without module prefix) of the target's functions, restricted to its line ranges."""
    import fnmatch

    funcs = _functions(_mutated_file(workdir, target).read_text())
    chosen = []
    for name, body in funcs.items():
        if name.endswith("_orig") or not any(fnmatch.fnmatch(name, g) for g in target.functions):
            continue
        orig = funcs[name.rsplit("__mutmut_", 1)[0] + "__mutmut_orig"]
        ranges = []
        for start, end in target.lines:
            lo = next((i for i, line in enumerate(orig) if start in line), None)
            if lo is not None:
                ranges.append((lo, next(i for i, line in enumerate(orig) if end in line and i >= lo)))
        changed = _changed_lines(orig, body)
        if not ranges or (changed and all(any(lo <= i <= hi for lo, hi in ranges) for i in changed)):
            chosen.append(name)
    return chosen


def _results(workdir: Path, target: Target) -> dict[str, int | None]:
    meta = json.loads(Path(str(_mutated_file(workdir, target)) + ".meta").read_text())
    return meta["exit_code_by_key"]


def run(name: str, workdir: Path, jobs: int) -> dict:
    target = TARGETS[name]
    _scratch(target, workdir)
    prefix = target.module + "."
    globs = [prefix + f for f in target.functions]
    if target.lines:
        # Generate the mutants (and the test stats) without running any, then pick the ones in the line range.
        _mutmut(workdir, "run", "--max-children", str(jobs), prefix + "__no_such_mutant__")
        globs = [prefix + n for n in _select_by_lines(workdir, target)]
        if not globs:
            raise SystemExit(f"{name}: no mutant changes the lines between {target.lines}")
    proc = _mutmut(workdir, "run", "--max-children", str(jobs), *globs)
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-4000:] + proc.stderr[-4000:])
        raise SystemExit(f"mutmut run failed for {name} (exit {proc.returncode})")
    import fnmatch

    codes = {k: v for k, v in _results(workdir, target).items() if any(fnmatch.fnmatch(k, g) for g in globs)}
    groups = {"killed": KILLED, "survived": SURVIVED, "no tests": NO_TESTS, "timeout": TIMEOUT}
    count = {g: sorted(k for k, v in codes.items() if v in codes_) for g, codes_ in groups.items()}
    other = sorted(set(codes) - {k for ks in count.values() for k in ks})
    survivors = {k: _mutmut(workdir, "show", k).stdout for k in count["survived"] + count["no tests"]}
    caught = len(count["killed"]) + len(count["timeout"])
    summary = {"target": name, "source": target.source, "tests": target.tests, "mutants": len(codes),
               "killed": len(count["killed"]), "timeout": len(count["timeout"]), "survived": count["survived"],
               "no_tests": count["no tests"], "other": {k: codes[k] for k in other},
               "score": round(100 * caught / len(codes), 1) if codes else None, "diffs": survivors}
    (workdir / f"mutation-{name}.json").write_text(json.dumps(summary, indent=1, ensure_ascii=False))
    return summary


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("target", nargs="?", choices=sorted(TARGETS))
    parser.add_argument("--list", action="store_true", help="print the targets and exit")
    parser.add_argument("--workdir", type=Path, help="scratch folder (default: a new temporary one, kept)")
    parser.add_argument("--jobs", type=int, default=1, help="mutants tested in parallel (default 1)")
    args = parser.parse_args()
    if args.list or args.target is None:
        for name, t in TARGETS.items():
            print(f"{name:15s} {t.source}  [{', '.join(t.functions)}]\n{'':15s} tests: {' '.join(t.tests)}")
        return 0
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix=f"genrob-mutation-{args.target}-"))
    if workdir.exists() and any(workdir.iterdir()):
        raise SystemExit(f"--workdir {workdir} is not empty")
    workdir.mkdir(parents=True, exist_ok=True)
    s = run(args.target, workdir, args.jobs)
    print(f"{s['target']}: {s['mutants']} mutants, {s['killed']} killed, {s['timeout']} timed out, "
          f"{len(s['survived'])} survived, {len(s['no_tests'])} without tests, {len(s['other'])} other; "
          f"score {s['score']} %  (details: {workdir}/mutation-{s['target']}.json)")
    for key, diff in s["diffs"].items():
        print(f"\n--- surviving: {key}\n{diff.strip()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
