"""Input alignment for cross-task transfer (paper §III-E): door and chair observations in the drawer's layout.

A policy pre-trained on ``genrob/OpenDrawer-v0`` reads 53 floats laid out as :data:`genrob.tasks.drawer.OBS_LAYOUT`.
To reuse it on doors and chairs, each task's natural observation is mapped onto that layout, and what the layout
cannot hold goes to a separate ``extra`` vector for the adapter:

- **Door** (``align_door_obs``): the door link and handle keep their *positions* in the drawer's ``link`` and
  ``handle`` slots; their *rotation* is left out of the aligned vector (the quaternion slots carry the cabinet's
  orientation, which is what a drawer's link has) and goes to ``extra`` together with the *radius*. The arc length
  of the handle's path stands in for the drawer's length: ``open_length = radius * open_angle``, and the swing is
  *unrolled* onto the drawer's pull axis (the cabinet's +x): ``full_length = radius * SUCCESS_ANGLE /
  OPEN_FRACTION`` and the fully-open slots lie ``full_length - open_length`` ahead of the link and handle along
  that axis, exactly where a drawer's would. Why the arc *to success* and not the whole swing: the drawer policy
  learned to stop at ``OPEN_FRACTION`` of its length, so this maps the drawer's success onto the door's (pi/4);
  with the whole swing (1.5-2.2 rad, arc 0.6-0.9 m against the drawers' 0.2-0.35 m) and the fully-open slots
  where the door really swings to (up to 0.5 m sideways), the drawer policy aimed 0.2 m beside the handle and
  Direct-Align opened 1 % of test doors (docs/results.md § 5).
- **Chair** (``align_chair_obs``): the chair's body pose fills both the drawer's ``link`` and ``handle`` slots,
  with the xy-plane *reversed*: positions (x, y, z) -> (-x, -y, z). The drawer is pulled towards +x; the chair is
  pushed towards -x, so in reversed coordinates its motion reads like a drawer opening. The start pose takes the
  cabinet's slot, the target the fully-open slots, and the distance from start to target the drawer's length
  (``open_length`` = how much of it is covered). Orientations are *not* turned: the chair's x axis already points
  at the hand (its backrest faces +x), as a cabinet's front does; turned by pi every chair read as a cabinet
  facing away, which the drawer policy never saw (it steered the hand 1-2 m away from the chair, where unturned
  it goes to the chair and shoves it 0.1-0.3 m towards the target).

Both functions are pure NumPy, work on one observation (D,) or a batch (..., D), and return float32 arrays
``(aligned (..., 53), extra (..., E))``. The ``extra`` layouts are :data:`DOOR_EXTRA_LAYOUT` and
:data:`CHAIR_EXTRA_LAYOUT`; both end with ``tcp_to_part``, the distance from the hand's TCP (computed from the
hand's joints in the observation) to the operated part's reference point (the door handle's grasp centre, the
chair's push point on the backrest): the gated adapter's ``d``, readable from the observation alone. It measures
to a point, where ``info["handle_distance"]`` measures to the part's surface.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from genrob.geometry import quat_to_matrix
from genrob.hand_model import TCP_OFFSET
from genrob.scenes.procedural.door import SUCCESS_ANGLE
from genrob.tasks.chair import CHAIR_OBS_DIM, CHAIR_OBS_LAYOUT
from genrob.tasks.door import DOOR_OBS_DIM, DOOR_OBS_LAYOUT
from genrob.tasks.drawer import OBS_DIM as DRAWER_OBS_DIM
from genrob.tasks.drawer import OBS_LAYOUT as DRAWER_OBS_LAYOUT
from genrob.tasks.drawer import OPEN_FRACTION

DOOR_EXTRA_LAYOUT: dict[str, slice] = {
    "link_quat": slice(0, 4),  # the door's orientation now
    "link_full_quat": slice(4, 8),  # ... and fully open
    "radius": slice(8, 9),  # handle distance from the hinge axis (m)
    "open_angle": slice(9, 10),  # rad
    "full_angle": slice(10, 11),  # rad
    "hinge_pos": slice(11, 14),
    "hinge_axis": slice(14, 17),
    "tcp_to_part": slice(17, 18),  # TCP to the handle's grasp centre (m)
}
DOOR_EXTRA_DIM = 18
CHAIR_EXTRA_LAYOUT: dict[str, slice] = {
    "chair_linvel": slice(0, 3),  # world frame, not reversed
    "chair_angvel": slice(3, 6),
    "tilt": slice(6, 7),  # rad
    "part_pos": slice(7, 10),  # push point on the backrest, world frame, not reversed
    "part_quat": slice(10, 14),
    "tcp_to_part": slice(14, 15),  # TCP to the push point (m)
}
CHAIR_EXTRA_DIM = 15


def _check(obs, dim: int, task: str) -> np.ndarray:
    a = np.asarray(obs, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] != dim:
        raise ValueError(f"{task} observation must have {dim} floats in its last axis, got shape {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError(f"{task} observation contains NaN or inf")
    return a


def hand_tcp_position(ee_qpos) -> np.ndarray:
    """World TCP position (..., 3) from the hand's joint positions (..., 8) as in the observation's ``ee_qpos``.

    The hand's base sits at the three slides; its hinges act in series x, y, z on the mount whose approach axis is
    world -x (:func:`genrob.tasks.hand_task.hand_rotation`), and the TCP lies ``TCP_OFFSET`` along the approach.
    """
    q = np.asarray(ee_qpos, dtype=np.float64)
    a, b, c = q[..., 3], q[..., 4], q[..., 5]
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    # First column of rot_x(a) @ rot_y(b) @ rot_z(c); the approach axis is minus it (the mount maps z to -x).
    col0 = np.stack([cb * cc, ca * sc + sa * sb * cc, sa * sc - ca * sb * cc], axis=-1)
    return q[..., :3] - TCP_OFFSET * col0


def reverse_xy_position(p) -> np.ndarray:
    """(x, y, z) -> (-x, -y, z): the point turned by pi about the world z axis."""
    p = np.asarray(p, dtype=np.float64)
    return np.concatenate([-p[..., :2], p[..., 2:3]], axis=-1)


def align_door_obs(obs) -> tuple[np.ndarray, np.ndarray]:
    """Door observation (..., 60) -> (drawer-layout observation (..., 53), extra (..., 18)). See the module doc."""
    o = _check(obs, DOOR_OBS_DIM, "door")
    L = DOOR_OBS_LAYOUT
    cab = o[..., L["cab"]]
    cab_quat = cab[..., 3:]
    radius, full_angle, open_angle = o[..., L["radius"]], o[..., L["full_angle"]], o[..., L["open_angle"]]
    full_length = radius * (SUCCESS_ANGLE / OPEN_FRACTION)
    open_length = radius * open_angle
    # where the fully-open slots lie, unrolled along the cabinet's x axis (first rotation column)
    ahead = (full_length - open_length) * quat_to_matrix(cab_quat)[..., :, 0]
    out = np.zeros(o.shape[:-1] + (DRAWER_OBS_DIM,))
    D = DRAWER_OBS_LAYOUT
    out[..., D["cab"]] = cab
    for name in ("link", "handle"):
        pos = o[..., L[name]][..., :3]
        out[..., D[name]] = np.concatenate([pos, cab_quat], axis=-1)
        out[..., D[name + "_full"]] = np.concatenate([pos + ahead, cab_quat], axis=-1)
    out[..., D["full_length"]] = full_length
    out[..., D["open_length"]] = open_length
    out[..., D["ee_qpos"]] = o[..., L["ee_qpos"]]
    out[..., D["ee_qvel"]] = o[..., L["ee_qvel"]]
    d = np.linalg.norm(hand_tcp_position(o[..., L["ee_qpos"]]) - o[..., L["handle"]][..., :3], axis=-1)
    extra = np.concatenate([
        o[..., L["link"]][..., 3:], o[..., L["link_full"]][..., 3:], radius, open_angle, full_angle,
        o[..., L["hinge_pos"]], o[..., L["hinge_axis"]], d[..., None],
    ], axis=-1)
    return out.astype(np.float32), extra.astype(np.float32)


def align_chair_obs(obs) -> tuple[np.ndarray, np.ndarray]:
    """Chair observation (..., 48) -> (drawer-layout observation (..., 53), extra (..., 15)). See the module doc."""
    o = _check(obs, CHAIR_OBS_DIM, "chair")
    L = CHAIR_OBS_LAYOUT
    chair, start, target = o[..., L["chair"]], o[..., L["start"]], o[..., L["target"]]
    chair_r = np.concatenate([reverse_xy_position(chair[..., :3]), chair[..., 3:]], axis=-1)
    start_quat = start[..., 3:]
    start_r = np.concatenate([reverse_xy_position(start[..., :3]), start_quat], axis=-1)
    goal_r = np.concatenate([reverse_xy_position(target), start_quat], axis=-1)
    full = np.linalg.norm(target[..., :2] - start[..., :2], axis=-1, keepdims=True)
    out = np.zeros(o.shape[:-1] + (DRAWER_OBS_DIM,))
    D = DRAWER_OBS_LAYOUT
    out[..., D["cab"]] = start_r
    out[..., D["link"]] = chair_r
    out[..., D["handle"]] = chair_r
    out[..., D["link_full"]] = goal_r
    out[..., D["handle_full"]] = goal_r
    out[..., D["full_length"]] = full
    out[..., D["open_length"]] = full - o[..., L["target_dist"]]
    out[..., D["ee_qpos"]] = o[..., L["ee_qpos"]]
    out[..., D["ee_qvel"]] = o[..., L["ee_qvel"]]
    part = o[..., L["part"]]
    d = np.linalg.norm(hand_tcp_position(o[..., L["ee_qpos"]]) - part[..., :3], axis=-1)
    extra = np.concatenate([o[..., L["chair_linvel"]], o[..., L["chair_angvel"]], o[..., L["tilt"]], part,
                            d[..., None]], axis=-1)
    return out.astype(np.float32), extra.astype(np.float32)


#: Tasks whose observations can be aligned to the drawer's layout: (aligner, extra columns).
ALIGNERS = {
    "genrob/OpenDoor-v0": (align_door_obs, DOOR_EXTRA_DIM),
    "genrob/PushChair-v0": (align_chair_obs, CHAIR_EXTRA_DIM),
}
#: How a policy reads an aligned task: not at all, the 53 drawer-layout floats, or those plus the extra block.
ALIGNMENT_MODES = ("none", "obs", "obs+extra")


def alignment_mode(task: str, policy_obs_dim: int, reads_extra_inputs: bool) -> str:
    """How a drawer-layout policy (``policy_obs_dim`` = 53) reads ``task``: 'none' where the task already speaks
    its layout (or the policy is not a drawer policy); 'obs+extra' for a policy that ``reads_extra_inputs`` (the
    gated adapter: ``genrob.nn.adapters.reads_extra_inputs``), which reads the extra block (its last column,
    ``tcp_to_part``, is the gate's d); 'obs' otherwise."""
    from genrob.tasks.registry import resolve_task

    try:
        task = resolve_task(task)
    except ValueError:
        return "none"  # not a genrob task (any Gymnasium id): nothing to align
    if task not in ALIGNERS or policy_obs_dim != DRAWER_OBS_DIM:
        return "none"
    return "obs+extra" if reads_extra_inputs else "obs"


def extra_dim(task: str) -> int:
    """Columns of ``task``'s extra block (DOOR_EXTRA_DIM, CHAIR_EXTRA_DIM)."""
    from genrob.tasks.registry import resolve_task

    return ALIGNERS[resolve_task(task)][1]


class AlignedObservation(gym.ObservationWrapper):
    """A door or chair env whose observations are the drawer's 53 floats (mode 'obs') or those followed by the
    task's extra block (mode 'obs+extra'), so a drawer policy and its adapters can act in it (paper §III-E)."""

    def __init__(self, env: gym.Env, task: str, mode: str = "obs"):
        from genrob.tasks.registry import resolve_task

        super().__init__(env)
        if mode not in ("obs", "obs+extra"):
            raise ValueError(f"alignment mode must be 'obs' or 'obs+extra', got {mode!r}")
        task = resolve_task(task)
        if task not in ALIGNERS:
            raise ValueError(f"no input alignment for task {task!r}; aligned tasks: {', '.join(ALIGNERS)}")
        self.align, n_extra = ALIGNERS[task]
        self.keep_extra = mode == "obs+extra"
        dim = DRAWER_OBS_DIM + (n_extra if self.keep_extra else 0)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (dim,), dtype=np.float32)

    def observation(self, observation):
        aligned, extra = self.align(observation)
        return np.concatenate([aligned, extra], axis=-1) if self.keep_extra else aligned
