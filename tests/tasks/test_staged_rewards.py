"""Exact values of the staged rewards in every stage, and the stage boundaries at their thresholds.

The drawer and the door share ``cabinet_reward.dense_reward`` (door: angles for q, the link's swing speed for the
speeds); the chair has its own. Each expected value below is written out term by term from the ManiSkill
formulas quoted in the modules' docstrings. The thresholds that reward and success share (static: 0.1 m/s and
1 rad/s for cabinets, 0.1 m/s and 0.2 rad/s for the chair) are checked on both sides, in the reward *and* in the
tasks' success, so moving one of them (or only one of its uses) fails here.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from genrob.tasks import cabinet_reward as cr
from genrob.tasks import chair_reward as ch
from genrob.tasks.cabinet_reward import CabinetRewardInput, dense_reward, stage_of

TINY = 1e-9


def cab(**kw) -> CabinetRewardInput:
    """A grasped handle (both fingers 5 mm off, grip midpoint 2 cm outside), closed joint, nothing moving."""
    base = dict(angle_err=0.0, finger_dists=(0.005, 0.005), mid_dist=0.02, q=0.0, qdot=0.0, q_target=0.3,
                link_lin_speed=0.0, link_ang_speed=0.0)
    return CabinetRewardInput(**{**base, **kw})


# ---- cabinet reward (drawer and door) ---------------------------------------------------------------------
def test_far_stage_value():
    # -3 angle/pi - 2 mean finger distance + (clip_norm(mid, -0.01, 0.004) - 1) - 2, stage term -7
    r, stage = dense_reward(cab(angle_err=0.5, finger_dists=(0.2, 0.4), mid_dist=-0.003))
    mid = (-0.003 + 0.01) / 0.014 - 1.0  # -0.5
    assert stage == cr.STAGE_FAR
    assert r == pytest.approx(-3 * 0.5 / math.pi - 2 * 0.3 + mid - 2 - 7, abs=1e-12)


def test_far_stage_caps_the_finger_distance_at_one_metre():
    r, _ = dense_reward(cab(finger_dists=(2.0, 3.0), mid_dist=1.0))
    assert r == pytest.approx(-2 * 1.0 + 0.0 - 2 - 7, abs=1e-12)


def test_close_stage_value_and_its_velocity_clip():
    base = -2 * 0.005 + 0 - 2  # angle 0, fingers 5 mm, midpoint outside (clip_norm = 1)
    for qdot, vel_term in ((0.2, 1.5 * 0.5), (-1.0, 0.0), (-0.1, 0.0), (0.5, 1.5), (2.0, 1.5)):
        r, stage = dense_reward(cab(q=0.075, qdot=qdot))
        assert stage == cr.STAGE_CLOSE
        assert r == pytest.approx(base + 0.5 * 0.25 + vel_term - 7 + 0.5, abs=1e-12), qdot


def test_open_stage_value_with_linear_and_angular_link_speed():
    base = -2 * 0.005 + 0 - 2
    # Open (q at the target), moving: the velocity bonus is replaced by -min(v + 0.5 w, 3); stage -7 + 0.5 + 3.5.
    r, stage = dense_reward(cab(q=0.3, qdot=0.3, link_lin_speed=0.3, link_ang_speed=0.4))
    assert stage == cr.STAGE_OPEN
    assert r == pytest.approx(base + 0.5 - (0.3 + 0.5 * 0.4) - 3.0, abs=1e-12)
    # The angular term alone (a door swinging with a still origin): w = 1.5 rad/s is not static, costs 0.75.
    r, stage = dense_reward(cab(q=0.3, link_ang_speed=1.5))
    assert stage == cr.STAGE_OPEN and r == pytest.approx(base + 0.5 - 0.75 - 3.0, abs=1e-12)
    # The penalty is capped at 3.
    r, _ = dense_reward(cab(q=0.3, link_lin_speed=5.0, link_ang_speed=5.0))
    assert r == pytest.approx(base + 0.5 - 3.0 - 3.0, abs=1e-12)


def test_static_stage_value_keeps_the_motion_penalty():
    base = -2 * 0.005 + 0 - 2
    # Beyond the target q's term stays at its cap (0.5); static speeds still cost v + 0.5 w; stage -7+0.5+3.5+1.
    r, stage = dense_reward(cab(q=0.35, link_lin_speed=0.05, link_ang_speed=0.5))
    assert stage == cr.STAGE_STATIC
    assert r == pytest.approx(base + 0.5 - (0.05 + 0.25) - 2.0, abs=1e-12)


def test_a_given_stage_is_used_as_given():
    x = cab(q=0.3)  # static by its numbers
    assert dense_reward(x, stage=cr.STAGE_OPEN) == (dense_reward(x)[0] - 1.0, cr.STAGE_OPEN)
    assert dense_reward(x, stage=cr.STAGE_FAR)[1] == cr.STAGE_FAR
    assert dense_reward(x, stage=cr.STAGE_FAR)[0] == pytest.approx(-2 * 0.005 - 2 - 7, abs=1e-12)


@pytest.mark.parametrize("field, at, expect_at, expect_beyond", [
    # (input, its threshold, stage at the threshold, stage just beyond it)
    ("link_lin_speed", cr.STATIC_LIN, cr.STAGE_STATIC, cr.STAGE_OPEN),
    ("link_ang_speed", cr.STATIC_ANG, cr.STAGE_STATIC, cr.STAGE_OPEN),
])
def test_static_thresholds_are_inclusive(field, at, expect_at, expect_beyond):
    assert stage_of(cab(q=0.3, **{field: at})) == expect_at
    assert stage_of(cab(q=0.3, **{field: at + TINY})) == expect_beyond


def test_static_thresholds_are_maniskills():
    assert (cr.STATIC_LIN, cr.STATIC_ANG, cr.CLOSE_DIST) == (0.1, 1.0, 0.01)


def test_close_and_open_boundaries():
    assert stage_of(cab(finger_dists=(0.01, 0.01))) == cr.STAGE_CLOSE
    assert stage_of(cab(finger_dists=(0.01, 0.01 + TINY))) == cr.STAGE_FAR
    assert stage_of(cab(finger_dists=(0.01 + TINY, 0.0))) == cr.STAGE_FAR
    assert stage_of(cab(mid_dist=TINY)) == cr.STAGE_CLOSE
    assert stage_of(cab(mid_dist=0.0)) == cr.STAGE_FAR
    assert stage_of(cab(q=0.3 - TINY)) == cr.STAGE_CLOSE
    assert stage_of(cab(q=0.3)) == cr.STAGE_STATIC


def test_midpoint_term_ramps_over_its_clip_range():
    far = dict(finger_dists=(0.5, 0.5))
    at = {m: dense_reward(cab(mid_dist=m, **far))[0] for m in (-0.02, -0.01, -0.003, 0.004, 0.05)}
    top = at[0.05]
    assert [top - at[m] for m in (-0.02, -0.01, -0.003, 0.004)] == pytest.approx([1.0, 1.0, 0.5, 0.0], abs=1e-12)


def test_normalised_reward_is_the_affine_map_of_the_dense_one():
    x = cab(q=0.3, qdot=0.3, link_lin_speed=0.3)
    r, stage = dense_reward(x)
    n, n_stage = cr.normalized_reward(x)
    assert n_stage == stage and n == pytest.approx((r + 15.0) / 11.5, abs=1e-12)
    assert (cr.DENSE_MIN, cr.DENSE_MAX) == (-15.0, -3.5)
    given, _ = cr.normalized_reward(x, stage=cr.STAGE_STATIC)  # a given stage is passed on to the dense reward
    assert given == pytest.approx((dense_reward(x, cr.STAGE_STATIC)[0] + 15.0) / 11.5, abs=1e-12) and given != n


def test_clip_norm_clips_both_ends_and_is_linear_between():
    assert [cr.clip_norm(x, 2.0, 4.0) for x in (1.0, 2.0, 2.5, 4.0, 9.0)] == [0.0, 0.0, 0.25, 1.0, 1.0]


# ---- the tasks: success and reward read the same thresholds -------------------------------------------
def _drawer_at(env, fraction: float, speed: float) -> dict:
    sc = env.scene
    dr = sc.drawers[env.drawer]
    lo, hi = dr.range
    sc.data.qpos[dr.qpos] = lo + fraction * (hi - lo)
    sc.data.qvel[dr.qvel] = speed
    sc.forward()
    return env.evaluate()


def _grasped(rin: CabinetRewardInput) -> CabinetRewardInput:
    return dataclasses.replace(rin, finger_dists=(0.0, 0.0), mid_dist=0.01)


def test_drawer_success_and_static_stage_switch_at_the_same_speed():
    from genrob.tasks.drawer import OpenDrawerEnv

    env = OpenDrawerEnv(cabinets=["cab-01"], randomize=False)
    env.reset(seed=0)
    for speed, static in ((0.1, True), (-0.1, True), (0.1 + 1e-7, False), (0.25, False)):
        info = _drawer_at(env, 0.95, speed)
        assert info["success"] is static, speed
        rin = info["reward_input"]
        assert rin.link_lin_speed == pytest.approx(abs(speed), abs=1e-12) and rin.link_ang_speed == 0.0
        assert stage_of(_grasped(rin)) == (cr.STAGE_STATIC if static else cr.STAGE_OPEN), speed
    assert not _drawer_at(env, 0.89, 0.0)["success"]  # static but short of 90 % open


def test_door_success_and_reward_see_its_swing_speed():
    """A door's link moves at w * r (r: hinge to the door's front centre); both 0.1 m/s and 1 rad/s apply."""
    from genrob.scenes.procedural.door import SUCCESS_ANGLE
    from genrob.tasks.door import OpenDoorEnv

    env = OpenDoorEnv(doors=["door-01"], randomize=False)
    env.reset(seed=0)
    sc = env.scene
    radius = sc.spec.link_radius()
    assert radius > 0.1  # so the 0.1 m/s limit binds before the 1 rad/s one
    lo = sc.hinge_range[0]

    def at(angle, rate):
        sc.data.qpos[sc.hinge_qpos] = lo + angle
        sc.data.qvel[sc.hinge_dof] = rate
        sc.forward()
        return env.evaluate()

    w_limit = cr.STATIC_LIN / radius
    for rate, static in ((0.0, True), (w_limit * (1 - 1e-6), True), (w_limit * (1 + 1e-6), False)):
        info = at(SUCCESS_ANGLE + 0.05, rate)
        rin = info["reward_input"]
        assert rin.link_ang_speed == pytest.approx(rate, abs=1e-12)
        assert rin.link_lin_speed == pytest.approx(rate * radius, abs=1e-12)
        assert info["success"] is static and info["open_enough"]
        assert stage_of(_grasped(rin)) == (cr.STAGE_STATIC if static else cr.STAGE_OPEN)
    # The open stage's penalty on the door is v + 0.5 w = w (r + 0.5).
    rin = _grasped(at(SUCCESS_ANGLE + 0.05, 0.5)["reward_input"])
    moving, _ = dense_reward(rin)
    still, _ = dense_reward(dataclasses.replace(rin, link_lin_speed=0.0, link_ang_speed=0.0))
    assert still - moving == pytest.approx(0.5 * (radius + 0.5) + 1.0, abs=1e-9)  # + the lost static bonus
    assert not at(SUCCESS_ANGLE - 1e-6, 0.0)["success"] and at(SUCCESS_ANGLE + 1e-6, 0.0)["success"]


def test_door_thresholds_are_inclusive_and_the_info_reports_the_state():
    from genrob.scenes.procedural.door import SUCCESS_ANGLE
    from genrob.tasks.door import OpenDoorEnv

    env = OpenDoorEnv(doors=["door-01"], randomize=False)
    env.reset(seed=0)
    sc = env.scene
    lo, hi = sc.hinge_range
    radius = sc.spec.link_radius()
    rate = cr.STATIC_LIN / radius
    while rate * radius > cr.STATIC_LIN:  # the largest swing rate whose link speed is exactly 0.1 m/s or just under
        rate = math.nextafter(rate, 0.0)
    while math.nextafter(rate, 1.0) * radius <= cr.STATIC_LIN:
        rate = math.nextafter(rate, 1.0)
    sc.data.qpos[sc.hinge_qpos] = lo + SUCCESS_ANGLE
    sc.data.qvel[sc.hinge_dof] = rate
    sc.forward()
    info = env.evaluate()
    q = float(sc.data.qpos[sc.hinge_qpos]) - lo
    assert q == SUCCESS_ANGLE or lo != 0.0
    assert info["open_enough"] and info["success"]  # open exactly at pi/4 and static exactly at the limit
    rin = info["reward_input"]
    assert rin.qdot == rate and rin.q == q and rin.q_target == SUCCESS_ANGLE and isinstance(rin.mid_dist, float)
    assert info["open_angle"] == q and info["open_fraction"] == pytest.approx(q / (hi - lo), abs=1e-15)
    sc.data.qvel[sc.hinge_dof] = math.nextafter(rate, 1.0)
    sc.forward()
    assert not env.evaluate()["success"]


def test_every_door_binds_the_linear_limit_first():
    """The door's link moves at w r with r > 0.1 m for every door, so 1 rad/s never decides 'static' before
    0.1 m/s does (which makes a < / <= change of the angular limit undetectable on doors)."""
    from genrob.scenes.procedural.door import door_ids, get_door

    assert min(get_door(d).link_radius() for d in door_ids("all")) > 0.1


# ---- chair reward -----------------------------------------------------------------------------------------
def chair(**kw) -> ch.ChairRewardInput:
    base = dict(ee_dist=0.05, tilt=0.1, target_dist=0.5, vel_to_target=0.3, lin_speed=0.3, ang_speed=0.0)
    return ch.ChairRewardInput(**{**base, **kw})


def _near(d: float, tilt: float) -> float:
    """The always-present terms: -d - clip(log(d + 1e-5), -10, 0) - 0.2 tilt."""
    return -d - min(max(math.log(d + 1e-5), -10.0), 0.0) - 0.2 * tilt


def test_chair_far_value():
    r, stage = ch.dense_reward(chair(ee_dist=0.5))
    assert stage == ch.STAGE_FAR and r == pytest.approx(2 * (_near(0.5, 0.1) - 10), abs=1e-12)
    r, _ = ch.dense_reward(chair(ee_dist=3.0))  # capped at 1 m: log(1) = 0
    assert r == pytest.approx(2 * (-1.0 - 0.02 - 10), abs=1e-9)


def test_chair_pushing_value():
    r, stage = ch.dense_reward(chair())
    push = 2 * (1 - math.exp(-0.3)) - 2 * 0.5
    assert stage == ch.STAGE_AT_CHAIR and r == pytest.approx(2 * (_near(0.05, 0.1) + push - 8), abs=1e-12)
    # Moving away: 1 - exp(0.5) unclipped; very fast away: clipped at -1 (and no overflow).
    r, _ = ch.dense_reward(chair(vel_to_target=-0.5))
    assert r == pytest.approx(2 * (_near(0.05, 0.1) + 2 * (1 - math.exp(0.5)) - 1.0 - 8), abs=1e-12)
    for v in (-4.0, -1000.0):
        r, _ = ch.dense_reward(chair(vel_to_target=v))
        assert r == pytest.approx(2 * (_near(0.05, 0.1) - 2 - 1.0 - 8), abs=1e-12), v
    r, _ = ch.dense_reward(chair(target_dist=5.0))  # capped at 2 m
    assert r == pytest.approx(2 * (_near(0.05, 0.1) + 2 * (1 - math.exp(-0.3)) - 4.0 - 8), abs=1e-12)


def test_chair_at_target_values():
    # On contact log(1e-5) is clipped to -10: +10. Moving at the target: 2 exp(-10 |v|), stage -10 + 2 + 2.
    r, stage = ch.dense_reward(chair(ee_dist=0.0, tilt=0.0, target_dist=0.1, lin_speed=0.3))
    assert stage == ch.STAGE_AT_TARGET and r == pytest.approx(2 * (10 + 2 * math.exp(-3) - 6), abs=1e-12)
    r, stage = ch.dense_reward(chair(ee_dist=0.0, tilt=0.0, target_dist=0.1, lin_speed=0.1, ang_speed=0.2))
    assert stage == ch.STAGE_STATIC and r == pytest.approx(2 * (10 + 2 * math.exp(-1) - 4), abs=1e-12)


def test_chair_tipped_value():
    r, stage = ch.dense_reward(chair(ee_dist=0.0, tilt=ch.TIPPED_TILT, target_dist=0.1, lin_speed=0.0))
    assert stage == ch.STAGE_FAR and r == pytest.approx(2 * (10 - 0.2 * ch.TIPPED_TILT - 15), abs=1e-12)


def test_chair_boundaries():
    assert ch.stage_of(chair(ee_dist=0.1 - TINY)) == ch.STAGE_AT_CHAIR
    assert ch.stage_of(chair(ee_dist=0.1)) == ch.STAGE_FAR
    assert ch.stage_of(chair(tilt=ch.TIPPED_TILT - TINY)) == ch.STAGE_AT_CHAIR
    assert ch.stage_of(chair(tilt=ch.TIPPED_TILT)) == ch.STAGE_FAR
    assert ch.stage_of(chair(target_dist=0.15)) == ch.STAGE_AT_TARGET
    assert ch.stage_of(chair(target_dist=0.15 + TINY)) == ch.STAGE_AT_CHAIR
    for lin, ang, stage in ((0.1, 0.2, ch.STAGE_STATIC), (0.1 + TINY, 0.0, ch.STAGE_AT_TARGET),
                            (0.0, 0.2 + TINY, ch.STAGE_AT_TARGET)):
        x = chair(target_dist=0.15, lin_speed=lin, ang_speed=ang)
        assert ch.stage_of(x) == stage and ch.dense_reward(x)[1] == stage
        # the reward's static bonus follows the same rule
        bonus = ch.dense_reward(x)[0] - 2 * (_near(0.05, 0.1) + 2 * math.exp(-10 * lin) - 6)
        assert bonus == pytest.approx(4.0 if stage == ch.STAGE_STATIC else 0.0, abs=1e-9)
    assert ch.dense_reward(chair(ee_dist=0.1, target_dist=0.1))[0] == pytest.approx(
        2 * (_near(0.1, 0.1) - 10), abs=1e-12)  # not near: no stage bonus at all


def test_chair_success_boundaries():
    ok = chair(target_dist=0.15, tilt=0.05 * math.pi - TINY, lin_speed=0.1, ang_speed=0.2, ee_dist=5.0)
    assert ch.is_success(ok)  # inclusive radius and speeds, no hand needed
    for change in (dict(target_dist=0.15 + TINY), dict(tilt=0.05 * math.pi), dict(lin_speed=0.1 + TINY),
                   dict(ang_speed=0.2 + TINY)):
        assert not ch.is_success(dataclasses.replace(ok, **change)), change
    assert (ch.TARGET_RADIUS, ch.STATIC_LIN, ch.STATIC_ANG, ch.NEAR_DIST) == (0.15, 0.1, 0.2, 0.1)


def test_chair_normalised_reward_and_bounds():
    assert ch.DENSE_MIN == pytest.approx(2 * (-1 - 0.2 * math.pi - 15)) and ch.DENSE_MAX == 16.0
    x = chair()
    r, stage = ch.dense_reward(x)
    n, n_stage = ch.normalized_reward(x)
    assert n_stage == stage and n == pytest.approx((r - ch.DENSE_MIN) / (ch.DENSE_MAX - ch.DENSE_MIN), abs=1e-12)
    assert ch.normalized_reward(x, stage=ch.STAGE_STATIC) == (n, ch.STAGE_STATIC)  # a given stage is passed on
    best = chair(ee_dist=0.0, tilt=0.0, target_dist=0.0, lin_speed=0.0)
    assert ch.dense_reward(best)[0] == pytest.approx(ch.DENSE_MAX) and ch.normalized_reward(best)[0] == 1.0
