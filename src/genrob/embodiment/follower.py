"""The follower: a whole-body robot shadows the disembodied hand and turns its IK feasibility into reward.

Paper §III-C: after every hand step the robot solves IK "nearby" from its current configuration to the hand's
new TCP pose (eq. 7); ``R_ik = +1`` when feasible, ``-1`` otherwise (eq. 8); the reward is
``w_ms * R_ms + w_ik * R_ik`` (eq. 9); robot success = task success and a feasible trajectory.

``RobotFollower`` wraps one hand env (any env whose ``info`` carries ``tcp_pose``), ``VecRobotFollower`` a
Gymnasium vector env, with one batched IK call across all envs per step. Both share ``FollowerCore``.

Keys added to ``info`` (vector envs: arrays):
    ik_feasible (bool), r_ik (+1/-1), r_ms (the hand task's reward), ik_pos_err (m), ik_rot_err (rad),
    ik_iterations, robot_q (dof,), infeasible_steps (int, this episode), trajectory_feasible (bool),
    task_success (the hand task's own success) and success (robot success: task_success and
    trajectory_feasible).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from genrob.embodiment.ik_config import FollowerConfig, ik_box
from genrob.embodiment.placement import PlacementError, place_base, placement_rng
from genrob.embodiment.visual import robot_drawing, update_mocap
from genrob.robots.ik import solve_nearby
from genrob.robots.robot import Robot

def _resolve_robot(robot: str | Robot) -> Robot:
    """A ``Robot``, a registered name or a robot spec file (``genrob.robots.spec``)."""
    from genrob.robots.spec import load_robot

    return load_robot(robot)


def _control_dt(env) -> float:
    dt = getattr(env.unwrapped, "dt", None) if hasattr(env, "unwrapped") else None
    if dt is None:
        fps = (getattr(env, "metadata", None) or {}).get("render_fps", 20)
        dt = 1.0 / float(fps)
    return float(dt)


class FollowerCore:
    """Batched follower state for N envs: robot configurations, infeasible-step counters, placement RNGs."""

    def __init__(self, robot: Robot, config: FollowerConfig, num_envs: int, dt: float):
        self.robot, self.cfg, self.n = robot, config, num_envs
        self.max_dev = ik_box(robot, config, dt)
        self.q = np.repeat(robot.home[None], num_envs, axis=0)
        self.infeasible = np.zeros(num_envs, dtype=int)
        self.rngs: list[np.random.Generator | None] = [None] * num_envs

    def seed(self, i: int, seed: int | None) -> None:
        self.rngs[i] = placement_rng(seed, self.rngs[i])

    def reset_env(self, i: int, tcp_pose: np.ndarray) -> bool:
        """Place robot ``i`` for a new episode; returns whether the start pose was reached."""
        self.q[i], reached = place_base(self.robot, tcp_pose, self.rngs[i], tol=self.cfg.tol,
                                        candidates=self.cfg.placement_candidates,
                                        fallback=self.cfg.unreachable_start != "raise")
        self.infeasible[i] = 0 if reached else 1
        return reached

    def start_at_robot(self, i: int, requested: np.ndarray) -> np.ndarray:
        """The TCP pose robot ``i`` actually has (the hand's new start, 'move_hand'); the start is then feasible."""
        pose = self.robot.fk(self.q[i][None])[0]
        shift = float(np.linalg.norm(pose[:3] - requested[:3]))
        if shift > self.cfg.max_start_shift:
            raise PlacementError(
                f"robot {self.robot.name!r} cannot get its TCP within {self.cfg.max_start_shift} m of the hand's "
                f"start pose {np.round(requested, 3).tolist()} (closest: {shift:.3f} m away)")
        self.infeasible[i] = 0
        return pose

    def follow(self, tcp_poses: np.ndarray, rows: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Solve IK nearby for ``rows`` (default all) toward ``tcp_poses`` (len(rows), 7); update q.

        All rows (every single-env step) take a path without fancy indexing: at one env the index bookkeeping
        around the IK would cost about as much as the IK itself."""
        hold = self.cfg.on_infeasible == "hold"
        if rows is None or len(rows) == self.n and np.array_equal(rows, np.arange(self.n)):
            res = solve_nearby(self.robot, self.q, tcp_poses, self.max_dev, self.cfg.tol, self.cfg.max_iters,
                               backend=self.cfg.backend)
            if hold:
                np.copyto(self.q, res.q, where=res.success[:, None])
            else:
                self.q[...] = res.q
            self.infeasible += ~res.success
        else:
            res = solve_nearby(self.robot, self.q[rows], tcp_poses, self.max_dev, self.cfg.tol, self.cfg.max_iters,
                               backend=self.cfg.backend)
            move = res.success if hold else np.ones(len(rows), dtype=bool)
            self.q[rows[move]] = res.q[move]
            self.infeasible[rows] += ~res.success
        return {"ik_feasible": res.success, "r_ik": self.r_ik(res.success), "ik_pos_err": res.pos_err,
                "ik_rot_err": res.rot_err, "ik_iterations": res.iterations}

    def r_ik(self, feasible) -> np.ndarray:
        return np.where(feasible, self.cfg.r_feasible, self.cfg.r_infeasible)

    def trajectory_feasible(self, rows) -> np.ndarray:
        return self.infeasible[rows] <= self.cfg.max_infeasible_steps


class RobotFollower(gym.Wrapper):
    """Wrap one hand env: the robot follows its TCP; reward and success become the robot's (see module doc)."""

    def __init__(self, env: gym.Env, robot: str | Robot, config: FollowerConfig | None = None,
                 visualize: bool = False):
        """``visualize``: the env was built with ``robot_mjcf(robot)`` in its world (``make_follower_env`` does
        that) and ``render()`` should draw the robot."""
        super().__init__(env)
        self.robot = _resolve_robot(robot)
        self.config = config or FollowerConfig()
        self.core = FollowerCore(self.robot, self.config, 1, _control_dt(env))
        self.visualize = visualize

    @property
    def robot_q(self) -> np.ndarray:
        return self.core.q[0].copy()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.core.seed(0, seed)
        reached = self.core.reset_env(0, _tcp(info))
        if not reached and self.config.unreachable_start == "move_hand":
            pose = self.core.start_at_robot(0, _tcp(info))
            obs, info = _movable(self.env.unwrapped).move_hand(pose)
            reached = True
        info = dict(info)
        traj = bool(self.core.trajectory_feasible([0])[0])
        task_success = bool(info.get("success", False))
        # The step-only keys too (zero at the start), so every info has the same keys (extra-observation columns).
        info.update(ik_pos_err=0.0, ik_rot_err=0.0, ik_iterations=0)
        info.update(ik_feasible=reached, r_ik=float(self.core.r_ik(reached)), robot_q=self.robot_q,
                    infeasible_steps=int(self.core.infeasible[0]), trajectory_feasible=traj,
                    task_success=task_success, success=task_success and traj)
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        out = self.core.follow(_tcp(info)[None])
        info = dict(info)
        task_success = bool(info.get("success", False))
        feasible_traj = bool(self.core.trajectory_feasible([0])[0])
        r_ik = float(out["r_ik"][0])
        info.update(
            ik_feasible=bool(out["ik_feasible"][0]), r_ik=r_ik, r_ms=float(reward),
            ik_pos_err=float(out["ik_pos_err"][0]), ik_rot_err=float(out["ik_rot_err"][0]),
            ik_iterations=int(out["ik_iterations"][0]), robot_q=self.robot_q,
            infeasible_steps=int(self.core.infeasible[0]), trajectory_feasible=feasible_traj,
            task_success=task_success, success=task_success and feasible_traj,
        )
        total = self.config.w_ms * float(reward) + self.config.w_ik * r_ik
        return obs, total, terminated, truncated, info

    def render(self):
        if self.visualize:
            update_mocap(self.env.unwrapped, self.robot, self.core.q[0])
        return self.env.render()


class VecRobotFollower(gym.vector.VectorWrapper):
    """Wrap a Gymnasium vector env of hand tasks; one batched IK call per step across all sub-envs.

    Supports the default autoreset mode (NEXT_STEP): a sub-env that ended is reset by the *next* ``step``; for it
    that step is a reset step (reward 0 from the vector env), where the follower places the base again and
    reports ``ik_feasible=True``, ``r_ik=0``.
    """

    def __init__(self, env: gym.vector.VectorEnv, robot: str | Robot, config: FollowerConfig | None = None):
        super().__init__(env)
        mode = env.metadata.get("autoreset_mode", gym.vector.AutoresetMode.NEXT_STEP)
        if str(getattr(mode, "value", mode)).lower() not in ("nextstep", "next_step"):
            raise ValueError(f"VecRobotFollower supports autoreset_mode NEXT_STEP only, got {mode!r}")
        self.robot = _resolve_robot(robot)
        self.config = config or FollowerConfig()
        dt = float(env.get_attr("dt")[0]) if _has_attr(env, "dt") else 1.0 / 20.0
        self.core = FollowerCore(self.robot, self.config, env.num_envs, dt)
        self._ended = np.zeros(env.num_envs, dtype=bool)

    def reset(self, *, seed=None, options=None):
        obs, infos = self.env.reset(seed=seed, options=options)
        seeds = _per_env_seeds(seed, self.num_envs)
        tcp = np.asarray(infos["tcp_pose"], dtype=float)
        reached = np.ones(self.num_envs, dtype=bool)
        infos = dict(infos)
        for i in range(self.num_envs):
            self.core.seed(i, seeds[i])
            reached[i] = self.core.reset_env(i, tcp[i])
            if not reached[i] and self.config.unreachable_start == "move_hand":
                reached[i] = self._move_hand(i, tcp[i], obs, infos)
        self._ended[:] = False
        task_success = np.asarray(infos.get("success", np.zeros(self.num_envs, bool)), dtype=bool)
        traj = self.core.trajectory_feasible(np.arange(self.num_envs))
        n = self.num_envs
        infos.update(ik_pos_err=np.zeros(n), ik_rot_err=np.zeros(n), ik_iterations=np.zeros(n, dtype=int))
        infos.update(ik_feasible=reached, r_ik=self.core.r_ik(reached), robot_q=self.core.q.copy(),
                     infeasible_steps=self.core.infeasible.copy(), trajectory_feasible=traj,
                     task_success=task_success, success=task_success & traj)
        return obs, infos

    def _move_hand(self, i: int, requested: np.ndarray, obs: np.ndarray, infos: dict) -> bool:
        """Start env ``i``'s hand where robot ``i`` can reach, patching its row of ``obs`` and ``infos``."""
        pose = self.core.start_at_robot(i, requested)
        obs_i, info_i = _movable(_sub_env(self.env, i)).move_hand(pose)
        obs[i] = obs_i
        for key in ("tcp_pose", "handle_distance", "stage", "is_close", "angle_err"):
            if key in infos and key in info_i:
                infos[key] = np.array(infos[key], copy=True)
                infos[key][i] = info_i[key]
        return True

    def step(self, actions):
        obs, rewards, terminated, truncated, infos = self.env.step(actions)
        n = self.num_envs
        tcp = np.asarray(infos["tcp_pose"], dtype=float)
        restarted = np.flatnonzero(self._ended)
        infos = dict(infos)
        for i in restarted:
            self.core.seed(i, None)  # continues this env's placement stream: deterministic given reset(seed)
            if not self.core.reset_env(i, tcp[i]) and self.config.unreachable_start == "move_hand":
                self._move_hand(i, tcp[i], obs, infos)
        live = np.flatnonzero(~self._ended)
        feasible, r_ik = np.ones(n, bool), np.zeros(n)
        pos_err, rot_err, iters = np.zeros(n), np.zeros(n), np.zeros(n, dtype=int)
        if live.size:
            out = self.core.follow(tcp[live], live)
            feasible[live], r_ik[live] = out["ik_feasible"], out["r_ik"]
            pos_err[live], rot_err[live], iters[live] = out["ik_pos_err"], out["ik_rot_err"], out["ik_iterations"]
        rewards = np.asarray(rewards, dtype=float)
        task_success = np.asarray(infos.get("success", np.zeros(n, bool)), dtype=bool)
        traj = self.core.trajectory_feasible(np.arange(n))
        infos.update(ik_feasible=feasible, r_ik=r_ik, r_ms=rewards.copy(), ik_pos_err=pos_err, ik_rot_err=rot_err,
                     ik_iterations=iters, robot_q=self.core.q.copy(), infeasible_steps=self.core.infeasible.copy(),
                     trajectory_feasible=traj, task_success=task_success, success=task_success & traj)
        total = np.where(self._ended, rewards, self.config.w_ms * rewards + self.config.w_ik * r_ik)
        self._ended = np.logical_or(terminated, truncated)
        return obs, total, terminated, truncated, infos


def _sub_env(env: gym.vector.VectorEnv, i: int):
    envs = getattr(env, "envs", None)
    if envs is None:
        raise RuntimeError("unreachable_start='move_hand' needs a sync vector env (it moves sub-env hands directly); "
                           "use vectorization_mode='sync' or unreachable_start='nearest'")
    return envs[i].unwrapped


def _movable(env):
    if not hasattr(env, "move_hand"):
        raise TypeError(f"{type(env).__name__} has no move_hand(tcp_pose), which unreachable_start='move_hand' "
                        "needs; use unreachable_start='raise' or 'nearest' with this task")
    return env


def _tcp(info: dict) -> np.ndarray:
    if "tcp_pose" not in info:
        raise KeyError("the hand env's info has no 'tcp_pose' (docs/architecture.md: hand-task contract)")
    return np.asarray(info["tcp_pose"], dtype=float)


def _has_attr(env, name: str) -> bool:
    try:
        env.get_attr(name)
        return True
    except AttributeError:
        return False


def _per_env_seeds(seed, n: int) -> list[int | None]:
    if seed is None:
        return [None] * n
    if isinstance(seed, (int, np.integer)):
        return [int(seed) + i for i in range(n)]  # Gymnasium's own convention for vector env seeds
    return list(seed)


def make_follower_env(task: str, robot: str | Robot, config: FollowerConfig | None = None, visualize: bool = False,
                      **env_kwargs) -> RobotFollower:
    """``gym.make(task)`` (a Gymnasium id) wrapped in a follower; ``visualize=True`` also draws the robot in
    rendered frames."""
    robot = _resolve_robot(robot)
    if visualize:
        bodies, assets = robot_drawing(robot)
        env_kwargs["extra_worldbody_xml"] = env_kwargs.get("extra_worldbody_xml", "") + bodies
        env_kwargs["extra_asset_xml"] = env_kwargs.get("extra_asset_xml", "") + assets
    return RobotFollower(gym.make(task, **env_kwargs), robot, config, visualize=visualize)


def make_follower_vec_env(task: str, robot: str | Robot, num_envs: int, config: FollowerConfig | None = None,
                          **env_kwargs) -> VecRobotFollower:
    """``gym.make_vec(task, num_envs)`` (a Gymnasium id; sync) wrapped in a batched follower."""
    envs = gym.make_vec(task, num_envs=num_envs, vectorization_mode="sync", **env_kwargs)
    return VecRobotFollower(envs, robot, config)
