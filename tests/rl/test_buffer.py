"""The replay buffer on its own: ring positions, what sampling can return, checkpoint state and its errors."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from genrob.rl.buffer import FIELDS, ReplayBuffer


def _add(buf: ReplayBuffer, first: int, n: int) -> None:
    """n transitions numbered first, first + 1, ...: obs = (k, -k), act = k / 10, rew = k, next_obs = obs + 1,
    term = k odd."""
    k = np.arange(first, first + n, dtype=float)
    buf.add(np.stack([k, -k], 1), (k / 10)[:, None], k, np.stack([k + 1, -k + 1], 1), k % 2)


def test_rows_land_in_ring_order_and_a_batch_wraps_around_the_end():
    buf = ReplayBuffer(5, 2, 1)
    assert len(buf) == 0 and buf.pos == 0
    _add(buf, 0, 3)
    assert (len(buf), buf.pos) == (3, 3)
    _add(buf, 3, 4)  # 3, 4 fill slots 3, 4; 5, 6 overwrite slots 0, 1
    assert (len(buf), buf.pos) == (5, 2)
    assert buf.data["rew"].tolist() == [5, 6, 2, 3, 4]
    assert buf.data["obs"][:, 1].tolist() == [-5, -6, -2, -3, -4]
    assert buf.data["act"][:, 0].tolist() == pytest.approx([0.5, 0.6, 0.2, 0.3, 0.4])
    assert buf.data["next_obs"][:, 0].tolist() == [6, 7, 3, 4, 5]
    assert buf.data["term"].tolist() == [1, 0, 0, 1, 0]
    assert all(buf.data[k].dtype == torch.float32 for k in FIELDS)
    _add(buf, 7, 3)  # exactly to the end and round again: 7, 8, 9 -> slots 2, 3, 4
    assert (len(buf), buf.pos) == (5, 0) and buf.data["rew"].tolist() == [5, 6, 7, 8, 9]


def test_a_single_transition_per_call_and_boolean_terminations():
    buf = ReplayBuffer(3, 2, 2)
    buf.add(np.ones((1, 2)), np.full((1, 2), 0.5), np.array([2.0]), np.zeros((1, 2)), np.array([True]))
    assert (len(buf), buf.pos) == (1, 1)
    assert buf.data["act"][0].tolist() == [0.5, 0.5] and buf.data["term"][0].item() == 1.0


def test_samples_come_only_from_the_filled_part_and_are_whole_rows():
    buf = ReplayBuffer(100, 2, 1, seed=3)
    _add(buf, 0, 7)
    batch = buf.sample(500)
    assert set(batch) == set(FIELDS) and batch["obs"].shape == (500, 2) and batch["rew"].shape == (500,)
    assert set(batch["rew"].tolist()) == set(range(7))  # every stored row, nothing from the zero tail
    k = batch["rew"]
    assert torch.equal(batch["obs"][:, 0], k) and torch.equal(batch["obs"][:, 1], -k)
    assert torch.equal(batch["next_obs"][:, 0], k + 1) and torch.equal(batch["term"], k % 2)
    assert torch.allclose(batch["act"][:, 0], k / 10)


def test_sampling_is_seeded():
    a, b, c = ReplayBuffer(50, 2, 1, seed=1), ReplayBuffer(50, 2, 1, seed=1), ReplayBuffer(50, 2, 1, seed=2)
    for buf in (a, b, c):
        _add(buf, 0, 50)
    assert torch.equal(a.sample(32)["rew"], b.sample(32)["rew"])
    assert not torch.equal(a.sample(32)["rew"], c.sample(32)["rew"])


def test_state_dict_holds_the_filled_part_and_restores_sampling_exactly():
    buf = ReplayBuffer(10, 2, 1, seed=4)
    _add(buf, 0, 6)
    buf.sample(3)  # advance the sampler: its state must travel too
    state = buf.state_dict()
    assert state["rew"].tolist() == [0, 1, 2, 3, 4, 5] and state["obs"].shape == (6, 2)
    assert state["meta"].tolist() == [10, 2, 1, 6, 6]
    again = ReplayBuffer(10, 2, 1, seed=99)
    again.load_state_dict(state)
    assert (len(again), again.pos) == (6, 6)
    for key in FIELDS:
        assert torch.equal(again.data[key], buf.data[key]), key
    assert torch.equal(again.sample(20)["rew"], buf.sample(20)["rew"])
    _add(again, 6, 1)
    _add(buf, 6, 1)
    assert torch.equal(again.data["rew"], buf.data["rew"])


def test_a_full_ring_resumes_at_its_write_position():
    buf = ReplayBuffer(4, 2, 1)
    _add(buf, 0, 6)  # pos 2, full
    again = ReplayBuffer(4, 2, 1)
    again.load_state_dict(buf.state_dict())
    assert (len(again), again.pos) == (4, 2)
    _add(again, 6, 1)
    assert again.data["rew"].tolist() == [4, 5, 6, 3]


def test_another_capacity_continues_after_the_stored_rows():
    buf = ReplayBuffer(4, 2, 1)
    _add(buf, 0, 3)
    bigger = ReplayBuffer(6, 2, 1)
    bigger.load_state_dict(buf.state_dict())
    assert (len(bigger), bigger.pos) == (3, 3)
    _add(buf, 0, 1)  # full at capacity 4: pos wraps to 0
    exact = ReplayBuffer(4, 2, 1)
    exact.load_state_dict(buf.state_dict())
    assert (len(exact), exact.pos) == (4, 0)
    five = ReplayBuffer(8, 2, 1)
    _add(five, 0, 5)
    small = ReplayBuffer(5, 2, 1)
    small.load_state_dict(five.state_dict())
    assert (len(small), small.pos) == (5, 0)  # 5 rows fill a ring of 5: the next write goes to slot 0


@pytest.mark.parametrize("capacity, obs_dim, act_dim, match", [
    (2, 2, 1, "capacity 2"), (4, 3, 1, "obs 3"), (4, 2, 2, "act 2")])
def test_a_state_that_does_not_fit_is_refused_with_the_numbers(capacity, obs_dim, act_dim, match):
    buf = ReplayBuffer(4, 2, 1)
    _add(buf, 0, 3)
    with pytest.raises(ValueError, match=match) as err:
        ReplayBuffer(capacity, obs_dim, act_dim).load_state_dict(buf.state_dict())
    assert "4/2/1/3" in str(err.value)


def test_the_default_sampler_seed_is_zero():
    a, b = ReplayBuffer(20, 2, 1), ReplayBuffer(20, 2, 1, seed=0)
    for buf in (a, b):
        _add(buf, 0, 20)
    assert torch.equal(a.sample(16)["rew"], b.sample(16)["rew"])
