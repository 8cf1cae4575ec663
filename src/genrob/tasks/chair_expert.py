"""A scripted expert for ``genrob/PushChair-v0``: come up behind the backrest and push it towards the target.

Like :class:`genrob.tasks.expert.DrawerExpert` (whose pose servo it reuses) it reads privileged state (the backrest's
push point, the chair's centre of mass, the target) and exists to prove the task is solvable with this physics and
reward, and for videos and smoke tests. The hand points its closed fingers square into the back of the backrest and
touches it where the line from the target through the chair's centre of mass meets the backrest, so the push drives
the chair towards the target without turning it. It then leads that contact point towards the target, slowing down
on the way in, and near the target backs off so the chair comes to rest inside the success radius.
"""

from __future__ import annotations

import numpy as np

from genrob.tasks.chair import PushChairEnv
from genrob.tasks.expert import DrawerExpert

PRE_PUSH = 0.1  # m behind the contact point before the straight approach
APPROACH_SPEED = 0.1  # m/s of the final approach (a gentle touch does not shove a chair on castors away)
MAX_SPEED, MIN_SPEED = 0.25, 0.06  # m/s of the push
STOP_DIST = 0.04  # m from the target where the hand lets go
EDGE = 0.05  # m: the contact point stays this far inside the backrest's side edges
#: The closed fingertips reach this far beyond the TCP (finger length 0.055 m from its base at 0.0584 m, minus
#: the TCP offset 0.1034 m): when they touch the backrest the TCP is this far behind it.
FINGER_REACH = 0.01
PRESS = 0.003  # m the goal sits inside the contact, for a steady touch
#: Share of the nominal friction deceleration (foot friction x g) counted on when a released chair coasts: the
#: task scales the feet's friction by 0.8-1.25 per episode.
DECEL_SHARE = 0.75


class ChairExpert(DrawerExpert):
    """Stateful per-episode policy; call :meth:`reset` at every episode start (or it resets itself)."""

    def reset(self) -> None:
        super().reset()
        self.release_pos: np.ndarray | None = None

    def _contact(self, env: PushChairEnv, push: np.ndarray, normal: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Where the line through the centre of mass along the push direction ``u`` crosses the back face."""
        sc = env.scene
        com = sc.data.xipos[sc.chair_body].copy()
        com[2] = push[2]
        un = float(u @ normal)
        if un > -0.2:  # target beside the chair: push at the centre and let the steering do what it can
            return push
        t = float((com - push) @ normal) / un
        c = com - t * u
        side = np.cross(np.array([0.0, 0.0, 1.0]), normal)
        half = env.scene.spec.seat_width / 2 - EDGE
        lateral = float(np.clip((c - push) @ side, -half, half))
        return push + lateral * side

    def _toward(self, env, tcp: np.ndarray, goal: np.ndarray, speed: float) -> np.ndarray:
        """A goal for the servo that moves the TCP towards ``goal`` at no more than ``speed``."""
        step = speed * env.dt / self.gain
        delta = goal - tcp
        n = float(np.linalg.norm(delta))
        return goal if n <= step else tcp + delta * (step / n)

    def act(self, env: PushChairEnv) -> np.ndarray:
        env = env.unwrapped
        if env._t == 0 and self.phase != "align":
            self.reset()
        push, push_rot = env.push_frame()
        chair, _ = env.chair_pose()
        normal = push_rot[:, 0].copy()
        normal[2] = 0.0
        normal /= max(np.linalg.norm(normal), 1e-9)
        up = np.array([0.0, 0.0, 1.0])
        rot = np.column_stack([np.cross(up, -normal), up, -normal])  # approach into the backrest, fingers vertical
        tcp = env.scene.data.site_xpos[env.scene.agent.tcp_site].copy()
        to_target = env.target[:2] - chair[:2]
        dist = float(np.linalg.norm(to_target))
        u = np.append(to_target / max(dist, 1e-9), 0.0)
        contact = self._contact(env, push, normal, u)
        vel, _ = env.chair_velocity()
        vel[2] = 0.0
        speed_now = float(np.linalg.norm(vel))
        self.timer += 1
        if self.phase == "align":
            goal = contact + PRE_PUSH * normal
            if np.linalg.norm(goal - tcp) < 0.02 or self.timer > 60:
                self.phase, self.timer = "approach", 0
        if self.phase == "approach":
            goal = self._toward(env, tcp, contact + (FINGER_REACH - PRESS) * normal, APPROACH_SPEED)
            if float((tcp - contact) @ normal) < FINGER_REACH + 0.003 or self.timer > 40:
                self.phase, self.timer = "push", 0
        # Past the target (now beside or behind the direction of travel): pushing on would carry the chair away.
        passed = speed_now > 0.03 and float(vel @ u) < 0.3 * speed_now and dist < 2 * STOP_DIST + 0.1
        decel = DECEL_SHARE * 9.81 * env.scene.spec.foot_friction
        coast = speed_now**2 / (2 * decel)
        if self.phase == "push" and (dist - coast < STOP_DIST or passed):
            self.phase, self.timer = "release", 0
            self.release_pos = tcp + 0.06 * normal
        if self.phase == "push":
            # Slow enough near the target that the chair, let go, coasts to a stop inside the radius.
            brake = np.sqrt(2 * decel * max(dist - STOP_DIST, 0.0))
            speed = float(np.clip(min(1.2 * (dist - 0.02), brake), MIN_SPEED, MAX_SPEED))
            goal = contact + (FINGER_REACH - PRESS) * normal + u * speed * env.dt / self.gain
        if self.phase == "release":
            goal = self.release_pos
        a6 = self._servo(env, self._joint_targets(env, goal, rot))
        return np.concatenate([a6, [-1.0, -1.0]]).astype(np.float32)
