import numpy as np
import pytest

from genrob.policies import ScriptedPolicy
from genrob.rollout import run_episode
from genrob.scenes.procedural.named_cabinets import cabinet_ids
from genrob.tasks.drawer import OpenDrawerEnv

FAST = ["cab-00", "cab-02", "cab-11", "cab-16"]  # bar, edge, knob in columns, knob


def _run(cids, episodes):
    env = OpenDrawerEnv(split="all")
    pol = ScriptedPolicy()
    results = [run_episode(env, pol, seed=s, options={"cabinet_id": c}) for c in cids for s in range(episodes)]
    return results



@pytest.mark.parametrize("cid", FAST)
def test_expert_opens_drawers(cid):
    results = _run([cid], 2)
    assert all(r.success for r in results), [(r.object_id, r.length) for r in results]
    for r in results:
        # the stage never falls back once the hand holds the handle, and it ends on the last stage
        first_close = r.stages.index(1)
        assert r.stages[-1] == 3 and min(r.stages[first_close:]) >= 1


def test_per_step_reward_rises_through_the_stages():
    env = OpenDrawerEnv(cabinets=["cab-05"])
    obs, info = env.reset(seed=3)
    pol = ScriptedPolicy()
    pol.reset()
    by_stage = {}
    done = False
    while not done:
        obs, r, te, tr, info = env.step(pol(env, obs))
        by_stage.setdefault(info["stage"], []).append(r)
        done = te or tr
    means = [np.mean(by_stage[s]) for s in sorted(by_stage)]
    assert sorted(by_stage) == [0, 1, 2, 3] or sorted(by_stage) == [0, 1, 3]
    assert means == sorted(means)


@pytest.mark.slow
def test_expert_opens_every_one_of_the_25_cabinets():
    results = _run(cabinet_ids("all"), 4)
    rate = np.mean([r.success for r in results])
    print(f"scripted expert: {rate:.1%} over {len(results)} episodes")
    assert rate == 1.0  # README: 100 % (100 episodes)
