"""``genrob/PushChair-v0``: the disembodied hand pushes a procedural chair onto a target (paper §III-E, §IV-A).

The same hand, action space, servo law and ``info`` contract as ``genrob/OpenDrawer-v0`` (shared through
:class:`genrob.tasks.hand_task.HandTaskEnv`). The chair stands on the floor near the origin with its backrest towards
the hand (+x); the target lies 0.4-0.7 m beyond it (towards -x, within +-20 degrees). A green disc marks the
target's success radius. :func:`genrob.tasks.alignment.align_chair_obs` maps the observation onto the drawer's
layout for transfer.

Observation (48 floats, world frame, quaternions (w, x, y, z)); slices in :data:`CHAIR_OBS_LAYOUT`:

====== ================ ===============================================================================
index  name             meaning
====== ================ ===============================================================================
0-6    ``chair``        chair body pose (origin: centre of the seat's top face, x towards the backrest)
7-9    ``chair_linvel`` its linear velocity (m/s)
10-12  ``chair_angvel`` its angular velocity (rad/s, world frame)
13-19  ``start``        the chair's pose at the start of the episode
20-22  ``target``       the target: xy on the floor, z = the chair origin's height when standing
23-29  ``part``         the push point on the back of the backrest (x = the face's outward normal)
30     ``tilt``         angle between the chair's z axis and the world's (rad)
31     ``target_dist``  chair to target in the xy plane (m)
32-39  ``ee_qpos``      hand joints: x, y, z slides (m), x, y, z hinges (rad), left, right finger (m)
40-47  ``ee_qvel``      their velocities
====== ================ ===============================================================================

Reward: ManiSkill's staged PushChair reward (:mod:`genrob.tasks.chair_reward`), stages on hand-to-chair distance,
tilt and chair-to-target progress. Success: the chair within 0.15 m of the target, upright (tilt < 0.05 pi) and
static (<= 0.1 m/s, <= 0.2 rad/s); the episode then ends unless ``terminate_on_success=False``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from genrob.geometry import quat_from_yaw
from genrob.scenes.procedural.chair import ChairSpec, chair_ids, get_chair
from genrob.sim.chair_scene import ChairScene, build_chair_scene
from genrob.tasks.chair_reward import (
    NEAR_DIST,
    STATIC_ANG,
    STATIC_LIN,
    TARGET_RADIUS,
    UPRIGHT_TILT,
    ChairRewardInput,
    dense_reward,
    is_success,
    normalized_reward,
    stage_of,
)
from genrob.tasks.hand_task import AgentStart, HandTaskEnv

CHAIR_OBS_LAYOUT: dict[str, slice] = {
    "chair": slice(0, 7),
    "chair_linvel": slice(7, 10),
    "chair_angvel": slice(10, 13),
    "start": slice(13, 20),
    "target": slice(20, 23),
    "part": slice(23, 30),
    "tilt": slice(30, 31),
    "target_dist": slice(31, 32),
    "ee_qpos": slice(32, 40),
    "ee_qvel": slice(40, 48),
}
CHAIR_OBS_DIM = 48
#: Target distance from the chair's start (m) and its bearing off straight ahead of the push (rad).
TARGET_DIST = (0.4, 0.7)
TARGET_BEARING = 0.35
#: Chair start: xy offset (m), yaw (rad) about facing the hand, and a per-episode factor on the feet's friction.
START_XY, START_YAW, FRICTION_SCALE = 0.05, 0.3, (0.8, 1.25)


def _box_stack(boxes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (np.array([b[0] for b in boxes]), np.array([b[1] for b in boxes]), np.array([b[2] for b in boxes]))


def _box_sdf(points: np.ndarray, centres: np.ndarray, rots: np.ndarray, halves: np.ndarray) -> np.ndarray:
    """(K, P) signed distances of P points to K oriented boxes, all given in one frame (< 0 inside)."""
    local = np.einsum("kpi,kij->kpj", points[None] - centres[:, None], rots)
    q = np.abs(local) - halves[:, None]
    return np.linalg.norm(np.maximum(q, 0.0), axis=2) + np.minimum(q.max(axis=2), 0.0)


class PushChairEnv(HandTaskEnv):
    """Push a chair onto a target with the floating hand. See the module docstring."""

    OBS_DIM = CHAIR_OBS_DIM
    dense_reward_fn = staticmethod(dense_reward)
    normalized_reward_fn = staticmethod(normalized_reward)

    OBJECT_KEY = "chair_id"
    OBJECT_KIND = "chairs"

    def __init__(
        self,
        split: str = "train",
        chairs: list[str] | None = None,
        specs: list[ChairSpec] | None = None,
        **hand_options,
    ):
        """
        Args:
            split: 'train' (15 chairs), 'test' (10 held-out chairs) or 'all'.
            chairs: explicit chair ids (overrides ``split``).
            specs: explicit chair specs (e.g. freshly sampled ones) instead of named ids.
            hand_options: the options every task shares (:class:`genrob.tasks.hand_task.HandTaskEnv`).
        """
        super().__init__(**hand_options)
        ids = chairs if chairs is not None else chair_ids(split)
        self._specs = self._select_specs(specs, ids, get_chair, "chairs")
        self.split = split
        self._base_friction: dict[str, np.ndarray] = {}
        self.scene: ChairScene | None = None

    # ---- episode ----------------------------------------------------------------------------------------
    @property
    def chair_ids(self) -> list[str]:
        return self.object_ids

    @property
    def chair_id(self) -> str | None:
        return self.object_id

    def _build_scene(self, spec: ChairSpec) -> ChairScene:
        sc = build_chair_scene(spec, self.physics_hz, self._extra_xml, agent=self.embodiment,
                               extra_top_xml=self._extra_assets)
        self._base_friction[f"seed-{spec.seed}"] = sc.geom_slide_friction(sc.chair_geoms)
        return sc

    def _initialize_episode(self, rng, task_options: dict) -> AgentStart:
        sc = self.scene
        spec = sc.spec
        self._surface = _box_stack(spec.surface_boxes())
        self._n_operated = len(spec.operated_boxes())  # the surface list ends with the operated parts
        ag = sc.agent
        self._probe_sites = np.array([ag.left_tip, ag.right_tip, ag.tcp_site])
        d = sc.data
        base_friction = self._base_friction[f"seed-{spec.seed}"]
        if self.randomize:
            xy = rng.uniform(-START_XY, START_XY, 2)
            yaw = rng.uniform(-START_YAW, START_YAW)
            bearing = math.pi + yaw + rng.uniform(-TARGET_BEARING, TARGET_BEARING)
            dist = rng.uniform(*TARGET_DIST)
            sc.set_geom_slide_friction(sc.chair_geoms, base_friction * rng.uniform(*FRICTION_SCALE))
        else:
            xy, yaw, bearing, dist = np.zeros(2), 0.0, math.pi, float(np.mean(TARGET_DIST))
            sc.set_geom_slide_friction(sc.chair_geoms, base_friction)
        a = sc.free_qpos
        d.qpos[a:a + 3] = [xy[0], xy[1], spec.seat_height]
        d.qpos[a + 3:a + 7] = quat_from_yaw(yaw)
        self._target = np.array([xy[0] + dist * math.cos(bearing), xy[1] + dist * math.sin(bearing),
                                 spec.seat_height])
        d.mocap_pos[sc.target_mocap] = [self._target[0], self._target[1], 0.001]
        # The agent starts behind the backrest, pointing at it, a little perturbed (the drawer's ranges).
        push, _ = spec.push_point()
        return AgentStart(origin=np.array([xy[0], xy[1], spec.seat_height]), yaw=yaw, anchor=np.array(push),
                          lateral=0.12, vertical=0.1)

    def _on_episode_start(self) -> None:
        sc = self.scene
        self._start = np.concatenate([sc.xpos[sc.chair_body], sc.xquat[sc.chair_body]])
        self._dist0 = max(float(np.linalg.norm(self._target[:2] - self._start[:2])), 1e-6)

    # ---- state ------------------------------------------------------------------------------------------
    @property
    def target(self) -> np.ndarray:
        """The target position (x, y on the floor; z = the chair origin's standing height)."""
        return self._target.copy()

    def chair_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """(position, rotation matrix) of the chair body."""
        sc = self.scene
        return sc.xpos[sc.chair_body].copy(), sc.xmat[sc.chair_body].reshape(3, 3).copy()

    def push_frame(self) -> tuple[np.ndarray, np.ndarray]:
        """(position, rotation) of the push point on the backrest; x = the back face's outward normal."""
        sc = self.scene
        return sc.site_xpos[sc.push_site].copy(), sc.site_xmat[sc.push_site].reshape(3, 3).copy()

    def chair_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """(linear velocity, angular velocity), both in the world frame."""
        sc = self.scene
        v = sc.qvel[sc.free_dof:sc.free_dof + 6]
        return v[:3].copy(), sc.xmat[sc.chair_body].reshape(3, 3) @ v[3:]

    def evaluate(self) -> dict[str, Any]:
        """Measure the state once: the info dict that reward, success and observation all read."""
        sc = self.scene
        pos = sc.xpos[sc.chair_body]
        rot = sc.xmat[sc.chair_body].reshape(3, 3)
        pts = (sc.site_xpos[self._probe_sites] - pos) @ rot  # fingertips and TCP in the chair frame
        sdf = _box_sdf(pts, *self._surface)  # (boxes, points)
        tips = np.maximum(sdf[:, :2].min(axis=0), 0.0)
        ee_dist = float(tips.mean())
        handle_distance = max(float(sdf[-self._n_operated:, 2].min()), 0.0)
        tilt = math.acos(min(max(float(rot[2, 2]), -1.0), 1.0))
        v = sc.qvel[sc.free_dof:sc.free_dof + 6]
        to_target = self._target[:2] - pos[:2]
        target_dist = float(math.hypot(to_target[0], to_target[1]))
        vel_to_target = float(v[:2] @ to_target) / max(target_dist, 1e-6)
        rin = ChairRewardInput(ee_dist=ee_dist, tilt=tilt, target_dist=target_dist, vel_to_target=vel_to_target,
                               lin_speed=float(np.linalg.norm(v[:3])), ang_speed=float(np.linalg.norm(v[3:])))
        progress = min(max(1.0 - target_dist / self._dist0, 0.0), 1.0)
        return {
            "success": is_success(rin),
            "at_target": target_dist <= TARGET_RADIUS,
            "upright": tilt < UPRIGHT_TILT,
            "static": rin.lin_speed <= STATIC_LIN and rin.ang_speed <= STATIC_ANG,
            "open_fraction": progress,
            "progress": progress,
            "is_close": ee_dist < NEAR_DIST,
            "handle_distance": handle_distance,
            "ee_dist": ee_dist,
            "tilt": tilt,
            "target_dist": target_dist,
            "stage": stage_of(rin),
            "reward_input": rin,
            **self._common_info(),
        }

    def _get_obs_extra(self) -> tuple:
        sc = self.scene
        b = sc.chair_body
        rot = sc.xmat[b].reshape(3, 3)
        v = sc.qvel[sc.free_dof:sc.free_dof + 6]
        tilt = math.acos(min(max(float(rot[2, 2]), -1.0), 1.0))
        dist = math.hypot(self._target[0] - sc.xpos[b][0], self._target[1] - sc.xpos[b][1])
        return (sc.xpos[b], sc.xquat[b], v[:3], rot @ v[3:], self._start, self._target,
                sc.site_xpos[sc.push_site], sc.site_quat(sc.push_site), (tilt, dist))
