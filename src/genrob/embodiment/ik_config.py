"""How a robot turns hand poses into joint motion: the IK settings, reward weights and start rules that the
kinematic follower (:mod:`genrob.embodiment.follower`) and the physically simulated robot
(:mod:`genrob.embodiment.physical`) share, and the per-step IK box (:func:`ik_box`) both derive from them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from genrob.robots.robot import Robot

#: The box a joint without a velocity limit gets under ``max_dev='velocity'`` (m or rad per control step).
UNLIMITED_JOINT_BOX = 0.1


@dataclass
class FollowerConfig:
    """How the robot follows the hand. Defaults: strict success as in the paper, box from velocity limits."""

    w_ms: float = 1.0
    """weight of the hand task's reward R_ms (eq. 9)"""
    w_ik: float = 1.0
    """weight of the feasibility reward R_ik (eq. 9)"""
    r_feasible: float = 1.0
    """R_ik of a feasible step (the paper's eq. 8: +1)"""
    r_infeasible: float = -1.0
    """R_ik of an infeasible step (the paper's eq. 8: -1). (0, -2) keeps the paper's spread between the two but
    adds nothing to feasible steps, so a base critic's values stay right for feasible behaviour and finishing
    the task early is never worth less than hovering feasibly (with +1, w_ms R_ms + w_ik can turn positive)"""
    max_dev: float | str = "velocity"
    """per-joint deviation box per step: a number (the paper's k_maxdev, same for every joint) or 'velocity'
    (each joint's velocity limit x the control period; joints without a limit get 0.1)"""
    tol: float | tuple[float, float] = 1e-3
    """IK tolerance k_errtol: position (m) = rotation (rad), or (pos_tol, rot_tol)"""
    max_iters: int = 100
    """IK iteration budget k_maxiter"""
    backend: str = "auto"
    """IK backend: 'auto' or 'numba' (the compiled DLS, the default) or 'klampt' (reference; the test extra)"""
    on_infeasible: str = "best"
    """what the robot does when IK fails: 'best' (move to the best-effort solution, inside limits and box) or
    'hold' (stay where it is)"""
    max_infeasible_steps: int = 0
    """infeasible steps an episode may have and still count as robot success (0 = strict, as in the paper)"""
    placement_candidates: int = 64
    """base placements tried at reset"""
    unreachable_start: str = "move_hand"
    """when no base placement reaches the hand's sampled start pose: 'move_hand' (place the robot as close as it
    gets and start the hand at the robot's actual TCP pose, as a real deployment would; PlacementError if that
    is more than ``max_start_shift`` away), 'raise' (PlacementError) or 'nearest' (keep the hand's pose, count the
    start as an infeasible step, so strict robot success is impossible)"""
    max_start_shift: float = 0.35
    """'move_hand' only: farthest (m) the hand's start may be moved to where the robot can reach"""

    def __post_init__(self):
        if self.on_infeasible not in ("best", "hold"):
            raise ValueError(f"on_infeasible must be 'best' or 'hold', got {self.on_infeasible!r}")
        if isinstance(self.max_dev, str) and self.max_dev != "velocity":
            raise ValueError(f"max_dev must be a number or 'velocity', got {self.max_dev!r}")
        if self.unreachable_start not in ("move_hand", "raise", "nearest"):
            raise ValueError(f"unreachable_start must be 'move_hand', 'raise' or 'nearest', "
                             f"got {self.unreachable_start!r}")
        if self.max_infeasible_steps < 0:
            raise ValueError("max_infeasible_steps must be >= 0")


def ik_box(robot: Robot, config: FollowerConfig, dt: float) -> np.ndarray:
    """(dof,) the IK's per-joint deviation box for one control period ``dt`` (s): each joint's velocity limit x
    ``dt`` under ``max_dev='velocity'`` (:data:`UNLIMITED_JOINT_BOX` where a joint has none), else ``max_dev``
    for every joint."""
    if config.max_dev == "velocity":
        return np.where(np.isfinite(robot.velocity), robot.velocity * dt, UNLIMITED_JOINT_BOX)
    return np.full(robot.dof, float(config.max_dev))
