"""The hand model: the free hand's frame, its action and its servo law, the one copy every hand-mover reads.

The free hand (the embodiment every skill is learned with), a physically simulated robot moving a commanded hand
pose, and the torch-free deployment runtime all turn the policy's 8-float action into hand targets the same way:

- the hand's 6 coordinates are 3 slides (m, the hand base's world position) and 3 hinges (rad) acting in series
  x, y, z on :data:`HAND_MOUNT` (:func:`hand_rotation`, inverted by :func:`hand_angles`); the TCP lies
  ``TCP_OFFSET`` m along the hand's z (:func:`hand_base`);
- the servo law (:func:`servo_targets`): ``target += a * MAX_VEL * dt``, kept within :data:`TARGET_BAND` of the
  measured coordinates (anti-windup: a blocked hand builds up no force) and within the coordinates' range;
- the finger mapping (:func:`finger_targets`): the action's two numbers in [-1, 1] -> openings in
  [0, ``finger_max``] m.

Also the hand's dimensions and joint names (:data:`TCP_OFFSET`, :data:`FINGER_BASE`, :data:`FINGER_MAX`,
:data:`HAND_JOINTS`, :data:`FINGER_JOINTS`), which the hand's MJCF (:mod:`genrob.embodiment.hand_mjcf`), the tasks'
experts and the robots read. Imports NumPy and genrob's geometry only (no simulator, no torch, no task, no scene),
so every layer and the deployment runtime use it as it is.
"""

from __future__ import annotations

import numpy as np

from genrob.geometry import euler_xyz_from_mat, rot_x, rot_y, rot_z

# ---- the hand's dimensions (Panda hand: franka_description, hand and finger links) and joint names --------------
#: Distance from the hand base to the tool centre point between the fingertip pads (Franka Panda docs).
TCP_OFFSET = 0.1034
#: Height of the finger joints above the hand base (franka_description hand.urdf, finger joint origin z).
FINGER_BASE = 0.0584
#: Largest opening of one finger (m): the finger slides' range and servo targets are [0, FINGER_MAX].
FINGER_MAX = 0.04
#: The free hand's 6 virtual joints (3 slides, then 3 hinges acting in series x, y, z) and its 2 finger slides.
HAND_JOINTS = ("hand_x", "hand_y", "hand_z", "hand_rx", "hand_ry", "hand_rz")
FINGER_JOINTS = ("finger_left", "finger_right")

#: Length of the hand action: 6 virtual-joint velocity commands + 2 finger position targets, each in [-1, 1].
ACT_DIM = 8
#: Velocity scale of the 6 virtual joints at |action| = 1: m/s for the slides, rad/s for the hinges.
MAX_VEL = np.array([0.4, 0.4, 0.4, 1.2, 1.2, 1.2])
#: How far a servo target may lead its joint (m, rad): bounds the force a blocked hand builds up.
TARGET_BAND = np.array([0.05, 0.05, 0.05, 0.3, 0.3, 0.3])
#: Hand frame at zero hinge angles (columns: hand x, y, z in world): approach along -x, fingers along +z.
HAND_MOUNT = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])

__all__ = ["ACT_DIM", "FINGER_BASE", "FINGER_JOINTS", "FINGER_MAX", "HAND_JOINTS", "HAND_MOUNT", "MAX_VEL", "TARGET_BAND", "TCP_OFFSET", "finger_targets",
           "hand_angles", "hand_base", "hand_rotation", "servo_targets"]


def hand_rotation(angles: np.ndarray, mount: np.ndarray = HAND_MOUNT) -> np.ndarray:
    """World rotation (3, 3) of the hand for hinge angles (rx, ry, rz) in rad: the hinges act in series x, y, z."""
    return rot_x(angles[0]) @ rot_y(angles[1]) @ rot_z(angles[2]) @ mount


def hand_angles(rot: np.ndarray, mount: np.ndarray = HAND_MOUNT) -> np.ndarray:
    """Hinge angles (3,) in rad of a hand whose TCP frame is ``rot`` (3, 3): the inverse of :func:`hand_rotation`,
    the middle angle in [-pi/2, pi/2]."""
    return euler_xyz_from_mat(rot @ mount.T)


def hand_base(tcp: np.ndarray, r_hand: np.ndarray) -> np.ndarray:
    """Position (m) of the hand's base frame (the virtual slides' point) for a TCP position and hand rotation."""
    return tcp - r_hand @ np.array([0.0, 0.0, TCP_OFFSET])


def finger_targets(action: np.ndarray, finger_max: float = FINGER_MAX) -> np.ndarray:
    """The action's two finger numbers (``action[6:]``, in [-1, 1]) as opening targets in [0, ``finger_max``] m."""
    return (action[6:] + 1.0) * (0.5 * finger_max)


def servo_targets(target: np.ndarray, action: np.ndarray, vel_step: np.ndarray, coords: np.ndarray,
                  lo: np.ndarray, hi: np.ndarray, band: np.ndarray = TARGET_BAND) -> np.ndarray:
    """The servo law: the 6 hand targets after one control period.

    ``target + action[:6] * vel_step`` (``vel_step`` = :data:`MAX_VEL` x the period, m and rad), then within
    ``band`` of the measured coordinates ``coords`` (6,), then within ``[lo, hi]`` (6,). Returns a new array."""
    t = target + action[:6] * vel_step
    t = np.minimum(np.maximum(t, coords - band), coords + band)
    return np.minimum(np.maximum(t, lo), hi)
