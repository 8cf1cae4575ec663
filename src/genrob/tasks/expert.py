"""A scripted expert for the cabinet tasks: reach in front of the handle, approach, grasp, pull.

It reads privileged state (the handle frame) from the env and turns a desired TCP pose into virtual-joint
velocity commands with a proportional law. It exists to prove that physics, reward and success fit together
(the task is solvable, and reward rises through the stages), and to make videos and smoke tests.
"""

from __future__ import annotations

import numpy as np

from genrob.geometry import euler_xyz_from_mat
from genrob.hand_model import TCP_OFFSET
from genrob.tasks.drawer import HAND_MOUNT, MAX_VEL, OpenDrawerEnv

PRE_GRASP = 0.09  # m in front of the handle before the straight approach
PULL_SPEED = 0.6  # fraction of the max slide speed while pulling


class DrawerExpert:
    """Stateful per-episode policy; call :meth:`reset` at every episode start (or it resets itself).

    A task's expert overrides :meth:`_grasp_rotation`, :meth:`_on_grasped` and :meth:`_move`, the phases after the
    grasp closes (the first is :attr:`GRASPED_PHASE`)."""

    #: The phase that follows ``close``.
    GRASPED_PHASE = "pull"

    def __init__(self, gain: float = 0.6):
        self.gain = gain
        self.reset()

    def reset(self) -> None:
        self.phase = "align"
        self.timer = 0
        self.grasp_rot: np.ndarray | None = None
        self.grasp_pos: np.ndarray | None = None

    def _joint_targets(self, env: OpenDrawerEnv, tcp_pos: np.ndarray, rot: np.ndarray) -> np.ndarray:
        q = env.ee_qpos()[:6]
        angles = euler_xyz_from_mat(rot @ HAND_MOUNT.T)
        angles = q[3:] + (angles - q[3:] + np.pi) % (2 * np.pi) - np.pi  # nearest equivalent angle
        base = tcp_pos - rot @ np.array([0.0, 0.0, TCP_OFFSET])
        return np.concatenate([base, angles])

    def _servo(self, env: OpenDrawerEnv, q_des: np.ndarray) -> np.ndarray:
        q = env.ee_qpos()[:6]
        return np.clip(self.gain * (q_des - q) / (MAX_VEL * env.dt), -1.0, 1.0)

    def _grasp_rotation(self, env: OpenDrawerEnv, hrot: np.ndarray, tcp_rot: np.ndarray) -> np.ndarray:
        """The grasp rotation to servo to: the one nearest the TCP's at the first step, kept for the episode (a
        drawer does not turn)."""
        if self.grasp_rot is None:
            options = env.grasp_rotations(hrot)
            self.grasp_rot = max(options, key=lambda g: np.sum(g * tcp_rot))
        return self.grasp_rot

    def _on_grasped(self, tcp: np.ndarray, hpos: np.ndarray, hrot: np.ndarray) -> None:
        self.grasp_pos = tcp - hpos  # keep the offset the grasp ended up with

    def _move(self, env: OpenDrawerEnv, hpos: np.ndarray, hrot: np.ndarray,
              g_rot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(TCP goal, hand rotation) once grasped: pull along the drawer's axis."""
        return hpos + self.grasp_pos + hrot[:, 0] * PULL_SPEED * MAX_VEL[0] * env.dt / self.gain, g_rot

    def act(self, env: OpenDrawerEnv) -> np.ndarray:
        """The action for this step: align in front of the handle, approach, close the fingers, then the task's
        own motion (:meth:`_move`) with the fingers closed."""
        env = env.unwrapped
        if env._t == 0 and self.phase != "align":
            self.reset()
        hpos, hrot = env.handle_frame()
        d = env.scene.data
        tcp = d.site_xpos[env.scene.agent.tcp_site]
        tcp_rot = d.site_xmat[env.scene.agent.tcp_site].reshape(3, 3)
        g_rot = self._grasp_rotation(env, hrot, tcp_rot)
        fingers = 1.0
        self.timer += 1
        if self.phase == "align":
            goal = hpos + PRE_GRASP * hrot[:, 0]
            if np.linalg.norm(goal - tcp) < 0.015 and np.sum(g_rot * tcp_rot) > 2.9:
                self.phase, self.timer = "approach", 0
        if self.phase == "approach":
            goal = hpos.copy()
            if np.linalg.norm(goal - tcp) < 0.006 or self.timer > 40:
                self.phase, self.timer = "close", 0
        if self.phase == "close":
            goal, fingers = hpos.copy(), -1.0
            if self.timer >= 6:
                self.phase, self.timer = self.GRASPED_PHASE, 0
                self._on_grasped(tcp, hpos, hrot)
        if self.phase not in ("align", "approach", "close"):
            fingers = -1.0
            goal, g_rot = self._move(env, hpos, hrot, g_rot)
        a6 = self._servo(env, self._joint_targets(env, goal, g_rot))
        return np.concatenate([a6, [fingers, fingers]]).astype(np.float32)
