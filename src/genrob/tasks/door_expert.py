"""A scripted expert for ``genrob/OpenDoor-v0``: reach in front of the handle, approach, grasp, swing along the arc.

Like :class:`genrob.tasks.expert.DrawerExpert` (whose pose servo it reuses) it reads privileged state (handle frame,
hinge axis, door angle) and exists to prove the task is solvable with this physics and reward, and for videos and
smoke tests. While swinging it leads the grasped handle by a small turn about the hinge axis, rotating the hand with
the door so the grasp stays square to the bar; past the success angle it holds still so the door comes to rest.
"""

from __future__ import annotations

import numpy as np

from genrob.geometry import rodrigues
from genrob.scenes.procedural.door import SUCCESS_ANGLE
from genrob.tasks.door import OpenDoorEnv
from genrob.tasks.expert import DrawerExpert

#: Door angular speed (rad/s) the swing aims at, and how far past pi/4 it opens before holding still.
SWING_SPEED = 0.7
OVERSHOOT = 0.15


class DoorExpert(DrawerExpert):
    """Stateful per-episode policy; call :meth:`reset` at every episode start (or it resets itself)."""

    GRASPED_PHASE = "swing"

    def reset(self) -> None:
        super().reset()
        self.grasp_k: int | None = None
        self.grip_local: np.ndarray | None = None

    def _grasp_rotation(self, env: OpenDoorEnv, hrot: np.ndarray, tcp_rot: np.ndarray) -> np.ndarray:
        """The grasp (chosen at the first step, nearest the TCP's rotation) in the door's frame now: it turns."""
        options = env.grasp_rotations(hrot)
        if self.grasp_k is None:
            self.grasp_k = int(np.argmax([np.sum(g * tcp_rot) for g in options]))
        return options[self.grasp_k]

    def _on_grasped(self, tcp: np.ndarray, hpos: np.ndarray, hrot: np.ndarray) -> None:
        self.grip_local = hrot.T @ (tcp - hpos)  # keep the offset the grasp ended up with

    def _move(self, env: OpenDoorEnv, hpos: np.ndarray, hrot: np.ndarray,
              g_rot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Swing along the arc, leading the handle by a small turn, until past the success angle; then hold."""
        if self.phase == "swing" and env.door_angle() >= SUCCESS_ANGLE + OVERSHOOT:
            self.phase, self.timer = "hold", 0
        if self.phase == "swing":
            anchor, axis = env.hinge_axis()
            turn = rodrigues(axis, SWING_SPEED * env.dt / self.gain)
            return anchor + turn @ (hpos + hrot @ self.grip_local - anchor), turn @ g_rot
        return hpos + hrot @ self.grip_local, g_rot
