"""Learning parity: genrob's SAC (its default SAC and network settings) beside Stable-Baselines3's SAC.

Same task, same environment-step budget, same schedule (one env, one gradient update per env step after the
same number of uniformly random warm-up steps, batch 256, 2x256 MLPs, lr 3e-4, tau 0.005, gamma 0.99, automatic
entropy: SB3's defaults, which genrob's SAC defaults equal), several seeds, one process at a time. Each learner
is then evaluated the same way: the deterministic (mean) action for ``--eval-episodes`` episodes on a fresh env
seeded 10000, 10001, ... The table prints mean +- std over seeds of that final return.

    python benchmarks/sac_parity.py --env Pendulum-v1 --steps 15000 --seeds 0 1 2
    python benchmarks/sac_parity.py --env Hopper-v5 --steps 30000 --seeds 0 1 2 --learners genrob sb3

Learners: ``genrob`` (defaults: dtype and compiled update by capability (``genrob.compute``), fused MLP node,
FastAdam; rows recorded before the dtype became ``auto`` ran bf16), ``genrob-fp32`` and ``genrob-bf16`` (the
same in one dtype, eager: the bf16 lever's cost in return is the difference of these two rows), ``genrob-b512``
(batch 512 at half the updates, UTD 0.5: the same transitions per env step, the "larger batch, fewer updates"
lever of ``sac_updates.py --work-rows``), ``genrob-compile`` (the defaults with ``SACConfig(compile="on")``: the
update as one compiled graph, ``genrob.rl.sac_compiled``), ``sb3``.
Results are appended one line per (learner, env, seed) to ``--out`` (JSON lines) as soon as a run ends, and runs
already there are skipped, so a killed sweep continues where it stopped.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

LEARNERS = ("genrob", "genrob-fp32", "genrob-bf16", "genrob-b512", "genrob-compile", "sb3")


def evaluate(act, env_id: str, episodes: int) -> float:
    """Mean return of ``act`` (obs -> action, deterministic) over ``episodes`` episodes seeded 10000 + i."""
    env = gym.make(env_id)
    returns = []
    for i in range(episodes):
        obs, _ = env.reset(seed=10_000 + i)
        done, total = False, 0.0
        while not done:
            obs, rew, term, trunc, _ = env.step(act(obs))
            total += float(rew)
            done = term or trunc
        returns.append(total)
    env.close()
    return float(np.mean(returns))


def run_genrob(env_id: str, steps: int, seed: int, learning_starts: int, dtype: str = "auto", utd: float = 1.0,
               **sac_overrides) -> object:
    from genrob.nn.networks import NetConfig
    from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
    from genrob.rl.policy import as_action_fn, load_policy
    from genrob.rl.pretrain import PretrainConfig, pretrain
    from genrob.rl.sac import SACConfig

    with tempfile.TemporaryDirectory() as tmp:
        cfg = PretrainConfig(
            env=EnvConfig(task=env_id, num_envs=1, eval_num_envs=1),
            net=dataclasses.replace(NetConfig(), dtype=dtype),
            sac=SACConfig(**sac_overrides),
            train=TrainConfig(total_steps=steps, learning_starts=learning_starts, utd=utd, seed=seed,
                              buffer_size=max(steps, 1)),
            run=RunConfig(runs_dir=tmp, eval_every=0, checkpoint_every=0, final_eval_episodes=1, progress=False,
                          tensorboard=False),
        )
        run_dir, _ = pretrain(cfg)
        return as_action_fn(load_policy(run_dir / "policy"))


def run_sb3(env_id: str, steps: int, seed: int, learning_starts: int) -> object:
    from stable_baselines3 import SAC

    model = SAC("MlpPolicy", gym.make(env_id), learning_starts=learning_starts, seed=seed, device="cpu", verbose=0)
    model.learn(total_timesteps=steps)
    return lambda obs: model.predict(obs, deterministic=True)[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="Pendulum-v1")
    ap.add_argument("--steps", type=int, default=15_000)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--learners", nargs="+", default=list(LEARNERS), choices=LEARNERS)
    ap.add_argument("--learning-starts", type=int, default=5_000, help="random warm-up steps (both learners)")
    ap.add_argument("--eval-episodes", type=int, default=10)
    ap.add_argument("--out", default="runs/sac_parity.jsonl")
    ap.add_argument("--report-only", action="store_true", help="print the table of --out without running")
    args = ap.parse_args()
    torch.set_num_threads(1)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    done = _read(out)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    if not args.report_only:
        for seed in args.seeds:  # seeds outermost: an interrupted sweep still has matched pairs
            for learner in args.learners:
                key = (learner, args.env, args.steps, seed)
                if key in done:
                    continue
                t0 = time.perf_counter()
                if learner == "sb3":
                    act = run_sb3(args.env, args.steps, seed, args.learning_starts)
                elif learner == "genrob-b512":
                    act = run_genrob(args.env, args.steps, seed, args.learning_starts, utd=0.5, batch_size=512)
                elif learner == "genrob-compile":
                    act = run_genrob(args.env, args.steps, seed, args.learning_starts, compile="on")
                elif learner in ("genrob-fp32", "genrob-bf16"):
                    act = run_genrob(args.env, args.steps, seed, args.learning_starts, dtype=learner[-4:],
                                     compile="off")
                else:
                    act = run_genrob(args.env, args.steps, seed, args.learning_starts)
                ret = evaluate(act, args.env, args.eval_episodes)
                row = {"learner": learner, "env": args.env, "steps": args.steps, "seed": seed, "return": ret,
                       "eval_episodes": args.eval_episodes, "learning_starts": args.learning_starts,
                       "wall_s": round(time.perf_counter() - t0, 1), "commit": commit}
                with out.open("a") as f:
                    f.write(json.dumps(row) + "\n")
                done[key] = row
                print(json.dumps(row), flush=True)
    _table(done, args.env, args.steps)


def _read(path: Path) -> dict:
    rows = {}
    if path.is_file():
        for line in path.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                rows[(r["learner"], r["env"], r["steps"], r["seed"])] = r
    return rows


def _table(rows: dict, env: str, steps: int) -> None:
    print(f"{env}, {steps} env steps, final deterministic return (mean +- std over seeds)")
    for learner in LEARNERS:
        got = sorted((k[3], r) for k, r in rows.items() if k[0] == learner and k[1] == env and k[2] == steps)
        if not got:
            continue
        vals = np.array([r["return"] for _, r in got])
        seeds = " ".join(f"{r['return']:.1f}" for _, r in got)
        print(f"  {learner:<12} {vals.mean():9.1f} +- {vals.std():6.1f}   n={len(vals)}  per seed: {seeds}  "
              f"(wall {np.mean([r['wall_s'] for _, r in got]):.0f} s/run, commits "
              f"{','.join(sorted({r['commit'] for _, r in got}))})")


if __name__ == "__main__":
    sys.exit(main())
