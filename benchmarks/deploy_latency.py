"""Deploy latency: one control step of the torch-free runtime (observation + ONNX policy + IK + safety rules) against
the 20 Hz period, beside the same step with the torch actor in the ONNX graph's place, on one core.

What is timed, per recorded step (a replay of real drawer episodes on the physically simulated robot, so every
row sees the joint states and estimates a robot would send; the simulator itself is not timed):
  runtime step   PolicyRuntime.step: FK, observation, ONNX action, servo target, solve_nearby, safety checks
  onnx policy    the ONNX graph alone on one observation
  torch policy   the torch actor alone on one observation (bf16 autocast as trained; and float32)
  runtime/torch  the runtime step with the torch actor (bf16) in the policy's place
  ik             solve_nearby alone, on the targets the runtime solved
Each is measured on the same steps in interleaved rounds (the machine is shared), pinned to one CPU core with one
intra-op thread for both onnxruntime and torch; p50 / p99 / max over all steps of all rounds, the share of steps
over 5 ms, and for the two full steps also their thread CPU time (wall-clock without the waits of a preempted
process: on an oversubscribed machine those make the wall-clock tail).

    python benchmarks/deploy_latency.py                    # hsr and a2single, shipped base + a LoRA and a ResAdapter
    python benchmarks/deploy_latency.py --robots hsr --rounds 3
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _pin_one_core() -> int:
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    return cpu


def _record(runtime, episodes: int, seed: int):
    """[(JointState, ObjectEstimate, now)] of real episodes, and the IK problems the runtime posed."""
    import copy

    from genrob.deploy.sim import SimulatedRobot, make_physical_robot_env

    env = make_physical_robot_env(runtime.spec["policy"]["task"], runtime.robot, {}, split="test")
    sim = SimulatedRobot(env, runtime.spec["observation"], runtime.period)
    rows, ik = [], []
    from genrob.robots import ik as ik_mod

    real = ik_mod.solve_nearby

    def spy(robot, q, target, *args, **kwargs):
        ik.append((np.array(q, copy=True), np.array(target, copy=True)))
        return real(robot, q, target, *args, **kwargs)

    ik_mod.solve_nearby = spy
    try:
        for ep in range(episodes):
            sim.reset(seed=seed + ep)
            runtime.reset(sim.read_joints())
            rows.append(None)  # episode boundary: reset here on replay
            while not sim.done:
                state, est, now = sim.read_joints(), sim.read_object(), sim.now()
                rows.append((copy.deepcopy(state), copy.deepcopy(est), now))
                res = runtime.step(state, est, now)
                sim.send(res.q_target, res.finger_target)
    finally:
        ik_mod.solve_nearby = real
        env.close()
    return rows, ik


def _episodes(rows):
    """Split the recording at its episode boundaries."""
    out, cur = [], []
    for row in rows:
        if row is None:
            if cur:
                out.append(cur)
            cur = []
        else:
            cur.append(row)
    if cur:
        out.append(cur)
    return out


def time_runtime(runtime, rows) -> tuple[list[int], list[int]]:
    """(wall-clock, thread CPU) step times over the recorded episodes; steps after a safety stop (an instant no-op)
    are not counted. CPU time leaves out the waits of a preempted process (on a shared machine those dominate
    the wall-clock tail)."""
    wall, cpu = [], []
    for ep in _episodes(rows):
        runtime.reset(ep[0][0])
        for state, est, now in ep:
            c0, t0 = time.thread_time_ns(), time.perf_counter_ns()
            res = runtime.step(state, est, now)
            dt, dc = time.perf_counter_ns() - t0, time.thread_time_ns() - c0
            if res.obs is not None or not res.stopped:
                wall.append(dt)
                cpu.append(dc)
    return wall, cpu


def time_calls(fn, args_list) -> list[int]:
    times = []
    for a in args_list:
        t0 = time.perf_counter_ns()
        fn(*a)
        times.append(time.perf_counter_ns() - t0)
    return times


def _stats(ns: list[int]) -> tuple[float, float, float, float]:
    """p50, p99, max (ms) and the share of calls over 5 ms (%)."""
    ms = np.asarray(ns) / 1e6
    return (float(np.percentile(ms, 50)), float(np.percentile(ms, 99)), float(ms.max()),
            100.0 * float(np.mean(ms > 5.0)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", nargs="+", default=["hsr", "a2single"])
    ap.add_argument("--methods", nargs="+", default=["direct", "lora", "resadapter"])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--seed", type=int, default=10_000)
    args = ap.parse_args(argv)

    cpu = _pin_one_core()
    import logging

    import torch

    logging.disable(logging.WARNING)
    torch.set_num_threads(1)
    from genrob.deploy.export import export_policy, fp32_actor, load_adapted_actor
    from genrob.deploy.perturbed import perturbed_adapter
    from genrob.deploy.runtime import PolicyRuntime
    from genrob.robots.ik import solve_nearby

    print(f"one core (cpu {cpu}), onnxruntime and torch with 1 thread; control period 50 ms; "
          f"{args.rounds} interleaved rounds")
    print("| robot | method | steps | runtime step p50 / p99 / max (ms), > 5 ms | its CPU time p50 / p99 / max | "
          "onnx policy p50 / p99 | ik p50 / p99 | torch policy bf16 p50 / p99 | torch fp32 p50 / p99 | "
          "runtime with torch p50 / p99 / max, > 5 ms | its CPU time p50 / p99 / max |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for robot in args.robots:
            for method in args.methods:
                adapter = None
                if method != "direct":
                    adapter = perturbed_adapter(Path(tmp) / f"{robot}-{method}", method, robot=robot)
                out = Path(tmp) / f"export-{robot}-{method}"
                export_policy("shipped", adapter, robot, out, verify_episodes=1)
                runtime = PolicyRuntime(out)
                rows, ik_calls = _record(runtime, args.episodes, args.seed)
                steps = [r for r in rows if r is not None]
                obs = []
                for ep in _episodes(rows):
                    runtime.reset(ep[0][0])
                    obs += [o for o in (runtime.step(*r).obs for r in ep) if o is not None]  # None: stopped
                actor = load_adapted_actor("shipped", adapter)[0]
                actor32 = fp32_actor(load_adapted_actor("shipped", adapter)[0])
                onnx_policy = runtime.policy

                def torch_policy(o, a=actor):
                    with torch.no_grad():
                        return a.act(torch.from_numpy(o[None]), deterministic=True)[0].numpy()

                def torch_policy32(o, a=actor32):
                    with torch.no_grad():
                        return a.act(torch.from_numpy(o[None]), deterministic=True)[0].numpy()

                torch_runtime = PolicyRuntime(out)
                torch_runtime.policy = torch_policy
                ik_args = [(runtime.robot, q, t, runtime.ik_box, runtime.ik_tol, runtime.ik_iters) for q, t in ik_calls]
                res = {k: [] for k in ("rt", "rt_cpu", "onnx", "ik", "torch", "torch32", "rt_torch", "rt_torch_cpu")}
                for _ in range(args.rounds):
                    wall, cpu_t = time_runtime(runtime, rows)
                    res["rt"] += wall
                    res["rt_cpu"] += cpu_t
                    res["onnx"] += time_calls(onnx_policy, [(o,) for o in obs])
                    res["ik"] += time_calls(solve_nearby, ik_args)
                    res["torch"] += time_calls(torch_policy, [(o,) for o in obs])
                    res["torch32"] += time_calls(torch_policy32, [(o,) for o in obs])
                    wall, cpu_t = time_runtime(torch_runtime, rows)
                    res["rt_torch"] += wall
                    res["rt_torch_cpu"] += cpu_t
                s = {k: _stats(v) for k, v in res.items()}
                print(f"| {robot} | {method} | {len(steps)} | {s['rt'][0]:.3f} / {s['rt'][1]:.3f} / {s['rt'][2]:.2f}, "
                      f"{s['rt'][3]:.1f} % | {s['rt_cpu'][0]:.3f} / {s['rt_cpu'][1]:.3f} / {s['rt_cpu'][2]:.2f} | "
                      f"{s['onnx'][0]:.3f} / {s['onnx'][1]:.3f} | {s['ik'][0]:.3f} / {s['ik'][1]:.3f} | "
                      f"{s['torch'][0]:.3f} / {s['torch'][1]:.3f} | {s['torch32'][0]:.3f} / {s['torch32'][1]:.3f} | "
                      f"{s['rt_torch'][0]:.3f} / {s['rt_torch'][1]:.3f} / {s['rt_torch'][2]:.2f}, "
                      f"{s['rt_torch'][3]:.1f} % | {s['rt_torch_cpu'][0]:.3f} / {s['rt_torch_cpu'][1]:.3f} / "
                      f"{s['rt_torch_cpu'][2]:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
