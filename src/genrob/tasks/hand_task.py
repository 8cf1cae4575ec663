"""What every hand task shares: the floating hand's action space, servo law, start placement, TCP pose, mocap
bodies for videos and rendering.

``genrob/OpenDrawer-v0``, ``genrob/OpenDoor-v0`` and ``genrob/PushChair-v0`` all move the same disembodied hand
with the same 8-float action, so a policy (or the follower that turns the hand's TCP into robot IK targets) can
move between them. A subclass builds its scene, places the object and the hand in ``reset`` and implements
:meth:`HandTaskEnv.evaluate` (the info dict), :meth:`HandTaskEnv._reward` and :meth:`HandTaskEnv._observation`.

The scene object a subclass stores in ``self.scene`` must expose what :func:`genrob.sim.scene.hand_ids` and
``CabinetScene`` provide: ``model``, ``data``, ``hand`` (:class:`genrob.sim.scene.HandIds`), the cached MjData views
``qpos``, ``qvel``, ``ctrl``, ``site_xpos``, ``site_xmat``, and ``step``, ``forward``, ``reset``, ``site_quat``,
``mocap_id``.

``self.cabinet_id`` holds the id of the current object (a cabinet, a door cabinet or a chair): the name is the
drawer task's, kept so the shared renderer (it caches one renderer per object) and ``genrob.rollout`` treat every
hand task alike.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from genrob.geometry import euler_xyz_from_mat, quat_to_mat, rot_x, rot_y, rot_z
from genrob.scenes.mjcf import FINGER_MAX, TCP_OFFSET

ACT_DIM = 8
#: Velocity scale of the 6 virtual joints at |action| = 1: m/s for the slides, rad/s for the hinges.
MAX_VEL = np.array([0.4, 0.4, 0.4, 1.2, 1.2, 1.2])
#: How far a servo target may lead its joint (m, rad): bounds the force a blocked hand builds up.
TARGET_BAND = np.array([0.05, 0.05, 0.05, 0.3, 0.3, 0.3])
REWARD_MODES = ("dense", "normalized_dense", "sparse")
#: Hand frame at zero hinge angles (columns: hand x, y, z in world): approach along -x, fingers along +z.
HAND_MOUNT = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def hand_rotation(angles: np.ndarray) -> np.ndarray:
    """World rotation of the hand for hinge angles (rx, ry, rz): the hinges act in series x, y, z."""
    return rot_x(angles[0]) @ rot_y(angles[1]) @ rot_z(angles[2]) @ HAND_MOUNT


class HandTaskEnv(gym.Env):
    """Base class of the hand tasks: spaces, action check, servo step, TCP pose, mocap and rendering."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}
    #: Observation length of the subclass (set by each task).
    OBS_DIM: int = 0

    def __init__(
        self,
        physics_hz: float = 500.0,
        control_hz: float = 20.0,
        max_episode_steps: int = 200,
        reward_mode: str = "dense",
        terminate_on_success: bool = True,
        randomize: bool = True,
        clip_actions: bool = False,
        render_mode: str | None = None,
        width: int = 320,
        height: int = 240,
        camera: str = "front",
        extra_worldbody_xml: str = "",
    ):
        """Options every hand task shares (subclasses take them as keyword arguments):

        Args:
            physics_hz, control_hz: simulation and control rates; physics must be a multiple of control.
            max_episode_steps: episode limit (truncation).
            reward_mode: 'dense' (the task's staged reward), 'normalized_dense' (mapped to [0, 1]) or 'sparse'.
            terminate_on_success: end the episode at success (episode length = steps to success).
            randomize: randomise object pose, hand start and joint friction/damping per episode.
            clip_actions: clip actions outside [-1, 1] instead of rejecting them.
            render_mode: None or 'rgb_array'; width, height, camera: the rendered view.
            extra_worldbody_xml: MJCF fragments added to the world (visual-only bodies for videos).
        """
        if reward_mode not in REWARD_MODES:
            raise ValueError(f"unknown reward_mode {reward_mode!r}; expected one of {REWARD_MODES}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"unknown render_mode {render_mode!r}; only 'rgb_array' is supported")
        ratio = physics_hz / control_hz
        if control_hz <= 0 or abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise ValueError(f"physics_hz={physics_hz} must be a positive multiple of control_hz={control_hz}")
        if max_episode_steps < 1:
            raise ValueError(f"max_episode_steps={max_episode_steps} must be >= 1")
        self.physics_hz, self.control_hz = float(physics_hz), float(control_hz)
        self.n_substeps = int(round(ratio))
        self.dt = 1.0 / control_hz
        self.max_episode_steps = int(max_episode_steps)
        self.reward_mode = reward_mode
        self.terminate_on_success = terminate_on_success
        self.randomize = randomize
        self.clip_actions = clip_actions
        self.render_mode = render_mode
        self.width, self.height, self.camera = width, height, camera
        self._extra_xml = extra_worldbody_xml
        self._renderers: dict[str, Any] = {}
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.OBS_DIM,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (ACT_DIM,), np.float32)
        self.scene = None
        self.cabinet_id: str | None = None
        self._t = 0

    @staticmethod
    def _select_specs(specs, ids, get, what: str) -> dict:
        """The task's objects by id: explicit specs (keyed ``seed-N``) or the named ids; an error if none."""
        selected = {f"seed-{s.seed}": s for s in specs} if specs is not None else {i: get(i) for i in ids}
        if not selected:
            raise ValueError(f"no {what} selected")
        return selected

    # ---- episode start ----------------------------------------------------------------------------------
    def _bind_hand(self, sc) -> None:
        """Cache what :meth:`step` needs of a freshly selected scene (velocity step, joint ranges)."""
        self._vel_step = MAX_VEL * self.dt
        self._range_lo, self._range_hi = sc.hand.jnt_range[:6, 0].copy(), sc.hand.jnt_range[:6, 1].copy()

    @staticmethod
    def _place_hand(sc, tcp: np.ndarray, angles: np.ndarray, fingers: np.ndarray) -> None:
        """Put the hand's TCP at ``tcp`` with hinge ``angles`` and finger openings, servo targets on the spot."""
        r_hand = hand_rotation(angles)
        base = tcp - r_hand @ np.array([0.0, 0.0, TCP_OFFSET])
        h = sc.hand
        sc.data.qpos[h.qpos] = np.concatenate([base, angles, fingers])
        sc.data.ctrl[h.ctrl] = sc.data.qpos[h.qpos]

    # ---- stepping ---------------------------------------------------------------------------------------
    def step(self, action):
        if self.scene is None:
            raise RuntimeError("call reset() before step()")
        a = self._check_action(action)
        sc = self.scene
        h = sc.hand
        q = sc.qpos[h.qpos_s][:6]
        ctrl = sc.ctrl[h.ctrl_s]  # a view: writes go to the model's controls
        # Move the servo targets by v * dt, within a band around the joints and within the joint ranges.
        target = ctrl[:6] + a[:6] * self._vel_step
        target = np.minimum(np.maximum(target, q - TARGET_BAND), q + TARGET_BAND)
        ctrl[:6] = np.minimum(np.maximum(target, self._range_lo), self._range_hi)
        ctrl[6:] = (a[6:] + 1.0) * (0.5 * FINGER_MAX)
        sc.step(self.n_substeps)
        if not math.isfinite(sc.qpos[h.qpos_s].sum()):
            raise FloatingPointError(f"simulation diverged on {self.cabinet_id} at step {self._t}")
        self._t += 1
        info = self.evaluate()
        reward = self._reward(info)
        terminated = bool(info["success"]) and self.terminate_on_success
        truncated = self._t >= self.max_episode_steps
        return self._observation(), reward, terminated, truncated, info

    def _check_action(self, action) -> np.ndarray:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (ACT_DIM,):
            raise ValueError(f"action must have shape ({ACT_DIM},), got {a.shape}")
        peak = float(np.abs(a).max())  # NaN propagates through max, so this one number also catches NaN/inf
        if not math.isfinite(peak):
            raise ValueError(f"action contains NaN or inf: {a.tolist()}")
        if peak > 1.0 + 1e-6:
            if not self.clip_actions:
                raise ValueError(f"action outside [-1, 1]: {a.tolist()} (pass clip_actions=True to clip)")
            a = np.clip(a, -1.0, 1.0)
        return a

    # ---- the task's part --------------------------------------------------------------------------------
    def evaluate(self) -> dict[str, Any]:
        """Measure the state once: the info dict that reward, success and observation all read."""
        raise NotImplementedError

    #: The task's staged reward functions, ``(reward_input, stage) -> (reward, stage)``; set by each task as
    #: ``staticmethod``s. ``reward_mode`` picks one of them (or the sparse success reward).
    dense_reward_fn = None
    normalized_reward_fn = None

    def _reward(self, info: dict[str, Any]) -> float:
        if self.reward_mode == "sparse":
            return float(info["success"])
        fn = self.dense_reward_fn if self.reward_mode == "dense" else self.normalized_reward_fn
        return fn(info["reward_input"], info["stage"])[0]

    def _observation(self) -> np.ndarray:
        raise NotImplementedError

    # ---- the hand ---------------------------------------------------------------------------------------
    def tcp_pose(self) -> np.ndarray:
        """World pose of the hand's TCP as (x, y, z, qw, qx, qy, qz)."""
        sc = self.scene
        return np.concatenate([sc.site_xpos[sc.hand.tcp_site], sc.site_quat(sc.hand.tcp_site)])

    def move_hand(self, tcp_pose) -> tuple[np.ndarray, dict[str, Any]]:
        """Start this episode with the TCP at ``tcp_pose`` (x, y, z, qw, qx, qy, qz) instead; returns (obs, info).

        Why: a whole-body robot may be unable to reach the hand's sampled start pose (a low drawer for a robot
        whose arm is mounted high). The follower then starts the hand where the robot's TCP actually is, which is
        what a real deployment does, instead of starting from an infeasible state. Only allowed before the first
        step of an episode.
        """
        if self.scene is None or self._t != 0:
            raise RuntimeError("move_hand() is only allowed after reset() and before the first step()")
        pose = np.asarray(tcp_pose, dtype=float)
        if pose.shape != (7,) or not np.isfinite(pose).all():
            raise ValueError(f"tcp_pose must be 7 finite numbers (x, y, z, qw, qx, qy, qz), got {pose.tolist()}")
        norm = float(np.linalg.norm(pose[3:]))
        if abs(norm - 1.0) > 1e-3:
            raise ValueError(f"tcp_pose quaternion must be unit length, got norm {norm:.4f}")
        sc = self.scene
        angles = euler_xyz_from_mat(quat_to_mat(pose[3:]) @ HAND_MOUNT.T)
        fingers = sc.qpos[sc.hand.qpos_s][6:].copy()
        self._place_hand(sc, pose[:3], angles, fingers)
        sc.forward()
        return self._observation(), self.evaluate()

    def set_mocap_pose(self, body: str, pos, quat) -> None:
        """Move a visual mocap body added through ``extra_worldbody_xml`` (for videos)."""
        mid = self.scene.mocap_id(body)
        self.scene.data.mocap_pos[mid], self.scene.data.mocap_quat[mid] = pos, quat

    # ---- rendering --------------------------------------------------------------------------------------
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from genrob.sim.render import render_frame

        return render_frame(self, self.camera)

    def close(self):
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()
