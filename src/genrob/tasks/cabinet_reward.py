"""ManiSkill's staged dense reward for opening a cabinet joint (paper eq. 1), as a pure function.

Facts from ManiSkill 1/2 ``OpenCabinetEnv``: the stage term starts at -7; "close" means both fingers
within 1 cm of the handle and the point between the fingertips outside it; once close, the joint's velocity and
position are rewarded; once open enough, velocity is replaced by a penalty on link motion; once also static, one
more stage bonus. Being a function of plain numbers, the same code serves drawers and doors and is tested on
hand-made states.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Both fingertips must be within this distance (m) of the handle to count as close (ManiSkill: 0.01).
CLOSE_DIST = 0.01
#: Link speed limits for "static" (ManiSkill: 0.1 m/s, 1 rad/s).
STATIC_LIN, STATIC_ANG = 0.1, 1.0
#: Bounds used by the normalised reward: the dense reward lies in [DENSE_MIN, DENSE_MAX] (distances capped at 1 m).
DENSE_MIN, DENSE_MAX = -15.0, -3.5

STAGE_FAR, STAGE_CLOSE, STAGE_OPEN, STAGE_STATIC = 0, 1, 2, 3
#: Stage names for tables and logs.
STAGE_NAMES = {STAGE_FAR: "far", STAGE_CLOSE: "close", STAGE_OPEN: "open", STAGE_STATIC: "static"}


def clip_norm(x: float, lo: float, hi: float) -> float:
    """Clip ``x`` to [lo, hi] and map it linearly to [0, 1] (ManiSkill's ``clip_and_normalize``)."""
    return (min(max(x, lo), hi) - lo) / (hi - lo)


@dataclass(slots=True)
class CabinetRewardInput:
    """Everything the reward reads, measured once per step by the task's ``evaluate()``."""

    angle_err: float  # rad, hand frame vs the nearest grasp frame of the handle
    finger_dists: tuple[float, float]  # m, each fingertip to the handle surface (0 on contact)
    mid_dist: float  # m, signed distance of the point between the fingertips to the handle (< 0 inside)
    q: float  # joint position relative to its closed end (m or rad)
    qdot: float  # joint velocity (m/s or rad/s), positive = opening
    q_target: float  # the open-enough position relative to the closed end (90 % of the range)
    link_lin_speed: float  # m/s
    link_ang_speed: float  # rad/s


def stage_of(x: CabinetRewardInput) -> int:
    close = max(x.finger_dists) <= CLOSE_DIST and x.mid_dist > 0
    open_enough = x.q >= x.q_target
    static = x.link_lin_speed <= STATIC_LIN and x.link_ang_speed <= STATIC_ANG
    if not close:
        # Success does not need the hand on the handle; the reward stage does (ManiSkill).
        return STAGE_FAR
    if not open_enough:
        return STAGE_CLOSE
    return STAGE_STATIC if static else STAGE_OPEN


def dense_reward(x: CabinetRewardInput, stage: int | None = None) -> tuple[float, int]:
    """(reward, stage) for one step. Reward is always within [DENSE_MIN, DENSE_MAX].

    ``stage`` may be passed when the caller already computed ``stage_of(x)``.
    """
    mean_d = min(sum(x.finger_dists) / len(x.finger_dists), 1.0)
    r = -3.0 * x.angle_err / np.pi - 2.0 * mean_d + (clip_norm(x.mid_dist, -0.01, 0.004) - 1.0) - 2.0
    stage_reward = -7.0
    if stage is None:
        stage = stage_of(x)
    if stage >= STAGE_CLOSE:
        stage_reward += 0.5
        r += 0.5 * clip_norm(x.q, 0.0, x.q_target)
        if stage == STAGE_CLOSE:
            r += 1.5 * clip_norm(x.qdot, -0.1, 0.5)
        else:
            stage_reward += 3.5
            r += -min(x.link_lin_speed + 0.5 * x.link_ang_speed, 3.0)
            if stage == STAGE_STATIC:
                stage_reward += 1.0
    return float(r + stage_reward), stage


def normalized_reward(x: CabinetRewardInput, stage: int | None = None) -> tuple[float, int]:
    """The dense reward mapped affinely to [0, 1] (1 = open, static and held, as in ManiSkill3's normalised mode)."""
    r, stage = dense_reward(x, stage)
    return (r - DENSE_MIN) / (DENSE_MAX - DENSE_MIN), stage
