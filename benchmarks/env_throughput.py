"""Control steps/s of genrob/OpenDrawer-v0 on one core beside a bare ``mj_step`` loop on the same model.

The bare loop replays the servo targets the env produced from the same start states, so it steps exactly the same
physics (same contacts) and does nothing else; the env adds action checking, target integration, ``evaluate()``, reward and observation. The overhead
share = 1 - bare_time / env_time. Both run interleaved in one process, several rounds, and the best round of each
is reported (least disturbed by other load on a shared machine).

A second table compares the embodiments at 500 Hz in the same process, interleaved: the free hand env, the
kinematic follower (hand env + one IK per step, the paper's scheme) and each robot physically simulated
(``embodiment="physical"``: IK, 25 substeps of the robot's own dynamics, observation and reward).

    python benchmarks/env_throughput.py [--steps 3000] [--rounds 3] [--no-overhead]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from genrob.tasks.drawer import OpenDrawerEnv  # noqa: E402


def record_controls(env: OpenDrawerEnv, actions: np.ndarray) -> tuple[list, np.ndarray]:
    """Run the env once and record its start states and the servo targets it sent, so the bare loop can replay
    exactly the same physics (same contacts, same cost per mj_step)."""
    env.reset(seed=0)
    starts, ctrls = [(0, env.scene.data.qpos.copy(), env.scene.data.qvel.copy(), env.scene.data.ctrl.copy())], []
    for k, a in enumerate(actions):
        _, _, te, tr, _ = env.step(a)
        ctrls.append(env.scene.data.ctrl.copy())
        if te or tr:
            env.reset(seed=k)
            starts.append((k + 1, env.scene.data.qpos.copy(), env.scene.data.qvel.copy(), env.scene.data.ctrl.copy()))
    return starts, np.array(ctrls)


def env_rate(env: OpenDrawerEnv, actions: np.ndarray) -> float:
    env.reset(seed=0)
    t = time.perf_counter()
    for k, a in enumerate(actions):
        _, _, te, tr, _ = env.step(a)
        if te or tr:
            env.reset(seed=k)
    return len(actions) / (time.perf_counter() - t)


def bare_rate(env: OpenDrawerEnv, starts: list, ctrls: np.ndarray) -> float:
    """Only ``mj_step`` with the recorded targets (single-cabinet env, so the model never changes)."""
    m, d = env.scene.model, env.scene.data
    n = env.n_substeps
    restarts = {k: (qp, qv, c) for k, qp, qv, c in starts}
    t = time.perf_counter()
    for k, c in enumerate(ctrls):
        if k in restarts:
            d.qpos[:], d.qvel[:], d.ctrl[:] = restarts[k]
        d.ctrl[:] = c
        mujoco.mj_step(m, d, nstep=n)
    return len(ctrls) / (time.perf_counter() - t)


def embodiment_envs() -> dict:
    """name -> env, every one on cab-00 at 500 Hz (randomised per episode)."""
    import logging

    from genrob.embodiment import make_follower_env
    from genrob.robots.registry import ROBOTS

    logging.getLogger("genrob.embodiment.physical").setLevel(logging.ERROR)  # the URDF-defaults warnings
    envs = {"hand": OpenDrawerEnv(cabinets=["cab-00"])}
    for robot in ROBOTS:
        envs[f"{robot} kinematic"] = make_follower_env("genrob/OpenDrawer-v0", robot, cabinets=["cab-00"])
    for robot in ROBOTS:
        envs[f"{robot} physical"] = OpenDrawerEnv(cabinets=["cab-00"], embodiment="physical", robot=robot)
    return envs


def compare_embodiments(actions: np.ndarray, rounds: int) -> None:
    envs = embodiment_envs()
    rates: dict[str, list[float]] = {k: [] for k in envs}
    for env in envs.values():  # warm-up: compile scenes, the IK, the placement
        env_rate(env, actions[:50])
    for _ in range(rounds):
        for name, env in envs.items():
            rates[name].append(env_rate(env, actions))
    hand = max(rates["hand"])
    print(f"\n{'embodiment (500 Hz)':<22} {'steps/s':>9} {'vs hand':>8}")
    for name, r in rates.items():
        print(f"{name:<22} {max(r):>9,.0f} {max(r) / hand:>7.2f}x")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--no-overhead", action="store_true", help="skip the env vs bare mj_step table")
    args = ap.parse_args()
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    print(f"commit {commit}, mujoco {mujoco.__version__}, {args.steps} control steps x {args.rounds} rounds, 1 thread")
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (args.steps, 8))
    if not args.no_overhead:
        overhead_table(actions, args.rounds)
    compare_embodiments(actions, args.rounds)


def overhead_table(actions: np.ndarray, rounds: int) -> None:
    print(f"{'physics':>8} {'env steps/s':>12} {'bare steps/s':>13} {'overhead':>9}")
    for hz in (100, 500):
        # One cabinet (randomised per episode) so the replayed model is the one the env stepped.
        env = OpenDrawerEnv(cabinets=["cab-00"], physics_hz=hz)
        starts, ctrls = record_controls(env, actions)
        e, b = [], []
        for _ in range(rounds):
            e.append(env_rate(env, actions))
            b.append(bare_rate(env, starts, ctrls))
        e_best, b_best = max(e), max(b)
        overhead = 1.0 - e_best / b_best
        print(f"{hz:>6}Hz {e_best:>12,.0f} {b_best:>13,.0f} {overhead:>8.1%}")


if __name__ == "__main__":
    main()
