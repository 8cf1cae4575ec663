"""Joint-level control of a task's agent: read its joints, drive them to targets for one control period.

Deployment runs the policy outside the task and sends joint targets back; an embodiment offers that by
implementing :class:`genrob.embodiment.base.JointControl` (the physically simulated robot does). These functions
take a task env (or a wrapper of one) and check the protocol, so a task carries no embodiment-specific method.
"""

from __future__ import annotations

import numpy as np

from genrob.embodiment.base import JointControl
from genrob.hand_model import FINGER_MAX


def joint_control(env, what: str = "joint-level control") -> JointControl:
    """The agent of task env ``env`` (``env.unwrapped``), checked to implement :class:`JointControl`."""
    agent = getattr(env.unwrapped, "embodiment", None)
    if not isinstance(agent, JointControl):
        name = getattr(agent, "name", type(agent).__name__)
        raise TypeError(f"{what} needs embodiment='physical' or another embodiment with joint-level control "
                        f"(genrob.embodiment.base.JointControl); this env's embodiment is {name!r}")
    return agent


def robot_joint_positions(env) -> np.ndarray:
    """The agent's measured joint positions (robot's IK order, ``robot.joint_names``; m or rad)."""
    return joint_control(env, "robot_joint_positions()").joint_positions(env.unwrapped.scene)


def step_joint_targets(env, q_target, finger_target):
    """One control period driving the agent's joints to ``q_target`` (robot's IK order; each joint moves at most
    its velocity limit x the period toward it) and its fingers to ``finger_target`` (2 openings, m); returns
    ``(obs, reward, terminated, truncated, info)`` with the task's reward and success, as ``env.step`` does."""
    agent = joint_control(env, "step_joint_targets()")
    task = env.unwrapped
    if task.scene is None:
        raise RuntimeError("call reset() before step_joint_targets()")
    q = np.asarray(q_target, dtype=float)
    f = np.asarray(finger_target, dtype=float)
    robot = agent.robot
    if q.shape != (robot.dof,) or not np.isfinite(q).all():
        raise ValueError(f"q_target must be {robot.dof} finite joint positions "
                         f"({', '.join(robot.joint_names)}), got {q.tolist()}")
    if f.shape != (2,) or not np.isfinite(f).all():
        raise ValueError(f"finger_target must be 2 finite openings in [0, {FINGER_MAX}] m, got {f.tolist()}")
    return task.step_with(agent.drive_joint_targets, q, f)
