#!/usr/bin/env python
"""Choose a pre-training run's checkpoint by a rule fixed before any test evaluation: validation sets only.

    python scripts/select_base.py RUN_DIR --from-step 200000 --real OUT/real.json [--episodes 50] [--out FILE]

Each checkpoint's ``policy/`` at or after ``--from-step`` (and a finished run's own ``policy/``, at its last step) is evaluated on three validation sets, ``--episodes``
episodes each at evaluation seed 10000 (``genrob evaluate``'s default, 5 envs): base-generator validation cabinets
(``cabinet_sets.validation_seeds(20)``), mix validation cabinets (``cabinet_sets.mix_seeds("validation", 20)``)
and, with ``--real``, the rebuilt real catalog's ``val`` split. The chosen checkpoint has the highest mean of the
sets' success rates, ties to the later step (:func:`choose`); ``--compare`` adds a policy folder (e.g. ``shipped``)
scored on the same sets, for the rule "replace the shipped base only if the chosen one's mean is higher". No test
cabinet is read: the sets are built from validation seeds and the catalog's ``val`` split only.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def validation_sets(real: str | None) -> dict[str, dict]:
    """name -> env kwargs of each validation set (never a test cabinet)."""
    from genrob.rl import cabinet_sets

    sets = {"base_val": {"cabinet_seeds": cabinet_sets.validation_seeds(20)},
            "mix_val": {"cabinet_seeds": cabinet_sets.mix_seeds("validation", 20), "cabinet_generator": "mix"}}
    if real is not None:
        sets["real_val"] = {"objects": str(real), "split": "val"}
    return sets


def choose(scores: dict[int, dict[str, float]]) -> int:
    """The step with the highest mean success over its sets; ties to the later step."""
    if not scores:
        raise ValueError("no checkpoint to choose from")
    return max(scores, key=lambda step: (sum(scores[step].values()) / len(scores[step]), step))


def _score(policy_dir: str, sets: dict[str, dict], episodes: int) -> dict[str, float]:
    from genrob.rl.evaluate import evaluate_policy
    from genrob.rl.policy import load_policy
    from genrob.rl.policy_env import make_policy_envs

    policy = load_policy(policy_dir)
    out = {}
    for name, kwargs in sets.items():
        envs = make_policy_envs(policy.task, "hand", 5, kwargs, policy.alignment)
        out[name] = float(evaluate_policy(policy.actor, envs, episodes, seed=10_000)["success_rate"])
        envs.close()
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--from-step", type=int, default=0)
    ap.add_argument("--real", default=None, help="the rebuilt real catalog (genrob scenes rebuild-real OUT/real.json)")
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--compare", default=None, help="also score this policy folder (or 'shipped') on the same sets")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    sets = validation_sets(args.real)
    steps = sorted(int(p.name.removeprefix("step_")) for p in (args.run_dir / "checkpoints").glob("step_*")
                   if (p / "policy").is_dir())
    folders = {s: args.run_dir / "checkpoints" / f"step_{s:09d}" / "policy" for s in steps}
    if (args.run_dir / "done").is_file() and (args.run_dir / "policy").is_dir():  # the finished run's last policy
        total = json.loads((args.run_dir / "config.json").read_text())["train"]["total_steps"]
        folders.setdefault(int(total), args.run_dir / "policy")
    scores = {}
    for step in sorted(s for s in folders if s >= args.from_step):
        scores[step] = _score(str(folders[step]), sets, args.episodes)
        print(json.dumps({"step": step, **scores[step]}), flush=True)
    chosen = choose(scores)
    result = {"rule": "highest mean validation success over the sets, ties to the later step", "sets": sets,
              "episodes": args.episodes, "scores": {str(k): v for k, v in scores.items()}, "chosen_step": chosen}
    if args.compare is not None:
        result["compare"] = {"policy": args.compare, "scores": _score(args.compare, sets, args.episodes)}
        print(json.dumps(result["compare"]), flush=True)
    print(f"chosen: step {chosen}")
    if args.out is not None:
        args.out.write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
