"""The free (disembodied) hand: 3 slides + 3 hinges + 2 fingers, each a stiff position servo (paper §III-B).

The action's first six numbers are virtual-joint velocity commands: each moves its servo's target by v·dt per
control step, within a band around the joint (anti-windup: a blocked hand builds up no force) and the joint's
range; the last two are finger position targets in [0, FINGER_MAX]. This is the embodiment every skill is
learned with; the observation's ``s_ee`` is its joint state.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from genrob.geometry import rot_x, rot_y, rot_z
from genrob.scenes.mjcf import FINGER_MAX, TCP_OFFSET, AgentMjcf, hand_mjcf
from genrob.sim.scene import hand_ids

ACT_DIM = 8
#: Velocity scale of the 6 virtual joints at |action| = 1: m/s for the slides, rad/s for the hinges.
MAX_VEL = np.array([0.4, 0.4, 0.4, 1.2, 1.2, 1.2])
#: How far a servo target may lead its joint (m, rad): bounds the force a blocked hand builds up.
TARGET_BAND = np.array([0.05, 0.05, 0.05, 0.3, 0.3, 0.3])
#: Hand frame at zero hinge angles (columns: hand x, y, z in world): approach along -x, fingers along +z.
HAND_MOUNT = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def hand_rotation(angles: np.ndarray) -> np.ndarray:
    """World rotation of the hand for hinge angles (rx, ry, rz): the hinges act in series x, y, z."""
    return rot_x(angles[0]) @ rot_y(angles[1]) @ rot_z(angles[2]) @ HAND_MOUNT


def hand_base(tcp: np.ndarray, r_hand: np.ndarray) -> np.ndarray:
    """Position of the hand's base frame (the virtual slides' point) for a TCP position and hand rotation."""
    return tcp - r_hand @ np.array([0.0, 0.0, TCP_OFFSET])


def finger_targets(action: np.ndarray) -> np.ndarray:
    """The action's two finger numbers in [-1, 1] as opening targets in [0, FINGER_MAX] m."""
    return (action[6:] + 1.0) * (0.5 * FINGER_MAX)


class FreeHand:
    """The disembodied hand as an :class:`genrob.embodiment.base.Embodiment`."""

    name = "hand"

    def __init__(self) -> None:
        self._vel_step = MAX_VEL * 0.05
        self.n_substeps = 25

    def mjcf(self) -> AgentMjcf:
        return hand_mjcf()

    def bind(self, model):
        return hand_ids(model)

    def configure(self, dt: float, n_substeps: int) -> None:
        self._vel_step = MAX_VEL * dt
        self.n_substeps = int(n_substeps)

    def seed(self, seed: int | None) -> None:
        """The hand has no randomness of its own (its start is the task's)."""

    def place(self, scene, tcp: np.ndarray, angles: np.ndarray, fingers: np.ndarray) -> None:
        h = scene.agent
        self._range_lo, self._range_hi = h.jnt_range[:6, 0].copy(), h.jnt_range[:6, 1].copy()
        base = hand_base(tcp, hand_rotation(angles))
        scene.data.qpos[h.qpos] = np.concatenate([base, angles, fingers])
        scene.data.ctrl[h.ctrl] = scene.data.qpos[h.qpos]

    def act(self, scene, action: np.ndarray) -> dict[str, Any] | None:
        h = scene.agent
        q = scene.qpos[h.qpos_s][:6]
        ctrl = scene.ctrl[h.ctrl_s]  # a view: writes go to the model's controls
        # Move the servo targets by v * dt, within a band around the joints and within the joint ranges.
        target = ctrl[:6] + action[:6] * self._vel_step
        target = np.minimum(np.maximum(target, q - TARGET_BAND), q + TARGET_BAND)
        ctrl[:6] = np.minimum(np.maximum(target, self._range_lo), self._range_hi)
        ctrl[6:] = finger_targets(action)
        scene.step(self.n_substeps)
        return None

    def ee_state(self, scene) -> tuple[np.ndarray, np.ndarray]:
        h = scene.agent
        return scene.qpos[h.qpos_s], scene.qvel[h.qvel_s]

    def shape_reward(self, reward: float, info: dict[str, Any]) -> float:
        return reward

    def start_info(self) -> dict[str, Any] | None:
        return None
