import numpy as np
import pytest

from genrob.scenes.procedural.named_cabinets import cabinet_ids
from genrob.tasks.cabinet_reward import STAGE_CLOSE, STAGE_STATIC
from genrob.tasks.drawer import OBS_LAYOUT, OpenDrawerEnv
from genrob.tasks.registry import resolve_task


@pytest.mark.parametrize("cid", cabinet_ids("all"))
def test_every_cabinet_builds_steps_and_rests_without_interpenetration(cid):
    env = OpenDrawerEnv(cabinets=[cid])
    for drawer in range(env._scene(cid).spec.n_drawers):
        env.reset(seed=1, options={"drawer": drawer})
        sc = env.scene
        d = sc.data
        for _ in range(5):
            env.step(np.zeros(8))
        # at rest nothing touches the hand and no drawer moves by itself
        hand = set(sc.hand.geoms.tolist())
        for c in d.contact[: d.ncon]:
            assert not ({c.geom1, c.geom2} & hand), "hand starts in contact"
        assert all(abs(d.qpos[dr.qpos]) < 1e-3 for dr in sc.drawers)


def test_observation_matches_the_state():
    env = OpenDrawerEnv(cabinets=["cab-04"], randomize=False)
    obs, info = env.reset(seed=0, options={"drawer": 2})
    hpos, _ = env.handle_frame()
    np.testing.assert_allclose(obs[OBS_LAYOUT["handle"]][:3], hpos, atol=1e-6)
    full_len = obs[OBS_LAYOUT["full_length"]][0]
    assert full_len == pytest.approx(env.scene.spec.travel(), rel=1e-5)
    np.testing.assert_allclose(obs[OBS_LAYOUT["handle_full"]][:3] - obs[OBS_LAYOUT["handle"]][:3],
                               [full_len, 0, 0], atol=1e-5)
    assert obs[OBS_LAYOUT["open_length"]][0] == pytest.approx(0.0, abs=1e-6)


def test_success_needs_open_and_static():
    env = OpenDrawerEnv(cabinets=["cab-01"], randomize=False)
    env.reset(seed=0)
    sc = env.scene
    dr = sc.drawers[0]
    lo, hi = dr.range
    sc.data.qpos[dr.qpos] = lo + 0.95 * (hi - lo)
    sc.data.qvel[dr.qvel] = 0.5  # open but moving
    sc.forward()
    assert not env.evaluate()["success"]
    sc.data.qvel[dr.qvel] = 0.0
    sc.forward()
    assert env.evaluate()["success"]
    sc.data.qpos[dr.qpos] = lo + 0.85 * (hi - lo)  # static but not open enough
    sc.forward()
    assert not env.evaluate()["success"]


@pytest.mark.parametrize("action, match", [
    (np.full(8, np.nan), "NaN"),
    (np.array([0, 0, np.inf, 0, 0, 0, 0, 0]), "NaN or inf"),
    (np.zeros(7), "shape"),
    (np.full(8, 2.0), r"outside \[-1, 1\]"),
])
def test_bad_actions_get_clear_errors(action, match):
    env = OpenDrawerEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)


def test_clip_actions_option():
    """clip_actions=True: an action outside [-1, 1] acts exactly as its clipped value (same state, same reward)."""
    over = np.array([2.0, -3.0, 1.5, 0.2, -1.2, 0.0, 5.0, -0.5])
    clipped, wild = OpenDrawerEnv(clip_actions=True), OpenDrawerEnv(clip_actions=True)
    clipped.reset(seed=0)
    wild.reset(seed=0)
    for _ in range(3):
        a = wild.step(over)
        b = clipped.step(np.clip(over, -1.0, 1.0))
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1] == b[1]
    moved = OpenDrawerEnv()
    moved.reset(seed=0)
    assert not np.array_equal(moved.step(np.zeros(8))[0], b[0])  # the clipped action did something


@pytest.mark.parametrize("kwargs, match", [
    (dict(split="validation"), "split"),
    (dict(cabinets=["cab-77"]), "cab-77"),
    (dict(reward_mode="shaped"), "reward_mode"),
    (dict(physics_hz=510), "multiple"),
])
def test_bad_construction_gets_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        OpenDrawerEnv(**kwargs)


def test_bad_reset_options():
    env = OpenDrawerEnv(split="test")
    with pytest.raises(ValueError, match="cab-00"):
        env.reset(options={"cabinet_id": "cab-00"})
    with pytest.raises(ValueError, match="drawer"):
        env.reset(options={"cabinet_id": "cab-15", "drawer": 9})
    with pytest.raises(ValueError, match="unknown task"):
        resolve_task("OpenFridge-v0")


def test_reward_modes_and_physics_rate():
    """Each mode's reward is its function of the step's measured state (not just a number in range)."""
    from genrob.tasks.cabinet_reward import dense_reward, normalized_reward

    expect = {"dense": lambda info: dense_reward(info["reward_input"])[0],
              "normalized_dense": lambda info: normalized_reward(info["reward_input"])[0],
              "sparse": lambda info: float(info["success"])}
    rewards = {}
    for mode, fn in expect.items():
        env = OpenDrawerEnv(reward_mode=mode, physics_hz=100)
        env.reset(seed=0)
        _, r, *_, info = env.step(np.zeros(8))
        assert r == fn(info), mode
        rewards[mode] = r
    assert rewards["dense"] < -3.5 and 0 < rewards["normalized_dense"] < 1 and rewards["sparse"] == 0.0


def test_stage_values_are_reachable_by_hand_made_grasp():
    from genrob.tasks.expert import DrawerExpert

    env = OpenDrawerEnv(cabinets=["cab-00"])
    env.reset(seed=0)
    ex = DrawerExpert()
    stages = []
    for _ in range(200):
        *_, te, tr, info = env.step(ex.act(env))
        stages.append(info["stage"])
        if te or tr:
            break
    assert STAGE_CLOSE in stages and stages[-1] == STAGE_STATIC
