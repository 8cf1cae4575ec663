import math

import gymnasium as gym
import numpy as np
import pytest

import genrob  # noqa: F401
from genrob.geometry import quat_from_yaw
from genrob.policies import ScriptedPolicy
from genrob.rollout import run_episode
from genrob.scenes.procedural.chair import chair_ids
from genrob.tasks.chair import CHAIR_OBS_LAYOUT, PushChairEnv
from genrob.tasks.chair_reward import (
    DENSE_MAX,
    DENSE_MIN,
    STAGE_AT_CHAIR,
    STAGE_AT_TARGET,
    STAGE_FAR,
    STAGE_STATIC,
    ChairRewardInput,
    dense_reward,
    is_success,
    normalized_reward,
    stage_of,
)

FAST = ["chair-00", "chair-01", "chair-18", "chair-22"]  # swivel+arms, legs, slippery castors, legs+arms


@pytest.mark.parametrize("cid", chair_ids())
def test_every_chair_builds_steps_and_rests(cid):
    env = PushChairEnv(chairs=[cid])
    obs, info = env.reset(seed=2)
    assert 0.4 - 1e-6 <= info["target_dist"] <= 0.7 + 1e-6 and not info["success"]
    start = env.chair_pose()[0]
    for _ in range(5):
        obs, r, *_ = env.step(np.zeros(8))
    assert np.isfinite(obs).all() and np.isfinite(r)
    sc = env.scene
    hand = set(sc.hand.geoms.tolist())
    for c in sc.data.contact[: sc.data.ncon]:
        assert not ({c.geom1, c.geom2} & hand), "hand starts in contact"
    np.testing.assert_allclose(env.chair_pose()[0], start, atol=2e-3)


def test_observation_matches_the_state():
    env = PushChairEnv(chairs=["chair-03"], randomize=False)
    obs, info = env.reset(seed=0)
    L = CHAIR_OBS_LAYOUT
    pos, rot = env.chair_pose()
    spec = env.scene.spec
    np.testing.assert_allclose(obs[L["chair"]][:3], pos, atol=1e-6)
    np.testing.assert_allclose(obs[L["start"]], obs[L["chair"]], atol=1e-6)
    np.testing.assert_allclose(obs[L["target"]], [-0.55, 0.0, spec.seat_height], atol=1e-5)
    np.testing.assert_allclose(obs[L["part"]][:3], spec.push_point()[0] + [0, 0, spec.seat_height], atol=1e-5)
    assert obs[L["target_dist"]][0] == pytest.approx(info["target_dist"], abs=1e-6)
    assert obs[L["tilt"]][0] == pytest.approx(0.0, abs=1e-6)


def _place(env, xy, yaw=0.0, tilt=0.0, vel=(0.0, 0.0, 0.0)):
    """Put the chair at ``xy`` (tilted about its y axis by ``tilt``), moving at ``vel``; return evaluate()."""
    sc = env.scene
    a = sc.free_qpos
    qy = np.array([math.cos(tilt / 2), 0.0, math.sin(tilt / 2), 0.0])
    qz = quat_from_yaw(yaw)
    w1, x1, y1, z1 = qz
    w2, x2, y2, z2 = qy
    q = [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
         w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2]
    sc.data.qpos[a:a + 3] = [xy[0], xy[1], sc.spec.seat_height]
    sc.data.qpos[a + 3:a + 7] = q
    sc.data.qvel[sc.free_dof:sc.free_dof + 6] = [*vel, 0.0, 0.0, 0.0]
    sc.forward()
    return env.evaluate()


def test_success_needs_the_radius_upright_and_static():
    env = PushChairEnv(chairs=["chair-02"], randomize=False)
    env.reset(seed=0)
    t = env.target
    assert _place(env, t[:2] + [0.149, 0.0])["success"]
    assert not _place(env, t[:2] + [0.0, 0.151])["success"]  # just outside the 0.15 m radius
    assert _place(env, t[:2], yaw=2.0)["success"]  # any heading will do
    assert _place(env, t[:2], tilt=0.04 * math.pi)["success"]
    tipped = _place(env, t[:2], tilt=0.3 * math.pi)
    assert not tipped["success"] and not tipped["upright"]
    assert not _place(env, t[:2], vel=(0.3, 0.0, 0.0))["success"]  # still rolling


def test_reward_stages_on_hand_made_inputs():
    base = dict(ee_dist=0.5, tilt=0.0, target_dist=0.5, vel_to_target=0.0, lin_speed=0.0, ang_speed=0.0)
    far = ChairRewardInput(**base)
    at_chair = ChairRewardInput(**{**base, "ee_dist": 0.0})
    pushing = ChairRewardInput(**{**base, "ee_dist": 0.0, "vel_to_target": 0.3, "lin_speed": 0.3})
    there = ChairRewardInput(**{**base, "ee_dist": 0.0, "target_dist": 0.1, "lin_speed": 0.3})
    done = ChairRewardInput(**{**base, "ee_dist": 0.0, "target_dist": 0.1})
    tipped = ChairRewardInput(**{**base, "ee_dist": 0.0, "tilt": 0.5 * math.pi})
    assert [stage_of(x) for x in (far, at_chair, there, done, tipped)] == [
        STAGE_FAR, STAGE_AT_CHAIR, STAGE_AT_TARGET, STAGE_STATIC, STAGE_FAR]
    r = {k: dense_reward(x)[0] for k, x in dict(far=far, at_chair=at_chair, pushing=pushing, there=there,
                                                  done=done, tipped=tipped).items()}
    assert r["far"] < r["at_chair"] < r["pushing"] < r["there"] < r["done"]
    assert r["tipped"] < r["at_chair"]  # tipping the chair costs 5 stage points, holding it or not
    # ManiSkill's numbers: far = 2 (-0.5 - log(0.5) - 10); done = 2 (10 + 2 + (-10 + 6))
    assert r["far"] == pytest.approx(2 * (-0.5 - math.log(0.5 + 1e-5) - 10))
    assert r["done"] == pytest.approx(2 * (10 + 2 - 4), abs=1e-12)  # on contact log(1e-5) clips to -10: exact
    assert is_success(done) and not is_success(there) and not is_success(tipped)


def test_dense_reward_is_bounded_and_normalized_in_unit_range():
    rng = np.random.default_rng(0)
    for _ in range(3000):
        x = ChairRewardInput(ee_dist=float(rng.choice([0.0, rng.uniform(0, 3)])), tilt=float(rng.uniform(0, math.pi)),
                             target_dist=float(rng.choice([0.0, rng.uniform(0, 5)])),
                             vel_to_target=float(rng.uniform(-20, 20)), lin_speed=float(rng.uniform(0, 20)),
                             ang_speed=float(rng.uniform(0, 5)))
        r, _ = dense_reward(x)
        assert DENSE_MIN - 1e-9 <= r <= DENSE_MAX + 1e-9
        assert 0.0 <= normalized_reward(x)[0] <= 1.0


def test_bad_input_gets_clear_errors():
    with pytest.raises(ValueError, match="chair-77"):
        PushChairEnv(chairs=["chair-77"])
    with pytest.raises(ValueError, match="multiple"):
        PushChairEnv(physics_hz=510)
    env = PushChairEnv(split="test")
    with pytest.raises(ValueError, match="chair-00"):
        env.reset(options={"chair_id": "chair-00"})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"door_id": "door-00"})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(6))


def test_reward_modes():
    expect = {"normalized_dense": lambda info: normalized_reward(info["reward_input"])[0],
              "sparse": lambda info: float(info["success"])}
    for mode, fn in expect.items():
        env = PushChairEnv(reward_mode=mode)
        env.reset(seed=0)
        _, r, *_, info = env.step(np.zeros(8))
        assert r == fn(info), mode  # the mode's function of the measured state, not just a number in [0, 1]
        assert 0.0 <= r < 1.0


def _expert_runs(cids, episodes):
    env = PushChairEnv(split="all")
    pol = ScriptedPolicy()
    return [run_episode(env, pol, seed=s, options={"chair_id": c}) for c in cids for s in range(episodes)]


@pytest.mark.parametrize("cid", FAST)
def test_expert_pushes_chairs_onto_the_target(cid):
    results = _expert_runs([cid], 1)
    assert all(r.success for r in results), [(r.object_id, r.length) for r in results]
    assert all(STAGE_AT_CHAIR in r.stages for r in results)  # it got there by pushing


@pytest.mark.slow
def test_expert_succeeds_on_at_least_80_percent_over_all_25_chairs():
    results = _expert_runs(chair_ids("all"), 4)
    rate = np.mean([r.success for r in results])
    print(f"chair expert: {rate:.1%} over {len(results)} episodes")
    assert rate >= 0.8


def test_scripted_policy_picks_the_expert_of_each_task():
    from genrob.policies import expert_for
    from genrob.tasks.chair_expert import ChairExpert
    from genrob.tasks.door import OpenDoorEnv
    from genrob.tasks.door_expert import DoorExpert
    from genrob.tasks.drawer import OpenDrawerEnv
    from genrob.tasks.expert import DrawerExpert

    pol = ScriptedPolicy()
    for env, kind in ((OpenDrawerEnv(), DrawerExpert), (PushChairEnv(), ChairExpert), (OpenDoorEnv(), DoorExpert),
                      (gym.make("genrob/PushChair-v0"), ChairExpert)):
        obs, _ = env.reset(seed=0)
        pol.reset()
        assert pol(env, obs).shape == (8,) and type(pol.expert) is kind
    with pytest.raises(ValueError, match="no scripted expert"):
        expert_for(object())
