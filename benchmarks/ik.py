"""IK benchmark: genrob's batched DLS backend beside Klampt's solve-nearby on identical targets, one run.

For each robot, targets come in three kinds, all from random start configurations q0 inside the limits:
  small  - a 20 Hz hand step: TCP moved 0.5-3 cm and turned 0.01-0.05 rad from fk(q0)
  large  - a jump: 5-15 cm and 0.1-0.3 rad
  hard   - beyond the deviation box: 40-60 cm and 0.3-0.6 rad (mostly infeasible with max_dev = 0.1)
Every solver gets the same (q0, target) pairs and the same box (max_dev = 0.1 per joint), tolerance
(1 mm, 1e-3 rad, Euclidean / geodesic) and iteration budget, and every answer is judged by
genrob.robots.ik.feasibility. Prints solves/s and success rate per robot x kind x batch size, then the follower
overhead (follower env step time / bare hand env step time).

    python benchmarks/ik.py            # full run (a few minutes on 2 cores)
    python benchmarks/ik.py --quick    # smaller target sets
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

import numpy as np

from genrob.robots.ik import solve_nearby
from genrob.robots.registry import ROBOTS, make_robot
from genrob.robots.transforms import matrix_to_quat, quat_to_matrix

KINDS = {"small": ((0.005, 0.03), (0.01, 0.05)), "large": ((0.05, 0.15), (0.1, 0.3)),
         "hard": ((0.4, 0.6), (0.3, 0.6))}
MAX_DEV, TOL, MAX_ITERS = 0.1, 1e-3, 100


def _rotvec_to_matrix(v: np.ndarray) -> np.ndarray:
    angle = np.linalg.norm(v, axis=1, keepdims=True)
    half = 0.5 * angle
    quat = np.concatenate([np.cos(half), np.sin(half) * v / np.maximum(angle, 1e-12)], axis=1)
    return quat_to_matrix(quat)


def make_targets(robot, kind: str, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(q0 (n, dof), targets (n, 7)): random starts 0.15 inside the limits, TCP displaced by ``kind``."""
    rng = np.random.default_rng(seed)
    q0 = robot.sample_q(rng, n)
    q0 = np.clip(q0, robot.lower + 0.15, robot.upper - 0.15)
    pose = robot.fk(q0)
    (d_lo, d_hi), (a_lo, a_hi) = KINDS[kind]
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    pos = pose[:, :3] + direction * rng.uniform(d_lo, d_hi, (n, 1))
    rot = _rotvec_to_matrix(axis * rng.uniform(a_lo, a_hi, (n, 1))) @ quat_to_matrix(pose[:, 3:])
    return q0, np.concatenate([pos, matrix_to_quat(rot)], axis=1)


def run_dls(robot, q0, targets, batch: int) -> tuple[float, float, float]:
    """(solves/s, success rate, mean iterations) solving in chunks of ``batch``."""
    ok, its = [], []
    solve_nearby(robot, q0[:batch], targets[:batch], MAX_DEV, TOL, MAX_ITERS)  # warm caches
    t0 = time.perf_counter()
    for i in range(0, len(q0), batch):
        res = solve_nearby(robot, q0[i : i + batch], targets[i : i + batch], MAX_DEV, TOL, MAX_ITERS)
        ok.append(res.success)
        its.append(res.iterations)
    dt = time.perf_counter() - t0
    return len(q0) / dt, float(np.concatenate(ok).mean()), float(np.concatenate(its).mean())


def run_klampt(robot, q0, targets) -> tuple[float, float, float]:
    solve_nearby(robot, q0[:1], targets[:1], MAX_DEV, TOL, MAX_ITERS, backend="klampt")  # build the model
    t0 = time.perf_counter()
    res = solve_nearby(robot, q0, targets, MAX_DEV, TOL, MAX_ITERS, backend="klampt")
    dt = time.perf_counter() - t0
    return len(q0) / dt, float(res.success.mean()), float(res.iterations.mean())


def follower_overhead(steps: int, num_envs: int) -> list[tuple[str, int, float, float]]:
    """Step time of the bare hand env and of each robot's follower on the same actions, single and vectorised."""
    import gymnasium as gym

    from genrob.embodiment import FollowerConfig, make_follower_env, make_follower_vec_env
    from genrob.tasks.registry import register_all

    register_all()
    cfg = FollowerConfig(unreachable_start="nearest")  # aliengo_z1 cannot reach the lowest start poses
    rng = np.random.default_rng(0)

    def timed(env, n: int) -> float:
        acts = rng.uniform(-0.3, 0.3, (steps,) + ((n, 8) if n > 1 else (8,))).astype(np.float32)
        env.reset(seed=0)
        t0 = time.perf_counter()
        for a in acts:
            _, _, term, trunc, _ = env.step(a)
            if n == 1 and (term or trunc):
                env.reset()
        return (time.perf_counter() - t0) / steps

    out = []
    for n in (1, num_envs):
        for name in ROBOTS:  # bare env timed right before each follower: the shared machine's noise hits both
            if n == 1:
                bare = timed(gym.make("genrob/OpenDrawer-v0"), 1)
                env = make_follower_env("genrob/OpenDrawer-v0", name, cfg)
            else:
                bare = timed(gym.make_vec("genrob/OpenDrawer-v0", num_envs=n, vectorization_mode="sync"), n)
                env = make_follower_vec_env("genrob/OpenDrawer-v0", name, n, cfg)
            out.append((name, n, bare, timed(env, n)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="4x fewer targets")
    ap.add_argument("--env-steps", type=int, default=400, help="steps per follower timing (0: skip)")
    ap.add_argument("--num-envs", type=int, default=32, help="vector env size for the follower timing")
    ap.add_argument("--skip-ik", action="store_true", help="only the follower timing")
    args = ap.parse_args()
    n_dls, n_klampt = (1024, 256) if args.quick else (4096, 1024)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    print(f"# genrob IK benchmark, commit {commit}, numpy {np.__version__}, threads "
          f"OMP={os.environ.get('OMP_NUM_THREADS', '-')}, python {sys.version.split()[0]}")
    print(f"# max_dev={MAX_DEV} tol={TOL} max_iters={MAX_ITERS}; DLS on {n_dls} targets per kind "
          f"(B=1: {n_dls // 8}), Klampt on the first {n_klampt}")
    print("| robot | targets | Klampt solves/s | Klampt success | DLS B=1 | DLS B=16 | DLS B=256 | DLS B=4096 | "
          "DLS success (same targets as Klampt / all) | speed-up at B=256 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name in ROBOTS if not args.skip_ik else []:
        robot = make_robot(name)
        for k, kind in enumerate(KINDS):
            q0, tgt = make_targets(robot, kind, n_dls, seed=100 + k)
            k_rate, k_ok, _ = run_klampt(robot, q0[:n_klampt], tgt[:n_klampt])
            rates = {}
            for batch in (1, 16, 256, 4096):
                n = n_dls // 8 if batch == 1 else n_dls
                rates[batch] = run_dls(robot, q0[:n], tgt[:n], batch)
            same = solve_nearby(robot, q0[:n_klampt], tgt[:n_klampt], MAX_DEV, TOL, MAX_ITERS).success.mean()
            print(f"| {name} | {kind} | {k_rate:,.0f} | {k_ok:.3f} | "
                  + " | ".join(f"{rates[b][0]:,.0f}" for b in (1, 16, 256, 4096))
                  + f" | {same:.3f} / {rates[4096][1]:.3f} | {rates[256][0] / k_rate:.1f}x |", flush=True)
    if args.env_steps > 0:
        print("\n| robot | envs | bare hand env step (ms) | follower env step (ms) | ratio |")
        print("|---|---|---|---|---|")
        for name, n, bare, follow in follower_overhead(args.env_steps, args.num_envs):
            print(f"| {name} | {n} | {bare * 1e3:.3f} | {follow * 1e3:.3f} | {follow / bare:.2f} |", flush=True)


if __name__ == "__main__":
    main()
