import math

import numpy as np
import pytest

from genrob.policies import ScriptedPolicy
from genrob.rollout import run_episode
from genrob.scenes.procedural.door import door_ids
from genrob.tasks.door import DOOR_OBS_LAYOUT, OpenDoorEnv

FAST = ["door-02", "door-04", "door-01", "door-10", "door-16"]  # hbar left, knob, vbar right, hbar right, test hbar


@pytest.mark.parametrize("did", door_ids())
def test_every_door_builds_steps_and_rests(did):
    env = OpenDoorEnv(doors=[did])
    env.reset(seed=1)
    sc = env.scene
    for _ in range(5):
        obs, r, *_ = env.step(np.zeros(8))
    assert np.isfinite(obs).all() and np.isfinite(r)
    hand = set(sc.hand.geoms.tolist())
    for c in sc.data.contact[: sc.data.ncon]:
        assert not ({c.geom1, c.geom2} & hand), "hand starts in contact"
    assert abs(env.door_angle()) < 1e-3


def test_observation_matches_the_state():
    env = OpenDoorEnv(doors=["door-03"], randomize=False)
    obs, _ = env.reset(seed=0)
    sc, spec = env.scene, env.scene.spec
    L = DOOR_OBS_LAYOUT
    hpos, hrot = env.handle_frame()
    np.testing.assert_allclose(obs[L["handle"]][:3], hpos, atol=1e-6)
    np.testing.assert_allclose(obs[L["link"]][:3], spec.door_front_centre(), atol=1e-4)
    np.testing.assert_allclose(obs[L["hinge_pos"]], spec.hinge_point(), atol=1e-4)
    np.testing.assert_allclose(obs[L["hinge_axis"]], [0, 0, spec.hinge_sign], atol=1e-6)
    assert obs[L["radius"]][0] == pytest.approx(spec.handle_radius(), rel=1e-5)
    assert obs[L["full_angle"]][0] == pytest.approx(spec.range, rel=1e-5)
    assert obs[L["open_angle"]][0] == pytest.approx(0.0, abs=1e-6)
    # the "full" poses are where the door really is at its upper limit
    sc.data.qpos[sc.hinge_qpos] = spec.range
    sc.forward()
    np.testing.assert_allclose(obs[L["handle_full"]][:3], sc.site_xpos[sc.handle_site], atol=1e-5)
    np.testing.assert_allclose(obs[L["link_full"]][:3], sc.xpos[sc.door_body], atol=1e-5)
    q_full = obs[L["link_full"]][3:]
    assert abs(float(np.dot(q_full, sc.xquat[sc.door_body]))) == pytest.approx(1.0, abs=1e-5)


def _set_angle(env, angle, rate=0.0):
    sc = env.scene
    sc.data.qpos[sc.hinge_qpos] = angle
    sc.data.qvel[sc.hinge_dof] = rate
    sc.forward()
    return env.evaluate()


def test_success_at_the_pi_over_4_boundary_and_only_when_static():
    env = OpenDoorEnv(doors=["door-01"], randomize=False)
    env.reset(seed=0)
    assert not _set_angle(env, math.pi / 4 - 0.01)["success"]
    info = _set_angle(env, math.pi / 4 + 0.01)
    assert info["success"] and info["open_enough"]
    assert info["open_fraction"] == pytest.approx((math.pi / 4 + 0.01) / env.scene.spec.range, rel=1e-4)
    assert not _set_angle(env, 1.2, rate=1.5)["success"]  # open but swinging
    assert not _set_angle(env, 0.0)["success"]


def test_dense_reward_stays_in_the_cabinet_reward_bounds_and_sparse_is_success():
    from genrob.tasks.cabinet_reward import DENSE_MAX, DENSE_MIN

    env = OpenDoorEnv(doors=["door-02"])
    env.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(20):
        _, r, *_ = env.step(rng.uniform(-1, 1, 8))
        assert DENSE_MIN <= r <= DENSE_MAX
    env = OpenDoorEnv(doors=["door-02"], reward_mode="sparse")
    env.reset(seed=0)
    assert env.step(np.zeros(8))[1] == 0.0


def test_bad_input_gets_clear_errors():
    with pytest.raises(ValueError, match="door-77"):
        OpenDoorEnv(doors=["door-77"])
    with pytest.raises(ValueError, match="split"):
        OpenDoorEnv(split="validation")
    with pytest.raises(ValueError, match="reward_mode"):
        OpenDoorEnv(reward_mode="shaped")
    env = OpenDoorEnv(split="test")
    with pytest.raises(ValueError, match="door-00"):
        env.reset(options={"door_id": "door-00"})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"drawer": 1})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.full(8, np.nan))


def test_object_id_option_is_accepted_for_the_shared_cli():
    env = OpenDoorEnv(split="test")
    _, info = env.reset(seed=0, options={"object_id": "door-17"})
    assert info["door_id"] == info["object_id"] == "door-17"
    assert "cabinet_id" not in info  # a door is not called a cabinet any more (issue 16 item 2)
    with pytest.raises(ValueError, match="disagree"):
        env.reset(seed=0, options={"object_id": "door-17", "door_id": "door-18"})


def _expert_runs(dids, episodes):
    env = OpenDoorEnv(split="all")
    pol = ScriptedPolicy()
    return [run_episode(env, pol, seed=s, options={"door_id": d}) for d in dids for s in range(episodes)]


@pytest.mark.parametrize("did", FAST)
def test_expert_opens_doors(did):
    results = _expert_runs([did], 1)
    assert all(r.success for r in results), [(r.object_id, r.length) for r in results]
    for r in results:
        first_close = r.stages.index(1)
        assert r.stages[-1] == 3 and min(r.stages[first_close:]) >= 1


@pytest.mark.slow
def test_expert_opens_at_least_80_percent_over_all_25_doors():
    results = _expert_runs(door_ids("all"), 4)
    rate = np.mean([r.success for r in results])
    print(f"door expert: {rate:.1%} over {len(results)} episodes")
    assert rate >= 0.8
