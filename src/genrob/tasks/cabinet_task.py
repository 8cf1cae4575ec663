"""What the cabinet tasks (``genrob/OpenDrawer-v0``, ``genrob/OpenDoor-v0``) share beyond every task's base: the
cabinet's per-episode randomisation, the agent's start in front of a handle, the sites whose distance to the
handle the reward measures, and the grasp rotations a handle allows.

- :meth:`CabinetTaskEnv._randomize_cabinet`: the cabinet base moved by +-0.1 m in x and y and turned by
  +-0.15 rad about z, and each joint's damping (N s/m or N m s/rad) and dry friction (N or N m) drawn from the
  task's ranges (fixed values without randomisation); it returns where the agent starts (:class:`AgentStart`,
  in front of the handle, at least 0.12 m above the floor).
- :meth:`CabinetTaskEnv._bind_probe_sites`: the agent's left and right fingertip, grip midpoint and TCP sites, in
  that order (``self._probe_sites``).
- :meth:`CabinetTaskEnv._cabinet_info`: the ``evaluate()`` info both tasks return, from the handle's frame, the best
  grasp's cosine and the joint's state.
- :func:`grasps_local`: the grasp rotations in a handle's frame by handle kind, computed once per kind.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from genrob.geometry import quat_from_yaw
from genrob.tasks.cabinet_reward import CLOSE_DIST, STATIC_ANG, STATIC_LIN, CabinetRewardInput, stage_of
from genrob.tasks.hand_task import AgentStart, HandTaskEnv
from genrob.tasks.handle_distance import handle_box_sdf

#: Cabinet base offset (m, x and y) and yaw (rad) drawn per episode: uniform in +-these.
BASE_SHIFT = 0.1
BASE_YAW = 0.15
#: The agent's TCP starts at least this high (m) above the floor.
START_MIN_HEIGHT = 0.12


@functools.cache
def grasps_local(kind: str) -> np.ndarray:
    """Grasp rotations (k, 3, 3) in the handle frame of a ``kind`` handle: approach along -x, the finger axis
    across the handle: +-y for a vertical bar, +-z for a horizontal one (and any other kind), both for a knob.
    The array is shared: do not write to it."""
    x, y, z = np.eye(3)
    approach = -x
    fingers = {"knob": [z, -z, y, -y], "vbar": [y, -y]}.get(kind, [z, -z])
    out = np.stack([np.column_stack([np.cross(f, approach), f, approach]) for f in fingers])
    out.setflags(write=False)
    return out


class CabinetTaskEnv(HandTaskEnv):
    """Base of the cabinet tasks: see the module docstring. Subclasses keep the :class:`HandTaskEnv` hooks."""

    #: (low, high) damping and dry friction drawn per joint and episode, and the values without randomisation.
    DAMPING: tuple[float, float] = (5.0, 20.0)
    FRICTION: tuple[float, float] = (0.05, 0.15)
    FIXED_DAMPING: float = 10.0
    FIXED_FRICTION: float = 0.1

    def _randomize_cabinet(self, rng: np.random.Generator, dofs, anchor) -> AgentStart:
        """Place the cabinet base and set the resistance of its joints ``dofs`` for this episode; the agent starts
        in front of ``anchor`` (the handle's centre in the cabinet frame)."""
        sc = self.scene
        if self.randomize:
            xy = rng.uniform(-BASE_SHIFT, BASE_SHIFT, 2)
            yaw = rng.uniform(-BASE_YAW, BASE_YAW)
            for dof in dofs:
                sc.set_dof_resistance(dof, rng.uniform(*self.DAMPING), rng.uniform(*self.FRICTION))
        else:
            xy, yaw = np.zeros(2), 0.0
            for dof in dofs:
                sc.set_dof_resistance(dof, self.FIXED_DAMPING, self.FIXED_FRICTION)
        sc.set_body_pose(sc.cabinet_body, [xy[0], xy[1], 0.0], quat_from_yaw(yaw))
        return AgentStart(origin=np.array([xy[0], xy[1], 0.0]), yaw=yaw, anchor=np.array(anchor),
                          min_height=START_MIN_HEIGHT)

    def _bind_probe_sites(self) -> None:
        """``self._probe_sites``: the sites whose distance to the handle the reward needs (fingertips, grip
        midpoint, TCP)."""
        ag = self.scene.agent
        self._probe_sites = np.array([ag.left_tip, ag.right_tip, ag.grip_mid, ag.tcp_site])

    def _handle_kind(self) -> str:
        """The kind of the handle this episode's task grasps (``vbar``, ``hbar``, ``knob``, ...)."""
        raise NotImplementedError

    def _grasps_local(self) -> np.ndarray:
        """Grasp rotations in the handle frame (k, 3, 3) of this episode's handle (:func:`grasps_local`)."""
        return grasps_local(self._handle_kind())

    def grasp_rotations(self, r_handle: np.ndarray) -> list[np.ndarray]:
        """World rotations a hand may hold the handle with: approach into the front, fingers across the handle."""
        return [r_handle @ g for g in self._grasps_local()]

    def _cabinet_info(self, hpos: np.ndarray, hrot: np.ndarray, cos: float, q: float, qdot: float, q_target: float,
                      span: float, lin_speed: float, ang_speed: float, **extra: Any) -> dict[str, Any]:
        """The info dict of one ``evaluate()``: ``hpos``, ``hrot`` the handle's grasp-centre frame (its box has the
        half extents ``self._handle_half_t``), ``cos`` the cosine of the TCP's angle to the nearest grasp rotation,
        ``q`` (from the closed end of the range), ``qdot`` the joint's state, ``q_target`` the open-enough value,
        ``span`` the joint's range and the link's speeds (m/s, rad/s) for the static test; ``extra`` keys follow the
        shared ones."""
        sdf = handle_box_sdf(self.scene.site_xpos[self._probe_sites], hpos, hrot, self._handle_half_t)
        finger_dists = (max(sdf[0], 0.0), max(sdf[1], 0.0))
        mid_dist = sdf[2]
        angle_err = math.acos(min(max(cos, -1.0), 1.0))
        rin = CabinetRewardInput(angle_err=angle_err, finger_dists=finger_dists, mid_dist=mid_dist, q=q, qdot=qdot,
                                 q_target=q_target, link_lin_speed=lin_speed, link_ang_speed=ang_speed)
        open_enough = q >= q_target
        static = lin_speed <= STATIC_LIN and ang_speed <= STATIC_ANG
        return {
            "success": bool(open_enough and static),
            "open_enough": bool(open_enough),
            "open_fraction": q / span,
            "is_close": bool(max(finger_dists) <= CLOSE_DIST and mid_dist > 0),
            "handle_distance": max(sdf[3], 0.0),
            "angle_err": angle_err,
            "stage": stage_of(rin),
            "reward_input": rin,
            **extra,
            **self._common_info(),
        }
