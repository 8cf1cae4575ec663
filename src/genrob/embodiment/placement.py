"""Base placement at reset: put the robot where the hand's start pose is reachable.

The hand starts in front of a cabinet with its TCP z axis (the approach direction) pointing at it, so the robot
should stand *behind* the hand. Candidates are drawn from the caller's generator (deterministic per seed):
base position at 0.2-0.9 m behind the TCP within +-60 degrees of the reversed approach direction, any yaw, the
robot's home posture for the arm. One batched IK call then moves every candidate onto the pose, the base
confined to +-0.1 m around its candidate so it cannot walk into the cabinet, yaw and arm free within their
limits. Among the feasible candidates the one farthest from its joint limits wins (room to follow the hand).
"""

from __future__ import annotations

import numpy as np

from genrob.robots.ik import solve_nearby
from genrob.robots.robot import Robot
from genrob.geometry import quat_to_matrix

#: Mixed into reset seeds so placement randomness is independent of the hand env's own stream.
PLACEMENT_SALT = 0x6E6E


class PlacementError(RuntimeError):
    """No base placement lets the robot reach the hand's start pose."""


def placement_rng(seed: int | None, current: np.random.Generator | None) -> np.random.Generator:
    """The placement generator after ``reset(seed=seed)``: a fresh one from (seed, :data:`PLACEMENT_SALT`) when a
    seed is given, else ``current`` continued (an unseeded one when there is none yet)."""
    if seed is not None:
        return np.random.default_rng([int(seed), PLACEMENT_SALT])
    return current if current is not None else np.random.default_rng()


def limit_margin(robot: Robot, q: np.ndarray) -> np.ndarray:
    """(B,) smallest distance to a joint limit over the bounded joints, as a fraction of each joint's range."""
    bounded = np.isfinite(robot.lower) & np.isfinite(robot.upper) & (robot.upper > robot.lower)
    if not bounded.any():
        return np.ones(len(q))
    span = (robot.upper - robot.lower)[bounded]
    return np.min(np.minimum(q[:, bounded] - robot.lower[bounded], robot.upper[bounded] - q[:, bounded]) / span, 1)


def place_base(
    robot: Robot, tcp_pose: np.ndarray, rng: np.random.Generator, *, candidates: int = 64, tol=1e-3,
    max_iters: int = 150, distance=(0.2, 0.9), spread_deg: float = 60.0, base_slack: float = 0.1,
    fallback: bool = False,
) -> tuple[np.ndarray, bool]:
    """(q (dof,), reached): a configuration whose TCP is at ``tcp_pose`` (7,), base behind the hand.

    When no candidate reaches the pose: raises PlacementError, or with ``fallback=True`` returns the candidate
    closest to it and ``reached=False`` (the follower then counts the episode's start as infeasible).
    """
    tcp_pose = np.asarray(tcp_pose, dtype=float)
    if robot.base == "fixed":
        res = solve_nearby(robot, robot.home, tcp_pose, np.inf, tol, max_iters * 2, restarts=candidates // 8,
                           seed=int(rng.integers(2**31)))
        if not res.success[0] and fallback:
            return res.q[0], False
        if not res.success[0]:
            raise PlacementError(f"robot {robot.name!r} has a fixed base and cannot reach the hand's start pose "
                                 f"{np.round(tcp_pose, 3).tolist()} (error {res.pos_err[0]:.3f} m)")
        return res.q[0], True
    approach = quat_to_matrix(tcp_pose[3:7])[:, 2]
    back = -approach[:2]
    if np.linalg.norm(back) < 1e-6:  # hand pointing straight up or down: any side will do
        back = np.array([1.0, 0.0])
    back /= np.linalg.norm(back)
    angle = np.arctan2(back[1], back[0]) + np.deg2rad(rng.uniform(-spread_deg, spread_deg, candidates))
    dist = rng.uniform(*distance, candidates)
    q0 = np.repeat(robot.home[None], candidates, axis=0)
    q0[:, 0] = tcp_pose[0] + dist * np.cos(angle)
    q0[:, 1] = tcp_pose[1] + dist * np.sin(angle)
    yaw_i = robot.n_base - 1
    q0[:, yaw_i] = rng.uniform(-np.pi, np.pi, candidates)
    dev = np.full(robot.dof, np.inf)
    dev[:2] = base_slack
    res = solve_nearby(robot, q0, tcp_pose[None], dev, tol, max_iters)
    if not res.success.any() and fallback:
        return res.q[int(np.argmin(res.pos_err + res.rot_err))], False
    if not res.success.any():
        raise PlacementError(
            f"no base placement for robot {robot.name!r} reaches the hand's start pose "
            f"{np.round(tcp_pose, 3).tolist()} ({candidates} candidates {distance[0]}-{distance[1]} m behind the "
            f"hand; best position error {res.pos_err.min():.3f} m). The pose may be out of the robot's reach "
            f"(e.g. too high or too low)."
        )
    ok = np.flatnonzero(res.success)
    best = ok[np.argmax(limit_margin(robot, res.q[ok]))]
    return res.q[best], True
