"""A scripted expert for ``genrob/OpenDoor-v0``: reach in front of the handle, approach, grasp, swing along the arc.

Like :class:`genrob.tasks.expert.DrawerExpert` (whose pose servo it reuses) it reads privileged state (handle frame,
hinge axis, door angle) and exists to prove the task is solvable with this physics and reward, and for videos and
smoke tests. While swinging it leads the grasped handle by a small turn about the hinge axis, rotating the hand with
the door so the grasp stays square to the bar; past the success angle it holds still so the door comes to rest.
"""

from __future__ import annotations

import numpy as np

from genrob.geometry import rodrigues
from genrob.scenes.door import SUCCESS_ANGLE
from genrob.tasks.door import OpenDoorEnv
from genrob.tasks.expert import PRE_GRASP, DrawerExpert

#: Door angular speed (rad/s) the swing aims at, and how far past pi/4 it opens before holding still.
SWING_SPEED = 0.7
OVERSHOOT = 0.15


class DoorExpert(DrawerExpert):
    """Stateful per-episode policy; call :meth:`reset` at every episode start (or it resets itself)."""

    def reset(self) -> None:
        super().reset()
        self.grasp_k: int | None = None
        self.grip_local: np.ndarray | None = None

    def act(self, env: OpenDoorEnv) -> np.ndarray:
        env = env.unwrapped
        if env._t == 0 and self.phase != "align":
            self.reset()
        hpos, hrot = env.handle_frame()
        normal = hrot[:, 0]
        d = env.scene.data
        tcp = d.site_xpos[env.scene.agent.tcp_site]
        tcp_rot = d.site_xmat[env.scene.agent.tcp_site].reshape(3, 3)
        options = env.grasp_rotations(hrot)
        if self.grasp_k is None:
            self.grasp_k = int(np.argmax([np.sum(g * tcp_rot) for g in options]))
        g_rot = options[self.grasp_k]
        fingers = 1.0
        self.timer += 1
        if self.phase == "align":
            goal = hpos + PRE_GRASP * normal
            if np.linalg.norm(goal - tcp) < 0.015 and np.sum(g_rot * tcp_rot) > 2.9:
                self.phase, self.timer = "approach", 0
        if self.phase == "approach":
            goal = hpos.copy()
            if np.linalg.norm(goal - tcp) < 0.006 or self.timer > 40:
                self.phase, self.timer = "close", 0
        if self.phase == "close":
            goal, fingers = hpos.copy(), -1.0
            if self.timer >= 6:
                self.phase, self.timer = "swing", 0
                self.grip_local = hrot.T @ (tcp - hpos)  # keep the offset the grasp ended up with
        if self.phase == "swing" and env.door_angle() >= SUCCESS_ANGLE + OVERSHOOT:
            self.phase, self.timer = "hold", 0
        if self.phase == "swing":
            fingers = -1.0
            anchor, axis = env.hinge_axis()
            turn = rodrigues(axis, SWING_SPEED * env.dt / self.gain)
            goal = anchor + turn @ (hpos + hrot @ self.grip_local - anchor)
            g_rot = turn @ g_rot
        if self.phase == "hold":
            fingers = -1.0
            goal = hpos + hrot @ self.grip_local
        a6 = self._servo(env, self._joint_targets(env, goal, g_rot))
        return np.concatenate([a6, [fingers, fingers]]).astype(np.float32)
