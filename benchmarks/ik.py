"""IK benchmark: genrob's compiled DLS and its NumPy test oracle beside Klampt's solve-nearby, identical targets.

For each robot, targets come in three kinds, all from random start configurations q0 inside the limits:
  small  - a 20 Hz hand step: TCP moved 0.5-3 cm and turned 0.01-0.05 rad from fk(q0)
  large  - a jump: 5-15 cm and 0.1-0.3 rad
  hard   - beyond the deviation box: 40-60 cm and 0.3-0.6 rad (mostly infeasible with max_dev = 0.1)
Every solver gets the same (q0, target) pairs and the same box (max_dev = 0.1 per joint), tolerance
(1 mm, 1e-3 rad, Euclidean / geodesic) and iteration budget, and every answer is judged by the same rule
(genrob.robots.ik's, compiled; the oracle applies its NumPy form). The NumPy solver is no package backend any
more: it is the test oracle (tests/robots/ik_oracle.py), imported from the checkout and timed as "NumPy". Prints
solves/s and success rate per robot x kind x batch size (each timing the best of --rounds interleaved rounds: the
machine is shared), the numba kernels' compile and cache-load times, then the follower overhead (follower env step
time / bare hand env step time, median of paired rounds) with the compiled IK; the follower has no NumPy column
since the NumPy backend was removed.

    python benchmarks/ik.py            # full run (several minutes on 2 cores)
    python benchmarks/ik.py --quick    # smaller target sets
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from genrob.robots.ik import solve_nearby
from genrob.robots.registry import ROBOTS, make_robot
from genrob.geometry import matrix_to_quat, quat_to_matrix

KINDS = {"small": ((0.005, 0.03), (0.01, 0.05)), "large": ((0.05, 0.15), (0.1, 0.3)),
         "hard": ((0.4, 0.6), (0.3, 0.6))}
MAX_DEV, TOL, MAX_ITERS = 0.1, 1e-3, 100


def _solver(backend: str):
    """``solve_nearby`` for a backend name, or the NumPy test oracle's for ``"oracle"`` (from this checkout)."""
    if backend != "oracle":
        return lambda *args: solve_nearby(*args, backend=backend)
    root = str(Path(__file__).resolve().parents[1])
    if root not in sys.path:
        sys.path.insert(0, root)
    from tests.robots import ik_oracle

    return ik_oracle.solve_nearby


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


def run_backend(robot, q0, targets, batch: int, backend: str, rounds: int,
                parallel: bool = False) -> tuple[float, np.ndarray]:
    """(solves/s, success mask) solving in chunks of ``batch``; the rate is the best of ``rounds`` passes."""
    from genrob.robots import ik_numba

    old = ik_numba.PARALLEL_MIN_ROWS
    ik_numba.PARALLEL_MIN_ROWS = 1 if parallel else None
    solve = _solver(backend)
    try:
        warm = min(batch, 16)
        solve(robot, q0[:warm], targets[:warm], MAX_DEV, TOL, MAX_ITERS)  # warm caches
        best, ok = 0.0, None
        for _ in range(rounds):
            masks = []
            t0 = time.perf_counter()
            for i in range(0, len(q0), batch):
                res = solve(robot, q0[i : i + batch], targets[i : i + batch], MAX_DEV, TOL, MAX_ITERS)
                masks.append(res.success)
            best = max(best, len(q0) / (time.perf_counter() - t0))
            ok = np.concatenate(masks)
        return best, ok
    finally:
        ik_numba.PARALLEL_MIN_ROWS = old


def compile_times() -> tuple[float, float]:
    """(cold compile s, cached load s) of the numba kernels, each in a fresh process (cold: an empty cache dir)."""
    import tempfile

    code = "from genrob.robots import ik_numba; print(ik_numba.warmup())"
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                    check=True).stdout.split()[-1])
        warm = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                    check=True).stdout.split()[-1])
    return cold, warm


def follower_overhead(steps: int, num_envs: int, rounds: int,
                      backends=("numba",)) -> list[tuple[str, int, float, dict[str, float]]]:
    """Step time of the bare hand env and of each robot's follower (per IK backend) on the same actions, single
    and vectorised: medians over ``rounds`` rounds, and the median of the per-round ratios follower / bare (a
    best-of-N bare time was once a lucky 0.19 ms against a usual 0.25 and made one ratio 1.58 instead of ~1.2)."""
    import gymnasium as gym

    from genrob.embodiment import FollowerConfig, make_follower_env, make_follower_vec_env
    from genrob.tasks.registry import register_all

    register_all()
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
        for name in ROBOTS:
            if n == 1:
                envs = {"bare": gym.make("genrob/OpenDrawer-v0")}
                for b in backends:  # aliengo_z1 cannot reach the lowest start poses: "nearest"
                    cfg = FollowerConfig(unreachable_start="nearest", backend=b)
                    envs[b] = make_follower_env("genrob/OpenDrawer-v0", name, cfg)
            else:
                envs = {"bare": gym.make_vec("genrob/OpenDrawer-v0", num_envs=n, vectorization_mode="sync")}
                for b in backends:
                    cfg = FollowerConfig(unreachable_start="nearest", backend=b)
                    envs[b] = make_follower_vec_env("genrob/OpenDrawer-v0", name, n, cfg)
            times = {k: [] for k in envs}
            for _ in range(rounds):  # bare and followers back to back in every round: a load spike hits all alike
                for k, env in envs.items():
                    times[k].append(timed(env, n))
            bare = np.array(times.pop("bare"))
            out.append((name, n, float(np.median(bare)),
                        {k: (float(np.median(v)), float(np.median(np.array(v) / bare))) for k, v in times.items()}))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="4x fewer targets")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved timing rounds (best is kept)")
    ap.add_argument("--env-steps", type=int, default=400, help="steps per follower timing (0: skip)")
    ap.add_argument("--num-envs", type=int, default=32, help="vector env size for the follower timing")
    ap.add_argument("--skip-ik", action="store_true", help="only the follower timing")
    args = ap.parse_args()
    n_dls, n_klampt = (1024, 256) if args.quick else (4096, 1024)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    import numba

    from genrob.robots import ik_numba

    print(f"# genrob IK benchmark, commit {commit}, numpy {np.__version__}, numba {numba.__version__}, "
          f"python {sys.version.split()[0]}, numba threads {numba.get_num_threads()}, "
          f"OMP={os.environ.get('OMP_NUM_THREADS', '-')}; load average {os.getloadavg()[0]:.1f}")
    if not args.skip_ik:
        cold, warm = compile_times()
        print(f"# numba kernels: compile {cold:.1f} s (first process ever, empty cache), load from cache {warm:.2f} s;"
              f" this process: {ik_numba.warmup(parallel=True):.2f} s (serial + parallel)")
        print(f"# max_dev={MAX_DEV} tol={TOL} max_iters={MAX_ITERS}; DLS on {n_dls} targets per kind "
              f"(B=1: {n_dls // 8}), Klampt on the first {n_klampt}; best of {args.rounds}")
        print("\n| robot | targets | Klampt | numba B=1 | B=16 | B=256 | B=4096 | numba 2 thr. B=256 | B=4096 | "
              "NumPy B=1 | B=16 | B=256 | B=4096 |")
        print("|---|---|" + "---|" * 11)
    batches = (1, 16, 256, 4096)
    summary = []
    for name in ROBOTS if not args.skip_ik else []:
        robot = make_robot(name)
        for k, kind in enumerate(KINDS):
            q0, tgt = make_targets(robot, kind, n_dls, seed=100 + k)
            sub = slice(0, n_klampt)
            k_rate, k_ok = run_backend(robot, q0[sub], tgt[sub], n_klampt, "klampt", args.rounds)
            rates, oks = {}, {}
            for backend in ("numba", "oracle"):
                for batch in batches:
                    n = n_dls // 8 if batch == 1 else n_dls
                    rates[backend, batch], oks[backend, batch] = run_backend(robot, q0[:n], tgt[:n], batch, backend,
                                                                             args.rounds)
            for batch in (256, 4096):
                rates["par", batch], _ = run_backend(robot, q0, tgt, batch, "numba", args.rounds, parallel=True)
            cells = [rates["numba", b] for b in batches] + [rates["par", 256], rates["par", 4096]] + \
                [rates["oracle", b] for b in batches]
            print(f"| {name} | {kind} | {k_rate:,.0f} | " + " | ".join(f"{c:,.0f}" for c in cells) + " |", flush=True)
            same_n = oks["numba", 4096][sub]
            same_d = oks["oracle", 4096][sub]
            summary.append((name, kind, k_ok.mean(), same_n.mean(), same_d.mean(), oks["numba", 4096].mean(),
                            bool(np.array_equal(oks["numba", 4096], oks["oracle", 4096])),
                            rates["numba", 256] / k_rate, rates["oracle", 256] / k_rate))
    if summary:
        print("\n| robot | targets | Klampt success | numba success (same targets / all) | "
              "NumPy oracle success (same) | numba mask = NumPy mask | numba B=256 vs Klampt | NumPy B=256 vs Klampt |")
        print("|---|---|---|---|---|---|---|---|")
        for name, kind, k_ok, s_n, s_d, all_n, same, up_n, up_d in summary:
            print(f"| {name} | {kind} | {k_ok:.3f} | {s_n:.3f} / {all_n:.3f} | {s_d:.3f} | "
                  f"{'yes' if same else 'NO'} | {up_n:.1f}x | {up_d:.1f}x |")
    if args.env_steps > 0:
        rounds = max(args.rounds, 5)
        print(f"\n# follower: {args.env_steps} steps per timing, medians of {rounds} rounds; ratio = median of the "
              "per-round ratios")
        print("| robot | envs | bare hand env step (ms) | follower, numba (ms) | ratio |")
        print("|---|---|---|---|---|")
        for name, n, bare, follow in follower_overhead(args.env_steps, args.num_envs, rounds):
            t_n, r_n = follow["numba"]
            print(f"| {name} | {n} | {bare * 1e3:.3f} | {t_n * 1e3:.3f} | {r_n:.2f} |", flush=True)


if __name__ == "__main__":
    main()
