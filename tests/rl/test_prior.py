"""The prior buffer (``genrob.rl.prior``): filled once, never overwritten, mixed into each batch at exactly its share.

Rows are told apart by their observation's sign: the prior buffer's rows are positive (1, 2, ...), the online
buffer's negative, so a batch says where each of its rows came from.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.vector import AutoresetMode

from genrob.rl.buffer import ReplayBuffer
from genrob.rl.prior import PriorBuffer, PriorPlan, collect_prior, mixed_batch, prior_rows

from .tiny_env import TinyEnv

OBS, ACT = 2, 2


def _rows(values):
    v = np.asarray(values, dtype=np.float32)
    n = len(v)
    return (np.stack([v, v], 1), np.zeros((n, ACT), np.float32), v, np.stack([v, v], 1), np.zeros(n, np.float32))


def _prior(n=12) -> PriorBuffer:
    buf = PriorBuffer(n, OBS, ACT, seed=3)
    buf.add(*_rows(np.arange(1, n + 1)))
    return buf


def test_a_full_prior_buffer_refuses_more_rows_and_keeps_its_own():
    buf = _prior(12)
    assert buf.full
    before = {k: v.clone() for k, v in buf.data.items()}
    with pytest.raises(ValueError, match="never overwritten"):
        buf.add(*_rows([99.0]))
    assert all(torch.equal(before[k], buf.data[k]) for k in before)
    partly = PriorBuffer(4, OBS, ACT)
    partly.add(*_rows([1.0, 2.0, 3.0]))
    with pytest.raises(ValueError, match="never overwritten"):
        partly.add(*_rows([4.0, 5.0]))  # one would fit, two do not: nothing is written
    assert len(partly) == 3


def test_the_prior_rows_survive_the_online_buffer_wrapping_around_three_times():
    prior, online = _prior(12), ReplayBuffer(10, OBS, ACT, seed=4)
    before = {k: v.clone() for k, v in prior.data.items()}
    for start in range(0, 35, 5):
        online.add(*_rows(-np.arange(start + 1, start + 6)))
        mixed_batch(online, prior, 16, 0.5)
    assert online.pos == 5 and len(online) == 10  # 35 rows through a ring of 10
    assert all(torch.equal(before[k], prior.data[k]) for k in before)
    assert set(prior.data["rew"].tolist()) == set(range(1, 13))


@pytest.mark.parametrize("share, batch, expected", [(0.5, 64, 32), (0.25, 64, 16), (0.3, 10, 3), (0.0, 8, 0),
                                                    (1.0, 8, 8), (0.5, 7, 4)])
def test_the_prior_share_of_a_batch_is_exactly_the_configured_one(share, batch, expected):
    prior, online = _prior(12), ReplayBuffer(100, OBS, ACT, seed=4)
    online.add(*_rows(-np.arange(1, 41)))
    assert prior_rows(share, batch) == expected
    for _ in range(5):
        b = mixed_batch(online, prior, batch, share)
        assert b["obs"].shape == (batch, OBS)
        from_prior = (b["rew"] > 0).sum().item()
        assert from_prior == expected
        assert bool((b["rew"][:expected] > 0).all()) and bool((b["rew"][expected:] < 0).all())  # prior rows first
        assert torch.equal(b["obs"][:, 0], b["rew"])  # whole rows, not columns of different rows


def test_mixed_sampling_is_seeded_and_round_trips_through_a_checkpoint():
    prior, online = _prior(12), ReplayBuffer(100, OBS, ACT, seed=4)
    online.add(*_rows(-np.arange(1, 41)))
    mixed_batch(online, prior, 16, 0.5)
    state_p, state_o = prior.state_dict(), online.state_dict()
    expected = [mixed_batch(online, prior, 16, 0.5)["rew"] for _ in range(3)]
    again_p, again_o = PriorBuffer(12, OBS, ACT, seed=0), ReplayBuffer(100, OBS, ACT, seed=0)
    again_p.load_state_dict(state_p)
    again_o.load_state_dict(state_o)
    assert again_p.full
    assert all(torch.equal(e, mixed_batch(again_o, again_p, 16, 0.5)["rew"]) for e in expected)


def test_a_plan_outside_its_ranges_is_refused():
    with pytest.raises(ValueError, match="prior_share"):
        PriorPlan(100, 1.5)
    with pytest.raises(ValueError, match="prior_steps"):
        PriorPlan(0, 0.5)


@pytest.mark.parametrize("n_step", [1, 3])
def test_collection_fills_exactly_the_planned_transitions_from_the_actors_own_actions(n_step):
    envs = gym.vector.SyncVectorEnv([TinyEnv, TinyEnv], autoreset_mode=AutoresetMode.SAME_STEP)
    drawn = []

    class Actor:
        def act(self, obs):
            a = torch.full((len(obs), ACT), 0.25 * (len(drawn) % 4))
            drawn.append(a)
            return a

    buf = PriorBuffer(13, OBS, ACT)  # not a multiple of the 2 envs
    steps = collect_prior(Actor(), envs, buf, n_step=n_step, gamma=0.5, seed=0)
    assert buf.full and len(buf) == 13
    assert steps == 2 * len(drawn)
    assert set(buf.data["act"][:, 0].tolist()) <= {0.0, 0.25, 0.5, 0.75}  # the actor's actions, no noise added
    if n_step == 1:
        assert bool((buf.data["steps"] == 1).all())
    else:
        assert buf.data["steps"].max().item() == 3.0


def test_an_unknown_prior_source_is_refused():
    with pytest.raises(ValueError, match="prior_source must be one of base, expert, got 'demo'"):
        PriorPlan(100, 0.5, "demo")
    with pytest.raises(ValueError, match="unknown prior source 'demo'"):
        collect_prior(None, None, PriorBuffer(4, OBS, ACT), n_step=1, gamma=0.5, seed=0, source="demo")


@pytest.mark.parametrize("gain", [None, 0.2])
def test_the_expert_source_stores_the_scripted_experts_own_actions_on_the_drawer(gain):
    """The buffer's actions are, row for row, what a drawer expert (of the planned gain) returns on a twin env reset
    with the collection's seed, and its rewards what that twin env pays."""
    from genrob.policies import expert_for
    from genrob.rl.prior import COLLECT_SEED_OFFSET
    from genrob.tasks.drawer import OpenDrawerEnv

    make = lambda: OpenDrawerEnv(split="train", max_episode_steps=8)  # noqa: E731
    envs = gym.vector.SyncVectorEnv([make], autoreset_mode=AutoresetMode.SAME_STEP)
    obs_dim, act_dim = envs.single_observation_space.shape[0], envs.single_action_space.shape[0]
    buf = PriorBuffer(12, obs_dim, act_dim)
    assert collect_prior(None, envs, buf, n_step=1, gamma=0.9, seed=5, source="expert", expert_gain=gain) == 12

    twin = make()
    expert = expert_for(twin) if gain is None else expert_for(twin, gain=gain)
    twin.reset(seed=(5 * 1_000_003 + COLLECT_SEED_OFFSET) % 2**31)
    acts, rews = [], []
    for _ in range(12):
        a = expert.act(twin)
        acts.append(a)
        _, r, term, trunc, _ = twin.step(a)
        rews.append(r)
        if term or trunc:
            twin.reset()
    np.testing.assert_array_equal(buf.data["act"][:12].numpy(), np.stack(acts))
    np.testing.assert_allclose(buf.data["rew"][:12].numpy(), np.asarray(rews, np.float32), rtol=0, atol=0)
    assert np.abs(np.stack(acts)[:, :6]).max() > 0.1  # the expert moved: the check compares real actions
    if gain is not None:  # and the gain reached it: the default expert acts otherwise on the same steps
        other = expert_for(make())
        twin.reset(seed=(5 * 1_000_003 + COLLECT_SEED_OFFSET) % 2**31)
        assert not np.allclose(other.act(twin), acts[0])


def test_the_expert_source_needs_a_synchronous_vector_env():
    class Async:
        def reset(self, seed=None):
            return np.zeros((1, OBS), np.float32), {}

    with pytest.raises(ValueError, match="needs --env.vectorization sync"):
        collect_prior(None, Async(), PriorBuffer(4, OBS, ACT), n_step=1, gamma=0.5, seed=0, source="expert")


def test_an_episode_end_stores_the_true_last_observation_not_the_next_episodes_first():
    """TinyEnv truncates after 8 steps; SAME_STEP autoreset returns the next episode's first observation there and
    the true last one under ``final_obs``: row 8k-1's next_obs must be that last one, and equal a twin env's."""
    from genrob.rl.prior import COLLECT_SEED_OFFSET
    from .tiny_env import EPISODE

    envs = gym.vector.SyncVectorEnv([TinyEnv], autoreset_mode=AutoresetMode.SAME_STEP)

    class Zero:
        def act(self, obs):
            return torch.zeros(len(obs), ACT)

    buf = PriorBuffer(2 * EPISODE, OBS, ACT)
    collect_prior(Zero(), envs, buf, n_step=1, gamma=0.5, seed=0)
    twin = TinyEnv()
    obs, _ = twin.reset(seed=(0 * 1_000_003 + COLLECT_SEED_OFFSET) % 2**31)
    for t in range(2 * EPISODE):
        nxt, *_ , trunc, _ = twin.step(np.zeros(ACT, np.float32))
        np.testing.assert_array_equal(buf.data["obs"][t].numpy(), obs)
        np.testing.assert_array_equal(buf.data["next_obs"][t].numpy(), nxt)  # the last one at t = 7 and 15
        obs = twin.reset()[0] if trunc else nxt
    assert not bool(buf.data["term"].any())  # truncation is not a termination


def test_the_expert_gain_is_refused_outside_its_range():
    assert PriorPlan(4, 0.5, "expert", expert_gain=1.0).expert_gain == 1.0
    for gain in (0.0, 1.01):
        with pytest.raises(ValueError, match="expert_gain must lie in"):
            PriorPlan(4, 0.5, "expert", expert_gain=gain)


@pytest.mark.parametrize("steps, share", [(1, 0.0), (1, 1.0), (5, 0.5)])
def test_the_smallest_plans_are_accepted(steps, share):
    assert PriorPlan(steps, share).steps == steps


@pytest.mark.parametrize("steps, share, match", [(0, 0.5, "prior_steps"), (2, -0.01, "prior_share"),
                                                 (2, 1.01, "prior_share")])
def test_plans_just_outside_are_refused(steps, share, match):
    with pytest.raises(ValueError, match=match):
        PriorPlan(steps, share)
