"""ManiSkill's staged dense reward for pushing a chair to a target, as a pure function of plain numbers.

Facts from ManiSkill 1's ``PushChairEnv.compute_dense_reward`` (the paper trains on ManiSkill's
reward): with ``d`` the mean distance of the end-effector points to the chair, ``tilt`` the angle between the chair's
z axis and the world's, ``dist`` the chair's xy distance to the target and ``v``, ``w`` its linear and angular speed:

- always ``r = -d - clip(log(d + 1e-5), -10, 0) - 0.2 tilt``, stage term -10;
- upright enough (``tilt < 0.2 pi``) and the hand at the chair (``d < 0.1``): stage +2, and then
  - at the target (``dist <= 0.15``): stage +2, ``r += 2 exp(-10 |v|)``; also static (``|v| <= 0.1``,
    ``|w| <= 0.2``): stage +2;
  - elsewhere: ``r += 2 clip(1 - exp(-v_t), -1, inf) - 2 dist`` with ``v_t`` the chair's velocity towards the
    target;
- tipped over (``tilt >= 0.2 pi``): stage -5;
- total ``2 (r + stage)``.

ManiSkill also subtracts ``1e-6 |action|``; the term is dropped here (the reward is a function of the state alone,
as the cabinet reward is, and the term is below any other by orders of magnitude).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Success and reward constants (ManiSkill 1 PushChair; the paper's §IV-A success radius and tilt).
TARGET_RADIUS = 0.15
UPRIGHT_TILT = 0.05 * math.pi  # success: tilt below this
TIPPED_TILT = 0.2 * math.pi  # reward: the chair counts as tipped over beyond this
NEAR_DIST = 0.1  # the hand is "at the chair" within this (m)
STATIC_LIN, STATIC_ANG = 0.1, 0.2  # m/s, rad/s
REWARD_SCALE = 2.0
#: Distances are capped here so the reward is bounded (m).
MAX_EE_DIST, MAX_TARGET_DIST = 1.0, 2.0
#: Bounds of the dense reward (follow from the terms above and the caps; checked in the tests).
DENSE_MIN = REWARD_SCALE * (-MAX_EE_DIST - 0.2 * math.pi - 15.0)
DENSE_MAX = REWARD_SCALE * (10.0 + 2.0 - 4.0)

STAGE_FAR, STAGE_AT_CHAIR, STAGE_AT_TARGET, STAGE_STATIC = 0, 1, 2, 3


@dataclass(slots=True)
class ChairRewardInput:
    """Everything the reward reads, measured once per step by the task's ``evaluate()``."""

    ee_dist: float  # m, mean distance of the fingertips to the chair's surface (0 on contact)
    tilt: float  # rad, angle between the chair's z axis and the world's z
    target_dist: float  # m, chair origin to the target in the xy plane
    vel_to_target: float  # m/s, the chair's horizontal velocity component towards the target
    lin_speed: float  # m/s, |linear velocity| of the chair
    ang_speed: float  # rad/s, |angular velocity| of the chair


def stage_of(x: ChairRewardInput) -> int:
    """0 far from the chair (or tipped over), 1 at the chair, 2 chair at the target, 3 there and static."""
    if x.tilt >= TIPPED_TILT or x.ee_dist >= NEAR_DIST:
        return STAGE_FAR
    if x.target_dist > TARGET_RADIUS:
        return STAGE_AT_CHAIR
    return STAGE_STATIC if x.lin_speed <= STATIC_LIN and x.ang_speed <= STATIC_ANG else STAGE_AT_TARGET


def is_success(x: ChairRewardInput) -> bool:
    """Paper §IV-A / ManiSkill: within the target radius, upright (tilt < 0.05 pi) and static. No hand needed."""
    return (x.target_dist <= TARGET_RADIUS and x.tilt < UPRIGHT_TILT and x.lin_speed <= STATIC_LIN
            and x.ang_speed <= STATIC_ANG)


def dense_reward(x: ChairRewardInput, stage: int | None = None) -> tuple[float, int]:
    """(reward, stage) for one step; the reward lies within [DENSE_MIN, DENSE_MAX]."""
    d = min(max(x.ee_dist, 0.0), MAX_EE_DIST)
    dist = min(x.target_dist, MAX_TARGET_DIST)
    r = -d - min(max(math.log(d + 1e-5), -10.0), 0.0) - 0.2 * x.tilt
    stage_reward = -10.0
    if stage is None:
        stage = stage_of(x)
    if x.tilt >= TIPPED_TILT:
        stage_reward -= 5.0
    elif x.ee_dist < NEAR_DIST:
        stage_reward += 2.0
        if dist <= TARGET_RADIUS:
            stage_reward += 2.0
            r += 2.0 * math.exp(-10.0 * x.lin_speed)
            if x.lin_speed <= STATIC_LIN and x.ang_speed <= STATIC_ANG:
                stage_reward += 2.0
        else:
            # 1 - exp(-v) overflows for very negative v, where the clip gives -1 anyway.
            toward = 1.0 - math.exp(-x.vel_to_target) if x.vel_to_target > -5.0 else -1.0
            r += 2.0 * max(toward, -1.0) - 2.0 * dist
    return float(REWARD_SCALE * (r + stage_reward)), stage


def normalized_reward(x: ChairRewardInput, stage: int | None = None) -> tuple[float, int]:
    """The dense reward mapped affinely to [0, 1]."""
    r, stage = dense_reward(x, stage)
    return (r - DENSE_MIN) / (DENSE_MAX - DENSE_MIN), stage
