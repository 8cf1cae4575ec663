import math

import pytest

from genrob.tasks.cabinet_reward import (
    DENSE_MAX,
    DENSE_MIN,
    STAGE_CLOSE,
    STAGE_FAR,
    STAGE_OPEN,
    STAGE_STATIC,
    CabinetRewardInput,
    clip_norm,
    dense_reward,
    normalized_reward,
)


def state(**kw):
    base = dict(angle_err=0.0, finger_dists=(0.005, 0.005), mid_dist=0.02, q=0.0, qdot=0.0, q_target=0.3,
                link_lin_speed=0.0, link_ang_speed=0.0)
    base.update(kw)
    return CabinetRewardInput(**base)


def test_clip_norm():
    assert clip_norm(-1, -0.1, 0.5) == 0 and clip_norm(1, -0.1, 0.5) == 1
    assert clip_norm(0.2, -0.1, 0.5) == pytest.approx(0.5)


def test_far_stage_when_a_finger_is_away_or_handle_inside_the_grip_midpoint():
    assert dense_reward(state(finger_dists=(0.005, 0.02)))[1] == STAGE_FAR
    assert dense_reward(state(mid_dist=-0.001))[1] == STAGE_FAR


def test_stages_rise_and_reward_rises_with_them():
    far = dense_reward(state(finger_dists=(0.2, 0.2), mid_dist=0.2, angle_err=0.5))
    close = dense_reward(state())
    pulling = dense_reward(state(q=0.15, qdot=0.3))
    opened_moving = dense_reward(state(q=0.3, qdot=0.3, link_lin_speed=0.3))
    opened_static = dense_reward(state(q=0.3, qdot=0.0))
    assert [far[1], close[1], pulling[1], opened_moving[1], opened_static[1]] == [
        STAGE_FAR, STAGE_CLOSE, STAGE_CLOSE, STAGE_OPEN, STAGE_STATIC]
    rewards = [far[0], close[0], pulling[0], opened_moving[0], opened_static[0]]
    assert rewards == sorted(rewards)


def test_exact_values_of_a_hand_made_state():
    # close, half open, moving at 0.2 m/s, 0.1 rad off
    r, stage = dense_reward(state(angle_err=0.1, q=0.15, qdot=0.2))
    import math

    expected = (-3 * 0.1 / math.pi - 2 * 0.005 + (1 - 1) - 2) + 0.5 * 0.5 + 1.5 * 0.5 + (-7 + 0.5)
    assert stage == STAGE_CLOSE and r == pytest.approx(expected)


def test_open_but_not_close_is_not_rewarded_as_open():
    assert dense_reward(state(finger_dists=(0.3, 0.3), q=0.3))[1] == STAGE_FAR


def test_bounds_and_normalisation():
    worst = state(angle_err=math.pi, finger_dists=(5.0, 5.0), mid_dist=-1.0)
    best = state(q=0.3, finger_dists=(0.0, 0.0))
    assert DENSE_MIN <= dense_reward(worst)[0] <= DENSE_MAX
    assert dense_reward(best)[0] == pytest.approx(DENSE_MAX)
    assert normalized_reward(best)[0] == pytest.approx(1.0)
    # worst: -3 (angle pi) - 2 (distance capped at 1 m) - 1 (midpoint deep inside) - 2 - 7 = DENSE_MIN exactly
    assert dense_reward(worst)[0] == pytest.approx(DENSE_MIN) and normalized_reward(worst)[0] == pytest.approx(0.0)
