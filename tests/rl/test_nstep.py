"""n-step returns: the accumulator's transitions by hand, the critic's gamma^k bootstrap, and the training loop's
stored n-step rows (with episode ends and the checkpoint cut)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch
from safetensors.torch import load_file

from genrob.rl.buffer import ReplayBuffer
from genrob.rl.nstep import NStepAccumulator
from genrob.rl.pretrain import pretrain

from .helpers import tiny_config
from .test_buffer_transitions import TERMINATE_AT, TRUNCATE_AT, _register
from .test_sac_target import GAMMA, ONLINE_Q, _agent, _batch


def _step(acc, t, rew, done=False, term=False, env_obs=None):
    """One single-env step: obs t, action t, next obs t + 1."""
    obs = np.array([[t]], np.float32) if env_obs is None else env_obs
    return acc.push(obs, obs * 10, np.array([rew]), obs + 1, np.array([term]), np.array([done]))


def _rows(out):
    obs, act, rew, nxt, term, steps = out
    return [(o[0], a[0], r, n[0], te, s) for o, a, r, n, te, s in zip(obs, act, rew, nxt, term, steps)]


def test_a_running_episode_emits_one_n_step_transition_per_step_once_n_are_seen():
    acc = NStepAccumulator(num_envs=1, n=3, gamma=0.5)
    assert _step(acc, 0, 1.0) is None and _step(acc, 1, 2.0) is None
    # rewards 1, 2, 4 -> 1 + 0.5 * 2 + 0.25 * 4 = 3; obs 0 -> next obs 3, three steps ahead
    assert _rows(_step(acc, 2, 4.0)) == [(0, 0, 3.0, 3, 0.0, 3.0)]
    assert _rows(_step(acc, 3, 8.0)) == [(1, 10, 2 + 2 + 2, 4, 0.0, 3.0)]


@pytest.mark.parametrize("term", [True, False])
def test_an_episode_end_drains_the_queue_with_shorter_lookaheads(term):
    acc = NStepAccumulator(num_envs=1, n=3, gamma=0.5)
    _step(acc, 0, 1.0)
    rows = _rows(_step(acc, 1, 2.0, done=True, term=term))
    t = float(term)  # terminated: nothing bootstraps; truncated: both bootstrap from the final obs (2)
    assert rows == [(0, 0, 1 + 0.5 * 2, 2, t, 2.0), (1, 10, 2.0, 2, t, 1.0)]
    assert _step(acc, 5, 1.0) is None  # the queue restarted empty


def test_flush_cuts_every_pending_transition_at_the_last_observation_seen():
    acc = NStepAccumulator(num_envs=1, n=4, gamma=0.5)
    _step(acc, 0, 1.0), _step(acc, 1, 2.0)
    assert _rows(acc.flush()) == [(0, 0, 2.0, 2, 0.0, 2.0), (1, 10, 2.0, 2, 0.0, 1.0)]
    assert acc.flush() is None


def test_envs_are_queued_apart_and_n_one_is_plain_transitions():
    acc = NStepAccumulator(num_envs=2, n=2, gamma=0.5)
    obs = np.array([[0.0], [100.0]], np.float32)
    first = acc.push(obs, obs, np.array([1.0, 5.0]), obs + 1, np.array([False, True]), np.array([False, True]))
    assert _rows(first) == [(100, 100, 5.0, 101, 1.0, 1.0)]  # env 1 ended; env 0 waits for its second step
    second = acc.push(obs + 1, obs + 1, np.array([2.0, 7.0]), obs + 2, np.array([False, False]),
                      np.array([False, False]))
    assert _rows(second) == [(0, 0, 1 + 0.5 * 2, 2, 0.0, 2.0)]
    plain = NStepAccumulator(num_envs=1, n=1, gamma=0.5)
    assert _rows(_step(plain, 0, 3.0)) == [(0, 0, 3.0, 1, 0.0, 1.0)]
    with pytest.raises(ValueError, match="n_step must be >= 1"):
        NStepAccumulator(num_envs=1, n=0, gamma=0.5)


def test_the_critic_bootstraps_with_gamma_to_the_lookahead():
    """The hand-computed batch of test_sac_target with steps 2 / 3 / 1: targets 1 + g^2 (-0.5), 0 + g^3 (-3), 2."""
    batch = _batch()
    batch["steps"] = torch.tensor([2.0, 3.0, 1.0])
    targets = [1 + GAMMA**2 * -0.5, GAMMA**3 * -3, 2.0]
    expected = 2 * sum((q - y) ** 2 for q in ONLINE_Q for y in targets) / 6
    assert _agent().update(batch)["losses/qf_loss"].item() == pytest.approx(expected, rel=1e-6)
    ones = _batch()
    ones["steps"] = torch.ones(3)
    assert _agent().update(ones)["losses/qf_loss"].item() == _agent().update(_batch())["losses/qf_loss"].item()


def test_a_replay_checkpoint_without_lookaheads_loads_as_one_step():
    buf = ReplayBuffer(8, 2, 1)
    buf.add(np.zeros((3, 2)), np.zeros((3, 1)), np.zeros(3), np.zeros((3, 2)), np.zeros(3), np.array([3, 2, 1]))
    old = {k: v for k, v in buf.state_dict().items() if k != "steps"}
    back = ReplayBuffer(8, 2, 1)
    back.data["steps"][:] = 7.0
    back.load_state_dict(old)
    assert back.data["steps"][:3].tolist() == [1.0, 1.0, 1.0]


def test_the_training_loop_stores_n_step_rows_and_cuts_them_at_the_checkpoint(tmp_path):
    """EpisodesEnv (test_buffer_transitions): kind 0 terminates at t = 3 with rewards 1, 2, 3; kind 1 is truncated
    at t = 4 with rewards 11 .. 14. n = 2, gamma 0.5 (the tiny config's). The checkpoint after 5 steps cuts the
    kind-1 episode after its second step (t = 2)."""
    cfg = tiny_config(tmp_path, total_steps=20, checkpoint_every=5)
    cfg = dataclasses.replace(
        cfg,
        env=dataclasses.replace(cfg.env, task=_register(), num_envs=1),
        train=dataclasses.replace(cfg.train, learning_starts=100, n_step=2),
        sac=dataclasses.replace(cfg.sac, gamma=0.5),
        run=dataclasses.replace(cfg.run, stop_after=6),
    )
    run_dir, result = pretrain(cfg)
    assert result is None and TERMINATE_AT == 3 and TRUNCATE_AT == 4
    buf = load_file(run_dir / "checkpoints" / "step_000000005" / "replay.safetensors")
    rows = [(tuple(o), r, tuple(n), te, s) for o, r, n, te, s in
            zip(buf["obs"].tolist(), buf["rew"].tolist(), buf["next_obs"].tolist(), buf["term"].tolist(),
                buf["steps"].tolist())]
    assert rows == [
        ((0, 0), 1 + 0.5 * 2, (2, 0), 0.0, 2.0),
        ((1, 0), 2 + 0.5 * 3, (3, 0), 1.0, 2.0),  # the terminal step ends the episode: drained with term 1
        ((2, 0), 3.0, (3, 0), 1.0, 1.0),
        ((0, 1), 11 + 0.5 * 12, (2, 1), 0.0, 2.0),
        ((1, 1), 12.0, (2, 1), 0.0, 1.0),  # the checkpoint's cut: bootstraps from the last obs seen
    ]
