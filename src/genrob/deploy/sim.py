"""Simulated robots behind :class:`genrob.deploy.interface.RobotInterface`, so the runtime drives in simulation
the loop it drives on hardware.

Two pieces, one contract. A *robot env* exposes (on the env or on ``env.unwrapped``)
``robot_joint_positions() -> q`` and ``step_joint_targets(q_target, finger_target) -> (obs, reward, terminated,
truncated, info)``, with ``obs`` in the task's observation layout and ``info["success"]``. The physically simulated
robots (genrob.embodiment's physical robot envs) follow it; :class:`KinematicRobotEnv` follows it today:
the joint targets are applied kinematically, and the task's hand is servoed to the robot's TCP (FK of those
targets) so it meets the drawer's physics; the joint positions read back are those that put the TCP where
the hand actually got to (servo lag, contact), found by IK from the target. :class:`SimulatedRobot` adapts any robot env to ``RobotInterface``:
joints from the env, fingers and the object blocks from the observation (the task's own observation code,
so the estimate is ground truth), a clock that advances one control period per command.

:func:`run_sim_episodes` runs the runtime on episodes seeded as ``genrob evaluate`` seeds its vector env (env copy
``i`` starts with ``seed + i`` and continues its random stream), so the two can be compared episode by episode.
"""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np

from genrob.deploy.interface import JointState, ObjectEstimate
from genrob.deploy.observation import hand_joints_from_tcp, twist_from_hand_rates
from genrob.robots.ik import solve_nearby


def task_hand() -> dict:
    """The hand task's conventions, as ``policy.json``'s ``hand`` section holds them."""
    from genrob.scenes.mjcf import TCP_OFFSET
    from genrob.tasks.hand_task import HAND_MOUNT

    return {"tcp_offset": float(TCP_OFFSET), "mount": HAND_MOUNT.tolist()}


class KinematicRobotEnv(gym.Wrapper):
    """A hand task with a kinematic robot in command: placement as the follower's, then joint targets in."""

    def __init__(self, env: gym.Env, robot, config=None):
        from genrob.embodiment.follower import FollowerConfig, FollowerCore, _control_dt
        from genrob.robots.registry import make_robot

        super().__init__(env)
        self.robot = make_robot(robot) if isinstance(robot, str) else robot
        self.config = config or FollowerConfig()
        self.core = FollowerCore(self.robot, self.config, 1, _control_dt(env))
        self.hand = task_hand()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """The follower's reset: base placement seeded by ``seed``; an unreachable start moves the hand."""
        from genrob.embodiment.follower import _movable, _tcp

        obs, info = self.env.reset(seed=seed, options=options)
        self.core.seed(0, seed)
        reached = self.core.reset_env(0, _tcp(info))
        if not reached and self.config.unreachable_start == "move_hand":
            obs, info = _movable(self.env.unwrapped).move_hand(self.core.start_at_robot(0, _tcp(info)))
        return obs, dict(info, robot_q=self.robot_joint_positions())

    def robot_joint_positions(self) -> np.ndarray:
        return self.core.q[0].copy()

    def robot_joint_velocities(self) -> np.ndarray:
        """The joint velocities that move the TCP as the hand moves now (least squares on the TCP Jacobian)."""
        base = self.env.unwrapped
        sc = base.scene
        hq, hv = sc.qpos[sc.hand.qpos_s][:6], sc.qvel[sc.hand.qvel_s][:6]
        twist = twist_from_hand_rates(hq, hv, self.hand)
        return np.linalg.lstsq(self.robot.jacobian(self.core.q[0])[0], twist, rcond=None)[0]

    def step_joint_targets(self, q_target, finger_target):
        from genrob.scenes.mjcf import FINGER_MAX

        base = self.env.unwrapped
        if base.scene is None:
            raise RuntimeError("call reset() before step_joint_targets()")
        q = np.asarray(q_target, dtype=float)
        f = np.asarray(finger_target, dtype=float)
        if q.shape != (self.robot.dof,) or f.shape != (2,):
            raise ValueError(f"joint targets must have shapes ({self.robot.dof},) and (2,), got {q.shape}, {f.shape}")
        if not (np.isfinite(q).all() and np.isfinite(f).all()):
            raise ValueError(f"joint targets contain NaN or inf: {q.tolist()}, {f.tolist()}")
        if not self.robot.within_limits(q, eps=1e-6)[0]:
            raise ValueError(f"joint targets outside the limits of {self.robot.name!r}: {q.tolist()}")
        q = np.clip(q, self.robot.lower, self.robot.upper)
        tcp = self.robot.fk(q)[0]
        sc = base.scene
        ctrl = sc.ctrl[sc.hand.ctrl_s]
        joints = hand_joints_from_tcp(tcp, self.hand, near=ctrl[:6])
        ctrl[:6] = np.clip(joints, base._range_lo, base._range_hi)
        ctrl[6:] = np.clip(f, 0.0, FINGER_MAX)
        sc.step(base.n_substeps)
        if not math.isfinite(sc.qpos[sc.hand.qpos_s].sum()):
            raise FloatingPointError(f"simulation diverged on {base.cabinet_id} at step {base._t}")
        base._t += 1
        info = base.evaluate()
        # Where the robot is now: the configuration nearest its target that puts the TCP where the hand got to
        # (servo lag, contact). A real position-controlled arm also reads back less than it was sent.
        res = solve_nearby(self.robot, q, np.asarray(info["tcp_pose"], dtype=float), np.inf, self.config.tol,
                           self.config.max_iters)
        self.core.q[0] = res.q[0]
        reward = base._reward(info)
        terminated = bool(info["success"]) and base.terminate_on_success
        truncated = base._t >= base.max_episode_steps
        info = dict(info, robot_q=self.robot_joint_positions(), robot_target_tcp=tcp,
                    readback_pos_err=float(res.pos_err[0]),
                    hand_lag=float(np.linalg.norm(np.asarray(info["tcp_pose"])[:3] - tcp[:3])))
        return base._observation(), reward, terminated, truncated, info

    def step(self, action):
        raise TypeError("KinematicRobotEnv takes joint targets: call step_joint_targets(q_target, finger_target)")


class SimulatedRobot:
    """``RobotInterface`` over a robot env (see the module docstring); the estimate is the simulator's truth."""

    def __init__(self, env: gym.Env, observation: dict, period: float):
        self.env = env
        self.target = env if hasattr(env, "step_joint_targets") else env.unwrapped
        if not hasattr(self.target, "step_joint_targets"):
            raise TypeError(f"{type(env).__name__} has no step_joint_targets(q_target, finger_target)")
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
        return self.info

    def now(self) -> float:
        return self.t

    def read_joints(self) -> JointState:
        a, v = self.blocks["ee_qpos"][0], self.blocks["ee_qvel"][0]
        dq = self.target.robot_joint_velocities() if hasattr(self.target, "robot_joint_velocities") else None
        return JointState(np.asarray(self.target.robot_joint_positions(), dtype=float),
                          np.asarray(self.obs[a + 6: a + 8], dtype=float), self.t, dq,
                          None if dq is None else np.asarray(self.obs[v + 6: v + 8], dtype=float))

    def read_object(self) -> ObjectEstimate:
        blocks = {k: np.asarray(self.obs[slice(*self.blocks[k])], dtype=float) for k in self.object_blocks}
        blocks |= {k: np.array([float(self.info[k])]) for k in self.extra}
        return ObjectEstimate(blocks, self.t)

    def send(self, q_target, finger_target) -> None:
        self.obs, _, self.terminated, self.truncated, self.info = self.target.step_joint_targets(q_target, finger_target)
        self.t += self.period

    @property
    def done(self) -> bool:
        return bool(self.terminated or self.truncated)


def episode_quota(episodes: int, num_envs: int) -> list[int]:
    """Episodes per env copy, as ``genrob.rl.evaluate.episode_quota`` splits them (that module imports torch)."""
    return [episodes // num_envs + (1 if i < episodes % num_envs else 0) for i in range(num_envs)]


def make_kinematic_env(task: str, robot, follower_kwargs: dict | None = None, **env_kwargs) -> KinematicRobotEnv:
    from genrob.embodiment.follower import FollowerConfig
    from genrob.tasks.registry import register_all, resolve_task

    register_all()
    return KinematicRobotEnv(gym.make(resolve_task(task), **env_kwargs), robot, FollowerConfig(**(follower_kwargs or {})))


def run_sim_episodes(export_dir: str | Path, episodes: int, num_envs: int = 5, seed: int = 10_000,
                     env_kwargs: dict | None = None, follower_kwargs: dict | None = None, safety=None,
                     make_env=None, runtime=None) -> dict:
    """The runtime on a simulated robot for ``episodes`` episodes; a summary shaped like ``evaluate_policy``'s.

    ``make_env(spec) -> robot env`` picks the simulator (default: :class:`KinematicRobotEnv` on the export's task
    and robot). Robot success = task success, every step IK-feasible (``max_infeasible_steps`` of the follower
    config), and no safety stop.
    """
    from genrob.deploy.runtime import PolicyRuntime, run_episode

    runtime = runtime or PolicyRuntime(export_dir, safety)
    spec = runtime.spec
    fk = dict(follower_kwargs or {})
    allowed = int(fk.get("max_infeasible_steps", 0))
    if make_env is None:
        kwargs = {"split": "test"} if env_kwargs is None else dict(env_kwargs)
        make_env = lambda s: make_kinematic_env(s["policy"]["task"], runtime.robot, fk, **kwargs)  # noqa: E731
    rows = []
    for i, quota in enumerate(episode_quota(episodes, num_envs)):
        sim = SimulatedRobot(make_env(spec), spec["observation"], runtime.period)
        for k in range(quota):
            sim.reset(seed=seed + i if k == 0 else None)
            results = run_episode(runtime, sim, max_steps=1 << 30, done=lambda: sim.done)
            infeasible = sum(not r.ik_success for r in results)
            refused = sum(not r.sent for r in results)
            stopped = bool(results and results[-1].stopped)
            task_success = bool(sim.info.get("success", False)) and sim.terminated
            rows.append({"success": task_success and infeasible <= allowed and not stopped,
                         "task_success": task_success, "length": len(results), "object": sim.info.get("cabinet_id"),
                         "infeasible_steps": infeasible, "refused_steps": refused, "stopped": stopped,
                         "reasons": sorted({r.split(":")[0] for res in results for r in res.reasons})})
        sim.env.close()
    return {
        "episodes": len(rows),
        "success_rate": float(np.mean([r["success"] for r in rows])) if rows else float("nan"),
        "episode_length": float(np.mean([r["length"] for r in rows])) if rows else float("nan"),
        "per_episode": {k: [r[k] for r in rows] for k in rows[0]} if rows else {},
    }
