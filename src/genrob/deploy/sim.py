"""Simulated robots behind :class:`genrob.deploy.interface.RobotInterface`, so the runtime drives in simulation
the loop it drives on hardware.

A *robot env* is a task env whose agent has joint-level control (:class:`genrob.embodiment.base.JointControl`):
``genrob.embodiment.joint_control`` reads its joints (``robot_joint_positions(env) -> q``) and steps it
(``step_joint_targets(env, q_target, finger_target) -> (obs, reward, terminated, truncated, info)``, ``obs`` in the
task's observation layout, ``info["success"]``). The tasks are with ``embodiment="physical"``
(``genrob.embodiment.physical``: the robot's links, servos and fingers simulated in the scene), and
:func:`make_physical_robot_env` builds one.
:class:`SimulatedRobot` adapts a robot env to ``RobotInterface``: joint positions from the env, joint velocities
from the simulator (as encoders report them; optional, the runtime differentiates positions without them), fingers
and the object blocks from the observation (the task's own observation code, so the estimate is ground truth), a
clock that advances one control period per command.

Why no kinematic robot here: a robot applied kinematically to the *free-hand* task would have to write the
hand's servo controls and the task's step counter and reward itself (the free hand takes hand actions only, and
the kinematic follower shadows the hand instead of taking joint targets); none of that is public, so the
physically simulated robot is the one simulated robot.

:func:`run_sim_episodes` runs the runtime on episodes seeded as ``genrob evaluate`` seeds its vector env (env copy
``i`` starts with ``seed + i`` and continues its random stream), so the two can be compared episode by episode.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

from genrob.deploy.interface import JointState, ObjectEstimate
from genrob.embodiment.joint_control import robot_joint_positions, step_joint_targets


class SimulatedRobot:
    """``RobotInterface`` over a robot env (see the module docstring); the estimate is the simulator's truth."""

    def __init__(self, env: gym.Env, observation: dict, period: float, report_velocities: bool = True):
        self.env = env
        self.report_velocities = report_velocities
        self.target = env.unwrapped
        if not hasattr(self.target, "embodiment"):
            raise TypeError(f"{type(self.target).__name__} is not a task env with an embodiment: make it with "
                            "embodiment='physical' (make_physical_robot_env)")
        self.blocks = {k: tuple(v) for k, v in observation["blocks"].items()}
        self.object_blocks = list(observation["object_blocks"])
        self.extra = list(observation.get("extra", ()))
        self.period = float(period)
        self.t = 0.0
        self.obs = self.info = None
        self.terminated = self.truncated = False

    def reset(self, seed: int | None = None) -> dict:
        self.obs, self.info = self.env.reset(seed=seed)
        self.t, self.terminated, self.truncated = 0.0, False, False
        robot_joint_positions(self.env)  # a robot env without joints says so here (TypeError), not mid-episode
        return self.info

    def now(self) -> float:
        return self.t

    def read_joints(self) -> JointState:
        """Positions from ``robot_joint_positions(env)``; velocities (joints and fingers) as encoders would report them,
        the simulator's own joint velocities (``scene.qvel`` at the robot's ids), unless ``report_velocities`` is
        off (then the runtime differentiates positions)."""
        a = self.blocks["ee_qpos"][0]
        dq = fv = None
        if self.report_velocities:
            scene = self.target.scene
            dq = np.asarray(scene.qvel[scene.agent.qvel], dtype=float).copy()
            fv = np.asarray(scene.qvel[scene.agent.finger_qvel], dtype=float).copy()
        return JointState(np.asarray(robot_joint_positions(self.env), dtype=float),
                          np.asarray(self.obs[a + 6: a + 8], dtype=float), self.t, dq, fv)

    def read_object(self) -> ObjectEstimate:
        blocks = {k: np.asarray(self.obs[slice(*self.blocks[k])], dtype=float) for k in self.object_blocks}
        blocks |= {k: np.array([float(self.info[k])]) for k in self.extra}
        return ObjectEstimate(blocks, self.t)

    def send(self, q_target, finger_target) -> None:
        step = step_joint_targets(self.env, q_target, finger_target)
        self.obs, _, self.terminated, self.truncated, self.info = step
        self.t += self.period

    @property
    def done(self) -> bool:
        return bool(self.terminated or self.truncated)


def episode_quota(episodes: int, num_envs: int) -> list[int]:
    """Episodes per env copy, as ``genrob.rl.evaluate.episode_quota`` splits them (that module imports torch)."""
    return [episodes // num_envs + (1 if i < episodes % num_envs else 0) for i in range(num_envs)]


def make_physical_robot_env(task: str, robot, follower_kwargs: dict | None = None, **env_kwargs) -> gym.Env:
    """The task with ``robot`` physically simulated (``genrob.embodiment.make_physical_env``, the env
    ``genrob evaluate --embodiment physical`` runs): base placement by the same FollowerConfig, joint targets in."""
    from genrob.embodiment import FollowerConfig, make_physical_env

    return make_physical_env(task, robot, FollowerConfig(**(follower_kwargs or {})), **env_kwargs)


def run_sim_episodes(export_dir: str | Path, episodes: int, num_envs: int = 5, seed: int = 10_000,
                     env_kwargs: dict | None = None, follower_kwargs: dict | None = None, safety=None,
                     make_env=None, runtime=None) -> dict:
    """The runtime on a simulated robot for ``episodes`` episodes; a summary shaped like ``evaluate_policy``'s.

    ``make_env(spec) -> robot env`` picks the simulator (default: the physically simulated robot,
    :func:`make_physical_robot_env`, on the export's task and robot). ``success`` is the task's, as
    ``genrob evaluate --embodiment physical`` counts it (an episode the safety rules stopped never succeeds);
    ``success_strict`` also asks every runtime IK step to be feasible (``max_infeasible_steps`` of the follower
    config), as the physical env's own ``success_strict`` does for its IK.
    """
    from genrob.deploy.runtime import PolicyRuntime, run_episode

    runtime = runtime or PolicyRuntime(export_dir, safety)
    spec = runtime.spec
    fk = dict(follower_kwargs or {})
    allowed = int(fk.get("max_infeasible_steps", 0))
    if make_env is None:
        kwargs = {"split": "test"} if env_kwargs is None else dict(env_kwargs)
        make_env = lambda s: make_physical_robot_env(s["policy"]["task"], runtime.robot, fk, **kwargs)  # noqa: E731
    rows = []
    for i, quota in enumerate(episode_quota(episodes, num_envs)):
        sim = SimulatedRobot(make_env(spec), spec["observation"], runtime.period)
        for k in range(quota):
            sim.reset(seed=seed + i if k == 0 else None)
            results = run_episode(runtime, sim, max_steps=1 << 30, done=lambda: sim.done)
            infeasible = sum(not r.ik_success for r in results)
            refused = sum(not r.sent for r in results)
            stopped = bool(results and results[-1].stopped)
            success = bool(sim.info.get("success", False)) and sim.terminated and not stopped
            rows.append({"success": success, "success_strict": success and infeasible <= allowed,
                         "length": len(results), "object": sim.info.get("object_id"),
                         "infeasible_steps": infeasible, "refused_steps": refused, "stopped": stopped,
                         "reasons": sorted({r.split(":")[0] for res in results for r in res.reasons})})
        sim.env.close()
    return {
        "episodes": len(rows),
        "success_rate": float(np.mean([r["success"] for r in rows])) if rows else float("nan"),
        "episode_length": float(np.mean([r["length"] for r in rows])) if rows else float("nan"),
        "per_episode": {k: [r[k] for r in rows] for k in rows[0]} if rows else {},
    }
