"""The free (disembodied) hand: 3 slides + 3 hinges + 2 fingers, each a stiff position servo (paper §III-B).

The action's first six numbers are virtual-joint velocity commands: each moves its servo's target by v·dt per
control step, within a band around the joint (anti-windup: a blocked hand builds up no force) and the joint's
range; the last two are finger position targets in [0, FINGER_MAX]. Both rules are the hand model's
(:mod:`genrob.hand_model`). This is the embodiment every skill is learned with; the observation's ``s_ee`` is its
joint state.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from genrob.embodiment.hand_mjcf import hand_mjcf
from genrob.hand_model import (  # noqa: F401  (re-exported: the hand's names predate the hand model)
    ACT_DIM,
    FINGER_JOINTS,
    HAND_JOINTS,
    HAND_MOUNT,
    MAX_VEL,
    TARGET_BAND,
    finger_targets,
    hand_base,
    hand_rotation,
    servo_targets,
)
from genrob.scenes.mjcf import AgentMjcf
from genrob.sim.scene import subtree_geoms


@dataclass
class HandIds:
    """Addresses of the hand's joints, actuators and sites in one compiled model."""

    qpos: np.ndarray  # (8,) qpos addresses of the 6 virtual + 2 finger joints
    qvel: np.ndarray  # (8,) dof addresses
    ctrl: np.ndarray  # (8,) actuator ids
    jnt_range: np.ndarray  # (8, 2)
    tcp_site: int
    left_tip: int
    right_tip: int
    grip_mid: int
    hand_body: int
    geoms: np.ndarray  # geom ids belonging to the hand
    # The same addresses as slices (the hand is built first, so they are contiguous): indexing with a slice
    # returns a view and costs a fraction of fancy indexing in the per-step hot path.
    qpos_s: slice
    qvel_s: slice
    ctrl_s: slice


def hand_ids(model) -> HandIds:
    """The free hand's ids in a compiled ``mujoco.MjModel`` (its :meth:`FreeHand.bind`)."""
    names = HAND_JOINTS + FINGER_JOINTS
    jids = [model.joint(n).id for n in names]
    hand_root = model.body("hand_root").id
    qpos = np.array([model.jnt_qposadr[j] for j in jids])
    qvel = np.array([model.jnt_dofadr[j] for j in jids])
    ctrl = np.array([model.actuator(f"act_{n}").id for n in names])
    for name, idx in (("qpos", qpos), ("qvel", qvel), ("ctrl", ctrl)):
        if not np.array_equal(idx, np.arange(idx[0], idx[0] + 8)):
            raise ValueError(f"hand {name} addresses are not contiguous: {idx.tolist()}")
    return HandIds(
        qpos=qpos,
        qvel=qvel,
        ctrl=ctrl,
        jnt_range=np.array([model.jnt_range[j] for j in jids]),
        tcp_site=model.site("tcp").id,
        left_tip=model.site("left_tip").id,
        right_tip=model.site("right_tip").id,
        grip_mid=model.site("grip_mid").id,
        hand_body=model.body("hand").id,
        geoms=subtree_geoms(model, hand_root),
        qpos_s=slice(int(qpos[0]), int(qpos[0]) + 8),
        qvel_s=slice(int(qvel[0]), int(qvel[0]) + 8),
        ctrl_s=slice(int(ctrl[0]), int(ctrl[0]) + 8),
    )


class FreeHand:
    """The disembodied hand as an :class:`genrob.embodiment.base.Embodiment`."""

    name = "kinematic"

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
        ctrl[:6] = servo_targets(ctrl[:6], action, self._vel_step, q, self._range_lo, self._range_hi)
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
