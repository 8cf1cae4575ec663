"""``genrob/OpenDoor-v0``: the disembodied hand opens a procedural cabinet door (paper §III-E, §IV-A, §IV-D).

The same hand, action space, servo law and ``info`` contract as ``genrob/OpenDrawer-v0`` (shared through
:class:`genrob.tasks.hand_task.HandTaskEnv`); the door's own observation keeps its natural quantities (angles, the
hinge axis, the arc's radius). :func:`genrob.tasks.alignment.align_door_obs` maps it onto the drawer's layout for
transfer.

Observation (60 floats, world frame, quaternions (w, x, y, z)); slices in :data:`DOOR_OBS_LAYOUT`:

====== ================ ===============================================================================
index  name             meaning
====== ================ ===============================================================================
0-6    ``cab``          cabinet base pose: position (3) + quaternion (4)
7-13   ``link``         door link pose now (origin: centre of the door's front face, x = outward normal)
14-20  ``link_full``    the door link's pose at the joint's upper limit (fully open)
21-27  ``handle``       handle grasp-centre pose now (orientation = the door's)
28-34  ``handle_full``  handle pose when fully open
35-37  ``hinge_pos``    a point on the hinge axis (at the door's mid height)
38-40  ``hinge_axis``   the hinge axis (unit vector; a positive joint angle turns the door about it)
41     ``radius``       horizontal distance of the handle from the hinge axis (m)
42     ``full_angle``   the joint's range (rad)
43     ``open_angle``   how far the door is open now (rad)
44-51  ``ee_qpos``      hand joints: x, y, z slides (m), x, y, z hinges (rad), left, right finger (m)
52-59  ``ee_qvel``      their velocities
====== ================ ===============================================================================

Reward: ManiSkill's staged cabinet reward (:func:`genrob.tasks.cabinet_reward.dense_reward`, the same function the
drawer uses) with the door angle as ``q``, its rate as ``qdot``, ``q* = pi/4`` as the open-enough target and the
door link's speeds for the static term. Success (paper §IV-A): the door opened >= pi/4 rad and static (link
<= 0.1 m/s and <= 1 rad/s, ManiSkill's limits); the episode then ends unless ``terminate_on_success=False``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from genrob.geometry import mat_to_quat, rodrigues
from genrob.scenes.procedural.door import SUCCESS_ANGLE, DoorSpec
from genrob.scenes.objects import door_objects
from genrob.sim.door_scene import DoorScene, build_door_scene
from genrob.tasks.cabinet_reward import dense_reward, normalized_reward
from genrob.tasks.cabinet_task import CabinetTaskEnv
from genrob.tasks.hand_task import AgentStart

DOOR_OBS_LAYOUT: dict[str, slice] = {
    "cab": slice(0, 7),
    "link": slice(7, 14),
    "link_full": slice(14, 21),
    "handle": slice(21, 28),
    "handle_full": slice(28, 35),
    "hinge_pos": slice(35, 38),
    "hinge_axis": slice(38, 41),
    "radius": slice(41, 42),
    "full_angle": slice(42, 43),
    "open_angle": slice(43, 44),
    "ee_qpos": slice(44, 52),
    "ee_qvel": slice(52, 60),
}
DOOR_OBS_DIM = 60
#: Hinge damping (N m s/rad) and dry friction (N m) drawn per episode. ManiSkill draws damping 5-20 for every
#: cabinet joint; on a hinge that resists like 12-50 N at a 0.4 m handle at 1 rad/s, more than a parallel-jaw
#: grasp on a bar holds here, so doors get a lighter range (friction keeps ManiSkill's 0.05-0.15).
HINGE_DAMPING = (0.5, 2.0)
HINGE_FRICTION = (0.05, 0.15)


class OpenDoorEnv(CabinetTaskEnv):
    """Open a cabinet door by at least pi/4 with the floating hand. See the module docstring."""

    OBS_DIM = DOOR_OBS_DIM
    dense_reward_fn = staticmethod(dense_reward)
    normalized_reward_fn = staticmethod(normalized_reward)

    DAMPING, FRICTION = HINGE_DAMPING, HINGE_FRICTION
    FIXED_DAMPING, FIXED_FRICTION = float(np.mean(HINGE_DAMPING)), float(np.mean(HINGE_FRICTION))

    OBJECT_KEY = "door_id"
    OBJECT_KIND = "doors"

    def __init__(
        self,
        split: str = "train",
        doors: list[str] | None = None,
        specs: list[DoorSpec] | None = None,
        objects: str | None = None,
        **hand_options,
    ):
        """
        Args:
            split: 'train' (15 doors), 'test' (10 held-out doors) or 'all'.
            doors: explicit door ids (overrides ``split``).
            specs: explicit door specs (e.g. freshly sampled ones) instead of named ids.
            objects: a furniture catalog (``genrob scenes import``) in place of the procedural doors; ``split`` and
                ``doors`` then select within it (an object with several doors gives ids ``ID/door<k>``).
            hand_options: the options every task shares (:class:`genrob.tasks.hand_task.HandTaskEnv`).
        """
        super().__init__(**hand_options)
        self._specs = door_objects(split, doors, specs, objects)
        self.split = split
        self.scene: DoorScene | None = None

    # ---- episode ----------------------------------------------------------------------------------------
    @property
    def door_ids(self) -> list[str]:
        return self.object_ids

    @property
    def door_id(self) -> str | None:
        return self.object_id

    def _build_scene(self, spec: DoorSpec) -> DoorScene:
        return build_door_scene(spec, self.physics_hz, self._extra_xml, agent=self.embodiment,
                                extra_top_xml=self._extra_assets)

    def _initialize_episode(self, rng, task_options: dict) -> AgentStart:
        sc = self.scene
        spec = sc.spec
        self._handle_half_t = tuple(spec.handle_half_extents())
        self._link_radius = spec.link_radius()
        self._grasps9 = self._grasps_local().reshape(-1, 9)  # fixed per door: the evaluate() hot path reuses it
        self._bind_probe_sites()
        # The agent starts in front of the handle, pointing at the door, a little perturbed (the drawer's ranges).
        return self._randomize_cabinet(rng, [sc.hinge_dof], spec.handle_centre())

    def _on_episode_start(self) -> None:
        self._full_poses = self._pose_at_full_open()

    def _pose_at_full_open(self) -> np.ndarray:
        """(14,) link and handle positions and the door's quaternion at the joint's upper limit.

        The cabinet does not move during an episode, so these are computed once per reset by turning the link's
        current pose about the hinge axis.
        """
        sc = self.scene
        _, hi = sc.hinge_range
        delta = hi - float(sc.qpos[sc.hinge_qpos])
        anchor, axis = sc.xanchor[sc.hinge_joint].copy(), sc.xaxis[sc.hinge_joint].copy()
        r = rodrigues(axis, delta)
        link = anchor + r @ (sc.xpos[sc.door_body] - anchor)
        handle = anchor + r @ (sc.site_xpos[sc.handle_site] - anchor)
        quat = mat_to_quat(r @ sc.xmat[sc.door_body].reshape(3, 3))
        return np.concatenate([link, quat, handle, quat])

    # ---- state ------------------------------------------------------------------------------------------
    def handle_frame(self) -> tuple[np.ndarray, np.ndarray]:
        """(position, rotation matrix) of the handle's grasp centre; x = the door's outward normal."""
        sc = self.scene
        return sc.site_xpos[sc.handle_site].copy(), sc.site_xmat[sc.handle_site].reshape(3, 3).copy()

    def hinge_axis(self) -> tuple[np.ndarray, np.ndarray]:
        """(a point on the hinge axis, the unit axis); a positive joint angle turns the door about it."""
        sc = self.scene
        return sc.xanchor[sc.hinge_joint].copy(), sc.xaxis[sc.hinge_joint].copy()

    def door_angle(self) -> float:
        sc = self.scene
        return float(sc.qpos[sc.hinge_qpos]) - sc.hinge_range[0]

    def _handle_kind(self) -> str:
        return self.scene.spec.handle.kind

    def evaluate(self) -> dict[str, Any]:
        """Measure the state once: the info dict that reward, success and observation all read."""
        sc = self.scene
        lo, hi = sc.hinge_range
        q = float(sc.qpos[sc.hinge_qpos]) - lo
        qdot = float(sc.qvel[sc.hinge_dof])
        hpos = sc.site_xpos[sc.handle_site]
        hrot = sc.site_xmat[sc.handle_site].reshape(3, 3)
        # The door turns, so its grasp frames do too: angle to G_k via the TCP rotation in the handle frame.
        tcp_rot = sc.site_xmat[sc.agent.tcp_site].reshape(3, 3)
        rel = (hrot.T @ tcp_rot).reshape(9)
        cos = (float((self._grasps9 @ rel).max()) - 1.0) / 2.0
        ang_speed = abs(qdot)
        return self._cabinet_info(hpos, hrot, cos, q, qdot, SUCCESS_ANGLE, hi - lo, ang_speed * self._link_radius,
                                  ang_speed, open_angle=q)

    def _get_obs_extra(self) -> tuple:
        sc = self.scene
        lo, hi = sc.hinge_range
        q = float(sc.qpos[sc.hinge_qpos]) - lo
        link_quat = sc.xquat[sc.door_body]
        full = self._full_poses
        cab = sc.cabinet_body
        return (sc.xpos[cab], sc.xquat[cab], sc.xpos[sc.door_body], link_quat, full[:7],
                sc.site_xpos[sc.handle_site], link_quat, full[7:], sc.xanchor[sc.hinge_joint],
                sc.xaxis[sc.hinge_joint], (sc.spec.handle_radius(), hi - lo, q))
